"""Check an FMU archive before anything reads or extracts it, then extract it safely.

An uploaded FMU is a zip from anyone. Before extraction we require: a zip file; no absolute
paths, ``..`` components, backslash tricks or symbolic links; a cap on the number of entries,
on the unpacked size and on the compression ratio of each entry (zip bombs); a well-formed
``modelDescription.xml``. Loading for simulation also requires a binary for this platform.
"""

from __future__ import annotations

import re
import shutil
import stat
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from core.errors import FMUArchiveError


@dataclass(frozen=True)
class ArchiveLimits:
    """Caps applied to an FMU archive before it is extracted."""

    max_unpacked_bytes: int = 512 * 1024 * 1024
    """Largest total unpacked size of all entries [bytes]."""
    max_ratio: float = 200.0
    """Largest unpacked/compressed size ratio of an entry larger than 1 MiB [1]."""
    max_entries: int = 20000
    """Largest number of entries in the archive [1]."""


_DRIVE = re.compile(r"^[A-Za-z]:")


def _label(path) -> str:
    return Path(path).name if isinstance(path, (str, Path)) else "<upload>"


def _describe_start(path: Path) -> str:
    try:
        head = path.read_bytes()[:8]
    except OSError as err:
        return f"an unreadable file ({err.strerror})"
    if not head:
        return "an empty file"
    if head.lstrip().startswith(b"<"):
        return "an XML or HTML text file"
    return f"a file starting with bytes {head!r}"


def _safe_member_name(info: zipfile.ZipInfo, label: str) -> PurePosixPath:
    raw = info.filename
    name = raw.replace("\\", "/")
    if name.startswith("/") or _DRIVE.match(name):
        raise FMUArchiveError(
            f"{label}: unsafe entry {raw!r}: absolute paths are not allowed in an FMU "
            "(expected a relative path such as 'binaries/linux64/Model.so')"
        )
    parts = PurePosixPath(name).parts
    if any(p == ".." for p in parts):
        raise FMUArchiveError(
            f"{label}: unsafe entry {raw!r}: '..' would write outside the extraction folder"
        )
    mode = info.external_attr >> 16
    if stat.S_ISLNK(mode):
        raise FMUArchiveError(f"{label}: unsafe entry {raw!r}: symbolic links are not allowed")
    return PurePosixPath(*[p for p in parts if p not in ("", ".")])


def check_archive(path, limits: ArchiveLimits = ArchiveLimits()) -> list[zipfile.ZipInfo]:
    """Validate the zip structure of an FMU and return its entries.

    Parameters
    ----------
    path: the ``.fmu`` file.
    limits: size and count caps.

    Raises :class:`FMUArchiveError` naming the file, the entry and what was wrong.
    """
    path = Path(path)
    label = _label(path)
    if not path.is_file():
        raise FMUArchiveError(f"{label}: FMU file not found at {path}")
    if not zipfile.is_zipfile(path):
        raise FMUArchiveError(
            f"{label}: not an FMU (expected a zip archive, found {_describe_start(path)})"
        )
    try:
        with zipfile.ZipFile(path) as zf:
            infos = zf.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as err:
        raise FMUArchiveError(f"{label}: damaged zip archive ({err})") from err
    if len(infos) > limits.max_entries:
        raise FMUArchiveError(
            f"{label}: too many entries (expected at most {limits.max_entries}, found {len(infos)})"
        )
    seen, total = set(), 0
    for info in infos:
        name = _safe_member_name(info, label)
        key = str(name).lower()
        if key in seen and not info.is_dir():
            raise FMUArchiveError(f"{label}: duplicate entry {info.filename!r}")
        seen.add(key)
        total += info.file_size
        if total > limits.max_unpacked_bytes:
            raise FMUArchiveError(
                f"{label}: unpacked size too large at entry {info.filename!r} (expected at most "
                f"{limits.max_unpacked_bytes / 2**20:.0f} MiB in total, found more than "
                f"{total / 2**20:.0f} MiB)"
            )
        ratio = info.file_size / max(info.compress_size, 1)
        if info.file_size > 2**20 and ratio > limits.max_ratio:
            raise FMUArchiveError(
                f"{label}: entry {info.filename!r} looks like a zip bomb (expected a compression "
                f"ratio of at most {limits.max_ratio:.0f}, found {ratio:.0f})"
            )
    if "modeldescription.xml" not in seen:
        raise FMUArchiveError(
            f"{label}: not an FMU (expected modelDescription.xml at the top of the archive, "
            f"found {len(infos)} entries without it)"
        )
    return infos


