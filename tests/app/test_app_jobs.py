"""core.jobs: background threads with progress, result and error capture, cancel, queueing."""

from __future__ import annotations

import threading
import time

import pytest

from core import jobs
from core.errors import DataError, MPCStudioError


@pytest.fixture(autouse=True)
def _empty_registry():
    jobs.clear()
    yield
    jobs.clear()


def _count(n, step_s=0.0, *, progress):
    total = 0
    for i in range(n):
        total += i
        progress((i + 1) / n, f"step {i + 1} of {n}")
        time.sleep(step_s)
    return total


def test_result_and_progress_are_captured():
    job_id = jobs.submit(_count, 10, name="sum", kind="demo", meta={"run": "a"})
    state = jobs.wait(job_id, timeout=5)
    assert state.status == "done" and state.finished_ok and not state.active
    assert state.result == sum(range(10))  # independent: Gauss' 45
    assert state.fraction == 1.0
    assert state.meta == {"run": "a"}
    assert state.elapsed >= 0
    assert jobs.latest("demo").id == job_id


def test_progress_is_visible_while_running_from_another_thread():
    gate = threading.Event()

    def work(*, progress):
        progress(0.25, "a quarter")
        gate.wait(5)
        return "ok"

    job_id = jobs.submit(work, name="gated")
    deadline = time.time() + 5
    while jobs.get(job_id).fraction < 0.25 and time.time() < deadline:
        time.sleep(0.01)
    mid = jobs.get(job_id)
    assert mid.status == "running" and mid.fraction == 0.25 and mid.message == "a quarter"
    gate.set()
    assert jobs.wait(job_id, 5).result == "ok"


def test_project_error_keeps_its_sentence():
    def bad(*, progress):
        raise DataError("not a number", file="w.csv", line=3, column="T", expected="a float")

    state = jobs.wait(jobs.submit(bad, name="read"), 5)
    assert state.status == "failed"
    assert state.error == "w.csv, line 3, column 'T': not a number (expected a float)"
    assert state.detail is None


def test_unexpected_error_gets_a_plain_sentence_and_no_traceback_in_it():
    def boom(*, progress):
        return 1 / 0

    state = jobs.wait(jobs.submit(boom, name="divide"), 5)
    assert state.status == "failed"
    assert "'divide' stopped on an unexpected problem (ZeroDivisionError" in state.error
    assert "Traceback" not in state.error
    assert "Traceback" in state.detail


def test_cancel_stops_at_next_progress_report():
    job_id = jobs.submit(_count, 1000, 0.01, name="long")
    time.sleep(0.05)
    assert jobs.cancel(job_id)
    state = jobs.wait(job_id, 5)
    assert state.status == "cancelled"
    assert state.fraction < 1.0
    assert not jobs.cancel(job_id)  # already finished


def test_at_most_max_running_jobs_run_and_the_rest_queue():
    gate = threading.Event()
    running = []

    def hold(*, progress):
        running.append(1)
        gate.wait(5)
        return len(running)

    ids = [jobs.submit(hold, name=f"h{i}") for i in range(jobs.MAX_RUNNING + 1)]
    deadline = time.time() + 5
    while len(running) < jobs.MAX_RUNNING and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(0.3)  # longer than the 0.2 s slot poll: the extra job would have started by now
    statuses = sorted(jobs.get(i).status for i in ids)
    assert statuses == ["queued"] + ["running"] * jobs.MAX_RUNNING
    gate.set()
    assert all(jobs.wait(i, 5).status == "done" for i in ids)


def test_progress_is_clamped_and_monotone_and_nan_is_ignored():
    seen = []

    def odd(*, progress):
        for value in (0.5, -1, float("nan"), 2.0):
            progress(value, "")
            seen.append(jobs.get("odd1").fraction)

    jobs.submit(odd, name="odd", job_id="odd1")
    assert jobs.wait("odd1", 5).status == "done"
    assert seen == [0.5, 0.5, 0.5, 1.0]


def test_active_id_cannot_be_reused_and_unknown_id_is_a_sentence():
    gate = threading.Event()
    jobs.submit(lambda *, progress: gate.wait(5), job_id="same")
    with pytest.raises(MPCStudioError, match="still"):
        jobs.submit(lambda *, progress: None, job_id="same")
    gate.set()
    jobs.wait("same", 5)
    jobs.submit(lambda *, progress: 7, job_id="same")
    assert jobs.wait("same", 5).result == 7
    assert jobs.get("nope") is None
    with pytest.raises(MPCStudioError, match="no job 'nope'"):
        jobs.wait("nope", 1)
    jobs.forget("same")
    assert jobs.get("same") is None


def _page_with_a_job():
    """A page that starts a gated job and shows its state with app.ui.job_status."""
    import threading

    import streamlit as st

    from app import state, ui

    state.init()
    gate = st.session_state.setdefault("gate", threading.Event())

    def work(*, progress):
        progress(0.4, "two fifths")
        gate.wait(10)
        return 42

    if st.button("go", key="go"):
        ui.start_job("demo", "Demo job", work)
    ui.job_status("demo", poll_s=0.2)


def test_job_status_shows_progress_then_the_result():
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_function(_page_with_a_job, default_timeout=30).run()
    assert not at.get("progress")
    at.button(key="go").click().run()
    deadline = time.time() + 5
    while jobs.latest("demo").fraction < 0.4 and time.time() < deadline:
        time.sleep(0.01)
    at.run()
    bar = at.get("progress")[0]
    assert bar.proto.value == 40 and "two fifths" in bar.proto.text
    at.session_state["gate"].set()
    assert jobs.wait(jobs.latest("demo").id, 5).result == 42
    at.run()
    assert at.success[0].value.startswith("Demo job: finished in")
    assert not at.get("progress")
