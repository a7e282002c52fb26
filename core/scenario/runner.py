"""Run a Scenario end to end: data -> emulator experiment -> estimation -> validation -> MPC and
baseline closed loops -> KPIs -> one run record in the store.

A study on measured data (``system.kind = "measured"``) takes the same path with two
differences (:mod:`core.scenario.measured`): the recorded CSV, replayed by
:class:`core.systems.MeasuredSystem`, replaces the emulator experiment, and the closed loops run
on the fitted model as the plant; ``solver_stats["system"]`` says so in its ``notes``.

:func:`execute` does the work and returns a :class:`~core.store.RunRecord` without touching the
store (so a Dask worker can run it); :func:`resolve_inputs` reads the scenario's input files
(from the store or from disk) into bytes; :func:`run` ties the three together.
"""

from __future__ import annotations

import datetime as dt
import logging
import tempfile
import time
from collections.abc import Callable
from contextlib import ExitStack
from math import gcd
from pathlib import Path

import numpy as np
import pandas as pd

from core.errors import MPCStudioError, ScenarioError
from core.scenario import steps
from core.scenario.schema import BUILTIN_SAMPLE_FMU, Scenario
from core.store.records import RunRecord, code_version, kpi_frame, metric_frame

log = logging.getLogger(__name__)

Progress = Callable[[float, str], None]


# -- inputs -------------------------------------------------------------------------------------


def resolve_inputs(scenario: Scenario, store=None) -> dict[str, bytes]:
    """The bytes of every source of ``scenario``: ``{source name: bytes}``.

    A ``sha256`` source is read from ``store``; a ``path`` source from disk, relative to the
    scenario's folder (``scenario.base_dir``); ``builtin:sample_fmu`` is the sample emulator.
    Raises :class:`ScenarioError` naming the source when a file cannot be found.
    """
    out: dict[str, bytes] = {}
    for name, source in scenario.sources.items():
        where = f"sources.{name}"
        if source.sha256 is not None:
            if store is None:
                raise ScenarioError(f"{where}.sha256: a stored file needs a store to read it from")
            if not store.has_file(source.sha256):
                raise ScenarioError(
                    f"{where}.sha256: no file {source.sha256[:12]}... in store {store.path}"
                )
            out[name] = store.get_file(source.sha256)
        elif source.path == BUILTIN_SAMPLE_FMU:
            from core.systems import sample_fmu_path

            out[name] = Path(sample_fmu_path()).read_bytes()
        else:
            path = Path(source.path)
            path = path if path.is_absolute() else scenario.base_dir / path
            if not path.is_file():
                raise ScenarioError(f"{where}.path: file not found: {path}")
            out[name] = path.read_bytes()
    return out


# -- the study ----------------------------------------------------------------------------------


