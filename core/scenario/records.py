"""Run records of a study: what the stages produced, as the frames the store keeps.

:func:`training_record` (a fitted and validated model), :func:`study_record` (a whole study:
training and the closed loops with their KPIs), :func:`open_loop_record` (one plan) and
:func:`failed_record`; each is a :class:`core.store.RunRecord` with its ``kind``
(:data:`core.store.RUN_KINDS`). The CLI (``run``, ``train``) and the wizard's jobs build their
records here, so a run stored by one reads the same in the other.
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd

from core.scenario.schema import Scenario
from core.store.records import (
    CLOSED_LOOP,
    OPEN_LOOP,
    TRAINING,
    RunRecord,
    code_version,
    kpi_frame,
    metric_frame,
)


def numeric(frame: pd.DataFrame) -> pd.DataFrame:
    """The numeric columns of ``frame`` as float (what the store keeps)."""
    return frame.select_dtypes(include=["number", "bool"]).astype(float)


def validation_frame(check) -> pd.DataFrame:
    """Measured outputs as is and the model's predictions as ``pred:<output>``."""
    series = getattr(check, "series", None) or {}
    parts = []
    if "measured" in series:
        parts.append(series["measured"])
    if "predicted" in series:
        parts.append(series["predicted"].add_prefix("pred:"))
    return numeric(pd.concat(parts, axis=1)) if parts else pd.DataFrame()


def estimation_stats(fit) -> dict:
    """The run record's ``solver_stats["estimation"]`` of an estimation result."""
    out = {
        "status": str(fit.status),
        "iterations": int(fit.iterations),
        "objective": float(fit.objective),
        "time_s": float(fit.time_s),
        "warnings": [str(w) for w in fit.warnings],
        "path": str(getattr(fit.model, "path", "lp")),  # "nlp": a nonlinear Modelica model
    }
    for key in ("x0", "x_end"):
        value = getattr(fit, key, None)
        if value is not None:
            out[key] = {k: float(v) for k, v in value.items()}
    return out


def experiment_frame(experiment) -> pd.DataFrame:
    """The ``experiment`` series: the emulator's outputs with the controls applied, or the
    recorded data with the controls derived from them, as they are."""
    measured, u = experiment.measured, experiment.controls
    if experiment.is_measured:
        return numeric(measured)
    return numeric(measured.join(u, how="left", suffixes=("", "_applied")))


def _now() -> dt.datetime:
    return dt.datetime.now(dt.UTC)


def training_record(scenario: Scenario, prepared, experiment, training, *, started=None,
                    project: str = "Default", name: str | None = None) -> RunRecord:  # fmt: skip
    """A training run: the fitted parameters, the validation metrics, the series
    ``experiment``, ``validation`` (also split in ``validation_measured`` /
    ``validation_predicted``) and ``training_predicted``, and ``solver_stats`` (``system``,
    ``estimation`` with the fitted start and end states, ``inputs`` notes)."""
    fit, check = training.fit, training.check
    series = {
        "experiment": experiment_frame(experiment),
        "validation_measured": numeric(check.series["measured"]),
        "validation_predicted": numeric(check.series["predicted"]),
        "validation": validation_frame(check),
    }
    if getattr(fit, "predicted", None) is not None:
        series["training_predicted"] = numeric(fit.predicted)
    return RunRecord(
        name=name or f"{scenario.name}: {scenario.model.template}",
        kind=TRAINING,
        scenario_json=scenario.to_json(),
        project=project,
        started_at=started,
        finished_at=_now(),
        code_version=code_version(),
        solver_stats={
            "system": experiment.system,
            "inputs": {"notes": list(prepared.notes)},
            "estimation": estimation_stats(fit),
            "validation": {"notes": [str(n) for n in getattr(check, "notes", [])]},
        },
        parameters=fit.parameters,
        metrics=metric_frame(check.metrics),
        timeseries={k: v for k, v in series.items() if v.shape[1]},
    )


