"""Bad and hostile FMUs: each gives its own clear error and the test process carries on."""

from __future__ import annotations

import gc
import os
import time
import zipfile

import numpy as np
import pandas as pd
import pytest
from systems_helpers import children_of_me, constant_controls, synthetic_weather, zip_like

from core.errors import (
    DataError,
    FMUArchiveError,
    FMUCrashError,
    FMUError,
    FMUMemoryError,
    FMUTimeoutError,
)
from core.systems import ArchiveLimits, FMUSystem, SandboxLimits, inspect_fmu

START = pd.Timestamp("2023-01-09 06:00", tz="UTC")
SHORT = SandboxLimits(wall_time_s=3.0, memory_mb=256)


@pytest.fixture()
def week():
    return synthetic_weather(START, 1, 263.15, step=600), constant_controls(START, 0.5)


@pytest.fixture(autouse=True)
def _children_before():
    """Child processes alive before the test (other areas' leftovers are not ours to judge)."""
    global _BEFORE
    _BEFORE = set(children_of_me())


_BEFORE: set = set()


def _assert_no_children():
    """No worker of this test is left, not even as a zombie."""
    deadline = time.monotonic() + 5
    while set(children_of_me()) - _BEFORE and time.monotonic() < deadline:
        time.sleep(0.05)
    assert set(children_of_me()) - _BEFORE == set()


# ---------------------------------------------------------------------------- archive checks


def test_not_a_zip(tmp_path):
    bad = tmp_path / "model.fmu"
    bad.write_text("<html>not found</html>")
    with pytest.raises(
        FMUArchiveError,
        match=r"model.fmu: not an FMU \(expected a zip archive, found an XML or HTML",
    ):
        inspect_fmu(bad)


@pytest.mark.parametrize(
    ("entry", "reason"),
    [
        ("../../evil.so", "'..' would write outside"),
        ("/etc/evil", "absolute paths"),
        ("C:\\evil.dll", "absolute paths"),
    ],
)
def test_unsafe_entry_paths(tmp_path, emulator_fmu, entry, reason):
    bad = zip_like(emulator_fmu, tmp_path / "trav.fmu", {entry: b"x"})
    with pytest.raises(FMUArchiveError, match=reason):
        FMUSystem(bad)
    assert not (tmp_path.parent / "evil.so").exists()


def test_symlink_entry(tmp_path, emulator_fmu):
    bad = zip_like(emulator_fmu, tmp_path / "link.fmu", {})
    with zipfile.ZipFile(bad, "a") as zf:
        info = zipfile.ZipInfo("resources/link")
        info.external_attr = 0o120777 << 16
        zf.writestr(info, "/etc/passwd")
    with pytest.raises(FMUArchiveError, match="symbolic links"):
        FMUSystem(bad)


def test_oversized_entry(tmp_path, emulator_fmu):
    big = np.random.default_rng(0).bytes(3 << 20)  # incompressible 3 MiB
    bad = zip_like(emulator_fmu, tmp_path / "big.fmu", {"resources/big.bin": big})
    limits = SandboxLimits(archive=ArchiveLimits(max_unpacked_bytes=2 << 20))
    with pytest.raises(
        FMUArchiveError,
        match=r"unpacked size too large at entry 'resources/big.bin' \(expected at most 2 MiB",
    ):
        FMUSystem(bad, limits=limits)


def test_zip_bomb_ratio(tmp_path, emulator_fmu):
    bad = zip_like(emulator_fmu, tmp_path / "bomb.fmu", {"resources/zeros.bin": bytes(16 << 20)})
    with pytest.raises(FMUArchiveError, match="looks like a zip bomb"):
        inspect_fmu(bad)


def test_no_binary_for_this_platform(tmp_path, emulator_fmu):
    with zipfile.ZipFile(emulator_fmu) as zf:
        lib = next(n for n in zf.namelist() if n.startswith("binaries/"))
    bad = zip_like(
        emulator_fmu,
        tmp_path / "win.fmu",
        {lib: None, "binaries/win64/ThreeZoneEmulator.dll": b"MZ"},
    )
    assert inspect_fmu(bad).platforms == ("win64",)  # inspecting needs no binary
    with pytest.raises(
        FMUArchiveError,
        match=r"no binary for this platform \(expected binaries/.*found win64 \(it has C sources",
    ):
        FMUSystem(bad)


