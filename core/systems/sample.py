"""Build the sample three-zone emulator FMU from its C source (``sample_data/emulator``).

Two variants share ``emulator.c``: the winter emulator ``ThreeZoneEmulator`` (heaters only; its
``modelDescription.xml`` and ``emulator_vars.h`` next to the source) and
``ThreeZoneCoolingEmulator`` (a cooling heat pump per zone as well; both files in
``cooling/``), chosen by ``sample_fmu_path(cooling=...)``.

The FMU is built with the C compiler (``$CC``, else ``gcc``/``cc``) against the FMI 2.0 headers
that ship in fmpy, zipped with its ``modelDescription.xml`` and sources, and cached under
``sample_data/emulator/build/`` (git-ignored) or, if that is not writable, the user cache dir.
A stamp of the source hash decides when to rebuild. A file lock makes concurrent first uses
(pytest workers, Dask workers) build once.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from core.errors import FMUError

EMULATOR_DIR = Path(__file__).resolve().parents[2] / "sample_data" / "emulator"
MODEL_IDENTIFIER = "ThreeZoneEmulator"
COOLING_IDENTIFIER = "ThreeZoneCoolingEmulator"
SOURCES = ("emulator.c", "emulator_vars.h")
VARIANTS = {False: (MODEL_IDENTIFIER, ""), True: (COOLING_IDENTIFIER, "cooling")}
"""``cooling -> (model identifier, folder of its modelDescription.xml and header)``."""


def _variant_files(src_dir: Path, cooling: bool) -> dict[str, Path]:
    """``{name in the FMU: file}`` of the model description and sources of a variant."""
    folder = src_dir / VARIANTS[cooling][1]
    return {
        "modelDescription.xml": folder / "modelDescription.xml",
        "emulator.c": src_dir / "emulator.c",
        "emulator_vars.h": folder / "emulator_vars.h",
    }


def fmi_headers_dir() -> Path:
    """The folder of FMI headers shipped by fmpy (``fmpy/c-code``)."""
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "c-code"


def platform_tag() -> tuple[str, str]:
    """FMI 2.0 binaries folder name and shared-library suffix for this machine."""
    import fmpy

    return fmpy.platform, fmpy.sharedLibraryExtension


def _source_hash(src_dir: Path, cooling: bool = False) -> str:
    h = hashlib.sha256()
    files = _variant_files(src_dir, cooling)
    for name in (*SOURCES, "modelDescription.xml"):
        h.update(name.encode())
        h.update(files[name].read_bytes())
    return h.hexdigest()[:16]


def _compiler() -> str:
    for cand in (os.environ.get("CC"), "gcc", "cc", "clang"):
        if cand and shutil.which(cand):
            return cand
    raise FMUError(
        "cannot build the sample emulator FMU: no C compiler found "
        "(expected gcc, cc or clang on PATH, or $CC)"
    )


def build_fmu(src_dir: Path, out_path: Path, cooling: bool = False) -> Path:
    """Compile ``src_dir/emulator.c`` into a source+binary FMU at ``out_path`` and return it
    (the winter variant, or with ``cooling`` the variant with cooling heat pumps)."""
    src_dir = Path(src_dir)
    out_path = Path(out_path)
    plat, ext = platform_tag()
    files = _variant_files(src_dir, cooling)
    with tempfile.TemporaryDirectory(prefix="mpc_fmu_build_") as tmp:
        staged_src = Path(tmp) / "src"  # the variant's header beside the one C source
        staged_src.mkdir()
        for name in SOURCES:
            shutil.copyfile(files[name], staged_src / name)
        lib = Path(tmp) / f"{VARIANTS[cooling][0]}{ext}"
        cmd = [
            _compiler(),
            "-shared",
            "-fPIC",
            "-O2",
            "-I",
            str(fmi_headers_dir()),
            "-I",
            str(staged_src),
            str(staged_src / "emulator.c"),
            "-o",
            str(lib),
            "-lm",
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise FMUError(
                f"cannot build the sample emulator FMU: {' '.join(cmd)} failed "
                f"with exit code {proc.returncode}:\n{proc.stderr[-2000:]}"
            )
        tmp_fmu = Path(tmp) / "out.fmu"
        with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.write(files["modelDescription.xml"], "modelDescription.xml")
            zf.write(lib, f"binaries/{plat}/{lib.name}")
            for name in SOURCES:
                zf.write(staged_src / name, f"sources/{name}")
        out_path.parent.mkdir(parents=True, exist_ok=True)
        staged = out_path.with_suffix(f".tmp{os.getpid()}")
        shutil.copyfile(tmp_fmu, staged)
        os.replace(staged, out_path)
    return out_path


def _cache_dirs() -> list[Path]:
    dirs = [EMULATOR_DIR / "build"]
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    dirs.append(Path(base) / "mpc_studio" / "emulator")
    return dirs


def sample_fmu_path(rebuild: bool = False, cooling: bool = False) -> Path:
    """The sample three-zone emulator FMU, built from C on first use and cached.

    Parameters
    ----------
    rebuild: build again even if a cached FMU for the current sources exists.
    cooling: the variant with a cooling heat pump per zone (``ThreeZoneCoolingEmulator``)
        instead of the winter emulator with heaters only (``ThreeZoneEmulator``).

    Returns the path of the FMU (``<identifier>-<source hash>-<platform>.fmu``). Raises :class:`FMUError` when the sources are
    missing or no C compiler is available.
    """
    if not (EMULATOR_DIR / "emulator.c").is_file():
        raise FMUError(f"sample emulator sources not found in {EMULATOR_DIR}")
    digest = _source_hash(EMULATOR_DIR, cooling)
    last_error: OSError | None = None
    for cache in _cache_dirs():
        try:
            cache.mkdir(parents=True, exist_ok=True)
            fmu = cache / f"{VARIANTS[cooling][0]}-{digest}-{sys.platform}.fmu"
            with open(cache / ".lock", "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)
                try:
                    if rebuild or not fmu.is_file():
                        # builds of older sources stay: a running session may hold their path
                        build_fmu(EMULATOR_DIR, fmu, cooling)
                finally:
                    fcntl.flock(lock, fcntl.LOCK_UN)
            return fmu
        except OSError as err:  # read-only checkout: fall back to the user cache
            last_error = err
    raise FMUError(f"cannot write the sample emulator FMU to any cache folder: {last_error}")
