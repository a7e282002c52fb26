"""The study steps: CSV loads give the same inputs as the office profile they were written from."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from core.scenario import Scenario, resolve_inputs
from core.scenario import inputs as ins


def test_csv_loads_match_the_office_profile(tiny_scenario):
    inputs = resolve_inputs(tiny_scenario)
    weather, meta = ins.read_weather(tiny_scenario, inputs)
    site = ins.site_of(tiny_scenario, meta)
    grid = ins.study_grid(tiny_scenario, site["tz"])
    office = ins.exogenous(tiny_scenario, weather, site, grid)
    gains = office.filter(regex="^int")
    # write the same gains as a CSV a user might bring: local wall-clock times, kW
    local = gains.tz_convert(site["tz"]).tz_localize(None) / 1000.0
    text = io.StringIO()
    local.rename_axis("Time").to_csv(text, date_format="%Y-%m-%d %H:%M", float_format="%.12g")
    column_map = {c: {"variable": c, "unit": "kW"} for c in gains.columns}
    csv_scenario = tiny_scenario.with_changes(
        {
            "sources.loads": {"kind": "csv", "path": "loads.csv", "column_map": column_map},
            "loads.kind": "source",
            "loads.source": "loads",
        }
    )
    csv_inputs = dict(inputs, loads=text.getvalue().encode())
    from_csv = ins.exogenous(csv_scenario, weather, site, grid, csv_inputs)
    # same instants after the local -> UTC conversion, same watts after kW -> W (12 digits kept)
    pd.testing.assert_index_equal(from_csv.index, office.index)
    np.testing.assert_allclose(
        from_csv[gains.columns].to_numpy(), gains.to_numpy(), rtol=1e-10, atol=1e-9
    )


def test_csv_gains_per_floor_area_use_the_studys_zone_areas(tiny_scenario):
    """MPCPy-style gain files in W/m2 (or W/ft2): each column times its zone's floor area
    (``loads.zone_areas``) gives the same watts as the office profile, to 12 digits."""
    inputs = resolve_inputs(tiny_scenario)
    weather, meta = ins.read_weather(tiny_scenario, inputs)
    site = ins.site_of(tiny_scenario, meta)
    grid = ins.study_grid(tiny_scenario, site["tz"])
    office = ins.exogenous(tiny_scenario, weather, site, grid)
    gains = office.filter(regex="^int")
    areas = ins.floor_areas(tiny_scenario)
    per_m2 = gains.copy()
    for col in gains.columns:
        per_m2[col] = gains[col] / areas[col.split("_", 1)[1]]
    units = {c: ("W/m2" if i % 2 == 0 else "W/ft2") for i, c in enumerate(gains.columns)}
    for col, unit in units.items():  # W/ft2 = W/m2 * 0.09290304 m2/ft2
        if unit == "W/ft2":
            per_m2[col] = per_m2[col] * 0.09290304
    local = per_m2.tz_convert(site["tz"]).tz_localize(None)
    text = io.StringIO()
    local.rename_axis("Time").to_csv(text, date_format="%Y-%m-%d %H:%M", float_format="%.15g")
    column_map = {c: {"variable": c, "unit": units[c]} for c in gains.columns}
    csv_scenario = tiny_scenario.with_changes(
        {
            "sources.loads": {"kind": "csv", "path": "loads.csv", "column_map": column_map},
            "loads.kind": "source",
            "loads.source": "loads",
        }
    )
    csv_inputs = dict(inputs, loads=text.getvalue().encode())
    from_csv = ins.exogenous(csv_scenario, weather, site, grid, csv_inputs)
    np.testing.assert_allclose(
        from_csv[gains.columns].to_numpy(), gains.to_numpy(), rtol=1e-10, atol=1e-9
    )


def test_comfort_weight_is_per_kelvin_hour_in_the_objectives_unit(tiny_scenario):
    """``soft_weight`` 3.6 means $3.60, 3.6 kWh or 3.6 kW per K.h, whatever the problem kind."""
    comfort = {"occupied": [22.0, 25.0], "unoccupied": [16.0, 30.0], "soft_weight": 3.6}
    expected = {  # by hand: per K.h -> per K.s divides by 3600; kWh -> J and kW -> W times 1e3/3.6e6
        "cost": 3.6 / 3600.0,  # $/(K.s)
        "cost_demand": 3.6 / 3600.0,  # $/(K.s)
        "energy": 3.6 * 3.6e6 / 3600.0,  # J/(K.s)
        "peak": 3.6 * 1000.0 / 3600.0,  # W/(K.s)
    }
    for kind, want in expected.items():
        s = tiny_scenario.with_changes({"control.comfort": comfort, "control.problem": kind})
        assert ins.comfort_weight(s) == pytest.approx(want, rel=1e-12), kind
        grid = pd.date_range("2026-01-05", periods=4, freq="1h", tz="UTC")
        soft = ins.constraints(s, ins.comfort(s, grid, "UTC"))
        assert soft and all(c.kind in ("sGTE", "sLTE") for c in soft)
        assert all(c.weight == pytest.approx(want, rel=1e-12) for c in soft)
    hard = tiny_scenario.with_changes({"control.comfort": dict(comfort, soft_weight=None)})
    assert ins.comfort_weight(hard) is None


def test_a_missing_parameter_file_is_a_sentence_not_a_key_error(tiny_scenario):
    from core.errors import ScenarioError

    s = tiny_scenario.with_changes(
        {
            "sources.params": {"kind": "parameters", "path": "params.csv"},
            "model.parameters_source": "params",
        }
    )
    with pytest.raises(ScenarioError, match=r"model\.parameters_source: the parameter table"):
        ins.build_model(s, {})


def test_an_fmu_input_can_be_left_at_its_start_value(tiny_scenario, tmp_path):
    """``None`` in ``system.inputs_map`` reaches FMUSystem, which then feeds that input nothing."""
    s = tiny_scenario.with_changes({"system.inputs_map": {"weaTBlaSky": None}})
    assert Scenario.from_json(s.to_json()).system.inputs_map == {"weaTBlaSky": None}
    inputs = resolve_inputs(s)
    site = ins.site_of(s, ins.read_weather(s, inputs)[1])
    with ins.build_system(s, inputs, tmp_path, site) as system:
        assert system.inputs_map == {"weaTBlaSky": None}
