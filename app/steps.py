"""The long steps of the wizard, run as background jobs (:mod:`core.jobs`). No Streamlit here.

Each function takes the Scenario and the store, calls core, reports ``progress(fraction,
message)`` and lands its result in the store (a dataset or a run), returning its id. The input
preparation (weather on the study grid, loads, tariff, comfort band, model from its template,
the FMU system) is :mod:`core.scenario.steps`, the same functions the runner uses. The closed
loop is :func:`core.scenario.run` as is.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import tempfile
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from core.errors import ScenarioError
from core.scenario import Scenario, resolve_inputs
from core.scenario import run as run_scenario
from core.scenario import steps as study
from core.store import RunRecord, Store, code_version, metric_frame

Progress = Callable[[float, str], None]

EMULATION = "emulation"
"""Dataset kind of an emulator simulation."""
TRAINING = "training"
"""Run-name prefix of a model training."""


@dataclasses.dataclass
class Prepared:
    """Study inputs on the study grid (UTC, base units)."""

    inputs: dict[str, bytes]
    site: dict
    exogenous: pd.DataFrame
    band: pd.DataFrame

    @property
    def tz(self) -> str:
        return self.site["tz"]


def _prepare(scenario: Scenario, store: Store) -> Prepared:
    inputs = resolve_inputs(scenario, store)
    weather, meta = study.read_weather(scenario, inputs)
    site = study.site_of(scenario, meta)
    grid = study.study_grid(scenario, site["tz"])
    exo = study.exogenous(scenario, weather, site, grid)
    band = study.comfort(scenario, grid, site["tz"])
    return Prepared(inputs, site, exo, band)


def _controls(scenario: Scenario) -> list[str]:
    return [f"conHea_{z}" for z in scenario.zones()]


def emulate(
    scenario: Scenario, store: Store, start, end, signal: str, project: str, *, progress: Progress
) -> int:
    """Simulate the emulator from ``start`` to ``end`` (UTC) under ``signal`` heater controls.

    ``signal``: ``"prbs"``/``"steps"`` (the training excitation) or a constant ``"0.5"`` [1].
    Stores the outputs with the applied controls as a dataset; returns the dataset id.
    """
    from core.systems import excitation

    progress(0.02, "preparing the weather, loads and tariff")
    prep = _prepare(scenario, store)
    grid = prep.exogenous.index
    index = grid[(grid >= start) & (grid < end)]
    if len(index) < 2:
        raise ScenarioError(
            f"The period {start} to {end} is outside the study's data "
            f"({grid[0]} to {grid[-1]}): pick dates inside it."
        )
    controls = _controls(scenario)
    if signal in ("prbs", "steps", "random"):
        x = scenario.estimation.excitation
        u = excitation(index, controls, kind=signal, seed=x.seed, **x.options)
    else:
        u = pd.DataFrame({c: float(signal) for c in controls}, index=index)
    progress(0.1, "starting the emulator")
    with tempfile.TemporaryDirectory(prefix="mpc_studio_emulate_") as scratch:
        system = study.build_system(scenario, prep.inputs, Path(scratch), prep.site)
        with system:
            progress(0.2, f"simulating {len(index)} steps")
            stop = min(pd.Timestamp(end), grid[-1])
            out = system.simulate(index[0], stop, prep.exogenous, u, step=scenario.system.step)
    frame = out.join(u, how="left", suffixes=("", "_applied"))
    progress(0.95, "saving the simulation")
    meta = {"start": str(index[0]), "end": str(index[-1]), "signal": signal}
    name = f"emulation {index[0].tz_convert(prep.tz):%Y-%m-%d} ({signal})"
    return store.save_dataset(
        name, study.numeric(frame), project=project, kind=EMULATION, metadata=meta
    )


def train(scenario: Scenario, store: Store, project: str, *, progress: Progress) -> int:
    """Emulate the training and validation experiments, fit the model, validate; store a run.

    The run (named ``training: <template>``) holds the fitted parameters, the validation
    metrics and the series ``experiment`` and ``validation``; returns its id.
    """
    from core.models import estimate, validate
    from core.systems import excitation

    started = dt.datetime.now(dt.UTC)
    progress(0.02, "preparing the weather, loads and tariff")
    prep = _prepare(scenario, store)
    tz, grid, exo = prep.tz, prep.exogenous.index, prep.exogenous
    e0, e1 = scenario.estimation.period.bounds(tz)
    v0, v1 = scenario.validation.period.bounds(tz)
    controls = _controls(scenario)
    x = scenario.estimation.excitation
    span = grid[(grid >= min(e0, v0)) & (grid < max(e1, v1))]
    u = excitation(span, controls, kind=x.kind, seed=x.seed, **x.options)  # also fills any gap
    in_val = (span >= v0) & (span < v1)
    u_val = excitation(span[in_val], controls, kind=x.kind, seed=scenario.validation.seed,
                       **x.options)  # fmt: skip
    u.loc[span[in_val]] = u_val.to_numpy()
    progress(0.05, "emulating the training and validation experiments")
    with tempfile.TemporaryDirectory(prefix="mpc_studio_train_") as scratch:
        system = study.build_system(scenario, prep.inputs, Path(scratch), prep.site)
        with system:
            measured = system.simulate(min(e0, v0), max(e1, v1), exo, u, step=scenario.system.step)
    progress(0.3, "estimating the model parameters")
    model = study.build_model(scenario, prep.inputs)
    outputs = list(scenario.estimation.outputs)
    fit = estimate(model, measured, exo, (e0, e1), outputs, controls=u,
                   progress=study.scaled(progress, 0.3, 0.9),
                   **scenario.estimation.options)  # fmt: skip
    progress(0.9, "validating on the held-out period")
    x0 = fit.x_end if v0 == e1 else None  # validation right after training: start where it ended
    u_end = u.reindex(u.index.union([v1]), method="ffill")  # controls held to the period's end
    check = validate(fit.model, measured, exo, (v0, v1), outputs, x0=x0, controls=u_end)
    series = {
        "experiment": study.numeric(measured.join(u, how="left", suffixes=("", "_applied"))),
        "validation_measured": study.numeric(check.series["measured"]),
        "validation_predicted": study.numeric(check.series["predicted"]),
        "validation": study.validation_frame(check),
    }
    if getattr(fit, "predicted", None) is not None:
        series["training_predicted"] = study.numeric(fit.predicted)
    progress(0.97, "saving the trained model")
    record = RunRecord(
        name=f"{TRAINING}: {scenario.model.template}",
        scenario_json=scenario.to_json(),
        project=project,
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        solver_stats={
            "estimation": {
                "status": str(fit.status),
                "iterations": int(fit.iterations),
                "objective": float(fit.objective),
                "time_s": float(fit.time_s),
                "warnings": [str(w) for w in fit.warnings],
                "x0": {k: float(v) for k, v in fit.x0.items()},
                "x_end": {k: float(v) for k, v in fit.x_end.items()},
            }
        },
        parameters=fit.parameters,
        metrics=metric_frame(check.metrics),
        timeseries=series,
    )
    return store.save_run(record)


def open_loop(
    scenario: Scenario, store: Store, training_run: int, day_start, project: str, name: str,
    *, progress: Progress,
) -> int:  # fmt: skip
    """Solve the control problem once over one day with the trained model; store a run.

    The initial state is the fitted state at the end of training. Returns the run id.
    """
    from core.optimization import solve

    started = dt.datetime.now(dt.UTC)
    progress(0.05, "preparing the inputs")
    prep = _prepare(scenario, store)
    model = study.build_model(scenario, prep.inputs).with_table(store.parameters(training_run))
    stats = store.run_info(training_run).get("solver_stats") or {}
    x0 = (stats.get("estimation") or {}).get("x_end")
    start = pd.Timestamp(day_start)
    end = start + pd.Timedelta(days=1)
    constraints = study.constraints(scenario, prep.band)
    progress(0.3, "solving the optimal control problem")
    sol = solve(model, start, end, scenario.control.step, prep.exogenous, constraints,
                kind=scenario.control.problem, x0=x0,
                demand_charges=study.demand_charges(scenario, prep.tz),
                on_infeasible="soften")  # fmt: skip
    frame = sol.to_frame().join(prep.exogenous[["price"]], how="left").join(prep.band, how="left")
    progress(0.95, "saving the plan")
    record = RunRecord(
        name=name,
        scenario_json=scenario.to_json(),
        project=project,
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        solver_stats={"open_loop": {k: _plain(v) for k, v in sol.stats.items()},
                      "objective": float(sol.objective), "softened": bool(sol.softened)},
        timeseries={"open_loop": study.numeric(frame)},
    )  # fmt: skip
    return store.save_run(record)


def _plain(value):
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def closed_loop(scenario: Scenario, store: Store, project: str, name: str, *, progress) -> int:
    """The whole study end to end (:func:`core.scenario.run`): MPC and baseline closed loops."""
    return run_scenario(scenario, store, progress, project=project, name=name)
