"""A run is written in one transaction: a writer killed with SIGKILL leaves it whole or absent."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from core.store import RunRecord, Store

N_ROWS = 150_000  # per variable: 4 variables x 2 series = 1.2 M rows, ~0.5 s to write here
VARIABLES = ("TZon_wes", "TZon_hal", "TZon_eas", "PTot")

CHILD = r"""
import sys, time
import numpy as np, pandas as pd
import core.store.runs as runs_mod
from core.store import Store, RunRecord

path, mode, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
variables = sys.argv[4].split(",")
store = Store(path, preload_sample=False)
index = pd.date_range("2026-01-01", periods=n, freq="1min", tz="UTC")
small = pd.DataFrame({"PTot": np.arange(10.0)}, index=index[:10])
store.save_run(RunRecord(name="committed", scenario_json="{}", timeseries={"mpc": small}))
if mode == "hook":
    original = runs_mod.write_series
    def stalled(cur, series, frame, **kw):
        rows = original(cur, series, frame, **kw)
        print("mid-write", flush=True)
        time.sleep(120)
        return rows
    runs_mod.write_series = stalled
big = pd.DataFrame({v: np.arange(n, dtype=float) + i for i, v in enumerate(variables)}, index=index)
record = RunRecord(name="big", scenario_json="{}", timeseries={"mpc": big, "baseline": big})
print("writing", flush=True)
store.save_run(record)
print("done", flush=True)
time.sleep(120)
"""


def _start(path, mode: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", CHILD, str(path), mode, str(N_ROWS), ",".join(VARIABLES)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(proc: subprocess.Popen, word: str, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if line.strip() == word:
            return
        if not line and proc.poll() is not None:
            raise AssertionError(f"child exited before '{word}': {proc.stderr.read()}")
    raise AssertionError(f"child never printed '{word}'")


def _kill(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL


def _check_whole_or_absent(path) -> str:
    """Reopen after the kill: run 1 intact, run 2 absent or complete, no orphan rows."""
    with Store(path, preload_sample=False) as st:
        runs = st.runs()
        assert runs["name"].iloc[0] == "committed"
        assert st.timeseries(1, "mpc")["PTot"].tolist() == list(np.arange(10.0))
        orphans = st.query(
            "SELECT count(*) AS n FROM timeseries t ANTI JOIN ts_variables v USING (var_id)"
        )["n"][0]
        assert orphans == 0
        if len(runs) == 1:
            outcome = "absent"
        else:
            assert runs["name"].tolist() == ["committed", "big"]
            for series in ("mpc", "baseline"):
                frame = st.timeseries(2, series)
                assert frame.shape == (N_ROWS, len(VARIABLES))
                for i, v in enumerate(VARIABLES):
                    np.testing.assert_array_equal(frame[v].to_numpy(), np.arange(N_ROWS) + i)
            outcome = "whole"
        # the file still takes writes after the crash
        frame = st.timeseries(1, "mpc")
        new = st.save_run(RunRecord(name="after", scenario_json="{}", timeseries={"mpc": frame}))
        assert st.run_info(new)["name"] == "after"
    return outcome


def test_sigkill_inside_the_transaction_leaves_no_trace(tmp_path):
    path = tmp_path / "s.duckdb"
    proc = _start(path, "hook")
    _wait_for(proc, "mid-write")  # one series is in the open transaction, the other is not
    _kill(proc)
    assert _check_whole_or_absent(path) == "absent"


@pytest.mark.parametrize("delay", [0.0, 0.1, 0.25, 0.5, "after commit"])
def test_sigkill_at_any_moment_leaves_the_run_whole_or_absent(tmp_path, delay):
    path = tmp_path / "s.duckdb"
    proc = _start(path, "timed")
    _wait_for(proc, "writing")
    if delay == "after commit":
        _wait_for(proc, "done")
    else:
        time.sleep(delay)
    _kill(proc)
    outcome = _check_whole_or_absent(path)
    if delay == "after commit":
        assert outcome == "whole"
