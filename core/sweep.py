"""Sweeps: many variants of a Scenario run on Dask, their results written by the store's owner.

``run_sweep(scenario, {"control.horizon": ["12h", "24h"], "control.prices.base": [0.1, 0.2]},
store)`` runs the four variants of the grid on a ``dask.distributed.LocalCluster`` (worker
processes, one thread each) or on the cluster at ``scheduler``. Workers only compute: each
returns a :class:`~core.store.RunRecord` and this process, which owns the store, writes it. The
input files are read here once and shipped to the workers (``scatter``), so workers need no
access to the store or to this machine's files. A variant that fails (a bad value, a solver
failure, a crashed worker) is stored as a failed run with its error; the others go on. A field
the Scenario does not have stops the sweep before anything is recorded (:func:`check_fields`).
Local workers fork from a forkserver that has imported the study code once (see
:func:`_warm_workers`), so they start warm.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as dt
import itertools
import json
import logging
import multiprocessing
import os
import sys
import time
import types
import warnings
from collections.abc import Callable
from typing import Any

from core.errors import MPCStudioError, ScenarioError

log = logging.getLogger(__name__)

Progress = Callable[[float, str], None]


def parse_vary(items: list[str]) -> dict[str, list[Any]]:
    """Parse ``["field=v1,v2", ...]`` (the CLI's ``--vary``) into ``{field: [values]}``.

    Each value is read as JSON when it parses (``0.1``, ``true``, ``[21, 24]``) and kept as text
    otherwise (``24h``). ``field=[[21,24],[22,25]]`` (a JSON list) gives the values directly.
    """
    out: dict[str, list[Any]] = {}
    for item in items:
        field, sep, text = item.partition("=")
        field = field.strip()
        if not sep or not field or not text.strip():
            raise ScenarioError(
                f"--vary {item!r}: expected FIELD=V1,V2 (e.g. control.horizon=12h,24h)"
            )
        if field in out:
            raise ScenarioError(f"--vary: field {field!r} given twice")
        values: list[Any] | None = None
        if text.strip().startswith("["):
            try:
                parsed = json.loads(text)
            except json.JSONDecodeError:
                parsed = None
            if isinstance(parsed, list):
                values = parsed
        if values is None:
            values = []
            for part in text.split(","):
                part = part.strip()
                try:
                    values.append(json.loads(part))
                except json.JSONDecodeError:
                    values.append(part)
        if not values:
            raise ScenarioError(f"--vary {item!r}: no values")
        out[field] = values
    return out


def variants(vary: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """The full grid of ``vary`` as a list of ``{field: value}`` (first field varies slowest)."""
    fields = list(vary)
    return [dict(zip(fields, combo, strict=True)) for combo in itertools.product(*vary.values())]


@dataclasses.dataclass
class SweepResult:
    """What a sweep left in the store."""

    sweep_id: int
    run_ids: list[int]
    """Every run of the sweep, in grid order (failed ones included)."""
    failed: list[tuple[dict[str, Any], str]]
    """``(variant, error)`` of the variants that failed."""
    elapsed_s: float
    """[s] wall time of the whole sweep."""


def check_fields(scenario, vary: dict[str, list[Any]]) -> None:
    """Raise :class:`ScenarioError` for a field of ``vary`` that the Scenario does not have.

    A misspelt field would fail every variant alike, so it stops the sweep before it starts; a
    bad value only fails its own variants (they are stored as failed runs).
    """
    for field, values in vary.items():
        try:
            scenario.with_changes({field: values[0]})
        except ScenarioError as err:
            text = str(err)
            if "no such field" in text or f"{field}: unknown field" in text:
                raise ScenarioError(
                    f"cannot vary {field}: the Scenario has no such field (a dotted path as in "
                    "the scenario JSON, e.g. control.horizon or control.prices.base)"
                ) from None


def _label(variant: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in variant.items())


def run_variant(
    scenario_json: str, base_dir: str | None, inputs: dict[str, bytes], variant: dict[str, Any]
):
    """Run one variant (on a worker) and return its RunRecord; never raises for a study error."""
    from core.scenario import Scenario, execute
    from core.scenario.runner import failed_record

    scenario = Scenario.from_json(scenario_json).with_base_dir(base_dir)
    started = dt.datetime.now(dt.UTC)
    try:
        # a worker has no terminal of its own: the study's warnings are kept in its run record
        # (solver_stats "warnings"), not printed on the sweep's stderr
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return execute(scenario, inputs)
    except MPCStudioError as err:
        return failed_record(scenario, str(err), started)
    except Exception as err:  # a bug or a crash in a library: still one failed variant
        log.exception("variant %s failed", _label(variant))
        return failed_record(scenario, f"unexpected {type(err).__name__}: {err}", started)


@contextlib.contextmanager
def _plain_main_module():
    """Hide the caller's ``__main__`` while worker processes are spawned.

    ``multiprocessing``'s spawn start method re-runs the parent's main script in every child.
    Inside Streamlit (and its AppTest) ``__main__`` is the app's page script, which must not run in
    a Dask worker; the workers only need ``core``, which they import by name.
    """
    saved = sys.modules.get("__main__")
    sys.modules["__main__"] = types.ModuleType("__main__")
    try:
        yield
    finally:
        if saved is not None:
            sys.modules["__main__"] = saved


#: What every variant imports: a forkserver imports it once, and local workers fork from it.
STUDY_MODULES = (
    "core.scenario",
    "core.control",
    "core.models",
    "core.optimization",
    "core.systems",
)
_ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
#: How local workers start: ``"forkserver"`` (warm, see :func:`_warm_workers`) or ``"spawn"``
#: (Dask's default; also used where there is no forkserver, e.g. Windows).
START_METHOD = "forkserver"


@contextlib.contextmanager
def _warm_workers():
    """Start local Dask workers from a forkserver that has imported :data:`STUDY_MODULES`.

    With the default ``spawn`` each worker is a fresh interpreter that imports distributed and
    the study code before its first variant (1-2 s each on a quiet machine, 4-6 s on a busy
    one). The forkserver imports them once and each worker is a fork of it; it stays up for the
    life of this process, so the next sweep (e.g. in the app) starts its workers at once. The
    forkserver is started with one BLAS/OpenMP thread, like Dask's spawned workers.
    """
    if START_METHOD != "forkserver" or "forkserver" not in multiprocessing.get_all_start_methods():
        yield
        return
    import dask
    from distributed.utils import get_mp_context

    saved = {key: os.environ.get(key) for key in _ONE_THREAD}
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        get_mp_context().set_forkserver_preload(["distributed", *STUDY_MODULES])
        os.environ.update(dict.fromkeys(_ONE_THREAD, "1"))
        try:
            yield
        finally:
            for key, value in saved.items():
                if value is None:
                    os.environ.pop(key, None)
                else:
                    os.environ[key] = value


def _client(scheduler: str | None, workers: int):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=10), None
        except (OSError, TimeoutError) as err:
            raise ScenarioError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
    try:
        with _plain_main_module(), _warm_workers(), warnings.catch_warnings():
            # the scheduler's health endpoint falls back to a free port when another cluster
            # holds 8787: not news for a user who asked for no dashboard
            warnings.filterwarnings("ignore", message="Port .* is already in use")
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # a worker that outlives the scheduler at shutdown logs a heartbeat traceback;
                # what a variant raises comes back as its failed run, so nothing is lost
                silence_logs=logging.CRITICAL,
            )
    except (OSError, RuntimeError, TimeoutError) as err:
        raise ScenarioError(
            f"could not start a local Dask cluster of {workers} workers: {err}"
        ) from None
    return Client(cluster), cluster


def run_sweep(
    scenario,
    vary: dict[str, list[Any]],
    store,
    *,
    scheduler: str | None = None,
    workers: int = 2,
    project: str | None = None,
    name: str | None = None,
    progress: Progress | None = None,
) -> SweepResult:
    """Run every variant of ``scenario`` over the grid ``vary`` and store each as a run.

    Parameters
    ----------
    scenario : Scenario
        The base study.
    vary : dict
        ``{dotted field path: [values]}``; the grid is their product.
    store : Store
        Where the runs go (written by this process only).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default a LocalCluster.
    workers : int
        Worker processes of the LocalCluster (one thread each).
    """
    from core.scenario import resolve_inputs
    from core.scenario.runner import failed_record

    if not vary:
        raise ScenarioError("a sweep needs at least one field to vary")
    if workers < 1:
        raise ScenarioError(f"a sweep needs at least one worker, found {workers}")
    check_fields(scenario, vary)
    progress = progress or (lambda fraction, message: None)
    project = project or scenario.name
    t0 = time.perf_counter()
    grid = variants(vary)
    run_ids: list[int | None] = [None] * len(grid)
    failed: list[tuple[dict[str, Any], str]] = []
    jobs: dict[int, tuple] = {}
    blobs: dict[str, bytes] = {}
    early: dict[int, str] = {}  # variants that fail before they reach a worker
    for i, change in enumerate(grid):
        try:
            variant = scenario.with_changes(change)
            inputs = resolve_inputs(variant, store)
        except MPCStudioError as err:
            early[i] = str(err)
            continue
        from core.store import sha256_of

        keys = {}
        for source, data in inputs.items():
            key = sha256_of(data)
            blobs.setdefault(key, data)
            keys[source] = key
        base = None if variant._base_dir is None else str(variant._base_dir)
        jobs[i] = (variant.to_json(), base, keys)
    # the cluster first: a sweep whose workers cannot start is not recorded at all
    client, cluster = _client(scheduler, workers) if jobs else (None, None)
    try:
        sweep_id = store.create_sweep(
            name or f"{scenario.name} sweep", scenario.to_json(), vary, project
        )

        def save(i: int, record) -> None:
            record.project, record.sweep_id, record.variant = project, sweep_id, grid[i]
            record.name = f"{scenario.name} [{_label(grid[i])}]"
            run_ids[i] = store.save_run(record)
            if record.status == "failed":
                failed.append((grid[i], record.error or "failed"))
            done = sum(r is not None for r in run_ids)
            progress(done / len(grid), f"variant {_label(grid[i])}: {record.status}")

        for i, error in early.items():
            save(i, failed_record(scenario, error, dt.datetime.now(dt.UTC)))
        if client is not None:
            shared = {key: client.scatter(data, broadcast=True) for key, data in blobs.items()}
            futures = {}
            for i, (text, base, keys) in jobs.items():
                inputs = {source: shared[key] for source, key in keys.items()}
                future = client.submit(
                    run_variant, text, base, inputs, grid[i], pure=False, retries=0
                )
                futures[future] = i
            from dask.distributed import as_completed

            for future in as_completed(futures):
                i = futures[future]
                try:
                    record = future.result()
                except Exception as err:  # the worker died or the task could not run
                    # the variant's own Scenario, so compare shows what this run was
                    record = failed_record(
                        jobs[i][0], f"worker failed: {type(err).__name__}: {err}", None
                    )
                save(i, record)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return SweepResult(
        sweep_id=sweep_id,
        run_ids=[r for r in run_ids if r is not None],
        failed=failed,
        elapsed_s=time.perf_counter() - t0,
    )