def loop_stats(result) -> dict:
    """``solver_stats[<controller>]`` of a closed-loop result: steps, statuses, iterations,
    solver time [s], warnings."""
    table = result.steps
    return {
        "steps": len(table),
        "statuses": {str(k): int(v) for k, v in table["status"].value_counts().items()}
        if "status" in table
        else {},
        "iterations": int(np.nansum(table["iterations"])) if "iterations" in table else 0,
        "t_solver_s": float(np.nansum(table["t_solver"])) if "t_solver" in table else 0.0,
        "warnings": [str(w) for w in result.warnings],
    }


def study_record(scenario: Scenario, prepared, experiment, training, loops, kpis: dict, *,
                 started=None, timings=None, total_s=None) -> RunRecord:  # fmt: skip
    """A whole study (kind ``closed loop``): the training's parameters and metrics, the
    closed loops' series and ``kpis`` (``{controller: {kpi: value}}``)."""
    fit, check = training.fit, training.check
    c0, c1 = scenario.control.period.bounds(prepared.tz)
    exo = experiment.exogenous
    timeseries = {
        "experiment": experiment_frame(experiment),
        "validation": validation_frame(check),
        "exogenous": numeric(exo.join(prepared.band).loc[c0:c1]),
    }
    for name, r in loops.results.items():
        timeseries[name] = numeric(r.to_frame())
    stats = {
        "system": {**experiment.system, **loops.plant},
        "inputs": {"notes": list(prepared.notes)},
        "estimation": estimation_stats(fit),
        "validation": {"notes": [str(n) for n in getattr(check, "notes", [])]},
        "problem_build_s": loops.build_s,
        "path": str(getattr(fit.model, "path", "lp")),  # "lp" (HiGHS) or "nlp" (IPOPT)
        "timings_s": dict(timings or {}),
        "total_s": total_s,
    }
    stats.update({name: loop_stats(r) for name, r in loops.results.items()})
    return RunRecord(
        name=scenario.name,
        kind=CLOSED_LOOP,
        scenario_json=scenario.to_json(),
        status="succeeded",
        started_at=started,
        finished_at=_now(),
        code_version=code_version(),
        solver_stats=stats,
        parameters=fit.parameters,
        metrics=metric_frame(check.metrics),
        kpis=kpi_frame(kpis),
        timeseries={k: v for k, v in timeseries.items() if v.shape[1]},
    )


def _plain(value):
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def open_loop_record(scenario: Scenario, prepared, solution, *, started=None,
                     project: str = "Default", name: str | None = None) -> RunRecord:  # fmt: skip
    """One open-loop plan (kind ``open loop``): the plan with the price and the comfort band
    (series ``open_loop``) and the solver's statistics."""
    frame = solution.to_frame().join(prepared.exogenous[["price"]], how="left")
    frame = frame.join(prepared.band, how="left")
    return RunRecord(
        name=name or f"{scenario.name}: open loop",
        kind=OPEN_LOOP,
        scenario_json=scenario.to_json(),
        project=project,
        started_at=started,
        finished_at=_now(),
        code_version=code_version(),
        solver_stats={"open_loop": {k: _plain(v) for k, v in solution.stats.items()},
                      "objective": float(solution.objective),
                      "softened": bool(solution.softened),
                      "inputs": {"notes": list(prepared.notes)}},
        timeseries={"open_loop": numeric(frame)},
    )


def failed_record(scenario, error: str, started: dt.datetime | None,
                  kind: str = CLOSED_LOOP) -> RunRecord:  # fmt: skip
    """The record of a study that failed with ``error`` (``scenario``: a Scenario or its JSON)."""
    text = scenario if isinstance(scenario, str) else scenario.to_json()
    name = scenario.name if isinstance(scenario, Scenario) else "scenario"
    return RunRecord(
        name=name,
        kind=kind,
        scenario_json=text,
        status="failed",
        started_at=started,
        finished_at=_now(),
        code_version=code_version(),
        error=error,
    )