def read_model_description_xml(path, limits: ArchiveLimits = ArchiveLimits()) -> bytes:
    """Check the archive and return the bytes of a well-formed ``modelDescription.xml``."""
    check_archive(path, limits)
    label = _label(path)
    with zipfile.ZipFile(path) as zf:
        xml = zf.read("modelDescription.xml")
    try:
        parser = ET.XMLParser()
        parser.feed(xml)
        root = parser.close()
    except ET.ParseError as err:
        line, col = err.position
        reason = re.sub(r": line \d+, column \d+$", "", str(err))
        raise FMUArchiveError(
            f"{label}: modelDescription.xml, line {line}, column {col + 1}: invalid XML "
            f"(expected a well-formed FMI model description, found: {reason})"
        ) from err
    if root.tag != "fmiModelDescription":
        raise FMUArchiveError(
            f"{label}: modelDescription.xml: unexpected root element (expected "
            f"<fmiModelDescription>, found <{root.tag}>)"
        )
    return xml


def binary_path(platform_dir: str, model_identifier: str, suffix: str) -> str:
    """Archive path of the shared library for one platform."""
    return f"binaries/{platform_dir}/{model_identifier}{suffix}"


def require_binary(path, candidates: list[str]) -> str:
    """Return the first of ``candidates`` (archive paths) present in the FMU, else raise."""
    label = _label(path)
    with zipfile.ZipFile(path) as zf:
        names = {i.filename.replace("\\", "/") for i in zf.infolist()}
    for cand in candidates:
        if cand in names:
            return cand
    platforms = sorted(
        {n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2}
    )
    found = ", ".join(platforms) if platforms else "no binaries at all"
    if any(n.startswith("sources/") for n in names):
        found += " (it has C sources, but the sandbox does not compile uploaded code)"
    raise FMUArchiveError(
        f"{label}: no binary for this platform (expected {' or '.join(candidates)}, found {found})"
    )


def safe_extract(path, dest, limits: ArchiveLimits = ArchiveLimits()) -> Path:
    """Extract a checked FMU into ``dest`` (created) and return it.

    Each entry is written to a path proven to lie inside ``dest`` and copied by streaming with
    a running byte count, so a lying size field cannot unpack more than the limit.
    """
    infos = check_archive(path, limits)
    label = _label(path)
    dest = Path(dest).resolve()
    dest.mkdir(parents=True, exist_ok=True)
    budget = limits.max_unpacked_bytes
    with zipfile.ZipFile(path) as zf:
        for info in infos:
            rel = _safe_member_name(info, label)
            if not rel.parts:
                continue
            target = (dest / Path(*rel.parts)).resolve()
            if dest not in target.parents:
                raise FMUArchiveError(f"{label}: unsafe entry {info.filename!r}")
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, open(target, "wb") as out:
                while chunk := src.read(1 << 20):
                    budget -= len(chunk)
                    if budget < 0:
                        raise FMUArchiveError(
                            f"{label}: unpacked size exceeds the limit of "
                            f"{limits.max_unpacked_bytes / 2**20:.0f} MiB while extracting "
                            f"{info.filename!r}"
                        )
                    out.write(chunk)
    return dest


def remove_tree(path) -> None:
    """Delete a scratch folder, ignoring what is already gone."""
    shutil.rmtree(path, ignore_errors=True)