def test_invalid_xml(tmp_path, emulator_fmu):
    with zipfile.ZipFile(emulator_fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
    broken = xml.replace("<ModelVariables>", '<ModelVariables><oops a="1" a="2"/>', 1)
    bad = zip_like(emulator_fmu, tmp_path / "xml.fmu", {"modelDescription.xml": broken.encode()})
    line = broken[: broken.index("<oops")].count("\n") + 1
    with pytest.raises(
        FMUArchiveError, match=rf"modelDescription.xml, line {line}, column \d+: invalid XML"
    ):
        inspect_fmu(bad)


def test_schema_violation(tmp_path, emulator_fmu):
    with zipfile.ZipFile(emulator_fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
    bad_xml = xml.replace('causality="input"', 'causality="sideways"', 1)
    bad = zip_like(
        emulator_fmu, tmp_path / "schema.fmu", {"modelDescription.xml": bad_xml.encode()}
    )
    with pytest.raises(FMUArchiveError, match="does not follow the FMI schema"):
        inspect_fmu(bad)


# ---------------------------------------------------------------------------- hostile native code


def test_segfault_in_do_step(hostile_fmus, week):
    exo, ctl = week
    with FMUSystem(hostile_fmus["segfault"], limits=SHORT) as system:
        with pytest.raises(
            FMUCrashError,
            match=r"crashed the sandbox worker \(killed by SIGSEGV\) while simulating",
        ):
            system.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
        with pytest.raises(FMUError, match="call reset"):
            system.advance(START + pd.Timedelta(hours=3), exo, ctl)
    _assert_no_children()


def test_do_step_that_never_returns(hostile_fmus, week):
    exo, ctl = week
    limits = SandboxLimits(wall_time_s=1.5)
    t0 = time.monotonic()
    with (
        FMUSystem(hostile_fmus["hang"], limits=limits) as system,
        pytest.raises(FMUTimeoutError, match=r"did not return within the wall-time limit of 1.5 s"),
    ):
        system.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
    assert time.monotonic() - t0 < 10
    _assert_no_children()


@pytest.mark.parametrize("mode", ["memory", "memory_checked"])
def test_unbounded_allocation(hostile_fmus, week, mode):
    exo, ctl = week
    with (
        FMUSystem(hostile_fmus[mode], limits=SHORT) as system,
        pytest.raises(
            FMUMemoryError, match=r"memory limit of 256 MiB|out of memory \(limit 256 MiB\)"
        ),
    ):
        system.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
    _assert_no_children()


def test_forged_reply_from_native_code(hostile_fmus, week):
    """Native code can write to the worker's socket; the caller reads JSON and raw floats with
    size caps (never pickle), so a forged message is a clear error, not code execution."""
    exo, ctl = week
    with (
        # the forged reply is the point here, not the time limit: a generous one, so that a busy
        # machine cannot turn this into a time-out
        FMUSystem(hostile_fmus["forged_reply"], limits=SandboxLimits(wall_time_s=30.0)) as system,
        pytest.raises(FMUCrashError, match="sent a malformed reply"),
    ):
        system.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
    _assert_no_children()


def test_caller_carries_on_after_a_crash(hostile_fmus, emulator_fmu, week):
    exo, ctl = week
    with FMUSystem(hostile_fmus["segfault"], limits=SHORT) as bad, pytest.raises(FMUCrashError):
        bad.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
    with FMUSystem(emulator_fmu, limits=SHORT) as good:
        out = good.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
        # a new run after reset works in the same system, on a new worker if needed
        again = good.simulate(START, START + pd.Timedelta(hours=2), exo, ctl)
    pd.testing.assert_frame_equal(out, again)
    _assert_no_children()


def test_worker_is_reaped_on_close_and_on_garbage_collection(emulator_fmu, week):
    exo, ctl = week
    system = FMUSystem(emulator_fmu)
    system.simulate(START, START + pd.Timedelta(hours=1), exo, ctl)
    pid, scratch = system._worker.proc.pid, system._scratch
    assert pid in children_of_me() and scratch.is_dir()
    system.close()
    assert pid not in children_of_me() and not scratch.exists()
    _assert_no_children()
    system.close()  # idempotent

    other = FMUSystem(emulator_fmu)
    other.simulate(START, START + pd.Timedelta(hours=1), exo, ctl)
    pid, scratch = other._worker.proc.pid, other._scratch
    del other
    gc.collect()
    _assert_no_children()
    assert not scratch.exists()
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_missing_input_column_is_a_data_error(emulator_fmu, week):
    exo, ctl = week
    with (
        FMUSystem(emulator_fmu) as system,
        pytest.raises(DataError, match="no data for FMU inputs weaHHorIR"),
    ):
        system.simulate(START, START + pd.Timedelta(hours=1), exo.drop(columns="weaHHorIR"), ctl)


def test_gap_and_short_data_are_data_errors(emulator_fmu, week):
    exo, ctl = week
    gappy = exo.drop(exo.index[10:20])
    with FMUSystem(emulator_fmu) as system:
        with pytest.raises(DataError, match="column 'weaTDryBul': exogenous data has a gap"):
            system.simulate(START, START + pd.Timedelta(hours=6), gappy, ctl)
        with pytest.raises(DataError, match="does not cover the simulated period"):
            system.simulate(START, START + pd.Timedelta(days=3), exo, ctl)
        with pytest.raises(DataError, match="whole communication steps"):
            system.simulate(START, START + pd.Timedelta(minutes=15), exo, ctl)


def _state(pid: int) -> str | None:
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


PARENT_SCRIPT = """
import os, sys, threading, time, pandas as pd
sys.path.insert(0, sys.argv[2])
from systems_helpers import constant_controls, synthetic_weather
from core.systems import FMUSystem, SandboxLimits
start = pd.Timestamp("2023-01-09 06:00", tz="UTC")
exo, ctl = synthetic_weather(start, 1, 263.15, step=600), constant_controls(start, 0.5)
system = FMUSystem(sys.argv[1], limits=SandboxLimits(wall_time_s=60))
system.reset(start)
print(system._ensure_worker().proc.pid, system._scratch, flush=True)
run = lambda: system.advance(start + pd.Timedelta(hours=2), exo, ctl)
threading.Thread(target=run, daemon=True).start()
time.sleep(1.0)
os._exit(0)  # the caller dies without closing anything, the hang FMU is inside doStep
"""


@pytest.mark.parametrize("which", ["emulator", "hang"])
def test_worker_exits_when_its_caller_dies(emulator_fmu, hostile_fmus, tmp_path, which):
    """Idle, the worker sees the socket close; busy in a doStep that never returns, its
    watchdog thread sees the parent PID change."""
    import subprocess
    import sys
    from pathlib import Path

    fmu = emulator_fmu if which == "emulator" else hostile_fmus["hang"]
    script = tmp_path / "parent.py"
    script.write_text(PARENT_SCRIPT)
    here = str(Path(__file__).resolve().parent)
    proc = subprocess.run([sys.executable, str(script), str(fmu), here],
                          capture_output=True, text=True, timeout=60, check=True)  # fmt: skip
    pid, scratch = proc.stdout.split()[:2]
    deadline = time.monotonic() + 5
    while _state(int(pid)) not in (None, "Z") and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _state(int(pid)) in (None, "Z")  # gone (or a zombie waiting for init to reap it)
    assert not Path(scratch).exists()  # the orphaned worker removed its scratch folder


def test_system_created_in_a_short_lived_thread_keeps_working(emulator_fmu, week):
    import threading

    exo, ctl = week
    box = {}

    def make():
        box["s"] = FMUSystem(emulator_fmu)
        box["s"].simulate(START, START + pd.Timedelta(hours=1), exo, ctl)

    t = threading.Thread(target=make)
    t.start()
    t.join()
    time.sleep(0.6)  # longer than the watchdog period
    with box["s"] as system:
        out = system.advance(START + pd.Timedelta(hours=2), exo, ctl)
    assert len(out) == 6
    _assert_no_children()
