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


def test_a_run_snapshot_does_not_replace_the_edited_study(app, h, store_path):
    """A run saves its own Scenario in the project (a re-run of an old run does too); a reload
    must reopen what the user was editing, not that snapshot."""
    from core.store import Store

    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/control.py").run()
    next(n for n in at.number_input if n.label == "Horizon [h]").set_value(12.0)
    next(b for b in at.button if b.label == "Apply the settings").click().run()
    assert at.session_state[state.SCENARIO].control.horizon == 12 * 3600.0
    with Store(store_path) as store:
        # what core.scenario.run stores as a job starts, here the snapshot of an older run
        snapshot = at.session_state[state.SCENARIO].with_changes({"control.horizon": "6h"})
        store.save_scenario(snapshot, project="Sample study")
    again = h.new_session(reload_of=at)
    assert again.session_state[state.STUDY] == "Sample study"
    assert again.session_state[state.SCENARIO].control.horizon == 12 * 3600.0


def test_loads_tab_says_what_the_runs_use(app, h):
    at = app
    at.button(key="start.sample").click().run()
    sc = at.session_state[state.SCENARIO]
    at.session_state[state.SCENARIO] = sc.with_changes(
        {
            "sources.loads": {
                "kind": "csv",
                "path": "gains.csv",
                "original_name": "gains.csv",
                "column_map": {"West": {"variable": "intConGai_wes", "unit": "W"}},
            },
            "loads.kind": "source",
            "loads.source": "loads",
        }
    )
    at.switch_page("views/building.py").run()
    assert at.radio(key="building.loads_how").value == "Upload a CSV"
    assert "The runs use the uploaded gains (gains.csv)." in h.texts(at)
    at.session_state[state.SCENARIO] = sc.with_changes({"loads.kind": "none"})
    at.switch_page("views/start.py").run()
    at.switch_page("views/building.py").run()
    assert at.radio(key="building.loads_how").value == "Office schedule"
    assert "The runs use no internal gains" in h.texts(at)
