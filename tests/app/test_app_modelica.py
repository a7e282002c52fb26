"""The Model page takes a Modelica .mo beside the templates: an unsupported construct shows
its line; a good file shows its states, inputs, outputs and the path it takes. (The upload of
the sample's .mo through to MPC is walked in tests/browser/test_browser_modelica.py.)"""

from __future__ import annotations

from pathlib import Path

from app import state

MODELS = Path(__file__).resolve().parents[2] / "sample_data" / "models"
HEAT_PUMP = Path(__file__).resolve().parents[1] / "data" / "modelica" / "heat_pump.mo"


def test_the_model_page_reads_a_mo_and_names_the_line_of_what_it_refuses(app, h, tmp_path):
    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/model.py").run()
    at.selectbox(key="model.template").set_value("modelica").run()
    assert "Upload a .mo file" in h.texts(at)
    bad = tmp_path / "bad.mo"
    text = (MODELS / "lbnl71t.mo").read_text().replace(
        "equation\n", "equation\n  when time > 100 then\n  end when;\n"
    )
    bad.write_text(text)
    h.upload(at, "model.mo", bad)
    line = text.splitlines().index("  when time > 100 then") + 1
    assert any(f"bad.mo, line {line}: a 'when'" in e for e in h.errors(at)), h.errors(at)
    # a good (nonlinear) model: what it has, how it is wired, the path it takes
    h.upload(at, "model.mo", HEAT_PUMP)
    assert not h.errors(at), h.errors(at)
    sc = at.session_state[state.SCENARIO]
    assert sc.model.template == "modelica" and sc.model.source == "modelica"
    assert sc.sources["modelica"].original_name == "heat_pump.mo"
    text = h.texts(at)
    assert "The model is nonlinear" in text and "IPOPT" in text
    assert "`conHea_z1`" in text and "`weaTDryBul`" in text and "`PHea_z1`" in text
    assert "The model's zones (z1: its TZon_<zone> states) are not the study's" in text
    wiring = at.dataframe[0].value.set_index("Modelica")
    assert wiring.at["COP", "Role"] == "variable" and wiring.at["PHea_z1", "Line"] == 11
