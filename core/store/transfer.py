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

Files stay in their place: series names (in ``run.json``, and in a record being exported) are
checked by :func:`core.datapaths.check_name`, every file import reads must resolve (symbolic
links followed) inside the export folder, and export writes only inside its target folder.
Garbage (a file that is not Parquet, a KPI ``abc``, text that is not UTF-8 JSON) is a
:class:`~core.errors.DataError` naming the file, never a NaN or a parser's exception.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd

from core.datapaths import allowed_roots, check_name, resolve_under, store_area
from core.errors import DataError, PathError, StoreError
from core.store.records import (
    KPI_COLUMNS,
    METRIC_COLUMNS,
    PARAMETER_COLUMNS,
    RUN_KINDS,
    RunRecord,
)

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
    for series in record.timeseries:
        try:
            check_name(series, "series name")
        except PathError as err:
            raise StoreError(f"cannot export run {run_id}: {err}") from None
    (directory / "timeseries").mkdir(parents=True, exist_ok=True)
    directory = directory.resolve()
    info = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "run_id": run_id,
        "name": record.name,
        "project": record.project,
        "status": record.status,
        "kind": record.kind,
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
        out.to_parquet(_inside(directory, f"timeseries/{series}.parquet"))
        text = out.copy()
        text.index = text.index.strftime("%Y-%m-%dT%H:%M:%S.%fZ")
        text.to_csv(_inside(directory, f"timeseries/{series}.csv"), float_format="%.17g")
    return directory


def _inside(directory: Path, relative: str) -> Path:
    """``directory / relative``, checked to stay inside ``directory`` (links followed)."""
    try:
        return resolve_under(directory / relative, [directory], what="exported file")
    except PathError as err:
        raise StoreError(f"export: {err}") from None


def _read_table(
    path: Path, columns: tuple[str, ...], numeric: tuple[str, ...] = ()
) -> pd.DataFrame:
    """A CSV of the export; ``numeric`` columns must hold numbers or empty cells, the first
    column (the row's name: controller, output, Name) text."""
    if not path.exists():
        raise DataError("file missing from the exported run", file=str(path))
    try:
        text = path.read_bytes().decode("utf-8-sig")
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except (UnicodeDecodeError, csv.Error) as err:
        raise DataError(
            "cannot parse CSV", file=str(path), expected="the UTF-8 CSV written by export",
            found=type(err).__name__,
        ) from None  # fmt: skip
    rows = [r for r in rows if r]  # blank lines
    header = rows[0] if rows else list(columns)
    for i, row in enumerate(rows[1:]):
        if len(row) != len(header):
            raise DataError(
                "a row has a different number of fields than the header",
                file=str(path),
                line=i + 2,
                expected=f"{len(header)} comma-separated fields",
                found=f"{len(row)} fields",
            )
    if len(set(header)) != len(header):
        raise DataError(
            "the header names a column twice", file=str(path), line=1,
            expected=", ".join(columns), found=",".join(header)[:200],
        )  # fmt: skip
    frame = pd.DataFrame(rows[1:], columns=header, dtype=object)
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise DataError(
            "missing columns",
            file=str(path),
            expected=", ".join(columns),
            found=", ".join(map(str, frame.columns))[:200] or "none",
        )
    key = columns[0]
    blank = frame[key].astype(str).str.strip().str.strip("\x00") == ""
    if blank.any():
        i = int(blank.to_numpy().nonzero()[0][0])
        raise DataError(
            "a row has no name", file=str(path), line=i + 2, column=key, expected="text"
        )
    for col in numeric:
        text = frame[col].astype(str).str.strip()
        empty = text.isin(["", "nan", "NaN", "None"])
        values = pd.to_numeric(text.where(~empty, "nan"), errors="coerce").astype(float)
        bad = ~np.isfinite(values) & ~empty
        if bad.any():
            i = int(bad.to_numpy().nonzero()[0][0])
            raise DataError(
                "a value is not a finite number",
                file=str(path),
                line=i + 2,
                column=col,
                expected="a number or an empty cell",
                found=repr(text.iloc[i][:40]),
            )
        frame[col] = values.astype(float)
    for col in columns:
        if col not in numeric:
            frame[col] = frame[col].astype(object).where(frame[col] != "", None)
    return frame


def _read_series(folder: Path, series: str, root: Path) -> pd.DataFrame:
    parquet = folder / f"{series}.parquet"
    if parquet.exists():
        source = _inside_export(parquet, root)
        try:
            frame = pd.read_parquet(source)
        except Exception as err:  # pyarrow raises its own kinds on garbage: all mean "not Parquet"
            raise DataError(
                "not a readable Parquet file", file=str(parquet),
                expected="the Parquet file written by export", found=type(err).__name__,
            ) from None  # fmt: skip
    else:
        csv = folder / f"{series}.csv"
        if not csv.exists():
            raise DataError(
                f"series '{series}' is listed in run.json but has no file",
                file=str(folder),
                expected=f"{series}.parquet or {series}.csv",
            )
        source = _inside_export(csv, root)
        try:
            frame = pd.read_csv(source, index_col="time")
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError,
                ValueError) as err:  # fmt: skip
            raise DataError(
                "cannot parse CSV", file=str(csv), expected="the CSV written by export",
                found=type(err).__name__,
            ) from None  # fmt: skip
        try:
            frame.index = pd.to_datetime(frame.index, utc=True, format="ISO8601")
        except (ValueError, TypeError, OverflowError):
            raise DataError(
                "bad time values", file=str(csv), column="time", expected="ISO 8601 UTC times"
            ) from None
        parquet = csv
    if not isinstance(frame.index, pd.DatetimeIndex) or frame.index.tz is None:
        raise DataError(
            "time index must be tz-aware UTC", file=str(parquet), found=str(frame.index.dtype)
        )
    bad = [c for c in frame.columns if not pd.api.types.is_numeric_dtype(frame[c])]
    if bad:
        raise DataError(
            "a series column is not numeric",
            file=str(parquet),
            column=str(bad[0])[:60],
            expected="numbers (base units)",
            found=str(frame[bad[0]].dtype),
        )
    return frame.tz_convert("UTC")


