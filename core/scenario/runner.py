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
from pathlib import Path

import numpy as np

from core.datapaths import source_file
from core.errors import MPCStudioError, ScenarioError
from core.scenario import stages, steps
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
            path = source_file(scenario, source.path, f"{where}.path", store)
            out[name] = path.read_bytes()
    return out


# -- the study ----------------------------------------------------------------------------------


def execute(scenario: Scenario, inputs: dict[str, bytes], progress: Progress | None = None):
    """Run the study and return its :class:`~core.store.RunRecord` (nothing is stored).

    ``inputs`` is what :func:`resolve_inputs` returns. The work is the stages of
    :mod:`core.scenario.stages` in a row (the wizard runs the same ones one at a time). Raises an
    :class:`MPCStudioError` subclass when a step fails (bad data, estimation or solver failure,
    emulator crash).
    """
    report = progress or steps.noop
    started = dt.datetime.now(dt.UTC)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}

    def lap(name: str, since: float) -> float:
        now = time.perf_counter()
        timings[name] = now - since
        return now

    report(0.0, "reading the weather")
    prep = stages.prepare(scenario, inputs)
    area = sum(scenario.loads.zone_areas.values())
    if not area > 0:
        raise ScenarioError("loads.zone_areas: the KPIs need the floor area of each zone [m2]")
    t = lap("inputs", t_start)
    c0, c1 = scenario.control.period.bounds(prep.tz)
    with tempfile.TemporaryDirectory(prefix="mpc_studio_run_") as scratch, ExitStack() as stack:
        system = None
        if scenario.system.kind == "fmu":
            system = stack.enter_context(stages.build_system(scenario, prep, Path(scratch)))
        experiment = stages.emulate(scenario, prep, steps.scaled(report, 0.05, 0.25),
                                    system=system)  # fmt: skip
        t = lap("experiment", t)
        training = stages.train(scenario, prep, experiment, steps.scaled(report, 0.25, 0.5))
        fit, check = training.fit, training.check
        t = lap("estimation", t)
        extra = bool(scenario.control.evaluation)
        loops = stages.closed_loop(scenario, prep, training, experiment,
                                   steps.scaled(report, 0.5, 0.8 if extra else 0.97),
                                   system=system)  # fmt: skip
        t = lap("closed_loops", t)
        evaluated = stages.evaluate(scenario, prep, training, experiment,
                                    steps.scaled(report, 0.8, 0.97), system=system)  # fmt: skip
        t = lap("evaluation", t)
    results = loops.results
    system_stats = {**experiment.system, **loops.plant}

    report(0.97, "computing the KPIs")
    band, exo, measured, u_exp = (
        prep.band,
        experiment.exogenous,
        experiment.measured,
        experiment.controls,
    )
    prices = exo[["price"]]
    kpis = {name: r.kpis(band, prices, area) for name, r in results.items()}
    kpis.update(evaluated)  # the trade-off and forecast-uncertainty runs, by controller name
    kpis = {c: {k: v for k, v in values.items() if v is not None} for c, values in kpis.items()}
    timeseries = {
        # measured: the recorded data with the controls derived from them, as they are
        "experiment": steps.numeric(
            measured
            if experiment.is_measured
            else measured.join(u_exp, how="left", suffixes=("", "_applied"))
        ),
        "validation": steps.validation_frame(check),
        "exogenous": steps.numeric(exo.join(band).loc[c0:c1]),
    }
    for name, r in results.items():
        timeseries[name] = steps.numeric(r.to_frame())
    timeseries = {k: v for k, v in timeseries.items() if v.shape[1]}
    stats = {
        "system": system_stats,
        "inputs": {"notes": list(prep.notes)},
        "estimation": estimation_stats(fit),
        "validation": {"notes": [str(n) for n in getattr(check, "notes", [])]},
        "problem_build_s": loops.build_s,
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


def estimation_stats(fit) -> dict:
    """The run record's ``solver_stats["estimation"]`` of an estimation result."""
    return {
        "status": str(fit.status),
        "iterations": int(fit.iterations),
        "objective": float(fit.objective),
        "time_s": float(fit.time_s),
        "warnings": [str(w) for w in fit.warnings],
    }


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
_with_options = stages.with_options
