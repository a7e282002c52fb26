"""Results of the open study read back from the store: last runs, KPI table, savings."""

from __future__ import annotations

import pandas as pd

from app import cached, state
from core.scenario import Scenario
from core.variables import plain_label

#: KPIs that are no saving to quote (a time ratio, the record's coverage).
NO_SAVING = ("time_rat", "time_rat_tot", "coverage")


def last_training_run() -> int | None:
    """The study's newest successful training run, or ``None``."""
    from app.steps import TRAINING

    runs = cached.runs()
    if runs.empty:
        return None
    mine = runs[
        (runs["project"] == state.study_name())
        & (runs["kind"] == TRAINING)
        & (runs["status"] == "succeeded")
    ]
    return int(mine["run_id"].max()) if not mine.empty else None


def control_runs() -> dict[int, str]:
    """``{run id: name}`` of the study's successful runs that are not trainings, newest first."""
    from app.steps import TRAINING

    runs = cached.runs()
    if runs.empty:
        return {}
    mine = runs[
        (runs["project"] == state.study_name())
        & (runs["kind"] != TRAINING)
        & (runs["status"] == "succeeded")
    ].sort_values("run_id", ascending=False)
    return {int(r): str(n) for r, n in zip(mine["run_id"], mine["name"], strict=True)}


def last_control_run() -> int | None:
    """The study's newest successful run that is not a model training."""
    found = control_runs()
    return next(iter(found)) if found else None


def run_summary(run_id: int) -> dict:
    info = cached.store().run_info(run_id)
    return {
        "name": info["name"],
        "finished": str(info.get("finished_at") or "")[:16],
        "series": cached.store().series_names(run_id),
    }


def _main_controllers(long: pd.DataFrame) -> pd.DataFrame:
    """The run's own MPC and baseline rows (not its trade-off or seed runs, which the Control
    page shows as curves)."""
    return long[long["controller"].isin(["mpc", "baseline"])] if not long.empty else long


def kpi_table(run_id: int) -> pd.DataFrame | None:
    """KPIs (plain names, the BOPTEST code in its own column) with MPC and baseline side by side
    and the saving of MPC [%] (the run's own MPC and baseline rows: trade-off and seed runs are
    curves on the Control page)."""
    long = _main_controllers(cached.kpis(run_id))
    if long.empty:
        return None
    wide = long.pivot_table(index=["kpi", "unit"], columns="controller", values="value")
    wide = wide.reset_index()
    wide.insert(0, "KPI", [plain_label(k) for k in wide["kpi"]])
    if {"mpc", "baseline"} <= set(wide.columns):
        base = wide["baseline"].where((wide["baseline"] != 0) & ~wide["kpi"].isin(NO_SAVING))
        wide["MPC saving [%]"] = (1 - wide["mpc"] / base) * 100
    wide = wide.set_index("KPI").rename(
        columns={"mpc": "MPC", "baseline": "Baseline", "kpi": "code", "unit": "unit"}
    )
    wide.columns.name = None
    return wide[[c for c in wide.columns if c != "code"] + ["code"]]


#: [K.h/zone] a discomfort difference below this is rounding in the sentence (2 decimals).
DISCOMFORT_TIE = 0.005


def summary(run_id: int) -> tuple[str, bool] | None:
    """``(sentence, good)``: what MPC saves against the baseline and how comfort compares;
    ``good`` is False when MPC had more discomfort (the sentence then says so, and by how much)
    or cost more. ``None`` without both controllers."""
    long = _main_controllers(cached.kpis(run_id))
    if long.empty or not {"mpc", "baseline"} <= set(long["controller"]):
        return None
    k = long.pivot_table(index="kpi", columns="controller", values="value")
    # the floor area the run's KPIs were divided by (the study may have changed since)
    run_scenario = Scenario.from_json(cached.store().run_info(run_id)["scenario_json"])
    area = sum(run_scenario.loads.zone_areas.values())
    parts, good = [], True
    if "cost_tot" in k.index and k.at["cost_tot", "baseline"]:
        saved = (k.at["cost_tot", "baseline"] - k.at["cost_tot", "mpc"]) * area
        pct = saved / (k.at["cost_tot", "baseline"] * area) * 100
        word = "saves" if saved >= 0 else "costs"
        good = good and saved >= 0
        parts.append(f"MPC {word} ${abs(saved):.2f} ({abs(pct):.1f} %) on energy bills")
    if "ener_tot" in k.index and k.at["ener_tot", "baseline"]:
        pct = (1 - k.at["ener_tot", "mpc"] / k.at["ener_tot", "baseline"]) * 100
        parts.append(f"uses {abs(pct):.1f} % {'less' if pct >= 0 else 'more'} energy")
    if not parts:
        return None
    sentence = "Over the period, " + ", ".join(parts)
    if "tdis_tot" in k.index:
        mpc, base = k.at["tdis_tot", "mpc"], k.at["tdis_tot", "baseline"]
        if mpc > base + DISCOMFORT_TIE:
            more = f", {(mpc / base - 1) * 100:.0f} % more" if base > DISCOMFORT_TIE else ""
            sentence += (
                f", but comfort was worse: {mpc:.2f} K.h/zone outside the comfort band against "
                f"{base:.2f} for the baseline ({mpc - base:.2f} K.h/zone more{more}). Raise "
                "the price of discomfort on Building data (Comfort) to trade savings for comfort"
            )
            good = False
        else:
            sentence += f", with discomfort {mpc:.2f} K.h/zone against {base:.2f} for the baseline"
    return sentence + ".", good


def savings(run_id: int) -> str | None:
    """The sentence of :func:`summary`, or ``None``."""
    found = summary(run_id)
    return None if found is None else found[0]


def run_notes(run_id: int) -> list[str]:
    """What the run says about its inputs and system (``solver_stats`` notes), as sentences."""
    stats = cached.store().run_info(run_id).get("solver_stats") or {}
    notes = list((stats.get("system") or {}).get("notes") or [])
    notes += list((stats.get("inputs") or {}).get("notes") or [])
    return [str(n) for n in notes]
