"""Background jobs for long work (emulation, estimation, closed loop) outside the UI thread.

A job is a plain function run in a daemon thread. It receives a ``progress(fraction, message)``
callback (the project-wide convention) and its return value or its error is captured. Jobs live
in one process-wide registry keyed by id, so a job keeps running and stays visible when the
Streamlit script that started it reruns, changes page or a browser session reconnects. Nothing
here imports Streamlit.

At most :data:`MAX_RUNNING` jobs run at once (the others wait as ``queued``); cancellation is
cooperative: the next ``progress`` call in a cancelled job raises :class:`JobCancelledError`.

Example::

    job_id = submit(core.scenario.run, scenario, store, name="closed loop", kind="control")
    ...
    job = get(job_id)
    job.status, job.fraction, job.message, job.result, job.error
"""

from __future__ import annotations

import logging
import math
import threading
import time
import traceback
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from core.errors import MPCStudioError

__all__ = [
    "MAX_RUNNING",
    "Job",
    "JobCancelledError",
    "JobState",
    "cancel",
    "clear",
    "forget",
    "get",
    "jobs",
    "latest",
    "submit",
    "wait",
]

log = logging.getLogger(__name__)

MAX_RUNNING = 2
"""Jobs allowed to run at the same time; the machine this targets has few cores."""

QUEUED, RUNNING, DONE, FAILED, CANCELLED = "queued", "running", "done", "failed", "cancelled"
FINISHED = frozenset({DONE, FAILED, CANCELLED})


class JobCancelledError(MPCStudioError):
    """Raised inside a job's ``progress`` callback once the job has been cancelled."""


@dataclass(frozen=True)
class JobState:
    """A consistent snapshot of a job, safe to read from any thread.

    Attributes
    ----------
    id, name, kind : str
        Registry key, label shown to the user, and a free category (e.g. ``"emulate"``).
    status : str
        ``queued``, ``running``, ``done``, ``failed`` or ``cancelled``.
    fraction : float
        Progress [1], 0..1.
    message : str
        Last progress message, or the error sentence when failed.
    result : Any
        Return value of the job function (``None`` until done).
    error : str or None
        A sentence for the user: ``str(err)`` of an :class:`MPCStudioError`, or a plain message
        for an unexpected error (the traceback goes to the log and to ``detail``).
    detail : str or None
        Traceback of an unexpected error, for logs only; never shown to a user.
    created, started, finished : float or None
        Wall-clock times [s since the epoch].
    meta : dict
        Free data given at submission (e.g. the run name), returned as is.
    """

    id: str
    name: str
    kind: str
    status: str
    fraction: float
    message: str
    result: Any
    error: str | None
    detail: str | None
    created: float
    started: float | None
    finished: float | None
    meta: dict

    @property
    def finished_ok(self) -> bool:
        return self.status == DONE

    @property
    def active(self) -> bool:
        """Queued or running."""
        return self.status not in FINISHED

    @property
    def elapsed(self) -> float:
        """Run time so far or in total [s]."""
        if self.started is None:
            return 0.0
        return (self.finished or time.time()) - self.started


@dataclass
class Job:
    """The mutable record behind a :class:`JobState`; only this module writes it."""

    id: str
    name: str
    kind: str
    meta: dict = field(default_factory=dict)
    status: str = QUEUED
    fraction: float = 0.0
    message: str = "waiting to start"
    result: Any = None
    error: str | None = None
    detail: str | None = None
    created: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    cancel_event: threading.Event = field(default_factory=threading.Event)
    done_event: threading.Event = field(default_factory=threading.Event)
    thread: threading.Thread | None = None

    def snapshot(self) -> JobState:
        with _LOCK:
            return JobState(
                id=self.id,
                name=self.name,
                kind=self.kind,
                status=self.status,
                fraction=self.fraction,
                message=self.message,
                result=self.result,
                error=self.error,
                detail=self.detail,
                created=self.created,
                started=self.started,
                finished=self.finished,
                meta=dict(self.meta),
            )


_LOCK = threading.RLock()
_REGISTRY: dict[str, Job] = {}
_SLOTS = threading.BoundedSemaphore(MAX_RUNNING)


def submit(
    fn: Callable[..., Any],
    /,
    *args: Any,
    name: str = "",
    kind: str = "job",
    meta: dict | None = None,
    job_id: str | None = None,
    **kwargs: Any,
) -> str:
    """Start ``fn(*args, progress=callback, **kwargs)`` in a background thread.

    Parameters
    ----------
    fn
        The work. It must accept a keyword ``progress`` (``progress(fraction [1], message)``).
    name
        Label shown to the user (defaults to the function name).
    kind
        Category used by :func:`latest` (e.g. ``"emulate"``, ``"estimate"``, ``"control"``).
    meta
        Free data kept with the job.
    job_id
        Id to use; a fresh one by default. An id still active raises :class:`MPCStudioError`.

    Returns
    -------
    str
        The job id.
    """
    job_id = job_id or uuid.uuid4().hex[:12]
    with _LOCK:
        old = _REGISTRY.get(job_id)
        if old is not None and old.status not in FINISHED:
            raise MPCStudioError(f"Job '{job_id}' is still {old.status}; wait or cancel it first.")
        job = Job(id=job_id, name=name or getattr(fn, "__name__", "job"), kind=kind)
        job.meta = dict(meta or {})
        _REGISTRY[job_id] = job
    thread = threading.Thread(
        target=_run, args=(job, fn, args, kwargs), name=f"mpc-job-{job_id}", daemon=True
    )
    job.thread = thread
    thread.start()
    return job_id


