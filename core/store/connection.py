"""Opening a store file: locking, telling a store from a foreign file, migrating."""

from __future__ import annotations

import datetime as dt
import logging
import os
import re
from pathlib import Path

import duckdb

from core.errors import StoreCorruptError, StoreError, StoreInUseError
from core.store.schema import APP_ID, SCHEMA_VERSION, migrate

log = logging.getLogger(__name__)

ENV_VAR = "MPC_STUDIO_DB"

#: DuckDB settings of every store connection. No extension is ever downloaded or loaded on its
#: own (a foreign file, e.g. SQLite, would otherwise make DuckDB fetch the extension that reads
#: it), and SQL cannot reach files outside the store (``Store.query`` cannot ``read_csv`` a
#: server file): the store reads and writes only its own file and Python frames it is handed.
CONNECTION_CONFIG = {
    "autoinstall_known_extensions": False,
    "autoload_known_extensions": False,
    "enable_external_access": False,
}

#: What to do about a damaged store (appended to every StoreCorruptError about damage).
DAMAGE_ADVICE = (
    "Restore the file from a backup; if it still opens, export the runs that can be read "
    "(mpc-studio export ID DIR) and import them into a new store"
)

#: Words in a DuckDB error that mean the file is damaged (truncated, overwritten, bad blocks).
DAMAGE_MARKERS = (
    "corrupt",
    "checksum",
    "could not read enough bytes",
    "invalid block",
    "block id",
    "failed to read",
    "serialization error",
)


def is_damage(err: Exception) -> bool:
    """True when a DuckDB error says the file itself is damaged."""
    text = str(err).lower()
    return any(marker in text for marker in DAMAGE_MARKERS)


def default_store_path() -> Path:
    """``$MPC_STUDIO_DB`` if set, else ``~/.mpc_studio/store.duckdb``."""
    env = os.environ.get(ENV_VAR)
    return Path(env).expanduser() if env else Path.home() / ".mpc_studio" / "store.duckdb"


def utcnow() -> dt.datetime:
    """Now in UTC, naive (how the store keeps times)."""
    return dt.datetime.now(dt.UTC).replace(tzinfo=None)


def naive_utc(value: dt.datetime | None) -> dt.datetime | None:
    """A datetime as naive UTC (naive input is taken as UTC)."""
    if value is None:
        return None
    if value.tzinfo is not None:
        value = value.astimezone(dt.UTC).replace(tzinfo=None)
    return value


def _translate_open_error(path: Path, err: duckdb.Error) -> StoreError:
    text = str(err)
    if "lock" in text.lower() and (
        "conflicting" in text.lower() or "could not set" in text.lower()
    ):
        pid = re.search(r"PID (\d+)", text)
        who = f" (PID {pid.group(1)})" if pid else ""
        return StoreInUseError(
            f"store is in use by another process{who}: {path}. Close the other MPC Studio "
            "(app, CLI or sweep) or choose another store with --db / MPC_STUDIO_DB."
        )
    if "different configuration" in text:
        return StoreError(
            f"store {path} is already open in this process with other settings "
            "(read-only and writable at once); use the open Store"
        )
    if "not a valid DuckDB database" in text or _foreign_header(path):
        return StoreCorruptError(
            f"{path} is not an MPC Studio store: it is not a DuckDB database"
            + _foreign_kind(path)
        )
    if isinstance(err, duckdb.IOException) and "permission" in text.lower():
        return StoreError(f"cannot open store {path}: permission denied")
    return StoreCorruptError(
        f"{path} cannot be opened as an MPC Studio store, it looks damaged "
        f"({first_line(text)}). {DAMAGE_ADVICE}."
    )


def first_line(text: str) -> str:
    line = text.strip().splitlines()[0] if text.strip() else "no detail"
    return line if len(line) <= 160 else line[:157] + "..."


_DUCKDB_MAGIC = b"DUCK"  # bytes 8..12 of every DuckDB database file


def _head(path: Path) -> bytes:
    try:
        with open(path, "rb") as fh:
            return fh.read(16)
    except OSError:
        return b""


def _foreign_header(path: Path) -> bool:
    """True when the file exists and is not a DuckDB file by its first bytes."""
    head = _head(path)
    return bool(head) and head[8:12] != _DUCKDB_MAGIC


