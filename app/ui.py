"""Small widgets shared by the pages: error guard, job progress, unit pickers, upload notes."""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import streamlit as st

from app import state
from core import jobs
from core.errors import MPCStudioError

log = logging.getLogger(__name__)


@contextmanager
def guard(what: str) -> Iterator[None]:
    """Run a block; show a project error as its sentence and anything else as a plain message.

    A Python traceback never reaches the user: the log gets it. An error that carries
    ``details`` (an FMU's worker traceback, without paths) shows them in a closed box.
    """
    try:
        yield
    except MPCStudioError as err:
        st.error(str(err), icon=":material/error:")
        if details := getattr(err, "details", ""):
            with st.expander("Details"):
                st.code(str(details), language=None)
    except Exception as err:
        log.exception("unexpected error while %s", what)
        st.error(
            f"Something went wrong while {what} ({type(err).__name__}: {err}). "
            "Check the inputs of this step and try again.",
            icon=":material/error:",
        )


def upload_note(kinds: str) -> str:
    """The help line under an uploader: accepted files and the size limit."""
    return f"{kinds}; at most {state.MAX_UPLOAD_MB} MB per file."


def need_study() -> bool:
    """Tell the user to open a study first; ``True`` if one is open."""
    if state.scenario() is not None:
        return True
    st.info(
        "No study is open. Go to **Start** and open the sample study, start a new one, "
        "or reopen a saved one.",
        icon=":material/info:",
    )
    return False


def unit_pickers(page: str) -> tuple[str, str]:
    """Display units for temperature and power (shared by all pages); returns both."""
    c1, c2 = st.columns(2)
    t = c1.segmented_control(
        "Temperature unit",
        state.TEMP_UNITS,
        default=state.temp_unit(),
        key=state.widget_key(page, "temp_unit"),
    )
    p = c2.segmented_control(
        "Power unit",
        state.POWER_UNITS,
        default=state.power_unit(),
        key=state.widget_key(page, "power_unit"),
    )
    st.session_state[state.TEMP_UNIT] = t or state.temp_unit()
    st.session_state[state.POWER_UNIT] = p or state.power_unit()
    return state.temp_unit(), state.power_unit()


def start_job(
    kind: str, label: str, fn: Callable[..., Any], *args: Any, meta: dict | None = None, **kw: Any
) -> str | None:
    """Submit ``fn`` as a background job of ``kind`` for this session; ``None`` on refusal."""
    current = jobs.get(state.job_id(kind))
    if current is not None and current.active:
        st.warning(f"'{current.name}' is still running; wait for it or cancel it first.")
        return None
    meta = {"study": state.study_name(), **(meta or {})}
    job_id = jobs.submit(fn, *args, name=label, kind=kind, meta=meta, **kw)
    state.set_job_id(kind, job_id)
    return job_id


def current_job(kind: str) -> jobs.JobState | None:
    """This session's last job of ``kind``, else the newest one for the open study (a reload)."""
    found = jobs.get(state.job_id(kind))
    if found is not None and found.meta.get("study") == state.study_name():
        return found  # (a job of a study reopened since belongs to that study, not this one)
    for candidate in jobs.jobs(kind):
        if candidate.meta.get("study") == state.study_name():
            state.set_job_id(kind, candidate.id)
            return candidate
    return None


def job_status(kind: str, *, poll_s: float = 1.0) -> jobs.JobState | None:
    """Show the state of this session's job of ``kind`` and refresh while it runs.

    Returns the job snapshot (``None`` if none was started). When a running job finishes, the
    whole page reruns once so it can show the results.
    """
    job = current_job(kind)
    if job is None:
        return None
    if job.active:
        _job_live(kind, poll_s)
        return jobs.get(job.id)
    _job_final(job)
    return job


def _job_final(job: jobs.JobState) -> None:
    if job.status == "done":
        st.success(f"{job.name}: finished in {job.elapsed:.1f} s.", icon=":material/check:")
    elif job.status == "cancelled":
        st.warning(f"{job.name}: cancelled.")
    else:
        st.error(job.error or f"{job.name} failed.", icon=":material/error:")


def _job_live(kind: str, poll_s: float) -> None:
    @st.fragment(run_every=poll_s)
    def live() -> None:
        job = jobs.get(state.job_id(kind))
        if job is None:
            return
        if not job.active:
            st.rerun(scope="app")
        st.progress(job.fraction, text=f"{job.name}: {job.message} ({job.elapsed:.0f} s)")
        if st.button("Cancel", key=f"cancel.{kind}.{job.id}"):
            jobs.cancel(job.id)

    live()


def period_input(label: str, first_day, days: int, key: str) -> tuple:
    """A first local day and a number of days; returns ``(date, days)``."""
    c1, c2 = st.columns(2)
    day = c1.date_input(f"{label}: first day (local)", value=first_day, key=f"{key}.day")
    n = c2.number_input(f"{label}: days", 1, 366, int(days), key=f"{key}.days")
    return day, int(n)