def _with_options(fn, where: str):
    """``fn`` whose unknown keyword arguments (a Scenario's ``options``) raise ScenarioError."""

    def call(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except TypeError as err:
            if "keyword argument" not in str(err):
                raise
            raise ScenarioError(f"{where}: {err}") from None

    return call


def _emulate(scenario: Scenario, system, exo, grid, controls, tz):
    """Run the training and validation experiments on the emulator: ``(measured, controls)``."""
    from core.systems import excitation

    e0, e1 = scenario.estimation.period.bounds(tz)
    v0, v1 = scenario.validation.period.bounds(tz)
    x = scenario.estimation.excitation
    # controls must cover each period's end too (zero-order hold onto the end sample)
    train_index = grid[(grid >= e0) & (grid <= e1)]
    val_index = grid[(grid >= v0) & (grid <= v1)]
    excite = _with_options(excitation, "estimation.excitation.options")
    u_train = excite(train_index, controls, kind=x.kind, seed=x.seed, **x.options)
    u_val = excite(val_index, controls, kind=x.kind, seed=scenario.validation.seed, **x.options)
    u_exp = pd.concat([u_train, u_val]).sort_index()
    u_exp = u_exp[~u_exp.index.duplicated(keep="last")]
    measured = system.simulate(min(e0, v0), max(e1, v1), exo, u_exp, step=scenario.system.step)
    return measured, u_exp


def execute(scenario: Scenario, inputs: dict[str, bytes], progress: Progress | None = None):
    """Run the study and return its :class:`~core.store.RunRecord` (nothing is stored).

    ``inputs`` is what :func:`resolve_inputs` returns. Raises an :class:`MPCStudioError` subclass
    when a step fails (bad data, estimation or solver failure, emulator crash).
    """
    from core.control import Thermostat, run_baseline, run_closed_loop
    from core.models import estimate, validate
    from core.optimization import Problem
    from core.systems import MeasuredSystem

    report = progress or steps.noop
    started = dt.datetime.now(dt.UTC)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}

    def lap(name: str, since: float) -> float:
        now = time.perf_counter()
        timings[name] = now - since
        return now

    report(0.0, "reading the weather")
    weather, meta = steps.read_weather(scenario, inputs)
    site = steps.site_of(scenario, meta)
    tz = site["tz"]
    grid = steps.study_grid(scenario, tz)
    exo = steps.exogenous(scenario, weather, site, grid, inputs)
    band = steps.comfort(scenario, grid, tz)
    area = sum(scenario.loads.zone_areas.values())
    if not area > 0:
        raise ScenarioError("loads.zone_areas: the KPIs need the floor area of each zone [m2]")
    t = lap("inputs", t_start)
    controls = [f"conHea_{z}" for z in scenario.zones()]
    e0, e1 = scenario.estimation.period.bounds(tz)
    v0, v1 = scenario.validation.period.bounds(tz)
    c0, c1 = scenario.control.period.bounds(tz)
    sys_step = scenario.system.step
    ctl_step = scenario.control.step

    model = steps.build_model(scenario, inputs)  # a bad template fails before the emulator runs
    outputs = list(scenario.estimation.outputs)
    e_start, e_end = min(e0, v0), max(e1, v1)
    is_measured = scenario.system.kind == "measured"
    system_stats: dict = {"kind": scenario.system.kind}
    with tempfile.TemporaryDirectory(prefix="mpc_studio_run_") as scratch, ExitStack() as stack:
        if is_measured:
            from core.scenario import measured as recorded

            report(0.05, "reading the measured data")
            data = recorded.read_measured(scenario, inputs, model, tz)
            exo, exo_notes = recorded.with_measured_exogenous(exo, data, tz)
            with MeasuredSystem(data.frame) as replay:
                measured = replay.simulate(e_start, e_end)
            u_exp = data.controls
            system_stats.update(
                file=data.meta.get("file"), rows=int(data.meta.get("rows") or len(data.frame)),
                issues=[str(i) for i in data.meta.get("issues", [])],
                notes=[recorded.PLANT_NOTE, *data.notes, *exo_notes],
            )  # fmt: skip
        else:
            system = stack.enter_context(steps.build_system(scenario, inputs, Path(scratch), site))
            report(0.05, "emulating the training and validation experiments")
            measured, u_exp = _emulate(scenario, system, exo, grid, controls, tz)
        t = lap("experiment", t)

        report(0.25, "estimating the model parameters")
        fit = _with_options(estimate, "estimation.options")(
            model, measured, exo, (e0, e1), outputs, controls=u_exp,
            progress=steps.scaled(report, 0.25, 0.45), **scenario.estimation.options,
        )  # fmt: skip
        t = lap("estimation", t)
        report(0.45, "validating on the held-out period")
        # the validation day follows the training days: start it from the fitted end state
        x_end = getattr(fit, "x_end", None) if v0 == e1 else None
        check = validate(fit.model, measured, exo, (v0, v1), outputs, x0=x_end,
                         controls=u_exp)  # fmt: skip
        t = lap("validation", t)

        report(0.5, "building the MPC problem")
        n_horizon = round(scenario.control.horizon / ctl_step)
        constraints = steps.constraints(scenario, band)
        problem = _with_options(Problem, "control.options")(
            fit.model, scenario.control.problem, n_horizon, ctl_step, constraints,
            steps.demand_charges(scenario, tz), **scenario.control.options,
        )  # fmt: skip
        estimator = None
        if scenario.control.estimator == "kalman":
            from core.models import KalmanFilter

            estimator = KalmanFilter(fit.model, ctl_step)
        if is_measured:
            # the fitted model is the plant (a recorded building cannot be driven)
            plant_step = gcd(round(sys_step), round(ctl_step))
            plant, x_init = recorded.model_plant(fit.model, scenario, exo, c0, plant_step)
            system_stats["plant"] = "fitted RC model (core.control.ModelSystem)"
            system_stats["plant_x_init"] = x_init
        else:
            plant, x_init = system, steps.initial_state(scenario)
        report(0.52, "running the MPC closed loop")
        mpc = run_closed_loop(plant, fit.model, problem, exo, c0, c1, ctl_step, estimator,
                              forecast_noise=scenario.control.forecast_noise,
                              progress=steps.scaled(report, 0.52, 0.85),
                              x_init=x_init)  # fmt: skip
        t = lap("mpc", t)
        results = {"mpc": mpc}
        if scenario.control.baseline.kind == "thermostat":
            report(0.85, "running the thermostat baseline")
            make = _with_options(Thermostat, "control.baseline.options")
            thermostat = make(band, **scenario.control.baseline.options)
            results["baseline"] = run_baseline(plant, thermostat, exo, c0, c1, ctl_step,
                                               progress=steps.scaled(report, 0.85, 0.97),
                                               x_init=x_init)  # fmt: skip
            t = lap("baseline", t)

    report(0.97, "computing the KPIs")
    prices = exo[["price"]]
    kpis = {name: r.kpis(band, prices, area) for name, r in results.items()}
    kpis = {c: {k: v for k, v in values.items() if v is not None} for c, values in kpis.items()}
    timeseries = {
        # measured: the recorded data with the controls derived from them, as they are
        "experiment": steps.numeric(
            measured if is_measured else measured.join(u_exp, how="left", suffixes=("", "_applied"))
        ),
        "validation": steps.validation_frame(check),
        "exogenous": steps.numeric(exo.join(band).loc[c0:c1]),
    }
    for name, r in results.items():
        timeseries[name] = steps.numeric(r.to_frame())
    timeseries = {k: v for k, v in timeseries.items() if v.shape[1]}
    stats = {
        "system": system_stats,
        "estimation": {
            "status": str(fit.status),
            "iterations": int(fit.iterations),
            "objective": float(fit.objective),
            "time_s": float(fit.time_s),
            "warnings": [str(w) for w in fit.warnings],
        },
        "validation": {"notes": [str(n) for n in getattr(check, "notes", [])]},
        "problem_build_s": float(getattr(problem, "build_time", float("nan"))),
        "timings_s": timings,
        "total_s": time.perf_counter() - t_start,
    }
    for name, r in results.items():
        table = r.steps
        stats[name] = {
            "steps": len(table),
            "statuses": {str(k): int(v) for k, v in table["status"].value_counts().items()}
            if "status" in table
            else {},
            "iterations": int(np.nansum(table["iterations"])) if "iterations" in table else 0,
            "t_solver_s": float(np.nansum(table["t_solver"])) if "t_solver" in table else 0.0,
            "warnings": [str(w) for w in r.warnings],
        }
    report(1.0, "done")
    return RunRecord(
        name=scenario.name,
        scenario_json=scenario.to_json(),
        status="succeeded",
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        solver_stats=stats,
        parameters=fit.parameters,
        metrics=metric_frame(check.metrics),
        kpis=kpi_frame(kpis),
        timeseries=timeseries,
    )


