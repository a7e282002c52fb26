"""AppTest: Emulator, Model, Control and Compare, with real jobs (fmpy, casadi, DuckDB).

One study runs through the pages like a user: simulate, train on one day, an open loop and a
closed loop of one day, then compare and export. Job results are checked against independent
arithmetic on the stored series.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from app import state
from core import jobs

pytestmark = pytest.mark.slow  # about 45 s: one closed loop of a day dominates


def _short_periods(at, h):
    """One training day (5 January) and one validation day (6 January) on the Model page."""
    at.switch_page("views/model.py").run()
    at.number_input(key="model.train.days").set_value(1)
    at.number_input(key="model.val.days").set_value(1)
    at.date_input(key="model.val.day").set_value(pd.Timestamp("2026-01-06").date())
    return at.run()


def test_emulator_inspects_wires_and_simulates(study, h, store_path):
    at = study
    at.switch_page("views/emulator.py").run()
    assert not h.errors(at), h.errors(at)
    values = {m.label: m.value for m in at.metric}
    assert values["Model"] == "ThreeZoneEmulator" and values["FMI"] == "2.0"
    # 8 weather + 9 gains + 3 heater inputs; 3 temperatures, 3 heater powers and the total.
    assert values["Inputs"] == "20" and values["Outputs"] == "7"
    at.text_input(key="emulator.q").input("PHea").run()
    shown = at.dataframe[0].value
    assert sorted(shown["name"]) == ["PHea_eas", "PHea_hal", "PHea_wes"]

    at.number_input(key="emulator.days").set_value(1)
    at.selectbox(key="emulator.signal").select("0")
    at.button(key="emulator.run").click().run()
    # The job keeps running when the user changes page, and shows its result on return.
    at.switch_page("views/start.py").run()
    job = jobs.wait(at.session_state[state.JOB_IDS]["emulate"], 120)
    assert job.status == "done", job.error
    at.switch_page("views/emulator.py").run()
    assert "Simulating 1 day(s): finished" in h.texts(at)
    fig = h.figures(at)[0]
    assert fig["layout"]["title"]["text"] == "Emulator outputs"
    # Heaters held at 0: no heater power at all (an independent answer, not a tolerance).
    for zone in ("wes", "hal", "eas"):
        assert max(abs(v) for v in h.trace(fig, f"PHea_{zone}")) == 0.0


def test_bad_fmu_gets_a_sentence(study, h):
    at = study
    at.switch_page("views/emulator.py").run()
    at.radio(key="emulator.which").set_value("Upload an FMU").run()
    path = h.DATA / "measured_odd_headers.csv"  # a text file renamed .fmu
    at.file_uploader(key="emulator.fmu").set_value(
        ("broken.fmu", path.read_bytes(), "application/octet-stream")
    )
    at.run()
    assert h.errors(at) and "broken.fmu" in h.errors(at)[0]
    assert not at.exception


def _upload_prices(at, h):
    """A tariff of 0.2 $/kWh (x5 18-21 h), then the uploaded 12/60 cents/kWh series for it."""
    at.switch_page("views/building.py").run()
    next(n for n in at.number_input if n.label == "Base price").set_value(0.2)
    next(b for b in at.button if b.label == "Apply the tariff").click().run()
    h.upload(at, "building.prices_csv", h.DATA / "prices_cents.csv")
    at.button(key="building.use_prices").click().run()
    assert at.session_state[state.SCENARIO].control.prices.source == "prices"
    return at


def test_model_control_compare(study, h, store_path):
    at = _short_periods(_upload_prices(study, h), h)
    assert not h.errors(at), h.errors(at)
    assert "lbnl71t" in at.selectbox(key="model.template").value
    at.button(key="model.run").click().run()
    assert h.finish(at, "train").status == "done"
    assert not h.errors(at), h.errors(at)
    verdict = [s.value for s in [*at.success, *at.warning] if "control" in s.value]
    assert len(verdict) == 1
    assert len(h.figures(at)) == 3  # measured vs predicted per zone

    shown = next(d.value for d in at.dataframe if "RMSE [K]" in d.value.columns)
    assert sorted(shown.index) == ["TZon_eas", "TZon_hal", "TZon_wes"]
    assert list(shown.columns) == ["RMSE [K]", "CV(RMSE) [%]", "NMBE [%]", "RMSE 24 h ahead [K]"]
    # The verdict agrees with the table: ready for MPC iff every zone has RMSE <= 0.5 K and
    # meets ASHRAE Guideline 14 hourly (CV(RMSE) <= 30 %, |NMBE| <= 10 %).
    ready = bool(
        (shown["RMSE [K]"] <= 0.5).all()
        and (shown["CV(RMSE) [%]"] <= 30).all()
        and (shown["NMBE [%]"].abs() <= 10).all()
    )
    assert ("ready for MPC" in verdict[0]) == ready
    assert ("not good enough for control" in verdict[0]) == (not ready)
    fig = h.figures(at)[0]
    measured = np.array(h.trace(fig, "measured"))
    predicted = np.array(h.trace(fig, "predicted"))
    ok = np.isfinite(measured) & np.isfinite(predicted)
    rmse = float(np.sqrt(np.mean((measured[ok] - predicted[ok]) ** 2)))
    zone = fig["data"][0]["meta"]  # the output's code; the axis says its plain name
    # The table's RMSE [K] equals the RMSE of the plotted series [degC] (a difference of
    # temperatures is the same in K and degC); 1e-9 K covers float rounding.
    assert abs(shown.loc[zone, "RMSE [K]"] - rmse) < 1e-9

    # Control: one-day open loop with the trained model, then a one-day closed loop.
    at.switch_page("views/control.py").run()
    at.number_input(key="control.period.days").set_value(1)
    next(b for b in at.button if b.label == "Apply the settings").click().run()
    assert not h.errors(at), h.errors(at)
    assert at.session_state[state.SCENARIO].control.period.end == "2026-01-13T00:00"
    at.text_input(key="control.name").input("open loop day").run()
    at.button(key="control.open").click().run()
    assert h.finish(at, "control").status == "done"
    assert not h.errors(at), h.errors(at)
    titles = [f["layout"]["title"]["text"] for f in h.figures(at)]
    assert "Open-loop plan: predicted zone temperatures" in titles

    at.text_input(key="control.name").input("closed loop day").run()
    at.button(key="control.closed").click().run()
    assert h.finish(at, "control", timeout=300).status == "done"
    assert not h.errors(at), h.errors(at)
    titles = [f["layout"]["title"]["text"] for f in h.figures(at)]
    assert "Zone temperatures and the comfort band (MPC)" in titles
    # the run priced energy with the uploaded series, not the tariff (0.2 and 1.0 $/kWh)
    fig = next(f for f in h.figures(at) if f["layout"]["title"]["text"].startswith("Heater power"))
    assert {round(v, 12) for v in h.trace(fig, "price")} == {0.12, 0.6}
    assert "energy price: sources.prices (prices_cents.csv) used from 2026-01-12 00:00" in (
        h.texts(at)
    )
    kpis = next(d.value for d in at.dataframe if "MPC saving [%]" in d.value.columns)
    assert {"MPC", "Baseline", "MPC saving [%]", "code"} <= set(kpis.columns)
    assert "tdis_tot" not in kpis.index  # plain names; the code stands beside them
    energy = kpis.loc["Energy use"]
    # The saving column is (1 - MPC / baseline) in %, recomputed here from the two columns.
    assert abs(energy["MPC saving [%]"] - (1 - energy["MPC"] / energy["Baseline"]) * 100) < 1e-9
    # The summary is a success only when MPC is not less comfortable (nor dearer) than the
    # baseline; otherwise a warning says plainly that comfort was worse and by how much.
    said = [a for a in [*at.success, *at.warning] if a.value.startswith("Over the period, MPC")]
    assert len(said) == 1, h.texts(at)
    tdis = kpis.loc["Thermal discomfort"]
    worse = tdis["MPC"] > tdis["Baseline"] + 0.005  # 0.005 K.h/zone: the sentence's rounding
    if worse:
        assert said[0] in at.warning and "but comfort was worse" in said[0].value
        more = f"({tdis['MPC'] - tdis['Baseline']:.2f} K.h/zone more"
        assert more in said[0].value
    else:
        assert "comfort was worse" not in said[0].value

    # Compare: both runs, KPIs side by side, settings that differ, export.
    at.switch_page("views/compare.py").run()
    assert not h.errors(at), h.errors(at)
    names = " ".join(at.dataframe[0].value["name"])
    assert "open loop day" in names and "closed loop day" in names
    assert "Settings that differ" in h.texts(at)
    labels = sorted(b.proto.label for b in at.get("download_button"))
    assert labels == ["Download CSV", "Download Parquet", "Download Scenario JSON"]
    table = at.dataframe[0].value
    run_ids = [int(r) for r in table["run_id"]]
    assert len(run_ids) == 3  # training, open loop, closed loop
    at.multiselect(key="compare.del").set_value([run_ids[1]])
    at.checkbox(key="compare.sure").check().run()
    at.button(key="compare.delete").click().run()
    assert "Deleted 1 run(s)." in h.texts(at)
    assert [int(r) for r in at.dataframe[0].value["run_id"]] == [run_ids[0], run_ids[2]]

    # Re-run the saved closed loop as a job, then cancel it: the job says so.
    at.selectbox(key="compare.one").select(run_ids[2]).run()
    at.button(key="compare.rerun").click().run()
    job_id = at.session_state[state.JOB_IDS]["rerun"]
    assert jobs.get(job_id).meta["study"] == "Test study"
    jobs.cancel(job_id)
    assert jobs.wait(job_id, 120).status == "cancelled"
    at.run()
    assert any("cancelled" in w.value for w in at.warning)

    # A reload (new session) reopens the study and shows the stored training results.
    again = h.new_session(reload_of=at)
    assert again.session_state[state.STUDY] == "Test study"
    again.switch_page("views/model.py").run()
    assert any("RMSE [K]" in d.value.columns for d in again.dataframe)
    assert len(h.figures(again)) == 3
