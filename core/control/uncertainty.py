"""Forecast uncertainty: the closed loop over N seeds of forecast errors, and a hedge.

Each seed runs MPC with its own AR(1) forecast errors on the weather and the loads
(:mod:`core.control.forecast`: zero now, growing with lead time); the plant sees the true
weather. The spread over seeds is reported as the median and the 10-90 % range of the savings
against the baseline (which needs no forecast, so it runs once) and of the discomfort. A hedged
MPC keeps a comfort margin that grows with lead time like the forecast error
(``run_closed_loop(..., hedge=K)``); running the same seeds with and without it shows whether
the margin buys comfort for its cost. The seeds are fixed, so the distribution is too.

Controller names in a run's KPI table: ``mpc~s<seed>~h<hedge>`` (:func:`controller_name`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
import pandas as pd

from core.errors import DataError

COLUMNS = ("hedge", "seed", "tdis_tot", "cost_tot", "ener_tot", "saving_pct")
"""Columns of a seed frame: hedge [K at 24 h], seed, discomfort [K.h/zone], cost [$/m2],
energy [kWh/m2], cost saving against the baseline [%]."""

DEFAULT_NOISE = {
    "weaTDryBul": 2.0,
    "weaTBlaSky": 2.0,
    "weaHGloHor": 80.0,
    "weaHDirNor": 120.0,
    "weaHDifHor": 40.0,
    "weaHGlo*": 60.0,
    "int*Gai_*": 0.0,
}
"""Forecast error std at 24 h lead [base units]: 2 K on the outdoor and sky temperatures (a
day-ahead forecast's typical RMSE), irradiances 40-120 W/m2. Loads get a relative error set by
:func:`noise_for` (their mean times ``load_error``)."""


def noise_for(exogenous: pd.DataFrame, columns, load_error: float = 0.2, weather=None) -> dict:
    """``{column: std at 24 h}`` for the ``columns`` the controller forecasts: the weather
    errors of :data:`DEFAULT_NOISE` (or ``weather``), and for each internal gain ``intXxxGai_<z>``
    ``load_error`` [1] times its mean [W]."""
    import fnmatch

    spec = dict(DEFAULT_NOISE if weather is None else weather)
    out = {}
    for c in columns:
        if c.startswith("int") and "Gai_" in c:
            if c in exogenous.columns and load_error > 0:
                out[c] = float(load_error * np.nanmean(np.abs(exogenous[c].to_numpy(float))))
            continue
        for key, std in spec.items():
            if std > 0 and (c == key or fnmatch.fnmatchcase(c, key)):
                out[c] = float(std)
                break
    return {k: v for k, v in out.items() if v > 0}


def controller_name(seed: int, hedge: float) -> str:
    """``mpc~s<seed>~h<hedge>``."""
    return f"mpc~s{int(seed)}~h{hedge:g}"


def seed_runs(
    run_mpc: Callable[[int, float], dict],
    baseline_cost: float,
    seeds: Iterable[int],
    hedges: Iterable[float] = (0.0,),
) -> pd.DataFrame:
    """``run_mpc(seed, hedge)`` -> KPI dict for every seed and hedge; one row each (see
    :data:`COLUMNS`), the saving against ``baseline_cost`` [$/m2]."""
    rows = []
    for h in hedges:
        for s in seeds:
            rows.append((float(h), int(s), run_mpc(int(s), float(h))))
    return frame_of(rows, baseline_cost)


def frame_of(rows, baseline_cost: float | None) -> pd.DataFrame:
    """A seed frame from ``(hedge, seed, kpis)`` rows."""
    data = []
    for h, s, k in rows:
        cost = k.get("cost_tot")
        saving = (
            100.0 * (baseline_cost - cost) / baseline_cost
            if baseline_cost and cost is not None
            else np.nan
        )
        data.append((h, s, k.get("tdis_tot"), cost, k.get("ener_tot"), saving))
    frame = pd.DataFrame(data, columns=list(COLUMNS))
    return frame.sort_values(["hedge", "seed"]).reset_index(drop=True)


def spread(seeds: pd.DataFrame, columns=("saving_pct", "tdis_tot", "cost_tot")) -> pd.DataFrame:
    """Median and 10-90 % range over seeds, per hedge: index hedge, columns
    ``<kpi>_p10 <kpi>_median <kpi>_p90`` and ``n`` (seeds)."""
    if seeds.empty:
        raise DataError("no seed runs to summarise", expected=">= 1 seed run", found="none")
    rows = {}
    for h, group in seeds.groupby("hedge"):
        row = {"n": len(group)}
        for c in columns:
            values = group[c].to_numpy(float)
            p10, p50, p90 = np.nanpercentile(values, [10, 50, 90])
            row.update({f"{c}_p10": p10, f"{c}_median": p50, f"{c}_p90": p90})
        rows[h] = row
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis("hedge")


def seeds_from_kpis(kpis: pd.DataFrame, baseline: str = "baseline") -> pd.DataFrame:
    """The seed frame from a run's long KPI rows (controllers ``mpc~s<seed>~h<hedge>``), the
    savings against the ``baseline`` controller's cost."""
    if kpis is None or kpis.empty:
        return frame_of([], None)
    base = kpis[(kpis["controller"] == baseline) & (kpis["kpi"] == "cost_tot")]["value"]
    base_cost = float(base.iloc[0]) if len(base) else None
    rows = []
    for name, group in kpis.groupby("controller"):
        parts = str(name).split("~")
        if len(parts) != 3 or parts[0] != "mpc":
            continue
        try:
            seed, hedge = int(parts[1][1:]), float(parts[2][1:])
        except ValueError:
            continue
        rows.append((hedge, seed, dict(zip(group["kpi"], group["value"], strict=True))))
    return frame_of(rows, base_cost)
