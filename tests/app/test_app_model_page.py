"""The Model page keeps the study's model as it is when the user only looks at it."""

from __future__ import annotations

from app import state


def test_visiting_the_model_page_does_not_rewrite_the_model(study):
    at = study
    at.switch_page("views/model.py").run()
    at.selectbox(key="model.template").set_value("1R1C").run()
    at.selectbox(key="model.zone").set_value("hal").run()
    model = at.session_state[state.SCENARIO].model
    assert model.template == "1R1C" and model.options["zone"] == "hal"
    # leaving the page drops its widgets; coming back must not fall back to the first zone
    at.switch_page("views/start.py").run()
    at.switch_page("views/model.py").run()
    again = at.session_state[state.SCENARIO]
    assert again.model.options["zone"] == "hal"
    assert again.estimation.outputs == ["TZon_hal"]
    assert at.selectbox(key="model.zone").value == "hal"


def test_pages_show_any_valid_scenario_values(app, h):
    """Values the wizard would not offer (from JSON, the CLI or a sweep) still show, not crash."""
    at = app
    at.button(key="start.sample").click().run()
    sc = at.session_state[state.SCENARIO]
    at.session_state[state.SCENARIO] = sc.with_changes(
        {
            "control.prices.base": 12.0,
            "control.prices.unit": "cents/kWh",
            "control.horizon": "30min",
            "control.step": "15min",
            "loads.peak_w_m2": 250.0,
        }
    )
    for page in ("building", "control"):
        at.switch_page(f"views/{page}.py").run()
        assert not at.exception, page
        assert not h.errors(at), (page, h.errors(at))
    at.switch_page("views/building.py").run()
    assert any(n.label == "Base price" and n.value == 12.0 for n in at.number_input)
