"""Export a run to files and import it again; compare runs side by side."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from core.errors import DataError, StoreError
from core.store import Store


@pytest.fixture
def store(tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as st:
        yield st


def test_export_import_round_trip(store, tmp_path, record_factory, same_record):
    record = record_factory(7, n=200)
    rid = store.save_run(record)
    out = store.export_run(rid, tmp_path / "export")
    names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert names == [
        "kpis.csv",
        "metrics.csv",
        "parameters.csv",
        "run.json",
        "scenario.json",
        "timeseries/baseline.csv",
        "timeseries/baseline.parquet",
        "timeseries/mpc.csv",
        "timeseries/mpc.parquet",
    ]
    # the CSV is readable by anyone: ISO UTC times and the same numbers
    csv = pd.read_csv(out / "timeseries" / "mpc.csv", index_col="time")
    assert csv.index[0] == "2026-01-12T00:00:00.000000Z"
    assert csv["PTot"].tolist() == record.timeseries["mpc"]["PTot"].tolist()
    with Store(tmp_path / "other.duckdb", preload_sample=False) as other:
        new = other.import_run(out)
        same_record(record, other.load_run(new))
        assert other.run_info(new)["code_version"] == store.run_info(rid)["code_version"]


def test_import_from_csv_only(store, tmp_path, record_factory, same_record):
    record = record_factory(8, n=50)
    out = store.export_run(store.save_run(record), tmp_path / "export")
    for parquet in (out / "timeseries").glob("*.parquet"):
        parquet.unlink()
    # %.17g in the CSV keeps every float64 exactly, so the round trip is exact
    same_record(record, store.load_run(store.import_run(out, project="Imported")))
    assert store.runs()["project"].tolist() == ["Default", "Imported"]


def test_bad_exports_are_refused(store, tmp_path, record_factory):
    rid = store.save_run(record_factory(0))
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "x").write_text("x")
    with pytest.raises(StoreError, match="expected an empty folder"):
        store.export_run(rid, busy)
    with pytest.raises(DataError, match=r"no run\.json"):
        store.import_run(tmp_path)
    out = store.export_run(rid, tmp_path / "e")
    (out / "run.json").write_text(json.dumps({"format": "something"}))
    with pytest.raises(DataError, match="not an exported MPC Studio run"):
        store.import_run(out)
    out = store.export_run(rid, tmp_path / "f")
    (out / "kpis.csv").write_text("a,b\n1,2\n")
    with pytest.raises(DataError, match=r"kpis.csv: missing columns \(expected controller"):
        store.import_run(out)


def test_failed_run_round_trip(store, tmp_path):
    """A failed run has no results: its empty tables and its error survive export and import."""
    from core.store import RunRecord

    failed = RunRecord(name="broken", scenario_json='{"name": "x"}', status="failed",
                       error="emulator crashed: killed by SIGSEGV")  # fmt: skip
    out = store.export_run(store.save_run(failed), tmp_path / "failed")
    new = store.import_run(out)
    back = store.load_run(new)
    assert (back.status, back.error, back.timeseries) == ("failed", failed.error, {})
    assert back.kpis.empty and back.metrics.empty and back.parameters.empty
    assert list(back.kpis.columns) == ["controller", "kpi", "value", "unit"]


def test_import_names_the_bad_field(store, tmp_path, record_factory):
    out = store.export_run(store.save_run(record_factory(0)), tmp_path / "e")
    info = json.loads((out / "run.json").read_text())
    (out / "run.json").write_text(json.dumps(dict(info, started_at="yesterday")))
    with pytest.raises(DataError, match=r"run\.json: bad time in field 'started_at'.*'yesterday'"):
        store.import_run(out)
    (out / "run.json").write_text(json.dumps(dict(info, format_version="2")))
    with pytest.raises(DataError, match="bad format_version"):
        store.import_run(out)
    (out / "run.json").write_text(json.dumps(dict(info, format_version=2)))
    with pytest.raises(DataError, match="exported by a newer MPC Studio"):
        store.import_run(out)
    with pytest.raises(DataError, match="no such folder"):
        store.import_run(tmp_path / "nowhere")
    assert len(store.runs()) == 1  # nothing half-imported


def test_compare_flags_differences_and_aligns_series(store, record_factory):
    a = store.save_run(record_factory(1))
    b = store.save_run(record_factory(2))
    later = record_factory(3)
    later.timeseries = {
        k: v.set_axis(v.index + pd.Timedelta("7D")) for k, v in later.timeseries.items()
    }
    c = store.save_run(later)
    same = store.compare([a, b])
    table = same.table.set_index(["section", "name"])
    ka, kb = (store.kpis(r).set_index(["controller", "kpi"])["value"] for r in (a, b))
    assert table.loc[("kpi", "mpc/cost_tot"), a] == ka[("mpc", "cost_tot")]
    assert table.loc[("kpi", "mpc/cost_tot"), b] == kb[("mpc", "cost_tot")]
    assert table.loc[("kpi", "mpc/cost_tot"), "unit"] == "$/m2"
    assert table.loc[("kpi", "mpc/cost_tot"), "differs"]
    assert not table.loc[("kpi", "baseline/cost_tot"), "differs"]
    assert table.loc[("setting", "control.horizon"), "differs"]
    assert not table.loc[("setting", "control.step"), "differs"]
    assert set(same.differences()["name"]) >= {"name", "mpc/cost_tot", "control.horizon"}
    assert same.align == "time"
    overlay = same.overlay("PTot", "mpc")
    assert list(overlay.columns) == [a, b]
    pd.testing.assert_series_equal(
        overlay[b], store.timeseries(b, "mpc")["PTot"], check_names=False, check_freq=False
    )
    shifted = store.compare([a, c])
    assert shifted.align == "elapsed"
    assert shifted.overlay("PTot").index[0] == pd.Timedelta(0)
    assert shifted.overlay("PTot")[c].tolist() == store.timeseries(c, "mpc")["PTot"].tolist()
    with pytest.raises(StoreError, match="no run with id 99"):
        store.compare([a, 99])


@pytest.mark.parametrize("kind", ["training", "open loop", "closed loop"])
def test_run_kind_survives_export_and_import(store, tmp_path, record_factory, kind):
    """A training run exported and imported is still a training run (not inferred from its
    name, which here says nothing), and a kind that is not one is refused by name."""
    import dataclasses

    record = dataclasses.replace(record_factory(3, n=20), name="plain name", kind=kind)
    out = store.export_run(store.save_run(record), tmp_path / "export")
    assert json.loads((out / "run.json").read_text())["kind"] == kind
    with Store(tmp_path / "other.duckdb", preload_sample=False) as other:
        rid = other.import_run(out)
        assert other.load_run(rid).kind == kind
        info = json.loads((out / "run.json").read_text())
        info["kind"] = "banana"
        (out / "run.json").write_text(json.dumps(info))
        with pytest.raises(DataError, match="kind"):
            other.import_run(out)