def _inside_export(path: Path, root: Path) -> Path:
    """``path`` resolved, refused unless it stays inside the export folder ``root``."""
    try:
        return resolve_under(path, [root], what="exported file")
    except PathError as err:
        raise DataError(str(err), file=str(path)) from None


def _read_json(path: Path, root: Path):
    try:
        raw = _inside_export(path, root).read_bytes()
    except OSError as err:
        raise DataError(f"cannot read: {err.strerror}", file=str(path)) from None
    try:
        return raw.decode("utf-8-sig"), json.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise DataError("not UTF-8 text", file=str(path), expected="UTF-8 JSON") from None
    except json.JSONDecodeError as err:
        raise DataError(f"invalid JSON: {err.msg}", file=str(path), line=err.lineno) from None
    except RecursionError:
        raise DataError("the JSON is nested too deeply", file=str(path)) from None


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


def import_run(store, directory: str | Path, project: str | None = None, *, roots=None) -> int:
    """Read an exported run from ``directory`` into ``store``; return the new run id.

    ``project`` overrides the project named in ``run.json``. ``directory`` must lie under
    ``roots`` (default: the allowed data roots of :mod:`core.datapaths` with the store's file
    area; the CLI passes the folder its user named). Every file read must stay inside it.
    """
    directory = Path(directory)
    try:
        roots = allowed_roots(store_area(store)) if roots is None else roots
        root = resolve_under(directory, roots, what="import folder")
    except PathError as err:
        raise DataError(str(err), file=str(directory)) from None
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
    _, info = _read_json(info_path, root)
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
    scenario_json, _ = _read_json(scenario_path, root)
    _check_fields(info, info_path)
    listed = info.get("series") or []
    series = [check_name(s, "series name", file=str(info_path)) for s in listed]
    parameters = _read_table(
        _inside_export(directory / "parameters.csv", root), ("Name", *PARAMETER_COLUMNS),
        ("Value", "Minimum", "Maximum", "Covariance"),
    )  # fmt: skip
    parameters["Free"] = parameters["Free"].map(_boolean)
    record = RunRecord(
        name=info.get("name", directory.name),
        scenario_json=scenario_json,
        status=info.get("status", "succeeded"),
        project=project or info.get("project") or "Default",
        started_at=_time_field(info, "started_at", info_path),
        finished_at=_time_field(info, "finished_at", info_path),
        code_version=info.get("code_version") or "",
        solver_stats=info.get("solver_stats") or {},
        error=info.get("error"),
        parameters=parameters.set_index("Name"),
        metrics=_read_table(
            _inside_export(directory / "metrics.csv", root), METRIC_COLUMNS, ("value",)
        ),
        kpis=_read_table(_inside_export(directory / "kpis.csv", root), KPI_COLUMNS, ("value",)),
        timeseries={s: _read_series(directory / "timeseries", s, root) for s in series},
        variant=info.get("variant"),
        kind=info.get("kind"),  # None (exports before run kinds): inferred on save
    )
    return store.save_run(record)


def _boolean(value):
    text = str(value).strip().lower()
    if text in ("true", "1", "1.0"):
        return True
    if text in ("false", "0", "0.0"):
        return False
    return None


def _check_fields(info: dict, path: Path) -> None:
    """The fields of run.json have the types export writes."""
    kinds = {
        "name": str, "project": str, "status": str, "code_version": str, "error": str,
        "solver_stats": dict, "variant": dict, "series": list,
    }  # fmt: skip
    for key, kind in kinds.items():
        value = info.get(key)
        if value is not None and not isinstance(value, kind):
            raise DataError(
                f"field '{key}' has the wrong type",
                file=str(path),
                column=key,
                expected=kind.__name__,
                found=type(value).__name__,
            )
    if info.get("kind") is not None and info["kind"] not in RUN_KINDS:
        raise DataError(
            "field 'kind' is not a run kind",
            file=str(path),
            column="kind",
            expected=", ".join(RUN_KINDS),
            found=repr(str(info["kind"])[:40]),
        )
    if info.get("status", "succeeded") not in ("succeeded", "failed"):
        raise DataError(
            "field 'status' is not a run status",
            file=str(path),
            column="status",
            expected="succeeded or failed",
            found=repr(str(info["status"])[:40]),
        )
