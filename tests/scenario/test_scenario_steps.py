"""The study steps: CSV loads give the same inputs as the office profile they were written from."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd

from core.scenario import resolve_inputs, steps


def test_csv_loads_match_the_office_profile(tiny_scenario):
    inputs = resolve_inputs(tiny_scenario)
    weather, meta = steps.read_weather(tiny_scenario, inputs)
    site = steps.site_of(tiny_scenario, meta)
    grid = steps.study_grid(tiny_scenario, site["tz"])
    office = steps.exogenous(tiny_scenario, weather, site, grid)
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
    from_csv = steps.exogenous(csv_scenario, weather, site, grid, csv_inputs)
    # same instants after the local -> UTC conversion, same watts after kW -> W (12 digits kept)
    pd.testing.assert_index_equal(from_csv.index, office.index)
    np.testing.assert_allclose(
        from_csv[gains.columns].to_numpy(), gains.to_numpy(), rtol=1e-10, atol=1e-9
    )
