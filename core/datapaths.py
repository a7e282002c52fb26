"""Where MPC Studio may read files from, and which names may become file names.

Every file that a Scenario or an import reads resolves (symbolic links followed) under an
*allowed data root*:

* ``sample_data/`` of this installation;
* the study's folder (the folder of the scenario file; a Scenario without a file, e.g. one read
  from the store or imported, has ``sample_data/`` as its folder);
* the store's file area: the folder that holds the store file;
* the folders an administrator lists in the environment variable :data:`ENV_ROOTS`
  (``MPC_STUDIO_DATA_ROOTS``, separated by ``os.pathsep``, ``:`` on Linux).

Anything else, an absolute path such as ``/etc/passwd`` or a relative one that climbs out with
``..``, is a :class:`~core.errors.PathError` that names the path and the field, and never
quotes the file (it is not read at all).

Names that become parts of paths (the series of a run, written as
``timeseries/<series>.parquet``) are checked by :func:`check_name`: a safe character set,
no separators, no ``..``, not empty, at most :data:`MAX_NAME_LENGTH` characters.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from pathlib import Path

from core.errors import PathError

ENV_ROOTS = "MPC_STUDIO_DATA_ROOTS"
SAMPLE_DATA = Path(__file__).resolve().parents[1] / "sample_data"
MAX_NAME_LENGTH = 64
#: Letters, digits, ``_``, ``-`` and ``.``, starting with a letter or digit.
SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


def check_name(name: object, what: str = "name", *, file: str | None = None) -> str:
    """``name`` if it is safe as one component of a file name; else :class:`PathError`.

    Safe: a string of letters, digits, ``_ - .`` starting with a letter or digit, without
    ``..``, at most :data:`MAX_NAME_LENGTH` characters (so no ``/``, ``\\``, drive letters,
    absolute paths or hidden files).
    """
    text = name if isinstance(name, str) else None
    ok = (
        text is not None
        and 0 < len(text) <= MAX_NAME_LENGTH
        and SAFE_NAME.fullmatch(text) is not None
        and ".." not in text
    )
    if not ok:
        shown = repr(name) if text is None or len(text) <= 80 else repr(text[:77]) + "..."
        raise PathError(
            f"{what} cannot be used as a file name",
            file=file,
            column=what,
            expected=f"1 to {MAX_NAME_LENGTH} letters, digits, '_', '-' or '.' (no '/', '\\', "
            "'..'), starting with a letter or digit",
            found=shown,
        )
    return text


def configured_roots() -> list[Path]:
    """The folders listed in ``$MPC_STUDIO_DATA_ROOTS`` (resolved; empty entries skipped)."""
    value = os.environ.get(ENV_ROOTS, "")
    return [Path(p).expanduser().resolve() for p in value.split(os.pathsep) if p.strip()]


def allowed_roots(*extra: str | os.PathLike | None) -> list[Path]:
    """``sample_data/``, the ``extra`` folders (the study's folder, the store's area...) and
    the configured roots, resolved, without duplicates."""
    roots: list[Path] = []
    for root in (SAMPLE_DATA, *extra, *configured_roots()):
        if root is None:
            continue
        path = Path(root).expanduser().resolve()
        if path not in roots:
            roots.append(path)
    return roots


def store_area(store) -> Path | None:
    """The store's file area: the folder holding the store file (None without a store)."""
    path = getattr(store, "path", None)
    return None if path is None else Path(path).resolve().parent


def resolve_under(
    path: str | os.PathLike,
    roots: Iterable[str | os.PathLike],
    *,
    base: str | os.PathLike | None = None,
    what: str = "path",
) -> Path:
    """``path`` (relative ones from ``base``) resolved, symbolic links followed; raises
    :class:`PathError` unless it lies under one of ``roots``. Nothing is opened."""
    raw = Path(path)
    if "\x00" in str(path):
        raise PathError("not a usable path", column=what, found="a NUL character")
    if not raw.is_absolute() and base is not None:
        raw = Path(base) / raw
    try:
        real = raw.expanduser().resolve()
    except (OSError, RuntimeError) as err:  # a symlink loop, a name too long
        raise PathError(
            "not a usable path", column=what, found=f"{path} ({type(err).__name__})"
        ) from None
    resolved_roots = [Path(r).resolve() for r in roots]
    if not any(real == r or real.is_relative_to(r) for r in resolved_roots):
        raise PathError(
            f"{str(path)!r} is outside the folders MPC Studio may read",
            column=what,
            expected="a file under "
            + ", ".join(str(r) for r in resolved_roots)
            + f" (an administrator can add folders with {ENV_ROOTS})",
            found=str(real),
        )
    return real


def scenario_roots(scenario, store=None) -> list[Path]:
    """The allowed roots of a Scenario: its folder, the store's area, sample_data, configured."""
    return allowed_roots(scenario.base_dir, store_area(store))


def source_file(scenario, path: str, where: str, store=None) -> Path:
    """The file of a ``path`` source of ``scenario`` (relative to its folder), checked to be
    under :func:`scenario_roots` and to exist; raises :class:`~core.errors.ScenarioError`
    naming the field ``where``."""
    from core.errors import ScenarioError

    try:
        real = resolve_under(
            path, scenario_roots(scenario, store), base=scenario.base_dir, what=where
        )
    except PathError as err:
        raise ScenarioError(str(err)) from None
    if not real.is_file():
        raise ScenarioError(f"{where}: file not found: {real}")
    return real
