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


def put_path(path: str, kind: str) -> str:
    """Keep a file on disk (a Scenario ``path`` source) in the store; return its SHA-256."""
    return _put_path(state.db_path(), path, kind, state.study_name() or "Default")


@st.cache_data(show_spinner=False, max_entries=32)
def _put_path(db: str | None, path: str, kind: str, project: str) -> str:
    from core.errors import ScenarioError

    if not Path(path).is_file():
        raise ScenarioError(f"The study's file {path} does not exist.")
    return _store(db).put_file(Path(path), Path(path).name, kind=kind, project=project)


@st.cache_data(show_spinner="Reading the weather file...", max_entries=8)
def read_epw(sha: str, name: str, year: int | None = None) -> tuple[pd.DataFrame, dict]:
    """``core.exodata.read_epw`` of a stored file (metadata without the per-row text fields)."""
    from core.exodata import read_epw as _read

    frame, meta = _read(_buffer(file_bytes(sha), name), year=year)
    meta = {k: v for k, v in meta.items() if k != "text_fields"}
    return frame, meta


@st.cache_data(show_spinner=False, max_entries=16)
def peek_csv(sha: str, name: str, sheet: str | None = None) -> tuple[list[str], pd.DataFrame]:
    """Columns and first rows of a stored CSV or workbook sheet (for the mapping table)."""
    from core.exodata import peek_csv as _peek

    return _peek(_buffer(file_bytes(sha), name), sheet=sheet)


@st.cache_data(show_spinner=False, max_entries=16)
def list_sheets(sha: str, name: str) -> list[str]:
    """Sheet names of a stored workbook; ``[]`` for a CSV, Parquet or archive."""
    from core.exodata.formats import list_sheets as _sheets

    return _sheets(_buffer(file_bytes(sha), name))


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
    sheet: str | None = None,
) -> tuple[pd.DataFrame, dict]:
    """``core.exodata.read_csv`` of a stored file (``sheet`` of a workbook); ``column_map`` as
    (column, variable, unit)."""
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
        sheet=sheet,
    )


@st.cache_data(show_spinner="Inspecting the FMU...", max_entries=8)
def inspect_fmu(path: str) -> Any:
    from core.systems import inspect_fmu as _inspect

    return _inspect(path)


@st.cache_resource(show_spinner="Building the sample emulator (first time only)...")
def sample_fmu_path(cooling: bool = False) -> Path:
    from core.systems import sample_fmu_path as _sample

    return Path(_sample(cooling=cooling))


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


def clear() -> None:
    """Forget cached data (after a store change outside the app, e.g. in tests)."""
    st.cache_data.clear()


# -- previews of the study's exogenous inputs (core builders, cached by their settings) -------


def span_index(span: tuple[str, str, float]) -> pd.DatetimeIndex:
    """UTC instants ``[start, end)`` every ``step`` [s] from ``(start ISO, end ISO, step)``."""
    start, end, step = span
    return pd.date_range(
        pd.Timestamp(start), pd.Timestamp(end), freq=pd.Timedelta(seconds=step), inclusive="left"
    )


@st.cache_data(show_spinner=False, max_entries=16)
def loads_used(span: tuple[str, str, float], scenario_json: str) -> pd.DataFrame:
    """The office internal gains the runs use on ``span`` [W]
    (:func:`core.scenario.inputs.office_gains`)."""
    from core.scenario import Scenario
    from core.scenario import inputs as study

    scenario = Scenario.from_json(scenario_json)
    return study.office_gains(scenario, span_index(span), scenario.site.tz)


def office_loads(span: tuple[str, str, float], loads_json: str, tz: str | None) -> pd.DataFrame:
    """The office gains of a Scenario's ``loads`` settings (as JSON) on ``span`` [W]; prefer
    :func:`loads_used` with the whole Scenario."""
    import json

    from core.scenario import Scenario

    loads = json.loads(loads_json)
    zones = list(loads.get("zone_areas") or {})
    scenario = Scenario.from_json({"name": "loads preview", "site": {"tz": tz},
                                   "system": {"zones": zones}, "loads": loads})  # fmt: skip
    return loads_used(span, scenario.to_json())


@st.cache_data(show_spinner=False, max_entries=16)
def tariff(span: tuple[str, str, float], scenario_json: str) -> pd.DataFrame:
    """The tariff of a Scenario's ``control.prices`` on ``span`` [$/J]
    (:func:`core.scenario.inputs.tariff`)."""
    from core.scenario import Scenario
    from core.scenario import inputs as study

    scenario = Scenario.from_json(scenario_json)
    return study.tariff(scenario, span_index(span), scenario.site.tz)


# -- results in the store -------------------------------------------------------------------------


@st.cache_data(show_spinner=False, max_entries=16)
def _dataset(db: str | None, dataset_id: int) -> pd.DataFrame:
    return _store(db).load_dataset(dataset_id)