def _foreign_kind(path: Path) -> str:
    head = _head(path)
    if head.startswith(b"SQLite format 3"):
        return " (it is an SQLite database)"
    if head.startswith(b"PAR1"):
        return " (it is a Parquet file)"
    if head.startswith(b"PK"):
        return " (it is a zip archive)"
    return ""


def _schema_version(con: duckdb.DuckDBPyConnection, path: Path) -> int | None:
    """The store's schema version, or None for an empty DuckDB database."""
    tables = {
        r[0]
        for r in con.execute(
            "SELECT table_name FROM information_schema.tables WHERE table_schema = 'main'"
        ).fetchall()
    }
    if not tables:
        return None
    if "meta" not in tables:
        listed = ", ".join(sorted(tables)[:5])
        raise StoreCorruptError(
            f"{path} is a DuckDB database but not an MPC Studio store "
            f"(expected a 'meta' table, found tables {listed})"
        )
    meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
    if meta.get("app") != APP_ID:
        raise StoreCorruptError(
            f"{path} is not an MPC Studio store (expected meta app '{APP_ID}', "
            f"found {meta.get('app')!r})"
        )
    try:
        return int(meta["schema_version"])
    except (KeyError, ValueError):
        raise StoreCorruptError(
            f"{path}: damaged store metadata (expected an integer schema_version, "
            f"found {meta.get('schema_version')!r})"
        ) from None


def open_store(path: Path, read_only: bool = False) -> tuple[duckdb.DuckDBPyConnection, bool]:
    """Open (creating or migrating as needed) the store at ``path``.

    Returns ``(connection, created)``; ``created`` is True when the file was new. Raises
    :class:`StoreInUseError` if another process holds the file, :class:`StoreCorruptError` for a
    file that is not a store or is damaged, :class:`StoreError` for a store newer than this code.
    """
    if path.is_dir():
        raise StoreError(f"cannot open store {path}: it is a directory, expected a file")
    _check_parents(path)
    existed = path.exists()
    if existed and path.stat().st_size == 0:
        raise StoreCorruptError(f"{path} is not an MPC Studio store: the file is empty")
    if existed and _foreign_header(path):
        # refused before DuckDB sees it: DuckDB would try to read an SQLite file with the
        # sqlite extension, and a foreign file must never be touched
        raise StoreCorruptError(
            f"{path} is not an MPC Studio store: it is not a DuckDB database"
            + _foreign_kind(path)
        )
    if not existed:
        if read_only:
            raise StoreError(f"cannot open store {path} read-only: the file does not exist")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise StoreError(
                f"cannot create store {path}: its folder {path.parent} cannot be made "
                f"({err.strerror or type(err).__name__})"
            ) from None
    try:
        con = duckdb.connect(str(path), read_only=read_only, config=CONNECTION_CONFIG)
    except duckdb.Error as err:
        raise _translate_open_error(path, err) from None
    try:
        version = _schema_version(con, path)
        created = version is None
        if version is None:
            version = 0
        if version > SCHEMA_VERSION:
            raise StoreError(
                f"{path} has store schema version {version}, newer than this MPC Studio "
                f"understands ({SCHEMA_VERSION}); upgrade MPC Studio to open it"
            )
        if version < SCHEMA_VERSION:
            if read_only:
                raise StoreError(
                    f"{path} has store schema version {version} and needs migrating to "
                    f"{SCHEMA_VERSION}; open it once writable"
                )
            log.info("migrating store %s from schema %d to %d", path, version, SCHEMA_VERSION)
            migrate(con, version)
    except StoreError:
        con.close()
        raise
    except duckdb.Error as err:
        con.close()
        raise StoreCorruptError(
            f"{path}: damaged MPC Studio store ({first_line(str(err))}). {DAMAGE_ADVICE}."
        ) from None
    return con, created


def _check_parents(path: Path) -> None:
    """A parent of the store path that is a file (``--db afile/s.duckdb``) is one sentence."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise StoreError(
                    f"cannot create store {path}: {parent} is a file, not a folder; give "
                    "--db (or MPC_STUDIO_DB) a path in a folder"
                )
            return
