"""The Model page keeps the study's model as it is when the user only looks at it."""

from __future__ import annotations

from app import state


def _button(at, label):
    return next(b for b in at.button if b.label == label)


def test_visiting_the_model_page_does_not_rewrite_the_model(blank_study, h):
    at = blank_study
    at.switch_page("views/model.py").run()
    # a new study has no zones: the page says where they come from and takes them typed
    assert "The study has no zones yet" in h.texts(at)
    at.text_input(key="model.zone_names").input("north-office, south-lab")
    _button(at, "Set the zones").click().run()
    assert at.session_state[state.SCENARIO].zones() == ["north-office", "south-lab"]
    at.selectbox(key="model.template").set_value("1R1C").run()
    at.selectbox(key="model.zone").set_value("south-lab").run()
    model = at.session_state[state.SCENARIO].model
    assert model.template == "1R1C" and model.options["zone"] == "south-lab"
    # leaving the page drops its widgets; coming back must not fall back to the first zone
    at.switch_page("views/start.py").run()
    at.switch_page("views/model.py").run()
    again = at.session_state[state.SCENARIO]
    assert again.model.options["zone"] == "south-lab"
    assert again.estimation.outputs == ["TZon_south-lab"]
    assert at.selectbox(key="model.zone").value == "south-lab"


def test_zone_properties_go_through_core_and_say_where_they_came_from(blank_study, h):
    at = blank_study
    at.switch_page("views/model.py").run()
    at.text_input(key="model.zone_names").input("north-office, south-lab")
    _button(at, "Set the zones").click().run()
    # the building's floor area once, split evenly over the zones
    at.number_input(key="model.total_area").set_value(300.0)
    at.button(key="model.split_area").click().run()
    sc = at.session_state[state.SCENARIO]
    assert sc.loads.zone_areas == {"north-office": 150.0, "south-lab": 150.0}
    assert "building floor area 300 m2 split evenly over the zones" in h.texts(at)
    # one zone's facades, windows, neighbour and heater; the other keeps what it had
    at.number_input(key="model.south-lab.area").set_value(120.0)
    at.selectbox(key="model.south-lab.walls").set_value("the facades picked here")
    at.multiselect(key="model.south-lab.faces").set_value(["Sou", "Wes"])
    at.number_input(key="model.south-lab.share").set_value(40.0)
    at.multiselect(key="model.south-lab.nbrs").set_value(["north-office"])
    at.number_input(key="model.south-lab.cap").set_value(3.5)
    _button(at, "Apply the zone properties").click().run()
    assert not h.errors(at), h.errors(at)
    sc = at.session_state[state.SCENARIO]
    lab, office = sc.model.zones["south-lab"], sc.model.zones["north-office"]
    assert [(f.orientation, f.window_share) for f in lab.facades] == [("Sou", 0.4), ("Wes", 0.4)]
    assert lab.heater_capacity == 3500.0 and lab.neighbours == ["north-office"]
    assert office.neighbours == ["south-lab"]  # the other side follows (core's rule)
    assert office.facades is None and office.heater_capacity is None
    assert sc.loads.zone_areas == {"north-office": 150.0, "south-lab": 120.0}
    assert sc.model.provenance["model.zones.south-lab.heater_capacity"] == "typed by the user"
    # a facade kind without a facade is a sentence naming the page and the zone
    at.selectbox(key="model.north-office.walls").set_value("the facades picked here")
    _button(at, "Apply the zone properties").click().run()
    assert any("Model > Zones and model properties > north-office" in e for e in h.errors(at))
    # the zone list: renaming drops the old zone's properties (core's rule), and says so
    at.text_input(key="model.zone_names").input("north-office, lab-2")
    _button(at, "Set the zones").click().run()
    assert at.session_state[state.SCENARIO].zones() == ["north-office", "lab-2"]
    assert "south-lab" not in at.session_state[state.SCENARIO].model.zones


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
