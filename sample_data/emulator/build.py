"""Build (or rebuild) the sample emulator FMU and check it with fmpy's validator.

    python sample_data/emulator/build.py [--rebuild] [--cooling] [--out FILE]

Without ``--out`` the FMU goes to the cache used by ``core.systems.sample_fmu_path()``
(``sample_data/emulator/build/``, git-ignored). Prints the path of the FMU.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from fmpy.validation import validate_fmu

from core.systems import sample_fmu_path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rebuild", action="store_true", help="build even if cached")
    parser.add_argument("--cooling", action="store_true", help="the variant with cooling")
    parser.add_argument("--out", type=Path, help="also copy the FMU to this file")
    args = parser.parse_args()
    fmu = sample_fmu_path(rebuild=args.rebuild, cooling=args.cooling)
    problems = validate_fmu(str(fmu))
    for problem in problems:
        print(f"fmpy validate: {problem}", file=sys.stderr)
    if args.out:
        shutil.copyfile(fmu, args.out)
        fmu = args.out
    print(fmu)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
