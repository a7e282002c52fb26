"""Benchmark: core.exodata.read_epw against pvlib.iotools.read_epw on the same full-year file.

Both read the same bytes from memory (no disk cache effects), best of ``--repeat`` runs of
``--number`` reads each. Prints both times and the ratio ours / pvlib (aim: <= 1).

    python bench/bench_epw.py [--file FILE.epw] [--number 5] [--repeat 5]

Default files: the shared Chicago TMY3 (``$MPC_STUDIO_SHARED_DATA`` or ``../shared/data``) when
present, and the project's synthetic sample year.
"""

from __future__ import annotations

import argparse
import io
import os
import timeit
from pathlib import Path

import pvlib

from core.exodata import read_epw

REPO = Path(__file__).resolve().parents[1]


def _default_files() -> list[Path]:
    shared = Path(os.environ.get("MPC_STUDIO_SHARED_DATA", REPO.parent / "shared" / "data"))
    files = sorted(shared.glob("*.epw")) if shared.is_dir() else []
    return [*files[:1], REPO / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"]


def bench(path: Path, number: int, repeat: int) -> tuple[float, float]:
    data = path.read_bytes()
    text = data.decode("latin-1")

    def ours():
        read_epw(io.BytesIO(data))

    def theirs():
        pvlib.iotools.read_epw(io.StringIO(text))

    ours()
    theirs()  # warm-up: imports, timezonefinder
    t_ours = min(timeit.repeat(ours, number=number, repeat=repeat)) / number
    t_pvlib = min(timeit.repeat(theirs, number=number, repeat=repeat)) / number
    return t_ours, t_pvlib


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--file", type=Path, action="append")
    parser.add_argument("--number", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"pvlib {pvlib.__version__}")
    for path in args.file or _default_files():
        t_ours, t_pvlib = bench(path, args.number, args.repeat)
        print(
            f"{path.name}: read_epw {t_ours * 1e3:.1f} ms, pvlib.iotools.read_epw "
            f"{t_pvlib * 1e3:.1f} ms, ratio ours/pvlib {t_ours / t_pvlib:.2f}"
        )


if __name__ == "__main__":
    main()
