"""AppTest: the Start page (studies) and Site and weather (EPW, weather CSV, bad files)."""

from __future__ import annotations

import tomllib
from pathlib import Path

from app import state

APP_DIR = Path(__file__).resolve().parents[2] / "app"


def test_start_explains_and_opens_studies(app, h):
    at = app
    intro = at.markdown[0].value
    assert intro.count(". ") + intro.endswith(".") == 3  # three sentences
    assert not h.errors(at)

    at.button(key="start.new").click().run()  # no name
    assert h.errors(at) == ["Start > New study: give the study a name (e.g. 'Office B, 2025')."]

    at.text_input(key="start.new_name").input("Office B").run()
    at.button(key="start.new").click().run()
    assert at.session_state[state.STUDY] == "Office B"
    assert at.session_state[state.SCENARIO].name == "Office B"
    assert "Study 'Office B' started" in h.texts(at)

    at.button(key="start.new").click().run()  # the same name again
    assert h.errors(at) == [
        "A study called 'Office B' exists already: reopen it or pick a new name."
    ]

    at.button(key="start.sample").click().run()
    assert at.session_state[state.STUDY] == "Sample study"
    assert "every page is filled in and can be run" in h.texts(at)
    at.button(key="start.sample_summer").click().run()
    assert at.session_state[state.STUDY] == "Summer sample study"
    summer = at.session_state[state.SCENARIO]
    assert summer.system.source and summer.control.prices.demand_charges
    assert any(z.cooling is not None for z in summer.model.zones.values())
    assert "The summer sample study is open" in h.texts(at)
    at.button(key="start.sample").click().run()
    assert at.session_state[state.STUDY] == "Sample study"

    at.selectbox(key="start.reopen_pick").select("Office B").run()
    at.button(key="start.reopen").click().run()
    assert at.session_state[state.STUDY] == "Office B"

    # A reload of this browser's page continues with the study it had open ...
    assert at.query_params[state.URL_STUDY] in ("Office B", ["Office B"])  # str or list by version
    again = h.new_session(reload_of=at)
    assert again.session_state[state.STUDY] == "Office B"
    assert again.session_state[state.SCENARIO].name == "Office B"
    # ... and a new browser session starts on Start with the list, whatever was saved last
    other = h.new_session()
    assert other.session_state[state.STUDY] is None and other.session_state[state.SCENARIO] is None
    assert other.query_params.get(state.URL_STUDY) in (None, [])
    listed = next(d.value for d in other.dataframe if "study" in d.value.columns)
    assert set(listed["study"]) >= {"Office B", "Sample study"}
    assert "No study is open" not in h.texts(other)  # Start is the page, not a complaint


def test_sample_study_fills_every_page(app, h):
    at = app
    at.button(key="start.sample").click().run()
    for page in ("site", "building", "emulator", "model", "control", "compare"):
        at.switch_page(f"views/{page}.py").run()
        assert not at.exception, page
        assert not h.errors(at), (page, h.errors(at))
    at.switch_page("views/site.py").run()
    assert {m.label: m.value for m in at.metric}["Time zone"] == "America/Chicago"
    assert h.figures(at), "the sample's weather is previewed"
    at.switch_page("views/control.py").run()
    assert at.radio(key="control.problem").value == "cost"  # the sample's problem


def test_pages_without_a_study_say_what_to_do(app):
    for page in ("site", "building", "emulator", "model", "control"):
        app.switch_page(f"views/{page}.py").run()
        assert not app.exception
        assert any("No study is open" in i.value for i in app.info), page


def test_epw_upload_sets_the_site_and_lists_issues(study, h):
    at = study
    values = {m.label: m.value for m in at.metric}
    # Chicago O'Hare, TMY3 header: 41.98 N, 87.92 W, zone of the station (published WMO 725300).
    assert values == {
        "Latitude [deg]": "41.980",
        "Longitude [deg]": "-87.920",
        "Time zone": "America/Chicago",
    }
    assert "missing values of" in h.texts(at)  # the reader's issues, in plain words
    assert f"at most {state.MAX_UPLOAD_MB} MB per file" in h.texts(at)
    assert state.MAX_UPLOAD_MB == 200  # the default of the setting (MPC_STUDIO_MAX_UPLOAD_MB)
    fig = h.figures(at)[0]
    assert fig["layout"]["xaxis2"]["title"]["text"] == "local time (America/Chicago)"
    assert {ax["title"]["text"] for k, ax in fig["layout"].items() if k.startswith("yaxis")} == {
        "[degC]",
        "[W/m2]",
    }
    # The dry-bulb trace is in degC: TMY3 January at O'Hare stays between -30 and +15 degC.
    tdry = h.trace(fig, "weaTDryBul")
    assert -30 < min(tdry) < max(tdry) < 15

    at.segmented_control(key="site.temp_unit").set_value("degF").run()
    fig = h.figures(at)[0]
    tdry_f = h.trace(fig, "weaTDryBul")
    # Same samples converted: F = C * 9/5 + 32 (float rounding only).
    assert abs(tdry_f[0] - (tdry[0] * 9 / 5 + 32)) < 1e-9
    assert not h.errors(at)


