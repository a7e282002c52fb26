"""Plants and seasonal comfort bands in the Scenario schema (issue 16)."""

from __future__ import annotations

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