def failed_record(scenario, error: str, started: dt.datetime | None) -> RunRecord:
    """The record of a study that failed with ``error`` (``scenario``: a Scenario or its JSON)."""
    text = scenario if isinstance(scenario, str) else scenario.to_json()
    name = scenario.name if isinstance(scenario, Scenario) else "scenario"
    return RunRecord(
        name=name,
        scenario_json=text,
        status="failed",
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        error=error,
    )


def run(
    scenario: Scenario,
    store,
    progress: Progress | None = None,
    *,
    project: str | None = None,
    name: str | None = None,
    raise_on_failure: bool = True,
) -> int:
    """Run ``scenario`` end to end and store one run record; return its run id.

    The run is filed under ``project`` (default: the scenario's name). A failing study is stored
    as a failed run with its error sentence, then the error is raised again (unless
    ``raise_on_failure`` is False: then the failed run's id is returned).
    """
    report = progress or steps.noop
    started = dt.datetime.now(dt.UTC)
    project = project or scenario.name
    scenario_id = store.save_scenario(scenario, project=project)
    try:
        inputs = resolve_inputs(scenario, store)
        record = execute(scenario, inputs, progress=report)
    except MPCStudioError as err:
        record = failed_record(scenario, str(err), started)
        record.project, record.scenario_id = project, scenario_id
        record.name = name or scenario.name
        run_id = store.save_run(record)
        log.warning("run %d failed: %s", run_id, err)
        if raise_on_failure:
            raise
        return run_id
    record.project, record.scenario_id = project, scenario_id
    record.name = name or scenario.name
    return store.save_run(record)


# Early names of the step functions (app code was written against them); use core.scenario.steps.
_weather, _site, _grid = steps.read_weather, steps.site_of, steps.study_grid
_exogenous, _comfort, _constraints = steps.exogenous, steps.comfort, steps.constraints
_demand_charges, _model, _system = steps.demand_charges, steps.build_model, steps.build_system
_numeric, _scaled = steps.numeric, steps.scaled
