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
from core.scenario import Scenario, records, resolve_inputs, run_training, stages
from core.scenario import run as run_scenario
from core.store import TRAINING, Store

Progress = Callable[[float, str], None]

EMULATION = "emulation"
"""Dataset kind of an emulator simulation."""
__all__ = ["EMULATION", "TRAINING", "closed_loop", "emulate", "open_loop", "prepare", "train"]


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
        name, records.numeric(frame), project=project, kind=EMULATION, metadata=meta
    )


def train(scenario: Scenario, store: Store, project: str, *, progress: Progress) -> int:
    """Run the training and validation experiments (or read the measured data), fit the model,
    validate; store a run of kind ``training`` (:func:`core.scenario.run_training`).

    The run holds the fitted parameters, the validation metrics, the series ``experiment`` and
    ``validation`` and ``solver_stats["system"]`` (the notes of a measured study); returns its id.
    """
    return run_training(scenario, store, progress, project=project,
                        name=f"{scenario.model.template} model")  # fmt: skip


def open_loop(
    scenario: Scenario, store: Store, training_run: int, day_start, project: str, name: str,
    *, progress: Progress,
) -> int:  # fmt: skip
    """Solve the control problem once over one day with the trained model; store a run of
    kind ``open loop``.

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
    progress(0.95, "saving the plan")
    record = records.open_loop_record(scenario, prep, sol, started=started, project=project,
                                      name=name)  # fmt: skip
    return store.save_run(record)


def closed_loop(scenario: Scenario, store: Store, project: str, name: str, *, progress) -> int:
    """The whole study end to end (:func:`core.scenario.run`): MPC and baseline closed loops."""
    return run_scenario(scenario, store, progress, project=project, name=name)
