"""Export a run to a folder of plain files and import it again.

Layout of an exported run::

    run.json                 what the run is (name, status, times, code version, solver stats)
    scenario.json            the Scenario that was run
    kpis.csv                 controller, kpi, value, unit
    metrics.csv              output, metric, value
    parameters.csv           Name, Free, Value, Minimum, Maximum, Covariance, Unit (base units)
    timeseries/<series>.parquet and <series>.csv
                             time (ISO 8601, UTC) and one column per variable (base units)

Import reads the Parquet files (exact) and falls back to the CSV files when Parquet is absent.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from core.errors import DataError, StoreError
from core.store.records import KPI_COLUMNS, METRIC_COLUMNS, PARAMETER_COLUMNS, RunRecord

FORMAT = "mpc-studio-run"
FORMAT_VERSION = 1


def _iso(ts) -> str | None:
    return None if ts is None else pd.Timestamp(ts).isoformat()


def export_run(store, run_id: int, directory: str | Path) -> Path:
    """Write run ``run_id`` of ``store`` into ``directory`` (created; must be empty)."""
    directory = Path(directory)
    if directory.exists() and (not directory.is_dir() or any(directory.iterdir())):
        raise StoreError(f"cannot export run {run_id} to {directory}: expected an empty folder")
    record = store.load_run(run_id)
    (directory / "timeseries").mkdir(parents=True, exist_ok=True)
    info = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "run_id": run_id,
        "name": record.name,
        "project": record.project,
        "status": record.status,
        "started_at": _iso(record.started_at),
        "finished_at": _iso(record.finished_at),
        "code_version": record.code_version,
        "solver_stats": record.solver_stats,
        "error": record.error,
        "variant": record.variant,
        "series": sorted(record.timeseries),
        "units": "base units (K, W, J, Pa, s, 1, $/J...); times UTC",
    }
    (directory / "run.json").write_text(json.dumps(info, indent=2, default=str) + "\n")
    (directory / "scenario.json").write_text(record.scenario_json)
    record.kpis.to_csv(directory / "kpis.csv", index=False)
    record.metrics.to_csv(directory / "metrics.csv", index=False)
    record.parameters.to_csv(directory / "parameters.csv", index=True, index_label="Name")
    for series, frame in record.timeseries.items():
        out = frame.rename_axis("time")
        out.to_parquet(directory / "timeseries" / f"{series}.parquet")
        text = out.copy()
        text.index = text.index.strftime("%Y-%m-%dT%H:%M:%S.%fZ")
        text.to_csv(directory / "timeseries" / f"{series}.csv", float_format="%.17g")
    return directory


def _read_table(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    if not path.exists():
        raise DataError("file missing from the exported run", file=str(path))
    try:
        frame = pd.read_csv(path)
    except (pd.errors.ParserError, UnicodeDecodeError) as err:
        raise DataError(f"cannot parse CSV: {err}", file=str(path)) from None
    except pd.errors.EmptyDataError:
        frame = pd.DataFrame(columns=list(columns))
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise DataError(
            "missing columns",
            file=str(path),
            expected=", ".join(columns),
            found=", ".join(map(str, frame.columns)) or "none",
        )
    return frame


def _read_series(folder: Path, series: str) -> pd.DataFrame:
    parquet = folder / f"{series}.parquet"
    if parquet.exists():
        frame = pd.read_parquet(parquet)
    else:
        csv = folder / f"{series}.csv"
        if not csv.exists():
            raise DataError(
                f"series '{series}' is listed in run.json but has no file",
                file=str(folder),
                expected=f"{series}.parquet or {series}.csv",
            )
        frame = pd.read_csv(csv, index_col="time")
        try:
            frame.index = pd.to_datetime(frame.index, utc=True, format="ISO8601")
        except (ValueError, TypeError) as err:
            raise DataError(f"bad time values: {err}", file=str(csv), column="time") from None
    if not isinstance(frame.index, pd.DatetimeIndex) or frame.index.tz is None:
        raise DataError(
            "time index must be tz-aware UTC", file=str(parquet), found=str(frame.index.dtype)
        )
    return frame.tz_convert("UTC")


def _time_field(info: dict, key: str, path: Path) -> pd.Timestamp | None:
    """``info[key]`` (ISO 8601 text) as a UTC timestamp, None when absent."""
    if not info.get(key):
        return None
    try:
        ts = pd.Timestamp(info[key])
    except (ValueError, TypeError):
        raise DataError(
            f"bad time in field '{key}'", file=str(path), expected="ISO 8601", found=repr(info[key])
        ) from None
    return ts.tz_localize("UTC") if ts.tz is None else ts.tz_convert("UTC")


def import_run(store, directory: str | Path, project: str | None = None) -> int:
    """Read an exported run from ``directory`` into ``store``; return the new run id.

    ``project`` overrides the project named in ``run.json``.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise DataError(
            "no such folder" if not directory.exists() else "not a folder",
            file=str(directory),
            expected="the folder written by export (with run.json)",
        )
    info_path = directory / "run.json"
    if not info_path.exists():
        raise DataError(
            "not an exported run (no run.json)", file=str(directory), expected="run.json"
        )
    try:
        info = json.loads(info_path.read_text())
    except json.JSONDecodeError as err:
        raise DataError(f"invalid JSON: {err.msg}", file=str(info_path), line=err.lineno) from None
    if not isinstance(info, dict) or info.get("format") != FORMAT:
        raise DataError(
            "not an exported MPC Studio run",
            file=str(info_path),
            expected=f"format '{FORMAT}'",
            found=repr(info.get("format") if isinstance(info, dict) else info),
        )
    version = info.get("format_version", 0)
    if not isinstance(version, int) or version > FORMAT_VERSION:
        raise DataError(
            "exported by a newer MPC Studio" if isinstance(version, int) else "bad format_version",
            file=str(info_path),
            expected=f"format_version <= {FORMAT_VERSION}",
            found=str(info.get("format_version")),
        )
    scenario_path = directory / "scenario.json"
    if not scenario_path.exists():
        raise DataError("file missing from the exported run", file=str(scenario_path))
    parameters = _read_table(directory / "parameters.csv", ("Name", *PARAMETER_COLUMNS))
    record = RunRecord(
        name=info.get("name", directory.name),
        scenario_json=scenario_path.read_text(),
        status=info.get("status", "succeeded"),
        project=project or info.get("project") or "Default",
        started_at=_time_field(info, "started_at", info_path),
        finished_at=_time_field(info, "finished_at", info_path),
        code_version=info.get("code_version") or "",
        solver_stats=info.get("solver_stats") or {},
        error=info.get("error"),
        parameters=parameters.set_index("Name"),
        metrics=_read_table(directory / "metrics.csv", METRIC_COLUMNS),
        kpis=_read_table(directory / "kpis.csv", KPI_COLUMNS),
        timeseries={s: _read_series(directory / "timeseries", s) for s in info.get("series", [])},
        variant=info.get("variant"),
    )
    return store.save_run(record)
