"""Cached calls into core: the store (one per file, shared by sessions) and the readers.

Pages call these instead of core directly so a widget change does not re-read a file: data
functions are keyed by the file's SHA-256 (bytes come from the store), resources by path.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import pandas as pd
import streamlit as st

from app import state
from core.store import Store


@st.cache_resource(show_spinner=False)
def _store(path: str | None) -> Store:
    return Store(path)


def store() -> Store:
    """The store of this app process (``$MPC_STUDIO_DB`` or the default file)."""
    return _store(state.db_path())


def _buffer(data: bytes, name: str) -> io.BytesIO:
    buf = io.BytesIO(data)
    buf.name = name  # readers name the file in their error sentences
    return buf


def put_upload(upload: Any, kind: str) -> tuple[str, str]:
    """Keep an upload (``st.file_uploader`` value) in the store; return ``(sha256, name)``."""
    data = upload.getvalue()
    sha = store().put_file(data, upload.name, kind=kind, project=state.study_name() or "Default")
    return sha, upload.name


def file_bytes(sha: str) -> bytes:
    return _file_bytes(state.db_path(), sha)


@st.cache_data(show_spinner=False, max_entries=32)
def _file_bytes(db: str | None, sha: str) -> bytes:
    return _store(db).get_file(sha)


@st.cache_data(show_spinner="Reading the weather file...", max_entries=8)
def read_epw(sha: str, name: str) -> tuple[pd.DataFrame, dict]:
    """``core.exodata.read_epw`` of a stored file (metadata without the per-row text fields)."""
    from core.exodata import read_epw as _read

    frame, meta = _read(_buffer(file_bytes(sha), name))
    meta = {k: v for k, v in meta.items() if k != "text_fields"}
    return frame, meta


@st.cache_data(show_spinner=False, max_entries=16)
def peek_csv(sha: str, name: str) -> tuple[list[str], pd.DataFrame]:
    """Columns and first rows of a stored CSV (for the mapping table)."""
    from core.exodata import peek_csv as _peek

    return _peek(_buffer(file_bytes(sha), name))


@st.cache_data(show_spinner=False, max_entries=16)
def suggest_mapping(columns: tuple[str, ...], sample: pd.DataFrame) -> dict:
    from core.exodata import suggest_mapping as _suggest

    return _suggest(list(columns), sample)


@st.cache_data(show_spinner="Reading the CSV file...", max_entries=16)
def read_csv(
    sha: str,
    name: str,
    column_map: tuple[tuple[str, str, str], ...],
    time_column: str | None,
    time_format: str | None,
    tz: str | None,
    latitude: float | None = None,
    longitude: float | None = None,
) -> tuple[pd.DataFrame, dict]:
    """``core.exodata.read_csv`` of a stored file; ``column_map`` as (column, variable, unit)."""
    from core.exodata import read_csv as _read

    mapping = {col: (var, unit or None) for col, var, unit in column_map}
    return _read(
        _buffer(file_bytes(sha), name),
        mapping,
        time_column=time_column,
        time_format=time_format,
        tz=tz,
        latitude=latitude,
        longitude=longitude,
    )


@st.cache_data(show_spinner="Inspecting the FMU...", max_entries=8)
def inspect_fmu(path: str) -> Any:
    from core.systems import inspect_fmu as _inspect

    return _inspect(path)


@st.cache_resource(show_spinner="Building the sample emulator (first time only)...")
def sample_fmu_path() -> Path:
    from core.systems import sample_fmu_path as _sample

    return Path(_sample())


def fmu_on_disk(sha: str, name: str) -> Path:
    """A stored FMU written once to a scratch folder (FMUs are read from a path)."""
    return _fmu_on_disk(state.db_path(), sha, name)


@st.cache_resource(show_spinner=False)
def _fmu_on_disk(db: str | None, sha: str, name: str) -> Path:
    import tempfile

    folder = Path(tempfile.gettempdir()) / "mpc_studio_fmus" / sha[:16]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / Path(name).name
    if not path.exists():
        path.write_bytes(_store(db).get_file(sha))
    return path


def reopen_last_study() -> None:
    """Open the study whose Scenario was saved last (a new session or a page reload)."""
    saved = store().scenarios()
    if saved.empty:
        return
    row = saved.sort_values("scenario_id").iloc[-1]
    state.set_study(store().load_scenario(int(row["scenario_id"])), str(row["project"]))


def clear() -> None:
    """Forget cached data (after a store change outside the app, e.g. in tests)."""
    st.cache_data.clear()