def dataset(dataset_id: int) -> pd.DataFrame:
    """A stored dataset (UTC, glossary names, base units)."""
    return _dataset(state.db_path(), dataset_id)


@st.cache_data(show_spinner=False, max_entries=32)
def _series(db: str | None, run_id: int, series: str) -> pd.DataFrame:
    return _store(db).timeseries(run_id, series)


def series(run_id: int, name: str) -> pd.DataFrame:
    """One time series of a stored run (runs never change once stored, so cached by id)."""
    return _series(state.db_path(), run_id, name)


def runs() -> pd.DataFrame:
    """The store's runs (not cached: runs are added and deleted)."""
    return store().runs()


@st.cache_data(show_spinner=False, max_entries=32)
def _metrics(db: str | None, run_id: int) -> pd.DataFrame:
    return _store(db).metrics(run_id)


def metrics(run_id: int) -> pd.DataFrame:
    """Validation metrics of a run (``output metric value``)."""
    return _metrics(state.db_path(), run_id)


@st.cache_data(show_spinner=False, max_entries=32)
def _parameters(db: str | None, run_id: int) -> pd.DataFrame:
    return _store(db).parameters(run_id)


def parameters(run_id: int) -> pd.DataFrame:
    """Fitted parameter table of a run (index ``Name``, base units)."""
    return _parameters(state.db_path(), run_id)


@st.cache_data(show_spinner=False, max_entries=32)
def _kpis(db: str | None, run_id: int) -> pd.DataFrame:
    return _store(db).kpis(run_id)


def kpis(run_id: int) -> pd.DataFrame:
    """KPIs of a run (``controller kpi value unit``)."""
    return _kpis(state.db_path(), run_id)


@st.cache_data(show_spinner=False, max_entries=16)
def parameter_table(scenario_json: str, names: tuple[tuple[str, str], ...] = ()) -> pd.DataFrame:
    """The parameter table of a Scenario's model (template, parameter file, overrides), with
    descriptions; ``names`` are the ``(source, sha256)`` of the files it reads."""
    from core.scenario import Scenario
    from core.scenario.inputs import build_model

    scenario = Scenario.from_json(scenario_json)
    table = build_model(scenario, _inputs(names)).describe()
    cols = ["Value", "Minimum", "Maximum", "Free", "Unit", "Description"]
    return table[[c for c in cols if c in table.columns]]


@st.cache_data(show_spinner="Comparing the runs...", max_entries=8)
def _comparison(db: str | None, run_ids: tuple[int, ...]):
    return _store(db).compare(list(run_ids))


def comparison(run_ids: tuple[int, ...]):
    """:func:`core.store.compare` of the runs (stored runs never change, so cached by ids)."""
    return _comparison(state.db_path(), run_ids)


# -- what the runs will use (core's own functions, cached by the Scenario and its files) -------


def _inputs(names: tuple[tuple[str, str], ...]) -> dict[str, bytes]:
    return {name: file_bytes(sha) for name, sha in names}


@st.cache_data(show_spinner=False, max_entries=16)
def band_used(
    span: tuple[str, str, float], scenario_json: str, names: tuple[tuple[str, str], ...]
) -> tuple[pd.DataFrame, list[str]]:
    """The comfort band the runs use on ``span`` (per-zone set points, uploaded bounds) [K]
    and the notes on the uploaded bounds (:func:`core.scenario.inputs.comfort`)."""
    from core.scenario import Scenario
    from core.scenario import inputs as study

    scenario = Scenario.from_json(scenario_json)
    notes: list[str] = []
    band = study.comfort(scenario, span_index(span), scenario.site.tz, _inputs(names), notes)
    return band, notes


@st.cache_data(show_spinner=False, max_entries=16)
def price_used(
    span: tuple[str, str, float], scenario_json: str, names: tuple[tuple[str, str], ...]
) -> tuple[pd.DataFrame, list[str]]:
    """The energy price the runs use on ``span`` [$/J] (the uploaded series where it has
    values, else the tariff) and the notes on it (:func:`core.scenario.inputs.prices_used`)."""
    from core.scenario import Scenario
    from core.scenario import inputs as study

    scenario = Scenario.from_json(scenario_json)
    notes: list[str] = []
    price = study.prices_used(scenario, span_index(span), scenario.site.tz, _inputs(names), notes)
    return price, notes


@st.cache_data(show_spinner="Checking the measured data...", max_entries=8)
def measured_data(scenario_json: str, names: tuple[tuple[str, str], ...]):
    """:func:`core.scenario.measured.read_measured` of the study's measured system: the data
    on the study's grid with the model's controls derived, and the notes."""
    from core.scenario import Scenario
    from core.scenario.inputs import build_model
    from core.scenario.measured import read_measured

    scenario = Scenario.from_json(scenario_json)
    inputs = _inputs(names)
    return read_measured(scenario, inputs, build_model(scenario, inputs), scenario.site.tz)