def test_bad_epw_gets_a_sentence_not_a_traceback(study, h):
    at = study
    h.upload(at, "site.epw", h.DATA / "not_an_epw.epw")
    assert len(h.errors(at)) == 1
    message = h.errors(at)[0]
    assert message.startswith("not_an_epw.epw")
    assert "Traceback" not in message and not at.exception
    # The study keeps its previous weather.
    assert at.session_state[state.SCENARIO].sources["weather"].original_name.endswith(".epw")
    assert at.session_state[state.SCENARIO].sources["weather"].original_name != "not_an_epw.epw"


def test_weather_csv_is_mapped_read_and_used(study, h):
    at = study
    path = h.DATA / "weather_small.csv"
    at.radio(key="site.kind").set_value("Weather CSV").run()
    h.upload(at, "site.csv", path)
    key = f"site.map.{h.sha12(path)}"
    # suggest_mapping pre-fills from the headers "Outdoor Temp (F)" and "GHI (W/m2)".
    assert at.selectbox(key=f"{key}.1.var").value == "weaTDryBul"
    assert at.selectbox(key=f"{key}.2.var").value == "weaHGloHor"
    assert at.selectbox(key=f"{key}.2.unit").value == "W/m2"
    at.selectbox(key=f"site.tz.{h.sha12(path)}").select("America/Chicago").run()
    assert not h.errors(at), h.errors(at)
    at.button(key="site.use_csv").click().run()
    sc = at.session_state[state.SCENARIO]
    assert sc.sources["weather"].kind == "csv"
    assert sc.sources["weather"].column_map["Outdoor Temp (F)"].variable == "weaTDryBul"
    fig = h.figures(at)[0]
    tdry = h.trace(fig, "weaTDryBul")
    # The file holds 20 + 8 sin(...) degF, i.e. 12..28 degF = -11.1..-2.2 degC.
    assert min(tdry) > -11.2 and max(tdry) < -2.1


def test_binary_and_epw_files_as_csv_get_sentences(study, h, chicago_epw):
    at = study
    at.radio(key="site.kind").set_value("Weather CSV").run()
    h.upload(at, "site.csv", h.DATA / "fmu_by_mistake.csv")
    assert h.errors(at) == [
        "fmu_by_mistake.csv: this is an FMU, not a table (expected a CSV, a workbook, Parquet, "
        "or a ZIP holding one CSV, found a ZIP archive with modelDescription.xml)"
    ]
    at.file_uploader(key="site.csv").set_value(
        ("weather.csv", chicago_epw.read_bytes(), "text/csv")
    )
    at.run()
    assert len(h.errors(at)) == 1
    assert h.errors(at)[0].startswith("weather.csv, line 1: this is an EPW weather file")
    assert not at.exception


def test_upload_limit_is_configured_as_stated():
    config = tomllib.loads((APP_DIR / ".streamlit" / "config.toml").read_text())
    assert config["server"]["maxUploadSize"] == state.MAX_UPLOAD_MB
    assert config["client"]["showErrorDetails"] == "none"


def test_widget_changes_do_not_reread_the_weather(app, h, chicago_epw, monkeypatch):
    import streamlit as st

    import core.exodata

    st.cache_data.clear()
    calls = []
    real = core.exodata.read_epw

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(core.exodata, "read_epw", counting)
    at = app
    at.text_input(key="start.new_name").input("Cache study")
    at.button(key="start.new").click().run()
    at.switch_page("views/site.py").run()
    h.upload(at, "site.epw", chicago_epw)
    first = len(calls)
    assert first >= 1
    at.segmented_control(key="site.temp_unit").set_value("degF").run()
    at.multiselect(key="site.cols").set_value(["weaTDryBul"]).run()
    at.switch_page("views/building.py").run()
    at.switch_page("views/site.py").run()
    assert len(calls) == first  # every rerun above used the cached frame
