"""The wizard's plants (Model page) and seasonal comfort bands (Control page), issue 16."""

from __future__ import annotations

from app import state


def _button(at, label):
    return next(b for b in at.button if b.label == label)


def _zones(at, names):
    at.switch_page("views/model.py").run()
    at.text_input(key="model.zone_names").input(names)
    _button(at, "Set the zones").click().run()
    at.number_input(key="model.total_area").set_value(100.0)
    at.button(key="model.split_area").click().run()


def test_a_heat_pump_with_its_cop_table_goes_through_core(blank_study, h):
    at = blank_study
    _zones(at, "north-office, south-lab")
    at.selectbox(key="model.plant.south-lab.ckind").set_value("heat_pump")
    at.number_input(key="model.plant.south-lab.ccap").set_value(4.0)
    at.selectbox(key="model.plant.south-lab.hkind").set_value("resistance")
    at.number_input(key="model.plant.south-lab.heff").set_value(90.0)
    _button(at, "Apply the plants").click().run()
    assert not h.errors(at), h.errors(at)
    lab = at.session_state[state.SCENARIO].model.zones["south-lab"]
    assert lab.cooling.kind == "heat_pump" and lab.cooling.capacity == 4000.0
    assert lab.cooling.cop.points == [(20.0, 5.0), (35.0, 3.0)]  # the table shown, in degC
    assert lab.heating.kind == "resistance" and lab.heating.efficiency == 0.9
    assert lab.simultaneous is False
    office = at.session_state[state.SCENARIO].model.zones.get("north-office")
    assert office is None or (office.cooling is None and office.heating is None)
    # the model built from it has the cooling signal and capacity (the parameter table)
    from core.scenario import inputs as ins

    model = ins.template_model(at.session_state[state.SCENARIO])
    assert "conCoo_south-lab" in model.controls and "conCoo_north-office" not in model.controls
    # back to "not cooled": the plant is removed
    at.selectbox(key="model.plant.south-lab.ckind").set_value("none")
    _button(at, "Apply the plants").click().run()
    assert at.session_state[state.SCENARIO].model.zones["south-lab"].cooling is None


def test_summer_and_winter_bands_on_the_control_page(blank_study, h):
    at = blank_study
    _zones(at, "z1")
    at.switch_page("views/control.py").run()
    assert not h.errors(at), h.errors(at)
    at.checkbox(key="control.season.summer.on").check()
    at.multiselect(key="control.season.summer.months").set_value([6, 7, 8])
    at.number_input(key="control.season.summer.occ.lo").set_value(23.5)
    at.number_input(key="control.season.summer.occ.hi").set_value(26.5)
    at.number_input(key="control.season.winter.occ.lo").set_value(21.0)
    _button(at, "Apply the seasons").click().run()
    assert not h.errors(at), h.errors(at)
    comfort = at.session_state[state.SCENARIO].control.comfort
    assert comfort.summer.months == [6, 7, 8]
    assert comfort.summer.occupied == (23.5, 26.5)
    assert comfort.occupied[0] == 21.0
    assert "in Jun, Jul, Aug 23.5-26.5 degC occupied" in h.texts(at)
    # a summer band upside down is core's sentence
    at.number_input(key="control.season.summer.occ.lo").set_value(27.0)
    _button(at, "Apply the seasons").click().run()
    assert any("control.comfort.summer" in e for e in h.errors(at)), h.errors(at)
    # and off again: one band all year
    at.checkbox(key="control.season.summer.on").uncheck()
    at.number_input(key="control.season.summer.occ.lo").set_value(23.0)
    _button(at, "Apply the seasons").click().run()
    assert at.session_state[state.SCENARIO].control.comfort.summer is None
