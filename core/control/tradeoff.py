"""Savings at equal comfort: the savings-discomfort trade-off of MPC and of its baseline.

A saving quoted at unequal comfort is not one a facility manager can act on: a thermostat that
lets the building be cold every morning is cheap. So each controller is run at several
settings, MPC at several prices of discomfort (comfort weights) and the thermostat at several
set-point offsets above the band's lower bound, giving two curves of cost against discomfort.
The headline saving reads the baseline's curve at MPC's own discomfort (linear interpolation
between the two baseline settings that bracket it): what a thermostat tuned to be exactly as
comfortable would cost, against what MPC costs.

:func:`tradeoff_curves` runs the settings (through callables, so any plant and period will do);
:func:`equal_comfort` reads the saving; :func:`curves_from_kpis` rebuilds the curves from the
KPI rows of a stored run (controller names ``mpc@<weight>`` and ``baseline@<offset>``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from core.errors import DataError

COLUMNS = ("controller", "setting", "tdis_tot", "cost_tot", "ener_tot")
"""Columns of a trade-off frame: controller (``mpc``/``baseline``), its setting (comfort
weight or set-point offset [K]), discomfort [K.h/zone], cost [$/m2], energy [kWh/m2]."""


def tradeoff_curves(
    run_mpc: Callable[[float], dict],
    run_baseline: Callable[[float], dict],
    weights: Iterable[float],
    offsets: Iterable[float],
) -> pd.DataFrame:
    """The two curves: ``run_mpc(weight)`` and ``run_baseline(offset)`` each return a KPI dict
    (:func:`core.control.kpis`); one row per run (see :data:`COLUMNS`)."""
    rows = [("mpc", float(w), run_mpc(float(w))) for w in weights]
    rows += [("baseline", float(o), run_baseline(float(o))) for o in offsets]
    return frame_of(rows)


def frame_of(rows) -> pd.DataFrame:
    """A trade-off frame from ``(controller, setting, kpis)`` rows."""
    data = [
        (c, s, k.get("tdis_tot"), k.get("cost_tot"), k.get("ener_tot")) for c, s, k in rows
    ]
    frame = pd.DataFrame(data, columns=list(COLUMNS))
    return frame.sort_values(["controller", "tdis_tot"]).reset_index(drop=True)


@dataclass(frozen=True)
class EqualComfort:
    """MPC's saving against the baseline at MPC's discomfort.

    tdis: MPC's discomfort [K.h/zone]; cost: MPC's cost [$/m2]; baseline_cost: the baseline's
    cost read at that discomfort [$/m2] (None outside its range); saving: [$/m2] and
    saving_pct [%] (None outside the range); bound: ``"exact"`` (interpolated),
    ``"at least"`` (MPC more comfortable than every baseline setting and cheaper than the most
    comfortable one: a lower bound while the baseline's cost rises with comfort) or ``None``;
    bound_pct: the saving against the nearest baseline setting when outside the range [%];
    sentence: what to tell the user.
    """

    tdis: float
    cost: float
    baseline_cost: float | None
    saving: float | None
    saving_pct: float | None
    bound: str | None
    bound_pct: float | None
    sentence: str


def equal_comfort(curves: pd.DataFrame, tdis: float, cost: float) -> EqualComfort:
    """MPC's saving at equal discomfort: the baseline's cost interpolated (linearly in
    discomfort) at MPC's ``tdis`` [K.h/zone], against MPC's ``cost`` [$/m2].

    curves: a trade-off frame (its ``baseline`` rows are used; at least two settings).
    """
    base = curves[curves["controller"] == "baseline"].dropna(subset=["tdis_tot", "cost_tot"])
    if len(base) < 2:
        raise DataError(
            "the savings at equal comfort need the baseline at two settings or more",
            expected=">= 2 baseline runs (set-point offsets)",
            found=f"{len(base)}",
        )
    # one cost per discomfort (the cheapest), in order of discomfort
    base = base.groupby("tdis_tot", as_index=False)["cost_tot"].min().sort_values("tdis_tot")
    x, y = base["tdis_tot"].to_numpy(float), base["cost_tot"].to_numpy(float)
    if x[0] <= tdis <= x[-1]:
        ref = float(np.interp(tdis, x, y))
        saving = ref - cost
        pct = 100.0 * saving / ref if ref else None
        word = "saves" if saving >= 0 else "costs"
        text = (
            f"At equal comfort ({tdis:.2f} K.h/zone of discomfort), MPC {word} "
            f"{abs(pct or 0.0):.1f} % against the thermostat tuned to be as comfortable "
            f"(read on the thermostat's trade-off curve between its set-point offsets)."
        )
        return EqualComfort(tdis, cost, ref, saving, pct, "exact", None, text)
    if tdis < x[0]:
        ref = float(y[0])
        pct = 100.0 * (ref - cost) / ref if ref else None
        if pct is not None and pct >= 0:
            text = (
                f"MPC ({tdis:.2f} K.h/zone) is more comfortable than the thermostat at every "
                f"offset tried (the most comfortable: {x[0]:.2f} K.h/zone) and still "
                f"{pct:.1f} % cheaper than it: the saving at equal comfort is at least that."
            )
            return EqualComfort(tdis, cost, None, None, None, "at least", pct, text)
        text = (
            f"MPC ({tdis:.2f} K.h/zone) is more comfortable than the thermostat at every offset "
            f"tried ({x[0]:.2f} K.h/zone at best) but {abs(pct or 0.0):.1f} % dearer than the "
            "most comfortable one: the saving at equal comfort cannot be read; try larger "
            "thermostat offsets or a lower MPC comfort weight."
        )
        return EqualComfort(tdis, cost, None, None, None, None, pct, text)
    ref = float(y[-1])
    pct = 100.0 * (ref - cost) / ref if ref else None
    text = (
        f"MPC ({tdis:.2f} K.h/zone) is less comfortable than the thermostat at every offset "
        f"tried ({x[-1]:.2f} K.h/zone at worst): the saving at equal comfort cannot be read; "
        "raise MPC's comfort weight or try lower thermostat offsets."
    )
    return EqualComfort(tdis, cost, None, None, None, None, pct, text)


def controller_name(kind: str, setting: float) -> str:
    """The KPI table's controller name of a trade-off run: ``mpc@<weight>``,
    ``baseline@<offset>``."""
    return f"{kind}@{setting:g}"


def curves_from_kpis(kpis: pd.DataFrame, own: dict | None = None) -> pd.DataFrame:
    """The trade-off frame from a run's long KPI rows (``controller kpi value``): the rows of
    controllers named ``mpc@<weight>`` / ``baseline@<offset>`` (:func:`controller_name`), and
    the run's own ``mpc`` and ``baseline`` as points at the settings ``own`` gives
    (``{"mpc": weight, "baseline": offset}``; NaN where unknown)."""
    rows = []
    if kpis is None or kpis.empty:
        return frame_of(rows)
    for name, group in kpis.groupby("controller"):
        if own is not None and name in ("mpc", "baseline"):
            setting = own.get(str(name))
            value = float("nan") if setting is None else float(setting)
            rows.append((str(name), value, dict(zip(group["kpi"], group["value"], strict=True))))
            continue
        kind, sep, setting = str(name).partition("@")
        if not sep or kind not in ("mpc", "baseline"):
            continue
        try:
            value = float(setting)
        except ValueError:
            continue
        rows.append((kind, value, dict(zip(group["kpi"], group["value"], strict=True))))
    return frame_of(rows)
