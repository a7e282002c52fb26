"""The long steps of the wizard, run as background jobs (:mod:`core.jobs`). No Streamlit here.

Each function takes the Scenario and the store, runs the study's stages from
:mod:`core.scenario.stages` (the same functions :func:`core.scenario.execute` runs in a row),
reports ``progress(fraction, message)`` and lands its result in the store (a dataset or a run),
returning its id. The closed loop is :func:`core.scenario.run` as is.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable

import pandas as pd

from core.errors import ScenarioError
from core.scenario import Scenario, resolve_inputs, stages
from core.scenario import run as run_scenario
from core.scenario import steps as study
from core.scenario.runner import estimation_stats
from core.store import RunRecord, Store, code_version, metric_frame

Progress = Callable[[float, str], None]

EMULATION = "emulation"
"""Dataset kind of an emulator simulation."""
TRAINING = "training"
"""Run-name prefix of a model training."""


def prepare(scenario: Scenario, store: Store) -> stages.Prepared:
    """The study's inputs on its grid (:func:`core.scenario.stages.prepare`), files from
    ``store``."""
    return stages.prepare(scenario, resolve_inputs(scenario, store))


def emulate(
    scenario: Scenario, store: Store, start, end, signal: str, project: str, *, progress: Progress
) -> int:
    """Simulate the emulator from ``start`` to ``end`` (UTC) under ``signal`` heater controls.

    ``signal``: ``"prbs"``/``"steps"`` (the training excitation) or a constant ``"0.5"`` [1].
    Stores the outputs with the applied controls as a dataset; returns the dataset id.
    """
    from core.systems import excitation

    if scenario.system.kind != "fmu":
        raise ScenarioError(
            "The study's system is measured data: there is no emulator to simulate (pick an "
            "FMU above, or train the model on the measured data on the Model page)."
        )
    progress(0.02, "preparing the weather, loads and tariff")
    prep = prepare(scenario, store)
    grid = prep.grid
    index = grid[(grid >= start) & (grid < end)]
    if len(index) < 2:
        raise ScenarioError(
            f"The period {start} to {end} is outside the study's data "
            f"({grid[0]} to {grid[-1]}): pick dates inside it."
        )
    controls = prep.controls()
    if signal in ("prbs", "steps", "random"):
        x = scenario.estimation.excitation
        u = excitation(index, controls, kind=signal, seed=x.seed, **x.options)
    else:
        u = pd.DataFrame({c: float(signal) for c in controls}, index=index)
    progress(0.2, f"simulating {len(index)} steps")
    stop = min(pd.Timestamp(end), grid[-1])
    out = stages.simulate(scenario, prep, index[0], stop, u)
    frame = out.join(u, how="left", suffixes=("", "_applied"))
    progress(0.95, "saving the simulation")
    meta = {"start": str(index[0]), "end": str(index[-1]), "signal": signal}
    name = f"emulation {index[0].tz_convert(prep.tz):%Y-%m-%d} ({signal})"
    return store.save_dataset(
        name, study.numeric(frame), project=project, kind=EMULATION, metadata=meta
    )


def train(scenario: Scenario, store: Store, project: str, *, progress: Progress) -> int:
    """Run the training and validation experiments (or read the measured data), fit the model,
    validate; store a run.

    The run (named ``training: <template>``) holds the fitted parameters, the validation
    metrics, the series ``experiment`` and ``validation`` and ``solver_stats["system"]`` (the
    notes of a measured study); returns its id.
    """
    started = dt.datetime.now(dt.UTC)
    progress(0.02, "preparing the weather, loads and tariff")
    prep = prepare(scenario, store)
    experiment = stages.emulate(scenario, prep, study.scaled(progress, 0.05, 0.3))
    training = stages.train(scenario, prep, experiment, study.scaled(progress, 0.3, 0.95))
    fit, check = training.fit, training.check
    measured, u = experiment.measured, experiment.controls
    series = {
        "experiment": study.numeric(
            measured
            if experiment.is_measured
            else measured.join(u, how="left", suffixes=("", "_applied"))
        ),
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
            "system": experiment.system,
            "estimation": {
                **estimation_stats(fit),
                "x0": {k: float(v) for k, v in fit.x0.items()},
                "x_end": {k: float(v) for k, v in fit.x_end.items()},
            },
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

    The plan starts where the closed loops start (:func:`core.scenario.stages.model_start`).
    Returns the run id.
    """
    started = dt.datetime.now(dt.UTC)
    progress(0.05, "preparing the inputs")
    prep = prepare(scenario, store)
    model = prep.model.with_table(store.parameters(training_run))
    start = pd.Timestamp(day_start)
    progress(0.3, "solving the optimal control problem")
    sol = stages.open_loop(scenario, prep, model, start, start + pd.Timedelta(days=1))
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
                      "objective": float(sol.objective), "softened": bool(sol.softened),
                      "inputs": {"notes": list(prep.notes)}},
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
