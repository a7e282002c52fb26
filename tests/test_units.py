"""Units: reference conversions from the issue and from published definitions."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import UnitError
from core.units import base_unit, check_quantity, convert, parse_unit, to_base

# (value, from, to, expected). Expected values are exact by definition (NIST SP 811) unless noted;
# tolerance 1e-6 relative covers the rounding of the published figures.
REFERENCE = [
    (20.0, "degC", "K", 293.15),
    (20.0, "degC", "degF", 68.0),
    (491.67, "degR", "K", 273.15),
    (1.0, "kW", "W", 1000.0),
    (1.0, "MW", "W", 1e6),
    (1.0, "Btuh", "W", 0.29307107),
    (1.0, "kBtuh", "W", 293.07107),
    (1.0, "hp", "W", 745.69987),
    (1.0, "kJ", "J", 1000.0),
    (1.0, "MJ", "J", 1e6),
    (1.0, "Btu", "J", 1055.05585),
    (1.0, "kBtu", "J", 1055055.85),
    (1.0, "Wh", "J", 3600.0),
    (1.0, "kWh", "J", 3.6e6),
    (1.0, "MWh", "J", 3.6e9),
    (1.0, "kW/m2", "W/m2", 1000.0),
    (1.0, "W/sf", "W/m2", 10.7639104),
    (1.0, "Btuh/sf", "W/m2", 3.15459075),
    (1.0, "Wh/m2", "J/m2", 3600.0),
    (1.0, "kWh/m2", "J/m2", 3.6e6),
    (1.0, "kBtu/sf", "J/m2", 11356526.7),
    (1.0, "kPa", "Pa", 1000.0),
    (1.0, "MPa", "Pa", 1e6),
    (1.0, "bar", "Pa", 1e5),
    (1.0, "inwg", "Pa", 249.0889),
    (1.0, "inHg", "Pa", 3386.389),
    (1.0, "psi", "Pa", 6894.7573),
    (1.0, "atm", "Pa", 101325.0),
    (50.0, "percent", "1", 0.5),
    (180.0, "deg", "rad", np.pi),
    (1.0, "min", "s", 60.0),
    (1.0, "h", "s", 3600.0),
    (1.0, "d", "s", 86400.0),
    (1.0, "cm", "m", 0.01),
    (1.0, "mm", "m", 0.001),
    (1.0, "km", "m", 1000.0),
    (1.0, "inch", "m", 0.0254),
    (1.0, "ft", "m", 0.3048),
    (1.0, "yd", "m", 0.9144),
    (1.0, "sf", "m2", 0.09290304),
    (1.0, "cf", "m3", 0.028316847),
    (1.0, "cfm", "m3/s", 0.00047194745),
    (1.0, "mph", "m/s", 0.44704),
    (36.0, "km/h", "m/s", 10.0),
    (1.0, "fc", "lx", 10.7639104),
    (1.0, "nt", "cd/m2", 1.0),
    (1.0, "$/kWh", "$/J", 1 / 3.6e6),
    (10.0, "cents/kWh", "$/kWh", 0.1),
    (1.0, "$/MWh", "$/kWh", 0.001),
    (1.0, "$/kW", "$/W", 0.001),
    (1.0, "$/MW", "$/W", 1e-6),
    (1.0, "kJ/(kg.K)", "J/(kg.K)", 1000.0),
    (1.0, "kJ/K", "J/K", 1000.0),
    (1.0, "kJ/(m2.K)", "J/(m2.K)", 1000.0),
    (1.0, "K/kW", "K/W", 0.001),
    (1.0, "(m2.K)/W", "(m2.K)/W", 1.0),
    (1.0, "W/(m2.K)", "W/(m2.K)", 1.0),
    (1.0, "g/cm3", "kg/m3", 1000.0),
    (1.0, "kg/s", "kg/s", 1.0),
]


@pytest.mark.parametrize(("value", "src", "dst", "expected"), REFERENCE)
def test_reference_conversions(value, src, dst, expected):
    assert convert(value, src, dst) == pytest.approx(expected, rel=1e-6)


def test_issue_reference_values():
    assert convert(20, "degC", "K") == pytest.approx(293.15, abs=1e-12)
    assert convert(20, "degC", "degF") == pytest.approx(68.0, abs=1e-9)
    out = convert(np.array([0, 5, 10, 15, 20]), "Btuh", "W")
    # Published values are rounded to 6 decimals, hence abs 1e-6.
    np.testing.assert_allclose(out, [0, 1.465355, 2.930711, 4.396066, 5.861421], atol=1e-6)


def test_series_keeps_index_and_name():
    idx = pd.date_range("2026-01-01", periods=3, freq="h", tz="UTC")
    s = pd.Series([32.0, 212.0, -40.0], index=idx, name="TemperatureF")
    out = convert(s, "degF", "degC")
    assert isinstance(out, pd.Series)
    assert out.name == "TemperatureF" and out.index.equals(idx)
    np.testing.assert_allclose(out.to_numpy(), [0.0, 100.0, -40.0], atol=1e-9)


def test_round_trip_arrays():
    x = np.linspace(-30, 40, 11)
    np.testing.assert_allclose(convert(convert(x, "degC", "degF"), "degF", "degC"), x, atol=1e-9)


@pytest.mark.parametrize(
    ("text", "base"),
    [("degF", "K"), ("Btuh", "W"), ("inHg", "Pa"), ("mph", "m/s"), ("percent", "1"),
     ("kWh", "J"), ("$/kWh", "$/J"), ("cents/kWh", "$/J"), ("W/sf", "W/m2"), ("°C", "K"),
     ("F", "K"), ("%", "1"), ("kBtuh", "W"), ("deg", "rad"), ("lx", "lx"), ("cd/m2", "cd/m2"),
     ("J/(kg.K)", "J/(kg.K)"), ("m²", "m2"), ("$/kW", "$/W")],
)  # fmt: skip
def test_user_strings_parse_to_base(text, base):
    assert base_unit(text) == base


def test_quantity_names_resolve():
    assert base_unit("temperature") == "K"
    assert base_unit("energy_price") == "$/J"


@pytest.mark.parametrize("bad", ["furlongz", "degQ", "kWhh", "??"])
def test_unknown_unit_is_a_clear_error(bad):
    with pytest.raises(UnitError, match="unknown unit"):
        parse_unit(bad)


def test_dimension_mismatch_is_a_clear_error():
    with pytest.raises(UnitError, match="cannot convert 'degC' to 'kW'"):
        convert(1.0, "degC", "kW")
    with pytest.raises(UnitError, match="does not measure temperature") as err:
        check_quantity("kW", "temperature", column="Temp")
    assert "column 'Temp'" in str(err.value)


def test_to_base_checks_quantity():
    values, unit = to_base(np.array([68.0]), "degF", "temperature")
    assert unit == "K"
    np.testing.assert_allclose(values, [293.15])
    with pytest.raises(UnitError):
        to_base(np.array([1.0]), "mph", "power")


def test_angles_and_ratios_do_not_mix():
    # pint gives both an empty dimension; converting degrees to percent would be silent nonsense
    with pytest.raises(UnitError, match="cannot convert 'deg' to 'percent'"):
        convert(90.0, "deg", "percent")
    assert convert(50.0, "percent", "1") == pytest.approx(0.5)
