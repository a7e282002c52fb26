"""File formats a table can come in: CSV text, ``.csv.gz``, a ZIP holding one CSV, workbooks
(``.xlsx``, ``.xlsm``, ``.xlsb``, ``.xls``, ``.ods``) and Parquet.

:func:`open_table` looks at the content (not the file name) and returns a :class:`Source`:
either the CSV text or a DataFrame with the row number of each row in the file, which the
tabular reader then puts through one pipeline (mapping, units, time zone, cleaning), so the
sentences about the data are the same whatever the format.

Limits: a file larger than :data:`MAX_UPLOAD_MB` (the upload limit; environment variable
``MPC_STUDIO_MAX_UPLOAD_MB``, default 200) is refused with a sentence, and so is compressed
content that expands past :data:`EXPANSION` times that limit.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import gzip
import io
import os
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._source import PathOrBuffer, decode, source_name


def _max_upload_mb() -> float:
    text = os.environ.get("MPC_STUDIO_MAX_UPLOAD_MB", "200")
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not np.isfinite(value) or value <= 0:
        raise DataError(
            "the upload limit setting is not a positive number",
            expected="MPC_STUDIO_MAX_UPLOAD_MB as a number of megabytes, e.g. 200",
            found=repr(text),
        )
    return int(value) if value.is_integer() else value


#: Largest file read or uploaded [MB]; the app's uploader states and enforces the same number.
MAX_UPLOAD_MB: float = _max_upload_mb()
#: Compressed content may expand to this many times :data:`MAX_UPLOAD_MB`.
EXPANSION = 5
#: Bytes read from the start of a file for a preview (more when the rows are long).
HEAD_BYTES = 256 * 1024
TABLE_SUFFIXES = (".csv", ".txt", ".tsv", ".dat")
WORKBOOK_SUFFIXES = (".xlsx", ".xlsm", ".xlsb", ".xls", ".ods")
#: File types the uploaders accept (without the dot).
UPLOAD_TYPES = ("csv", "txt", "tsv", "gz", "zip", "xlsx", "xlsm", "xlsb", "xls", "ods", "parquet")


@dataclass(frozen=True)
class Source:
    """What :func:`open_table` found: CSV ``text``, or a ``frame`` with its row ``lines``."""

    name: str
    """File name for messages (a ZIP member as ``archive.zip/member.csv``)."""
    format: str
    """``csv``, ``csv.gz``, ``zip``, ``workbook`` or ``parquet``."""
    text: str | None = None
    encoding: str | None = None
    frame: pd.DataFrame | None = None
    lines: np.ndarray | None = None
    """Row number in the file of each row of ``frame`` (the header is row 1 of a workbook)."""
    sheet: str | None = None
    sheets: tuple[str, ...] = ()
    truncated: bool = False
    """Only the head of the file was read (a preview)."""
    notes: list[str] = field(default_factory=list)


def size_error(name: str, megabytes: float, what: str = "file") -> DataError:
    """The sentence for a file over the limit."""
    return DataError(
        f"the {what} is larger than the upload limit",
        file=name,
        expected=f"at most {MAX_UPLOAD_MB:g} MB (the setting MPC_STUDIO_MAX_UPLOAD_MB)",
        found=f"{megabytes:.1f} MB",
    )


def check_size(nbytes: int, name: str) -> None:
    """Refuse a file larger than :data:`MAX_UPLOAD_MB`."""
    if nbytes > MAX_UPLOAD_MB * 1e6:
        raise size_error(name, nbytes / 1e6)


def _binary(path_or_buffer: PathOrBuffer, name: str):
    """A seekable binary file object, or the text of a text buffer."""
    if isinstance(path_or_buffer, bytes | bytearray | memoryview):
        return io.BytesIO(bytes(path_or_buffer))
    if isinstance(path_or_buffer, str | os.PathLike):
        path = Path(path_or_buffer)
        if not path.is_file():
            raise DataError("file not found", file=str(path), expected="an existing file")
        check_size(path.stat().st_size, name)
        return path.open("rb")
    if hasattr(path_or_buffer, "read"):
        if hasattr(path_or_buffer, "seek"):
            with contextlib.suppress(OSError, io.UnsupportedOperation):
                path_or_buffer.seek(0)
        if isinstance(path_or_buffer, io.TextIOBase):
            return path_or_buffer.read()
        if getattr(path_or_buffer, "seekable", lambda: False)():
            return path_or_buffer
        return io.BytesIO(path_or_buffer.read())
    raise DataError(
        "cannot read this input",
        file=name,
        expected="a path, bytes or a file-like object",
        found=type(path_or_buffer).__name__,
    )


def _nbytes(fh) -> int:
    here = fh.tell()
    end = fh.seek(0, io.SEEK_END)
    fh.seek(here)
    return end


def _read_limited(fh, name: str, head: bool, limit_mb: float, what: str) -> bytes:
    """Read a (decompressing) stream; the head only for a preview, else up to the limit."""
    if head:
        return fh.read(HEAD_BYTES)
    cap = int(limit_mb * 1e6)
    data = fh.read(cap + 1)
    if len(data) > cap:
        raise DataError(
            f"the {what} expands beyond the limit",
            file=name,
            expected=f"at most {limit_mb:g} MB once uncompressed ({EXPANSION} times the upload "
            "limit)",
            found="more",
        )
    return data


def _text(raw: bytes, head: bool, name: str, fmt: str, **kw) -> Source:
    truncated = head and len(raw) >= HEAD_BYTES
    if truncated:  # cut at the last full line, so no character or row is split
        cut = raw.rfind(b"\n")
        raw = raw[: cut + 1] if cut > 0 else raw
    text, encoding = decode(raw)
    return Source(name, fmt, text=text, encoding=encoding, truncated=truncated, **kw)


def open_table(
    path_or_buffer: PathOrBuffer, *, sheet: str | int | None = None, head: bool = False
) -> Source:
    """Open a table file of any supported format (see the module docstring).

    ``sheet`` picks a workbook sheet by name or position (default: the first). ``head=True``
    reads only the start of the file (a preview): about :data:`HEAD_BYTES` of text, or the
    first rows of a sheet or a Parquet file.
    """
    name = source_name(path_or_buffer)
    fh = _binary(path_or_buffer, name)
    if isinstance(fh, str):
        text = fh.removeprefix("\ufeff")
        check_size(len(text), name)
        return Source(name, "csv", text=text, encoding="text")
    try:
        check_size(_nbytes(fh), name)
        magic = fh.read(8)
        fh.seek(0)
        if magic.startswith(b"\x1f\x8b"):
            return _gzip(fh, name, head)
        if magic.startswith(b"PK\x03\x04") or magic.startswith(b"PK\x05\x06"):
            return _zip(fh, name, head, sheet)
        if magic.startswith(b"PAR1"):
            return _parquet(fh, name, head)
        if magic.startswith(b"\xd0\xcf\x11\xe0"):
            return _workbook(fh, name, head, sheet)
        raw = fh.read(HEAD_BYTES) if head else fh.read()
        return _text(raw, head, name, "csv")
    finally:
        if fh is not path_or_buffer:
            fh.close()


def list_sheets(path_or_buffer: PathOrBuffer) -> list[str]:
    """Sheet names of a workbook (for a sheet picker); ``[]`` for any other format."""
    name = source_name(path_or_buffer)
    fh = _binary(path_or_buffer, name)
    if isinstance(fh, str):
        return []
    try:
        magic = fh.read(8)
        fh.seek(0)
        if magic.startswith(b"\xd0\xcf\x11\xe0") or (magic.startswith(b"PK") and _is_workbook(fh)):
            return list(_open_workbook(fh, name).sheet_names)
        return []
    finally:
        if fh is not path_or_buffer:
            fh.close()


def _gzip(fh, name: str, head: bool) -> Source:
    try:
        with gzip.GzipFile(fileobj=fh) as gz:
            raw = _read_limited(gz, name, head, EXPANSION * MAX_UPLOAD_MB, "gzip content")
    except (OSError, EOFError, zlib.error) as exc:
        raise DataError(
            "the gzip file is damaged", file=name, expected="a complete .gz file",
            found=type(exc).__name__,
        ) from None  # fmt: skip
    inner = name[:-3] if name.lower().endswith(".gz") else name
    if raw[:4] == b"PAR1" or raw[:2] == b"PK":
        raise DataError(
            "a gzip file must hold a CSV text", file=name, expected="a .csv.gz file",
            found="binary content",
        )  # fmt: skip
    return _text(raw, head, name, "csv.gz", notes=[f"'{inner}' was read from the gzip file."])


def _is_workbook(fh) -> bool:
    try:
        with zipfile.ZipFile(fh) as zf:
            names = set(zf.namelist())
    except (zipfile.BadZipFile, OSError, ValueError):
        return False
    finally:
        fh.seek(0)
    return bool({"xl/workbook.xml", "xl/workbook.bin"} & names) or (
        "content.xml" in names and "mimetype" in names
    )


def _zip(fh, name: str, head: bool, sheet) -> Source:
    if _is_workbook(fh):
        return _workbook(fh, name, head, sheet)
    try:
        zf = zipfile.ZipFile(fh)
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise DataError(
            "the ZIP archive is damaged", file=name, expected="a complete .zip file",
            found=str(exc)[:80],
        ) from None  # fmt: skip
    with zf:
        names = zf.namelist()
        if "modelDescription.xml" in names:
            raise DataError(
                "this is an FMU, not a table", file=name, expected="a CSV, a workbook, "
                "Parquet, or a ZIP holding one CSV", found="a ZIP archive with modelDescription.xml",
            )  # fmt: skip
        files = [
            i for i in zf.infolist()
            if not i.is_dir() and not PurePosixPath(i.filename).name.startswith(".")
            and not i.filename.startswith("__MACOSX/")
        ]  # fmt: skip
        tables = [i for i in files if i.filename.lower().endswith(TABLE_SUFFIXES)]
        if len(tables) != 1:
            listed = ", ".join(repr(i.filename[:60]) for i in files[:5]) or "no files"
            raise DataError(
                "a ZIP archive must hold exactly one CSV file",
                file=name,
                expected="one file ending in " + ", ".join(TABLE_SUFFIXES),
                found=f"{len(tables)} such files among {listed}",
            )
        info = tables[0]
        member = PurePosixPath(info.filename).name
        if info.flag_bits & 0x1:
            raise DataError(
                "the CSV in the ZIP archive is encrypted", file=name,
                expected="an archive without a password", found=repr(member),
            )  # fmt: skip
        try:
            with zf.open(info) as inner:
                raw = _read_limited(inner, name, head, EXPANSION * MAX_UPLOAD_MB, "ZIP content")
        except (zipfile.BadZipFile, NotImplementedError, RuntimeError, OSError, EOFError,
                zlib.error) as exc:  # fmt: skip
            raise DataError(
                "the CSV in the ZIP archive cannot be read", file=name,
                expected="a member stored or deflated, with a correct checksum",
                found=f"{type(exc).__name__} for {member!r}",
            ) from None  # fmt: skip
    return _text(
        raw, head, f"{name}/{member}", "zip", notes=[f"'{member}' was read from the ZIP archive."]
    )


def _open_workbook(fh, name: str):
    from python_calamine import CalamineWorkbook

    try:
        return CalamineWorkbook.from_filelike(fh)
    except Exception as exc:  # calamine raises its own error types for damaged files
        raise DataError(
            "the workbook cannot be read", file=name, expected="an .xlsx, .xls or .ods workbook",
            found=f"{type(exc).__name__}: {str(exc)[:80]}",
        ) from None  # fmt: skip


def _workbook(fh, name: str, head: bool, sheet) -> Source:
    book = _open_workbook(fh, name)
    sheets = tuple(book.sheet_names)
    if not sheets:
        raise DataError("the workbook has no sheets", file=name, expected="a sheet of data")
    if sheet is None:
        chosen = sheets[0]
    elif isinstance(sheet, int) and not isinstance(sheet, bool) and 0 <= sheet < len(sheets):
        chosen = sheets[sheet]
    elif isinstance(sheet, str) and sheet in sheets:
        chosen = sheet
    else:
        raise DataError(
            "no such sheet in the workbook",
            file=name,
            expected="one of " + ", ".join(repr(s) for s in sheets),
            found=repr(sheet),
        )
    try:
        rows = book.get_sheet_by_name(chosen).to_python(
            skip_empty_area=False, nrows=200 if head else None
        )
    except Exception as exc:  # calamine's errors for damaged sheets
        raise DataError(
            "the sheet cannot be read", file=name, expected="a readable sheet",
            found=f"{type(exc).__name__}: {str(exc)[:80]}",
        ) from None  # fmt: skip
    frame, lines = _sheet_frame(rows, name, chosen)
    notes = [f"The sheet '{chosen}' was read."] if len(sheets) > 1 else []
    return Source(
        name, "workbook", frame=frame, lines=lines, sheet=chosen, sheets=sheets,
        truncated=head, notes=notes,
    )  # fmt: skip


def _blank(v) -> bool:
    return v is None or (isinstance(v, str) and not v.strip())


def _sheet_frame(rows: list[list], name: str, sheet: str) -> tuple[pd.DataFrame, np.ndarray]:
    """A sheet's rows as a DataFrame: the first non-empty row is the header; empty rows are
    skipped (as blank lines of a CSV); each column typed by :func:`_column`."""
    numbered = [(i + 1, r) for i, r in enumerate(rows) if not all(_blank(v) for v in r)]
    if len(numbered) < 2:
        raise DataError(
            "the sheet has no data rows",
            file=name,
            expected=f"a header row and at least one data row in sheet '{sheet}'",
            found=f"{len(numbered)} non-empty row(s)",
        )
    header = list(numbered[0][1])
    width = max(k + 1 for k, v in enumerate(header) if not _blank(v))
    names = [str(v).strip() if not _blank(v) else f"Unnamed: {k}" for k, v in
             enumerate(header[:width])]  # fmt: skip
    body = [r for _, r in numbered[1:]]
    for line, r in numbered[1:]:
        extra = [v for v in r[width:] if not _blank(v)]
        if extra:
            raise DataError(
                "a value lies beyond the last named column", file=name, line=line,
                expected=f"{width} columns, as in the header row of sheet '{sheet}'",
                found=repr(str(extra[0])[:60]),
            )  # fmt: skip
    columns = {}
    for k, col in enumerate(names):
        if col in columns:
            raise DataError(
                "two columns have the same name", file=name, line=numbered[0][0], column=col,
                expected="distinct column names", found=f"'{col}' twice",
            )  # fmt: skip
        columns[col] = _column([r[k] if k < len(r) else "" for r in body])
    lines = np.array([line for line, _ in numbered[1:]])
    return pd.DataFrame(columns), lines


def _column(values: list) -> pd.Series:
    """Numbers stay numbers, dates and times become datetimes, anything else text."""
    present = [v for v in values if not _blank(v)]
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pd.Series([float(v) if not _blank(v) else np.nan for v in values], dtype=float)
    if present and all(isinstance(v, dt.date) for v in present):  # datetime is a date too
        return pd.Series(pd.to_datetime([None if _blank(v) else v for v in values]))
    return pd.Series([_cell_text(v) for v in values], dtype=object)


def _cell_text(v) -> str:
    if _blank(v):
        return ""
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, dt.datetime):
        return v.isoformat(sep=" ")
    if isinstance(v, dt.date | dt.time):
        return v.isoformat()
    return str(v).strip()


def _parquet(fh, name: str, head: bool) -> Source:
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(fh)
        if head:
            batch = next(pf.iter_batches(batch_size=200), None)
            table = pa.Table.from_batches([batch]) if batch is not None else pf.schema_arrow.empty_table()
        else:
            table = pf.read()
        frame = table.to_pandas()
    except (pa.ArrowException, OSError, ValueError, TypeError) as exc:
        raise DataError(
            "the Parquet file cannot be read", file=name, expected="a Parquet table",
            found=f"{type(exc).__name__}: {str(exc)[:80]}",
        ) from None  # fmt: skip
    if not isinstance(frame.index, pd.RangeIndex):
        frame = frame.reset_index()
    frame.columns = [str(c) for c in frame.columns]
    if frame.empty:
        raise DataError(
            "the file has no data rows", file=name, expected="at least one row",
            found="an empty table",
        )  # fmt: skip
    for col in frame.columns:
        if isinstance(frame[col].dtype, pd.DatetimeTZDtype):
            continue
        if frame[col].dtype == object or pd.api.types.is_bool_dtype(frame[col]):
            frame[col] = frame[col].map(_cell_text).astype(object)
    lines = np.arange(1, len(frame) + 1)
    return Source(name, "parquet", frame=frame, lines=lines, truncated=head)
