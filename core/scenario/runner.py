"""Run a Scenario end to end: inputs -> stages -> one run record in the store.

The direction is one way: :mod:`core.scenario.inputs` turns settings and files into frames,
:mod:`core.scenario.stages` runs the experiment, the fit, validation and closed loops on them,
:mod:`core.scenario.records` turns what the stages return into a run record, and this module
ties them together: :func:`execute` (no store), :func:`train` (training and validation only),
:func:`run` and :func:`run_training` (into the store).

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
from contextlib import ExitStack, suppress
from pathlib import Path

from core.datapaths import source_file
from core.errors import MPCStudioError, ScenarioError
from core.scenario import records, stages
from core.scenario.progress import Progress, noop, scaled
from core.scenario.schema import BUILTIN_COOLING_FMU, BUILTIN_FMUS, Scenario
from core.store.records import CLOSED_LOOP, TRAINING, RunRecord

log = logging.getLogger(__name__)

# re-exported for callers written against the runner
failed_record = records.failed_record
estimation_stats = records.estimation_stats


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
        elif source.path in BUILTIN_FMUS:
            from core.systems import sample_fmu_path

            fmu = sample_fmu_path(cooling=source.path == BUILTIN_COOLING_FMU)
            out[name] = Path(fmu).read_bytes()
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
    report = progress or noop
    started = dt.datetime.now(dt.UTC)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}

    def lap(name: str, since: float) -> float:
        now = time.perf_counter()
        timings[name] = now - since
        return now

    stages.check_runnable(scenario, closed_loop=True)
    report(0.0, "reading the weather")
    prep = stages.prepare(scenario, inputs)
    area = stages.floor_area(scenario)
    t = lap("inputs", t_start)
    with tempfile.TemporaryDirectory(prefix="mpc_studio_run_") as scratch, ExitStack() as stack:
        system = None
        if scenario.system.kind == "fmu":
            system = stack.enter_context(stages.build_system(scenario, prep, Path(scratch)))
        experiment = stages.emulate(scenario, prep, scaled(report, 0.05, 0.25), system=system)
        t = lap("experiment", t)
        training = stages.train(scenario, prep, experiment, scaled(report, 0.25, 0.5))
        t = lap("estimation", t)
        extra = bool(scenario.control.evaluation)
        loops = stages.closed_loop(scenario, prep, training, experiment,
                                   scaled(report, 0.5, 0.8 if extra else 0.97),
                                   system=system)  # fmt: skip
        t = lap("closed_loops", t)
        evaluated = stages.evaluate(scenario, prep, training, experiment,
                                    scaled(report, 0.8, 0.97), system=system)  # fmt: skip
        t = lap("evaluation", t)

    report(0.97, "computing the KPIs")
    prices = experiment.exogenous[["price"]] if "price" in experiment.exogenous else None
    # every controller is billed the tariff's demand charges (the baseline has no problem)
    charges = stages.tariff_demand_charges(scenario, prep.tz)
    kpis = {name: r.kpis(prep.band, prices, area, demand_charges=charges)
            for name, r in loops.results.items()}  # fmt: skip
    kpis.update(evaluated)  # the trade-off and forecast-uncertainty runs, by controller name
    kpis = {c: {k: v for k, v in values.items() if v is not None} for c, values in kpis.items()}
    record = records.study_record(scenario, prep, experiment, training, loops, kpis,
                                  started=started, timings=timings,
                                  total_s=time.perf_counter() - t_start)  # fmt: skip
    report(1.0, "done")
    return record


def train(scenario: Scenario, inputs: dict[str, bytes], progress: Progress | None = None):
    """Train and validate only (the emulator experiment or the measured data, the fit, the
    validation): a :class:`~core.store.RunRecord` of kind ``training`` (nothing is stored)."""
    report = progress or noop
    started = dt.datetime.now(dt.UTC)
    stages.check_runnable(scenario, closed_loop=False)
    report(0.0, "preparing the weather, loads and tariff")
    prep = stages.prepare(scenario, inputs)
    experiment = stages.emulate(scenario, prep, scaled(report, 0.05, 0.3))
    training = stages.train(scenario, prep, experiment, scaled(report, 0.3, 0.95))
    report(0.97, "saving the trained model")
    return records.training_record(scenario, prep, experiment, training, started=started)


def unexpected_sentence(err: Exception) -> str:
    """``unexpected <Type>: <first line, at most 200 characters>`` (no file contents dumps)."""
    text = str(err).strip().splitlines()[0] if str(err).strip() else ""
    text = text if len(text) <= 200 else text[:197] + "..."
    return f"unexpected {type(err).__name__}: {text} (a bug; run with --debug for the traceback)"


RECORDED_RUN = "mpc_studio_run_id"
"""Attribute an untyped error carries once :func:`run` stored it as a failed run (its id)."""


def _stored(scenario, store, work, kind, progress, project, name, raise_on_failure) -> int:
    report = progress or noop
    started = dt.datetime.now(dt.UTC)
    project = project or scenario.name
    scenario_id = store.save_scenario(scenario, project=project)

    def failed(sentence: str) -> int:
        record = failed_record(scenario, sentence, started, kind=kind)
        record.project, record.scenario_id = project, scenario_id
        record.name = name or scenario.name
        return store.save_run(record)

    try:
        inputs = resolve_inputs(scenario, store)
        record = work(scenario, inputs, progress=report)
    except MPCStudioError as err:
        run_id = failed(str(err))
        log.warning("run %d failed: %s", run_id, err)
        if raise_on_failure:
            raise
        return run_id
    except Exception as err:  # a bug: stored as a failed run all the same, then raised again
        run_id = failed(unexpected_sentence(err))
        log.error("run %d failed with an unexpected %s", run_id, type(err).__name__)
        with suppress(AttributeError):  # an exception type without a __dict__ stays unmarked
            setattr(err, RECORDED_RUN, run_id)
        raise
    record.project, record.scenario_id = project, scenario_id
    record.name = name or record.name
    return store.save_run(record)


def run(
    scenario: Scenario,
    store,
    progress: Progress | None = None,
    *,
    project: str | None = None,
    name: str | None = None,
    raise_on_failure: bool = True,
) -> int:
    """Run ``scenario`` end to end and store one run record (kind ``closed loop``); return its
    run id.

    The run is filed under ``project`` (default: the scenario's name). A failing study is stored
    as a failed run with its error sentence, then the error is raised again (unless
    ``raise_on_failure`` is False: then the failed run's id is returned).
    """
    return _stored(scenario, store, execute, CLOSED_LOOP, progress, project, name,
                   raise_on_failure)  # fmt: skip


def run_training(
    scenario: Scenario,
    store,
    progress: Progress | None = None,
    *,
    project: str | None = None,
    name: str | None = None,
    raise_on_failure: bool = True,
) -> int:
    """Train and validate ``scenario`` (:func:`train`) and store the training run; return its
    id. Failures are stored and raised as in :func:`run`."""
    return _stored(scenario, store, train, TRAINING, progress, project, name, raise_on_failure)


__all__ = ["RunRecord", "execute", "resolve_inputs", "run", "run_training", "train"]
