"""Compare stored runs: KPIs, metrics and key settings side by side, and aligned time series."""

from __future__ import annotations

import dataclasses
import json

import pandas as pd

from core.errors import StoreError

#: Scenario fields shown even when all runs agree (dotted-path prefixes).
KEY_SETTINGS = (
    "site.",
    "system.kind",
    "system.step",
    "model.template",
    "model.zones",
    "estimation.",
    "validation.",
    "control.",
    "baseline.",
)


def flatten(value, prefix: str = "") -> dict[str, object]:
    """Flatten nested dicts/lists into ``{dotted.path: scalar}`` (lists of scalars kept whole)."""
    out: dict[str, object] = {}
    if isinstance(value, dict):
        for key, sub in value.items():
            out.update(flatten(sub, f"{prefix}{key}."))
    elif isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
        for i, sub in enumerate(value):
            key = sub.get("name", i) if isinstance(sub, dict) else i
            out.update(flatten(sub, f"{prefix}{key}."))
    else:
        out[prefix[:-1]] = json.dumps(value) if isinstance(value, list) else value
    return out


def _differs(values: list) -> bool:
    normal = [None if (isinstance(v, float) and pd.isna(v)) else v for v in values]
    return any(v != normal[0] for v in normal[1:])


@dataclasses.dataclass
class Comparison:
    """Runs side by side.

    ``table`` has columns ``section name unit <run_id>... differs``; sections are ``run``,
    ``kpi`` (``controller/kpi``), ``metric`` (``output/metric``) and ``setting`` (dotted Scenario
    path; key settings always, any other setting when it differs). ``series`` has one column per
    ``(series, variable, run_id)``; its index is UTC time when all runs cover the same times,
    else the time elapsed since each run's first sample (``align`` says which: ``"time"`` or
    ``"elapsed"``).
    """

    run_ids: list[int]
    table: pd.DataFrame
    series: pd.DataFrame
    align: str

    def differences(self) -> pd.DataFrame:
        """Only the rows of :attr:`table` whose values differ between runs."""
        return self.table[self.table["differs"]]

    def overlay(self, variable: str, series: str = "mpc") -> pd.DataFrame:
        """One variable of one series, a column per run (for an overlay plot)."""
        try:
            return self.series[(series, variable)]
        except KeyError:
            raise StoreError(
                f"no series {series!r} variable {variable!r} in this comparison"
            ) from None


def _rows(store, run_ids: list[int]) -> list[dict]:
    rows: list[dict] = []

    def add(section: str, name: str, unit: str, values: dict[int, object]) -> None:
        row = {"section": section, "name": name, "unit": unit}
        row.update({rid: values.get(rid) for rid in run_ids})
        row["differs"] = _differs([values.get(rid) for rid in run_ids])
        rows.append(row)

    infos = {rid: store.run_info(rid) for rid in run_ids}
    facts = (("name", ""), ("status", ""), ("error", ""), ("code_version", ""), ("duration", "s"))
    for key, unit in facts:
        values = {}
        for rid, info in infos.items():
            if key == "duration":
                start, end = info["started_at"], info["finished_at"]
                values[rid] = (
                    None if start is None or end is None else (end - start).total_seconds()
                )
            else:
                values[rid] = info[key]
        add("run", key, unit, values)
    ids = [int(r) for r in run_ids]
    kpis = store.query(
        "SELECT run_id, controller, kpi, value, unit FROM kpis "
        "WHERE list_contains(?, run_id) ORDER BY rowid",
        [ids],
    )
    table: dict[tuple[str, str], dict[int, float]] = {}
    units: dict[tuple[str, str], str] = {}
    for rid, c, k, v, u in kpis.itertuples(index=False):
        table.setdefault((c, k), {})[int(rid)] = None if pd.isna(v) else float(v)
        units.setdefault((c, k), u or "")
    for (c, k), values in table.items():
        add("kpi", f"{c}/{k}", units[(c, k)], values)
    metrics = store.query(
        "SELECT run_id, output, metric, value FROM metrics "
        "WHERE list_contains(?, run_id) ORDER BY rowid",
        [ids],
    )
    table = {}
    for rid, o, m, v in metrics.itertuples(index=False):
        table.setdefault((o, m), {})[int(rid)] = None if pd.isna(v) else float(v)
    for (o, m), values in table.items():
        add("metric", f"{o}/{m}", "", values)
    settings = {}
    for rid, info in infos.items():
        try:
            settings[rid] = flatten(json.loads(info["scenario_json"]))
        except json.JSONDecodeError:
            settings[rid] = {}
    paths = dict.fromkeys(p for s in settings.values() for p in s)
    for path in paths:
        values = {rid: settings[rid].get(path) for rid in run_ids}
        if _differs(list(values.values())) or path.startswith(KEY_SETTINGS):
            add("setting", path, "", values)
    return rows


def _series(store, run_ids: list[int]) -> tuple[pd.DataFrame, str]:
    frames: dict[tuple[str, int], pd.DataFrame] = {}
    for rid in run_ids:
        for name in store.series_names(rid):
            frames[(name, rid)] = store.timeseries(rid, name)
    if not frames:
        return pd.DataFrame(), "time"
    first: dict[str, pd.DatetimeIndex] = {}
    for (series, _), frame in frames.items():
        first.setdefault(series, frame.index)
    same = all(frame.index.equals(first[series]) for (series, _), frame in frames.items())
    align = "time" if same else "elapsed"
    columns = {}
    for (series, rid), frame in frames.items():
        if align == "elapsed" and len(frame.index):
            frame = frame.set_axis(frame.index - frame.index[0]).rename_axis("elapsed")
        for variable in frame.columns:
            columns[(series, variable, rid)] = frame[variable]
    out = pd.concat(columns, axis=1, sort=True) if columns else pd.DataFrame()
    out.columns.names = ["series", "variable", "run_id"]
    return out.sort_index(axis=1, level=[0, 1], sort_remaining=False), align


def compare(store, run_ids: list[int]) -> Comparison:
    """Compare runs of ``store``: one table of run facts, KPIs, metrics and settings, and the
    time series aligned for overlay plots. Raises :class:`StoreError` for an unknown run id."""
    run_ids = [int(r) for r in run_ids]
    if not run_ids:
        raise StoreError("compare needs at least one run id")
    if len(set(run_ids)) != len(run_ids):
        raise StoreError(f"compare got a run id twice: {run_ids}")
    table = pd.DataFrame(_rows(store, run_ids))
    series, align = _series(store, run_ids)
    return Comparison(run_ids=run_ids, table=table, series=series, align=align)
