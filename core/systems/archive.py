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
import zlib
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
MODEL_DESCRIPTION = "modelDescription.xml"
#: Compression methods Python's zipfile reads (stored, deflate, bzip2, LZMA).
_METHODS = {zipfile.ZIP_STORED: "stored", zipfile.ZIP_DEFLATED: "deflate",
            zipfile.ZIP_BZIP2: "bzip2", zipfile.ZIP_LZMA: "LZMA"}  # fmt: skip
#: Longest entry name and longest path component [bytes] (what file systems accept).
MAX_NAME_BYTES, MAX_PART_BYTES = 1024, 255
#: What reading a damaged or hostile entry can raise inside zipfile.
_READ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, RuntimeError, NotImplementedError,
                ValueError, OSError)  # fmt: skip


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
    longest = max((len(p.encode("utf-8")) for p in parts), default=0)
    if len(raw.encode("utf-8")) > MAX_NAME_BYTES or longest > MAX_PART_BYTES:
        raise FMUArchiveError(
            f"{label}: entry name too long ({_short(raw)}, {len(raw)} characters; expected at "
            f"most {MAX_NAME_BYTES} bytes, {MAX_PART_BYTES} per folder or file name)"
        )
    if info.flag_bits & 0x1:
        raise FMUArchiveError(
            f"{label}: entry {_short(raw)} is encrypted (expected an FMU without passwords)"
        )
    if info.compress_type not in _METHODS:
        raise FMUArchiveError(
            f"{label}: entry {_short(raw)} uses compression method {info.compress_type} "
            f"(expected one of: {', '.join(_METHODS.values())})"
        )
    return PurePosixPath(*[p for p in parts if p not in ("", ".")])


def _short(name: str, n: int = 60) -> str:
    """An entry name quoted for a message, cut to ``n`` characters."""
    return repr(name if len(name) <= n else name[: n - 3] + "...")


def _read_entry(zf: zipfile.ZipFile, info: zipfile.ZipInfo, label: str, out, budget: int) -> int:
    """Stream one entry into ``out`` (a file or a bytearray) with a running byte count;
    return the budget left. A damaged entry (bad CRC, truncated data, a size field that lies)
    is a :class:`FMUArchiveError`."""
    try:
        with zf.open(info) as src:
            while chunk := src.read(1 << 20):
                budget -= len(chunk)
                if budget < 0:
                    raise FMUArchiveError(
                        f"{label}: unpacked size exceeds the limit while reading "
                        f"{_short(info.filename)} (a zip bomb, or a size field that lies)"
                    )
                if isinstance(out, bytearray):
                    out += chunk
                else:
                    out.write(chunk)
    except FMUArchiveError:
        raise
    except _READ_ERRORS as err:
        reason = str(err).split(" for file")[0] or type(err).__name__
        raise FMUArchiveError(
            f"{label}: entry {_short(info.filename)} is damaged and cannot be read "
            f"({reason}; expected an intact zip archive)"
        ) from None
    return budget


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
    seen: dict = {}
    kept, total = [], 0
    for info in infos:
        name = _safe_member_name(info, label)
        key = str(name).lower()
        first = seen.get(key)
        if first is not None and not info.is_dir():
            same = (first.CRC, first.file_size) == (info.CRC, info.file_size)
            if same and not first.is_dir():
                continue  # an identical copy: extracted once
            raise FMUArchiveError(
                f"{label}: conflicting duplicate entries {_short(first.filename)} and "
                f"{_short(info.filename)} (expected each file once, or identical copies)"
            )
        seen.setdefault(key, info)
        kept.append(info)
        total += info.file_size
        if total > limits.max_unpacked_bytes:
            raise FMUArchiveError(
                f"{label}: unpacked size too large at entry {_short(info.filename)} (expected at "
                f"most {limits.max_unpacked_bytes / 2**20:.0f} MiB in total, found more than "
                f"{total / 2**20:.0f} MiB)"
            )
        ratio = info.file_size / max(info.compress_size, 1)
        if info.file_size > 2**20 and ratio > limits.max_ratio:
            raise FMUArchiveError(
                f"{label}: entry {_short(info.filename)} looks like a zip bomb (expected a "
                f"compression ratio of at most {limits.max_ratio:.0f}, found {ratio:.0f})"
            )
    _model_description_entry(kept, label)
    infos = kept
    return infos


def _model_description_entry(infos: list[zipfile.ZipInfo], label: str) -> zipfile.ZipInfo:
    """The entry named exactly ``modelDescription.xml`` at the top (FMI: case-sensitive)."""
    for info in infos:
        if info.filename == MODEL_DESCRIPTION:
            return info
    near = [
        i
        for i in infos
        if i.filename.replace("\\", "/").strip("/").lower().removeprefix("./")
        == MODEL_DESCRIPTION.lower()
    ]
    if near:
        found = near[0].filename
        why = "a directory" if near[0].is_dir() else "a different spelling"
        raise FMUArchiveError(
            f"{label}: not an FMU (expected a file named exactly 'modelDescription.xml' at the "
            f"top of the archive, found {_short(found)}, {why})"
        )
    raise FMUArchiveError(
        f"{label}: not an FMU (expected modelDescription.xml at the top of the archive, "
        f"found {len(infos)} entries without it)"
    )


def read_model_description_xml(path, limits: ArchiveLimits = ArchiveLimits()) -> bytes:
    """Check the archive and return the bytes of a well-formed ``modelDescription.xml``."""
    infos = check_archive(path, limits)
    label = _label(path)
    entry = _model_description_entry(infos, label)
    data = bytearray()
    with zipfile.ZipFile(path) as zf:
        _read_entry(zf, entry, label, data, limits.max_unpacked_bytes)
    xml = bytes(data)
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
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                with open(target, "wb") as out:
                    budget = _read_entry(zf, info, label, out, budget)
            except OSError as err:
                raise FMUArchiveError(
                    f"{label}: entry {_short(info.filename)} cannot be extracted "
                    f"({err.strerror or err}; expected an ordinary file name)"
                ) from None
    return dest


def remove_tree(path) -> None:
    """Delete a scratch folder, ignoring what is already gone."""
    shutil.rmtree(path, ignore_errors=True)
