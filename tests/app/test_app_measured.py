"""AppTest: measured data uploaded on Building data become the study's system (fit on them,
the fitted model as the plant), and the Control page shows the run's notes."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from app import state
from core.scenario.measured import PLANT_NOTE

pytestmark = pytest.mark.slow  # about 25 s: a training and a one-day closed loop

# The frozen BMS export of the scenario tests (made on the sample emulator and the sample
# weather): 5 January 00:00 to 7 January 06:00, local time, every 10 min.
BMS = Path(__file__).resolve().parents[1] / "data" / "scenario" / "bms_tiny.csv"
MAP = {
    1: ("TZon_wes", "degF"),
    2: ("TZon_hal", "degC"),
    3: ("TZon_eas", "degF"),
    4: ("PHea_wes", "kW"),
    5: ("conHea_hal", "percent"),
    6: ("PHea_eas", "kW"),
    7: ("(ignore)", ""),
}


def _keep_measured(at, h):
    at.switch_page("views/building.py").run()
    h.upload(at, "building.measured_csv", BMS)
    key = f"building.measured.map.{h.sha12(BMS)}"
    for i, (var, unit) in MAP.items():
        at.selectbox(key=f"{key}.{i}.var").select(var)
        at.selectbox(key=f"{key}.{i}.unit").select(unit)
    at.selectbox(key=f"building.measured.timefmt.{h.sha12(BMS)}").select("%m/%d/%Y %H:%M")
    at.selectbox(key=f"building.measured.tz.{h.sha12(BMS)}").select("America/Chicago")
    at.run()
    assert not h.errors(at), h.errors(at)
    at.button(key="building.use_measured").click().run()
    # kept, and the page says plainly that the runs do not use them yet, and where to switch
    assert "Not used by the runs yet" in h.texts(at)
    return at


def test_measured_data_become_the_system(app, h):
    at = app
    at.button(key="start.sample").click().run()  # the sample weather the export was made on
    _keep_measured(at, h)

    # Emulator page: use measured data instead of an FMU
    at.switch_page("views/emulator.py").run()
    at.radio(key="emulator.which").set_value("Use measured data instead of an FMU").run()
    system = at.session_state[state.SCENARIO].system
    assert system.kind == "measured" and system.source == "measured"
    # the sample's training period (5-8 January) is longer than the export: the page says why
    assert h.errors(at) == [
        "Model > Periods > Training period (estimation.period) (2026-01-05 00:00 to "
        "2026-01-08 00:00, local time): the measured data (bms_tiny.csv) cover only part of it "
        "(they cover 2026-01-05 00:00 to 2026-01-07 06:00); move the period inside that span"
    ]
    at.switch_page("views/model.py").run()
    at.number_input(key="model.train.days").set_value(1)
    at.number_input(key="model.val.days").set_value(1)
    at.date_input(key="model.val.day").set_value(pd.Timestamp("2026-01-06").date())
    at.button(key="model.run").click().run()
    assert h.finish(at, "train").status == "done"
    assert not h.errors(at), h.errors(at)
    assert any("RMSE [K]" in d.value.columns for d in at.dataframe)
    assert "Notes on this training" in h.texts(at) and PLANT_NOTE in h.texts(at)

    at.switch_page("views/emulator.py").run()
    assert not h.errors(at), h.errors(at)
    words = h.texts(at)
    # the controls derived from the recorded heater powers, by the model's heater factor
    assert PLANT_NOTE in words and "conHea_wes = PHea_wes / 1850" in words
    rows = {m.label: m.value for m in at.metric}["Rows on the study grid"]
    assert rows == "325"  # 54 h every 10 min, both ends included: 54 * 6 + 1
    assert any(f["layout"]["title"]["text"].startswith("Measured zone") for f in h.figures(at))

    at.switch_page("views/building.py").run()
    assert "These measured data are the study's system" in h.texts(at)

    # Control: a one-day closed loop on the fitted model; the run's notes are shown
    at.switch_page("views/control.py").run()
    assert "fits the model on the measured data" in h.texts(at)
    at.number_input(key="control.period.days").set_value(1)
    next(b for b in at.button if b.label == "Apply the settings").click().run()
    at.button(key="control.closed").click().run()
    job = h.finish(at, "control", timeout=300)
    assert job.status == "done", job.error
    assert not h.errors(at), h.errors(at)
    words = h.texts(at)
    assert "Notes on this run" in words and PLANT_NOTE in words
    assert "conHea_eas = PHea_eas / " in words


def test_measured_system_without_data_says_what_to_do(app, h):
    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/emulator.py").run()
    at.radio(key="emulator.which").set_value("Use measured data instead of an FMU").run()
    assert h.errors(at) == [
        "Building data > Measured data: no measured data are kept with the study; upload and "
        "map them there, then press 'Keep as the study's measured data'"
    ]
    assert at.session_state[state.SCENARIO].system.kind == "fmu"
