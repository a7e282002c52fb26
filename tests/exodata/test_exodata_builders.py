"""Office loads, time-of-use prices, demand charges, constraints and comfort bands."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import (
    Constraint,
    DemandCharge,
    comfort_band,
    comfort_constraints,
    office_loads,
    time_of_use,
)
from core.exodata.loads import OFFICE_WEEKDAY, OFFICE_WEEKEND

TZ = "America/Chicago"


def _year(year=2023, freq="1h"):
    return pd.date_range(f"{year}-01-01", f"{year + 1}-01-01", freq=freq, tz=TZ, inclusive="left")


def test_office_loads_weekly_energy_analytic():
    """One local week, hourly: energy = (5 sum(weekday) + 48 weekend) * peak * area * 1 h."""
    idx = pd.date_range("2023-01-02", periods=7 * 24, freq="1h", tz=TZ).tz_convert("UTC")
    loads = office_loads(idx, {"wes": 100.0, "eas": 50.0}, peak_w_m2=20.0, tz=TZ)
    assert list(loads.columns) == [
        f"{s}_{z}" for z in ("wes", "eas") for s in ("intConGai", "intRadGai", "intLatGai")
    ]
    total_wes = loads.filter(like="_wes").sum(axis=1)
    expected = (5 * sum(OFFICE_WEEKDAY) + 48 * OFFICE_WEEKEND) * 20.0 * 100.0
    assert total_wes.sum() == pytest.approx(expected, rel=1e-12)
    # split 40/40/20 and area scaling
    assert loads["intLatGai_wes"].sum() == pytest.approx(0.2 * expected)
    np.testing.assert_allclose(loads["intConGai_eas"], loads["intConGai_wes"] / 2)


def test_office_loads_follow_local_clock_across_dst():
    """10:00 local on a Monday is 16:00 UTC in January (CST) and 15:00 UTC in July (CDT)."""
    idx = pd.DatetimeIndex(
        ["2023-01-09 16:00", "2023-07-10 15:00", "2023-07-10 16:00", "2023-07-15 15:00"], tz="UTC"
    )
    loads = office_loads(idx, {"hal": 10.0}, peak_w_m2=10.0, split=(1, 0, 0), tz=TZ)
    got = loads["intConGai_hal"].to_numpy()
    np.testing.assert_allclose(got, [90.0, 90.0, 90.0, 10.0])  # Sat 15 July: weekend 0.1


def test_office_loads_errors():
    idx = pd.date_range("2023-01-01", periods=3, freq="1h", tz="UTC")
    with pytest.raises(DataError, match="split"):
        office_loads(idx, {"a": 1.0}, split=(0.5, 0.5, 0.5))
    with pytest.raises(DataError, match="positive"):
        office_loads(idx, {"a": -1.0})
    with pytest.raises(DataError, match="time zone"):
        office_loads(idx.tz_localize(None), {"a": 1.0})
    with pytest.raises(DataError, match="unknown time zone"):
        office_loads(idx, {"a": 1.0}, tz="Mars/Olympus")


def test_time_of_use_counts_over_a_year_with_dst():
    """x5 from 18:00 to 21:00 local: exactly 3 h a day, 365 days, DST days included."""
    idx = _year().tz_convert("UTC")
    base = 0.10 / 3.6e6  # 10 c/kWh in $/J
    price = time_of_use(idx, base, [(18, 21, 5)], TZ)["price"]
    peak = price > base * 1.5
    assert peak.sum() == 365 * 3
    local = price.index[peak.to_numpy()].tz_convert(TZ)
    assert set(local.hour) == {18, 19, 20}
    assert price[peak].unique() == pytest.approx([5 * base])
    # night window across midnight
    night = time_of_use(idx, base, [(22, 6, 0.5)], TZ)["price"]
    assert (night < base).sum() == 365 * 8


def test_time_of_use_weekdays_and_errors():
    idx = pd.date_range("2023-01-02", periods=7 * 24, freq="1h", tz=TZ).tz_convert("UTC")
    price = time_of_use(idx, 1.0, [(18, 21, 5)], TZ, weekdays_only=True)["price"]
    assert (price == 5).sum() == 5 * 3
    with pytest.raises(DataError, match="out of range"):
        time_of_use(idx, 1.0, [(18, 25, 5)], TZ)
    with pytest.raises(DataError, match="malformed"):
        time_of_use(idx, 1.0, [(18, 21)], TZ)


def test_demand_charge_peak_inside_its_period():
    idx = pd.date_range("2023-07-10", periods=24, freq="1h", tz=TZ).tz_convert("UTC")
    power = pd.Series(1000.0, index=idx)
    power.iloc[3] = 9000.0  # 03:00 local: outside 12-18
    power.iloc[14] = 4000.0  # 14:00 local: inside
    dc = DemandCharge(price=0.015, start_hour=12, end_hour=18, tz=TZ, name="on-peak")
    assert dc.active(idx).sum() == 6
    assert dc.cost(power) == pytest.approx(0.015 * 4000.0)
    with pytest.raises(DataError, match="price"):
        DemandCharge(price=-1.0)


def test_constraint_validation():
    idx = pd.date_range("2023-01-01", periods=4, freq="1h", tz="UTC")
    c = Constraint("TZon_wes", "GTE", 293.15)
    np.testing.assert_allclose(c.values_on(idx), 293.15)
    s = Constraint("TZon_wes", "sLTE", pd.Series([300.0] * 4, index=idx), weight=2.0)
    assert s.soft
    with pytest.raises(DataError, match="horizon"):
        s.values_on(pd.date_range("2023-01-01", periods=6, freq="1h", tz="UTC"))
    with pytest.raises(DataError, match="unknown constraint kind"):
        Constraint("TZon_wes", "between", 1.0)
    with pytest.raises(DataError, match="weight"):
        Constraint("TZon_wes", "sGTE", 1.0)
    with pytest.raises(DataError, match="needs a value"):
        Constraint("TZon_wes", "final")
    with pytest.raises(DataError, match="time zone"):
        Constraint("TZon_wes", "GTE", pd.Series([1.0], index=pd.DatetimeIndex(["2023-01-01"])))
    assert Constraint("TZon_wes", "cyclic").value is None
    assert Constraint("conHea_wes", "dLTE", 1 / 3600).kind == "dLTE"


def test_comfort_band_and_constraints():
    idx = pd.date_range("2023-01-02", periods=7 * 24, freq="1h", tz=TZ).tz_convert("UTC")
    band = comfort_band(idx, ["wes", "eas"], (294.15, 297.15), (288.15, 303.15), (8, 18), TZ)
    assert list(band.columns) == ["TZonMin_wes", "TZonMax_wes", "TZonMin_eas", "TZonMax_eas"]
    occupied = band["TZonMin_wes"] == 294.15
    assert occupied.sum() == 5 * 10  # Mon-Fri, 08:00-18:00 local
    assert set(band.index[occupied.to_numpy()].tz_convert(TZ).hour) == set(range(8, 18))
    hard = comfort_constraints(band)
    assert [(c.variable, c.kind) for c in hard] == [
        ("TZon_wes", "GTE"),
        ("TZon_wes", "LTE"),
        ("TZon_eas", "GTE"),
        ("TZon_eas", "LTE"),
    ]
    soft = comfort_constraints(band, soft_weight=100.0)
    assert {c.kind for c in soft} == {"sGTE", "sLTE"} and soft[0].weight == 100.0
    np.testing.assert_allclose(soft[1].values_on(idx), band["TZonMax_wes"])
    with pytest.raises(DataError, match="invalid"):
        comfort_band(idx, ["wes"], occupied=(297.0, 294.0))
    with pytest.raises(DataError):
        comfort_constraints(band.rename(columns={"TZonMin_wes": "foo"}))
    # schedule as a boolean Series
    mask = pd.Series(False, index=idx)
    mask.iloc[:5] = True
    custom = comfort_band(idx, ["hal"], schedule=mask)
    assert (custom["TZonMin_hal"] == 294.15).sum() == 5
