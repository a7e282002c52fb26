"""The ``mpc-studio`` command line: list, compare, export/import, failures without tracebacks."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.cli import main
from core.scenario import SAMPLE_DATA, Scenario
from core.store import RunRecord, Store, kpi_frame


def _record(seed: int) -> RunRecord:
    index = pd.date_range("2026-01-12", periods=24, freq="1h", tz="UTC")
    rng = np.random.default_rng(seed)
    return RunRecord(
        name=f"run {seed}",
        scenario_json=json.dumps({"name": "s", "control": {"horizon": 3600 * (seed + 1)}}),
        kpis=kpi_frame({"mpc": {"cost_tot": 1.0 + seed, "tdis_tot": 0.2}}),
        metrics=pd.DataFrame({"output": ["TZon_wes"], "metric": ["RMSE"], "value": [0.1]}),
        timeseries={"mpc": pd.DataFrame({"PTot": rng.uniform(0, 1, 24)}, index=index)},
    )


@pytest.fixture
def db(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path, preload_sample=False) as store:
        for seed in range(2):
            store.save_run(_record(seed))
    return path


def test_runs_and_compare(db, capsys):
    assert main(["runs", "--db", str(db), "--json"]) == 0
    runs = json.loads(capsys.readouterr().out)
    assert [r["run_id"] for r in runs] == [1, 2] and runs[0]["status"] == "succeeded"
    assert main(["--db", str(db), "compare", "1", "2", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["mpc/cost_tot"]["1"] == 1.0 and rows["mpc/cost_tot"]["2"] == 2.0
    assert rows["mpc/cost_tot"]["differs"] and not rows["mpc/tdis_tot"]["differs"]
    assert rows["control.horizon"]["differs"]
    assert main(["compare", "1", "2", "--db", str(db)]) == 0
    lines = {line.split()[1]: line for line in capsys.readouterr().out.splitlines()[1:]}
    # the differing KPI is starred, the equal one is not
    assert lines["mpc/cost_tot"].rstrip().endswith("*")
    assert not lines["mpc/tdis_tot"].rstrip().endswith("*")


def test_export_then_import(db, tmp_path, capsys):
    out = tmp_path / "exported"
    assert main(["export", "2", str(out), "--db", str(db)]) == 0
    assert (out / "timeseries" / "mpc.parquet").exists()
    other = tmp_path / "other.duckdb"
    assert main(["import", str(out), "--db", str(other)]) == 0
    assert "imported run 1" in capsys.readouterr().out
    with Store(other, preload_sample=False) as a, Store(db, preload_sample=False) as b:
        pd.testing.assert_frame_equal(a.timeseries(1, "mpc"), b.timeseries(2, "mpc"))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "missing.json"], "error: cannot read scenario file missing.json"),
        (["compare", "1", "7"], "error: no run with id 7 in the store"),
        (["export", "9", "out"], "error: no run with id 9 in the store"),
        (["import", "."], "error: .: not an exported run (no run.json)"),
        (["import", "gone"], "error: gone: no such folder"),
        (["show", "5"], "error: no run with id 5 in the store"),
    ],
)
def test_failures_are_one_sentence(db, tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    assert main([*argv, "--db", str(db)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(message) and "Traceback" not in err


def test_invalid_scenario_names_the_field(db, tmp_path, capsys):
    data = json.loads((SAMPLE_DATA / "sample_study.json").read_text())
    data["control"]["horizon"] = "-1h"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    assert main(["run", str(path), "--db", str(db)]) == 1
    err = capsys.readouterr().err
    assert "control.horizon: a duration must be positive" in err and "Traceback" not in err


def test_store_in_use_from_another_process(db):
    """The console script in a second process: exit code 1 and one clear sentence."""
    with Store(db, preload_sample=False):
        done = subprocess.run(
            [sys.executable, "-m", "core.cli", "runs", "--db", str(db)],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert done.returncode == 1
    assert done.stderr.startswith("error: store is in use by another process")
    assert "Traceback" not in done.stderr


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _child_env(pid: int) -> dict[str, str]:
    """Environment of the first child process of ``pid`` (Linux /proc)."""
    children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    raw = Path(f"/proc/{children[0]}/environ").read_bytes().split(b"\0")
    return dict(item.decode().split("=", 1) for item in raw if b"=" in item)


def _child_argv(pid: int) -> list[str]:
    """Command line of the first child process of ``pid`` (Linux /proc)."""
    children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    return Path(f"/proc/{children[0]}/cmdline").read_bytes().decode().split("\0")


def test_unknown_options_are_refused_outside_app(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["runs", "--server.address", "x"])
    assert exit_info.value.code == 2
    assert "unrecognized arguments: --server.address x" in capsys.readouterr().err


def test_app_command_serves_streamlit_with_the_store(db):
    port = _free_port()
    env = dict(os.environ)
    env.pop("MPC_STUDIO_DB", None)
    proc = subprocess.Popen(
        # as the README runs it (no --headless), plus a Streamlit option passed through
        [
            sys.executable,
            "-m",
            "core.cli",
            "app",
            "--port",
            str(port),
            "--db",
            db,
            "--server.address",
            "127.0.0.1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 90
        health = None
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                url = f"http://127.0.0.1:{port}/_stcore/health"
                with urllib.request.urlopen(url, timeout=2) as resp:
                    health = resp.read().decode()
                    break
            except OSError:
                time.sleep(0.5)
        assert health == "ok", proc.stderr.read() if proc.poll() is not None else "no answer"
        # streamlit got the store path through MPC_STUDIO_DB
        assert _child_env(proc.pid)["MPC_STUDIO_DB"] == str(db.resolve())
        # always headless (a first non-headless run waits for an e-mail address on the
        # terminal), and the extra option reached Streamlit
        argv = _child_argv(proc.pid)
        assert argv[argv.index("--server.headless") + 1] == "true"
        assert argv[argv.index("--server.address") + 1] == "127.0.0.1"
    finally:
        os.killpg(proc.pid, 15)
        _, err = proc.communicate(timeout=30)
    assert f"store {db}" in err


def _tiny_study(chicago_epw) -> Scenario:
    """The sample study cut to seconds (as tests/scenario/conftest.py does) on the TMY3 file."""
    return Scenario.load(SAMPLE_DATA / "sample_study.json").with_changes(
        {
            "name": "tiny study",
            "sources.weather.path": str(chicago_epw),
            "estimation.period": {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"},
            "validation.period": {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"},
            "control.horizon": "6h",
            "control.step": "30min",
            "control.period": {"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"},
        }
    )


def test_run_prints_the_run_id_kpis_and_metrics(tmp_path, chicago_epw, capsys):
    path = _tiny_study(chicago_epw).save(tmp_path / "tiny.json")
    db = tmp_path / "s.duckdb"
    assert main(["run", str(path), "--db", str(db), "--quiet"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0] == "run 1 succeeded: tiny study"
    assert text[1] == "KPIs:" and text[2].split() == ["kpi", "unit", "mpc", "baseline"]
    assert main(["show", "1", "--db", str(db), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["run_id"] == 1 and out["status"] == "succeeded"
    cost = {k["controller"]: k["value"] for k in out["kpis"] if k["kpi"] == "cost_tot"}
    # the text table shows the stored numbers to 4 significant digits
    row = next(line.split() for line in text if line.split()[:1] == ["cost_tot"])
    assert row == ["cost_tot", "$/m2", f"{cost['mpc']:.4g}", f"{cost['baseline']:.4g}"]
    kpis = {(k["controller"], k["kpi"]) for k in out["kpis"]}
    assert {("mpc", "cost_tot"), ("baseline", "cost_tot")} <= kpis
    assert {m["output"] for m in out["metrics"]} == {"TZon_wes", "TZon_hal", "TZon_eas"}
    with Store(db) as store:
        assert store.run_info(1)["project"] == "tiny study"


def test_sweep_records_failed_variants_and_exits_non_zero(db, capsys):
    scenario = SAMPLE_DATA / "sample_study.json"
    argv = ["sweep", str(scenario), "--vary", "control.horizon=-1h,0", "--db", str(db), "--json"]
    assert main(argv) == 1
    out = json.loads(capsys.readouterr().out)
    assert [r["status"] for r in out["runs"]] == ["failed", "failed"]
    assert [r["control.horizon"] for r in out["runs"]] == ["-1h", 0]
    assert "a duration must be positive" in out["runs"][0]["error"]
    assert main(["sweep", str(scenario), "--vary", "control.horizon", "--db", str(db)]) == 1
    assert capsys.readouterr().err.startswith("error: --vary 'control.horizon': expected")


NOTES = [
    "measured system: the MPC and the baseline run on the fitted RC model as the plant",
    "conHea_wes = PHea_wes / 1850 (the model's heater factor)",
]


def test_show_prints_kpis_by_controller_then_the_notes(db, capsys):
    stats = {
        "system": {"kind": "measured", "notes": NOTES, "issues": ["2 missing values filled"]},
        "estimation": {"warnings": ["parameter 'RExt_wes' hit its upper bound"]},
        "validation": {"notes": ["validation starts from the fitted end state"]},
    }
    with Store(db, preload_sample=False) as store:
        rid = store.save_run(
            RunRecord(
                name="measured",
                scenario_json="{}",
                solver_stats=stats,
                kpis=kpi_frame(
                    {"mpc": {"cost_tot": 0.0705425, "tdis_tot": 1.0}, "baseline": {"cost_tot": 2}}
                ),
            )
        )
    assert main(["show", str(rid), "--db", str(db)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"run {rid} succeeded: measured"
    # one row per KPI, one column per controller, 4 significant digits; a missing value blank
    assert lines[1:5] == [
        "KPIs:",
        "       kpi     unit     mpc baseline",
        "  cost_tot     $/m2 0.07054        2",
        "  tdis_tot K.h/zone       1         ",
    ]
    notes = lines.index("Notes:")
    assert notes > lines.index("Metrics:") > 4  # the notes come after the KPIs and metrics
    # the system's notes first, then the other sections'; then data issues and warnings
    assert lines[notes + 1 :] == [
        f"  - {NOTES[0]}",
        f"  - {NOTES[1]}",
        "  - validation starts from the fitted end state",
        "Data issues:",
        "  - 2 missing values filled",
        "Warnings:",
        "  - parameter 'RExt_wes' hit its upper bound",
    ]
    assert main(["show", str(rid), "--db", str(db), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["notes"] == [*NOTES, "validation starts from the fitted end state"]
    assert out["data_issues"] == ["2 missing values filled"]
    # a run without notes prints no empty sections
    assert main(["show", "1", "--db", str(db)]) == 0
    text = capsys.readouterr().out
    assert "Notes:" not in text and "Warnings:" not in text
    assert "  TZon_wes  0.1" in text.splitlines()[text.splitlines().index("Metrics:") + 2]


def test_read_commands_never_create_a_store(tmp_path, capsys):
    missing = tmp_path / "typo.duckdb"
    for argv in (["runs"], ["show", "1"], ["compare", "1"], ["export", "1", str(tmp_path / "e")]):
        assert main([*argv, "--db", str(missing)]) == 1
        assert capsys.readouterr().err.startswith(f"error: no store at {missing}")
    assert not missing.exists() and not (tmp_path / "e").exists()


def test_sweep_of_an_unknown_field_stops_before_it_starts(db, capsys):
    scenario = SAMPLE_DATA / "sample_study.json"
    argv = ["sweep", str(scenario), "--vary", "control.horizn=3h,6h", "--db", str(db)]
    assert main(argv) == 1
    assert capsys.readouterr().err.startswith(
        "error: cannot vary control.horizn: the Scenario has no such field"
    )
    with Store(db, preload_sample=False) as store:
        assert store.sweeps().empty and len(store.runs()) == 2  # nothing was recorded


def test_run_of_a_measured_study_shows_the_plant_note_after_the_kpis(tmp_path, capsys):
    """End to end on the frozen BMS fixture (2 training days, a 6 h closed loop): the KPIs come
    from the fitted model as the plant, and the printed run says so right after them."""
    from core.scenario.measured import PLANT_NOTE

    tiny_csv = Path(__file__).resolve().parents[1] / "data" / "scenario" / "bms_tiny.csv"
    study = Scenario.load(SAMPLE_DATA / "measured" / "measured_study.json").with_changes(
        {
            "sources.weather.path": str(SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw"),
            "sources.bms.path": str(tiny_csv),
            "estimation.period": {"start": "2026-01-05T00:00", "end": "2026-01-07T00:00"},
            "validation.period": {"start": "2026-01-07T00:00", "end": "2026-01-07T06:00"},
            "control.horizon": "6h",
            "control.step": "30min",
            "control.period": {"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"},
            "control.initial_temperature": 22.2,
        }
    )
    path = study.save(tmp_path / "measured.json")
    assert main(["run", str(path), "--db", str(tmp_path / "s.duckdb"), "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    kpis, metrics, notes = (lines.index(t) for t in ("KPIs:", "Metrics:", "Notes:"))
    assert kpis < metrics < notes
    assert lines[notes + 1] == f"  - {PLANT_NOTE}"
    assert "  - conHea_wes = PHea_wes / 1850 (the model's heater factor)" in lines[notes:]
    issues = lines[lines.index("Data issues:") + 1 :]
    assert any("interpolated" in line for line in issues)  # the fixture's N/A cells


def test_a_file_that_is_not_a_store_is_one_sentence(tmp_path, capsys):
    weather = tmp_path / "weather.epw"
    weather.write_text("LOCATION,Chicago Ohare Intl Ap,IL,USA,TMY3,725300\n" * 50)
    for argv in (["runs"], ["run", str(SAMPLE_DATA / "sample_study.json")]):
        assert main([*argv, "--db", str(weather)]) == 1
        err = capsys.readouterr().err
        assert err == f"error: {weather} is not an MPC Studio store: it is not a DuckDB database\n"
    assert weather.read_text().startswith("LOCATION,Chicago")  # left as it was


def test_sweep_on_two_local_workers_prints_the_grid_quietly(tmp_path, chicago_epw):
    """The console script in its own process, as a user runs it: the grid's results in grid
    order, and nothing on stderr but the progress lines (no cluster logs, no worker warnings:
    the study's warnings are kept in each run)."""
    path = _tiny_study(chicago_epw).save(tmp_path / "tiny.json")
    argv = ["sweep", str(path), "--vary", "control.prices.base=0.3,0.1", "--workers", "2"]
    done = subprocess.run(
        [sys.executable, "-m", "core.cli", *argv, "--db", str(tmp_path / "s.duckdb"), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    runs = json.loads(done.stdout)["runs"]
    assert [r["control.prices.base"] for r in runs] == [0.3, 0.1]
    assert [r["status"] for r in runs] == ["succeeded", "succeeded"]
    # the thermostat ignores prices: its energy is the same and its cost scales with the price
    # (only float rounding between them: 1e-9)
    dear, cheap = runs
    assert dear["baseline/ener_tot"] == pytest.approx(cheap["baseline/ener_tot"], rel=1e-9)
    assert dear["baseline/cost_tot"] == pytest.approx(3 * cheap["baseline/cost_tot"], rel=1e-9)
    noise = [line for line in done.stderr.splitlines() if not line.startswith("[")]
    assert noise == [], done.stderr
