"""Internal gains per floor area (MPCPy's W/m2 gain files) map through the zone floor areas."""

from __future__ import annotations

import io

import numpy as np
import pytest

from core.errors import DataError
from core.exodata import read_internal_loads

CSV = "Time,intCon_a,intRad_a,intCon_b\n2026-01-05 00:00,2.0,1.0,0.5\n2026-01-05 01:00,4.0,1.5,0.0\n"


def test_w_per_m2_and_w_per_ft2_become_watts():
    cmap = {
        "intCon_a": ("intConGai_a", "W/m2"),
        "intRad_a": ("intRadGai_a", "W/ft2"),
        "intCon_b": ("intConGai_b", "W"),  # already a power: no area needed
    }
    frame, meta = read_internal_loads(io.StringIO(CSV), cmap, zone_areas={"a": 12.5}, tz="UTC")
    np.testing.assert_allclose(frame["intConGai_a"], [25.0, 50.0])  # 2 and 4 W/m2 x 12.5 m2
    # 1 ft2 = 0.09290304 m2 exactly, so 1 W/ft2 = 10.7639 W/m2
    np.testing.assert_allclose(frame["intRadGai_a"], np.array([1.0, 1.5]) / 0.09290304 * 12.5)
    np.testing.assert_allclose(frame["intConGai_b"], [0.5, 0.0])
    assert "intCon_a" not in frame.columns
    assert meta["per_area"]["intCon_a"] == {
        "variable": "intConGai_a", "unit": "W/m2", "area_m2": 12.5,
    }  # fmt: skip


def test_a_per_area_column_without_its_zone_area_names_the_column():
    cmap = {"intCon_a": ("intConGai_a", "W/m2")}
    with pytest.raises(DataError, match=r"intCon_a.*floor area of zone 'a'"):
        read_internal_loads(io.StringIO(CSV), cmap, tz="UTC")
    with pytest.raises(DataError, match="zone_areas with 'a'"):
        read_internal_loads(io.StringIO(CSV), cmap, zone_areas={"b": 3.0}, tz="UTC")
    with pytest.raises(DataError, match="must be positive"):
        read_internal_loads(io.StringIO(CSV), cmap, zone_areas={"a": 0.0}, tz="UTC")
