"""The Model page takes a Modelica .mo beside the templates: what it shows, the wiring, the
errors with their line."""

from __future__ import annotations

from pathlib import Path

from app import state

MODELS = Path(__file__).resolve().parents[2] / "sample_data" / "models"
HEAT_PUMP = Path(__file__).resolve().parents[1] / "data" / "modelica" / "heat_pump.mo"


def test_uploading_the_sample_mo_makes_it_the_model(app, h, tmp_path):
    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/model.py").run()
    at.selectbox(key="model.template").set_value("modelica").run()
    assert "Upload a .mo file" in h.texts(at)
    h.upload(at, "model.mo", MODELS / "lbnl71t.mo")
    h.upload(at, "model.mo_params", MODELS / "lbnl71t_parameters.csv")
    assert not h.errors(at), h.errors(at)
    sc = at.session_state[state.SCENARIO]
    assert sc.model.template == "modelica" and sc.sources["modelica"].original_name == "lbnl71t.mo"
    assert sc.model.parameters_source == "modelica_parameters"
    text = h.texts(at)
    assert "linear in its states and inputs" in text and "`TWal_wes`" in text
    assert "`conHea_hal`" in text and "`PTot`" in text
    wiring = at.dataframe[0].value
    assert set(wiring["Role"]) >= {"state", "control", "disturbance", "output", "parameter"}
    # a nonlinear model is said to run through IPOPT
    h.upload(at, "model.mo", HEAT_PUMP)
    assert "nonlinear" in h.texts(at)


def test_an_unsupported_construct_shows_its_line(app, h, tmp_path):
    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/model.py").run()
    at.selectbox(key="model.template").set_value("modelica").run()
    bad = tmp_path / "bad.mo"
    text = (MODELS / "lbnl71t.mo").read_text().replace(
        "equation\n", "equation\n  when time > 100 then\n  end when;\n"
    )
    bad.write_text(text)
    h.upload(at, "model.mo", bad)
    line = text.splitlines().index("  when time > 100 then") + 1
    assert any(f"bad.mo, line {line}: a 'when'" in e for e in h.errors(at)), h.errors(at)
