"""Open a path, bytes or a file-like object (e.g. a Streamlit upload) as text.

The one place where exodata readers turn "something the user gave us" into a string and a name
for error messages. Encodings tried in order: UTF-8 (a byte-order mark is removed), then Latin-1
(which accepts any byte, so it is the fallback, reported in the returned encoding).
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path
from typing import IO

from core.errors import DataError

PathOrBuffer = str | os.PathLike | bytes | IO[str] | IO[bytes]


def source_name(path_or_buffer: PathOrBuffer) -> str:
    """A short name for messages: the file name, an upload's ``name``, or ``<buffer>``."""
    if isinstance(path_or_buffer, str | os.PathLike):
        return Path(path_or_buffer).name
    name = getattr(path_or_buffer, "name", None)
    return Path(str(name)).name if name else "<buffer>"


def read_bytes(path_or_buffer: PathOrBuffer) -> tuple[bytes | str, str]:
    """Return the raw content (bytes, or str for a text buffer) and the source name."""
    name = source_name(path_or_buffer)
    if isinstance(path_or_buffer, bytes):
        return path_or_buffer, name
    if isinstance(path_or_buffer, str | os.PathLike):
        path = Path(path_or_buffer)
        if not path.is_file():
            raise DataError("file not found", file=str(path), expected="an existing file")
        return path.read_bytes(), name
    if hasattr(path_or_buffer, "read"):
        if hasattr(path_or_buffer, "seek"):
            with contextlib.suppress(OSError, io.UnsupportedOperation):
                path_or_buffer.seek(0)
        return path_or_buffer.read(), name
    raise DataError(
        "cannot read this input",
        file=name,
        expected="a path, bytes or a file-like object",
        found=type(path_or_buffer).__name__,
    )


def decode(raw: bytes | str) -> tuple[str, str]:
    """Decode bytes as UTF-8 (BOM removed) or Latin-1; return ``(text, encoding)``."""
    if isinstance(raw, str):
        return raw.removeprefix("\ufeff"), "text"
    if raw.startswith(b"\xef\xbb\xbf"):
        return raw[3:].decode("utf-8", errors="replace"), "utf-8-sig"
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        return raw.decode("utf-16"), "utf-16"
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        return raw.decode("latin-1"), "latin-1"


def read_text(path_or_buffer: PathOrBuffer) -> tuple[str, str, str]:
    """Return ``(text, source_name, encoding)``; raise :class:`DataError` for an empty input."""
    raw, name = read_bytes(path_or_buffer)
    text, encoding = decode(raw)
    if not text.strip():
        raise DataError("the file is empty", file=name, expected="data", found="no content")
    return text, name, encoding