def _progress_for(job: Job) -> Callable[[float, str], None]:
    def progress(fraction: float, message: str = "") -> None:
        if job.cancel_event.is_set():
            raise JobCancelledError(f"'{job.name}' was cancelled.")
        try:
            value = float(fraction)
        except (TypeError, ValueError):
            value = job.fraction
        value = job.fraction if math.isnan(value) else min(max(value, 0.0), 1.0)
        with _LOCK:
            job.fraction = max(job.fraction, value)
            if message:
                job.message = str(message)

    return progress


def _run(job: Job, fn: Callable[..., Any], args: tuple, kwargs: dict) -> None:
    acquired = False
    try:
        while not (acquired := _SLOTS.acquire(timeout=0.2)):
            if job.cancel_event.is_set():
                raise JobCancelledError(f"'{job.name}' was cancelled before it started.")
        with _LOCK:
            job.status, job.started, job.message = RUNNING, time.time(), "started"
        result = fn(*args, progress=_progress_for(job), **kwargs)
    except JobCancelledError as err:
        _finish(job, CANCELLED, error=str(err))
    except MPCStudioError as err:
        _finish(job, FAILED, error=str(err))
    except Exception as err:
        log.exception("job %s (%s) failed unexpectedly", job.id, job.name)
        sentence = (
            f"'{job.name}' stopped on an unexpected problem ({type(err).__name__}: {err}). "
            "Check the inputs of this step and try again; if it persists, report it."
        )
        _finish(job, FAILED, error=sentence, detail=traceback.format_exc())
    else:
        _finish(job, DONE, result=result)
    finally:
        if acquired:
            _SLOTS.release()


def _finish(job: Job, status: str, *, result: Any = None, error=None, detail=None) -> None:
    with _LOCK:
        job.status = status
        job.result = result
        job.error = error
        job.detail = detail
        job.finished = time.time()
        if status == DONE:
            job.fraction, job.message = 1.0, "finished"
        else:
            job.message = error or status
    job.done_event.set()


def get(job_id: str | None) -> JobState | None:
    """Snapshot of job ``job_id``, or ``None`` if there is no such job."""
    if job_id is None:
        return None
    with _LOCK:
        job = _REGISTRY.get(job_id)
    return job.snapshot() if job is not None else None


def jobs(kind: str | None = None) -> list[JobState]:
    """Snapshots of all jobs (of one ``kind`` if given), newest first."""
    with _LOCK:
        found = [j for j in _REGISTRY.values() if kind is None or j.kind == kind]
    return sorted((j.snapshot() for j in found), key=lambda s: s.created, reverse=True)


def latest(kind: str) -> JobState | None:
    """The newest job of ``kind``, or ``None``."""
    found = jobs(kind)
    return found[0] if found else None


def cancel(job_id: str) -> bool:
    """Ask job ``job_id`` to stop at its next progress report; ``False`` if not active."""
    with _LOCK:
        job = _REGISTRY.get(job_id)
        if job is None or job.status in FINISHED:
            return False
        job.cancel_event.set()
        job.message = "cancelling..."
    return True


def wait(job_id: str, timeout: float | None = None) -> JobState:
    """Block until job ``job_id`` finishes (or ``timeout`` [s] passes) and return its snapshot.

    Raises :class:`MPCStudioError` if there is no such job or it is still active at the timeout.
    """
    with _LOCK:
        job = _REGISTRY.get(job_id)
    if job is None:
        raise MPCStudioError(f"There is no job '{job_id}'.")
    if not job.done_event.wait(timeout):
        raise MPCStudioError(f"Job '{job.name}' still {job.status} after {timeout} s.")
    return job.snapshot()


def forget(job_id: str) -> None:
    """Drop a finished job from the registry (an active job is cancelled first)."""
    cancel(job_id)
    with _LOCK:
        _REGISTRY.pop(job_id, None)


def clear(timeout: float = 5.0) -> None:
    """Cancel every job, wait up to ``timeout`` [s] for each, and empty the registry (tests)."""
    with _LOCK:
        all_jobs = list(_REGISTRY.values())
    for job in all_jobs:
        job.cancel_event.set()
    for job in all_jobs:
        job.done_event.wait(timeout)
    with _LOCK:
        _REGISTRY.clear()
