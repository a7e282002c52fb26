"""Plants and seasonal comfort bands in the Scenario schema (issue 16)."""

from __future__ import annotations

import pandas as pd
import pytest

from core.errors import ScenarioError
from core.scenario import Scenario


def _study(zone_spec: dict, comfort: dict | None = None) -> dict:
    data = {
        "name": "cooling",
        "system": {"zones": ["a"]},
        "model": {"zones": {"a": zone_spec}},
    }
    if comfort is not None:
        data["control"] = {"comfort": comfort}
    return data


def test_an_old_study_has_no_plants_and_one_band():
    sc = Scenario.from_json({"name": "old", "system": {"zones": ["a"]}})
    assert sc.control.comfort.summer is None
    spec = Scenario.from_json(_study({"heater_capacity": 2000})).model.zones["a"]
    assert spec.heating is None and spec.cooling is None and spec.simultaneous is False


def test_a_heat_pump_round_trips_through_json():
    hp = {"kind": "heat_pump", "capacity": 3000, "cop": {"points": [[20, 4.5], [35, 2.5]]}}
    sc = Scenario.from_json(
        _study({"heating": hp, "cooling": hp}, {"summer": {"months": [6, 7, 8]}})
    )
    again = Scenario.from_json(sc.to_json())
    assert again == sc
    assert again.model.zones["a"].cooling.cop.points == [(20.0, 4.5), (35.0, 2.5)]
    assert again.control.comfort.summer.months == [6, 7, 8]


@pytest.mark.parametrize(
    ("spec", "field", "words"),
    [
        ({"cooling": {"kind": "heat_pump"}}, "model.zones.a.cooling", "needs its 'cop'"),
        ({"cooling": {"kind": "resistance"}}, "model.zones.a", "cannot cool"),
        ({"heating": {"kind": "ideal", "capacity": -1}}, "model.zones.a.heating.capacity", ""),
        (
            {"heating": {"kind": "heat_pump", "cop": {"points": [[30, 3], [20, 4]]}}},
            "model.zones.a.heating.cop",
            "strictly increasing",
        ),
        (
            {"heating": {"kind": "heat_pump", "cop": {"points": [[0, 0]]}}},
            "model.zones.a.heating.cop",
            "above 0",
        ),
    ],
)
def test_a_bad_plant_names_its_field(spec, field, words):
    with pytest.raises(ScenarioError) as err:
        Scenario.from_json(_study(spec))
    assert field in str(err.value) and words in str(err.value)


def test_a_bad_summer_band_names_its_field():
    with pytest.raises(ScenarioError, match=r"control.comfort.summer.*months must be 1..12"):
        Scenario.from_json(_study({}, {"summer": {"months": [13]}}))
    with pytest.raises(ScenarioError, match=r"control.comfort.summer.*lower bound 27"):
        Scenario.from_json(_study({}, {"summer": {"occupied": [27, 24]}}))


def _two_zones():
    from core.scenario import edit

    sc = edit.new_study("summer")
    sc = edit.set_zones(sc, ["north", "south"])
    sc = edit.set_floor_area(sc, total_m2=80.0)
    hp = {"kind": "heat_pump", "capacity": 2500.0,
          "cop": {"points": [[68.0, 4.0], [95.0, 2.5]], "unit": "degF"}}  # fmt: skip
    sc = edit.set_plant(sc, "south", "cooling", hp)
    sc = edit.set_plant(sc, "south", "heating", {"kind": "resistance", "efficiency": 0.9,
                                                  "capacity": 1800.0})  # fmt: skip
    return edit.set_summer_comfort(sc, [6, 7, 8], (23.0, 26.0), (18.0, 30.0))


def test_plants_reach_the_model_in_base_units():
    from core.scenario import inputs as ins

    sc = _two_zones()
    model = ins.template_model(sc)
    assert "conCoo_south" in model.controls and "conCoo_north" not in model.controls
    curve, zone = model.power_curves["PCoo_south"]
    assert zone == "south"
    assert curve.temperatures == pytest.approx((293.15, 308.15))  # 68 and 95 degF
    # the zone reference of a cooling COP: the middle of the summer occupied band
    assert curve.zone_reference == pytest.approx(273.15 + 24.5)
    table = model.parameters["Value"]
    assert table["QCooMax_south"] == 2500.0
    assert table["QHeaMax_south"] == pytest.approx(1800.0 / 0.9)  # electric = thermal / eff
    assert table["etaHea_south"] == 0.9
    assert ins.cooled_zones(model) == ("south",)


def test_the_summer_band_applies_in_its_months_only():
    from core.scenario import inputs as ins

    sc = _two_zones()
    tz = "America/Chicago"
    grid = pd.DatetimeIndex(["2026-05-31 16:00", "2026-06-01 16:00"]).tz_localize(tz)
    band = ins.comfort(sc, grid.tz_convert("UTC"), tz)  # a Sunday in May, a Monday in June, 16:00 local
    assert band["TZonMax_north"].iloc[0] == pytest.approx(273.15 + 30.0)  # winter unoccupied
    assert band["TZonMin_north"].iloc[1] == pytest.approx(273.15 + 23.0)  # summer occupied
    assert band["TZonMax_south"].iloc[1] == pytest.approx(273.15 + 26.0)


def test_the_study_thermostat_cools_the_cooled_zones():
    from core.scenario import edit, stages
    from core.scenario import inputs as ins

    sc = _two_zones()
    model = ins.template_model(sc)
    grid = pd.date_range("2026-07-01", periods=4, freq="h", tz="UTC")
    band = ins.comfort(sc, grid, "UTC")
    therm = stages.thermostat(sc, band, model)
    assert therm.cooling_zones == ("south",) and therm.allow_simultaneous == ()
    sc = edit.set_plant(sc, "south", "cooling", sc.model.zones["south"].cooling,
                        simultaneous=True)  # fmt: skip
    assert stages.thermostat(sc, band, model).allow_simultaneous == ("south",)


def test_a_zone_term_in_the_cop_is_stated_as_an_approximation():
    from core.scenario import edit
    from core.scenario import inputs as ins

    sc = _two_zones()
    cop = {"points": [[20.0, 4.0]], "zone_slope": 0.1}
    sc = edit.set_plant(sc, "north", "cooling", {"kind": "heat_pump", "cop": cop})
    notes = ins.plant_notes(sc)
    assert len(notes) == 1 and "model.zones.north.cooling.cop.zone_slope" in notes[0]
    assert "nonlinear" in notes[0] and "zone reference" in notes[0]


def test_plants_on_a_template_with_its_own_heaters_are_refused_not_ignored():
    from core.scenario import edit
    from core.scenario import inputs as ins

    sc = edit.set_template(_two_zones(), "lbnl71t")
    with pytest.raises(ScenarioError, match=r"model.zones.south.*fixes its own heaters"):
        ins.template_model(sc)
