"""BOPTEST KPIs against exact integrals of known piecewise signals, computed by hand.

Conventions (core.control.kpis): a power sample is the power held over the interval ending at
it; prices, emission factors and comfort bounds hold from their own time stamps; temperatures
are linear between samples. Each expected value below is the exact integral of those signals,
so the tolerance is float rounding (1e-9 relative).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import kpis, peak_15min, thermal_discomfort, window_means
from core.errors import DataError
from core.exodata import DemandCharge

J_PER_KWH = 3.6e6
T0 = pd.Timestamp("2017-01-02 00:00", tz="UTC")
EXACT = 1e-9


def _frame():
    idx = pd.date_range(T0, periods=3, freq="30min")
    return pd.DataFrame(
        {
            "TZon_a": [292.0, 293.0, 296.0],
            "TZon_b": [294.0, 294.0, 294.0],
            "PTot": [1000.0, 2000.0, 3000.0],
        },
        index=idx,
    )


def _band(index):
    return pd.DataFrame(
        {"TZonMin_a": 293.0, "TZonMax_a": 295.0, "TZonMin_b": 293.0, "TZonMax_b": 295.0},
        index=index,
    )


def test_kpis_by_hand():
    f = _frame()
    price = pd.Series([0.1, 0.3, 0.3], index=f.index) / J_PER_KWH  # [$/J], held
    out = kpis(
        f,
        _band(f.index),
        price,
        area=10.0,
        emission_factor=0.5 / J_PER_KWH,
        step=900.0,
        control_times=[1.0, 3.0],
    )
    # zone a: below 293 K from 1 K to 0 over the first half hour (triangle 0.25 K.h), then
    # 293 -> 296 K crosses 295 K two thirds in: a triangle of 1 K over 10 min (1/12 K.h)
    assert thermal_discomfort(f, _band(f.index)) == {
        "a": pytest.approx(0.25 + 1 / 12, rel=EXACT),
        "b": 0.0,
    }
    assert out["tdis_tot"] == pytest.approx((0.25 + 1 / 12) / 2, rel=EXACT)  # per zone
    # held power: 2 kW over the first half hour, 3 kW over the second = 2.5 kWh over 10 m2
    assert out["ener_tot"] == pytest.approx(0.25, rel=EXACT)
    # cost: 1 kWh at 0.1 $/kWh + 1.5 kWh at 0.3 $/kWh = 0.55 $ over 10 m2
    assert out["cost_tot"] == pytest.approx(0.055, rel=EXACT)
    assert out["emis_tot"] == pytest.approx(0.125, rel=EXACT)  # 2.5 kWh * 0.5 kg/kWh / 10 m2
    # 15-min windows from the start: 2, 2, 3, 3 kW
    assert out["pele_tot"] == pytest.approx(0.3, rel=EXACT)
    assert out["time_rat"] == pytest.approx(2.0 / 900.0)  # BOPTEST's name
    assert "time_rat_tot" not in out
    assert out["coverage"] == 1.0


def _held_run(record_s: float) -> pd.DataFrame:
    """Power held at 1, 3, 0, 2 kW over four 30-min control steps, recorded every
    ``record_s`` (each sample the power just before it)."""
    idx = pd.date_range(T0, T0 + pd.Timedelta("2h"), freq=pd.Timedelta(seconds=record_s))
    k = np.minimum(((idx - T0).total_seconds().to_numpy() - 1e-6) // 1800, 3).astype(int)
    power = np.array([1000.0, 3000.0, 0.0, 2000.0])[np.maximum(k, 0)]
    return pd.DataFrame({"PTot": power}, index=idx)


@pytest.mark.parametrize("record_s", [30.0, 60.0, 600.0, 1800.0])
def test_held_power_and_price_are_exact_on_any_record(record_s):
    # a tariff step at 00:45 and 01:05 (between the coarse samples) and an emission step at
    # 01:20: each record interval is split where they change, so every record gives the same
    # exact integral
    price = pd.Series(
        [0.1, 0.5, 0.2, 0.2], index=T0 + pd.to_timedelta(["0min", "45min", "65min", "120min"])
    ) / J_PER_KWH  # fmt: skip
    factor = pd.Series(
        [0.4, 0.8, 0.8], index=T0 + pd.to_timedelta(["0min", "80min", "120min"])
    ) / J_PER_KWH  # fmt: skip
    out = kpis(_held_run(record_s), prices=price, emission_factor=factor, area=2.0)
    # energy: (1 + 3 + 0 + 2) kW * 0.5 h = 3 kWh over 2 m2
    assert out["ener_tot"] == pytest.approx(1.5, rel=EXACT)
    # cost: 1 kW x 0.5 h x 0.1 + 3 kW x (0.25 h x 0.1 + 0.25 h x 0.5) + 0 + 2 kW x 0.5 h x 0.2
    cost = 0.05 + 3 * (0.025 + 0.125) + 0.2
    assert out["cost_tot"] == pytest.approx(cost / 2.0, rel=EXACT)
    # emissions: 2 kWh before 01:00 at 0.4 kg/kWh, 1 kWh from 01:30 at 0.8 (none in between)
    emis = (0.5 + 1.5) * 0.4 + 2 * 0.5 * 0.8
    assert out["emis_tot"] == pytest.approx(emis / 2.0, rel=EXACT)
    # the 15-min windows of 3 kW held from 00:30 to 01:00
    assert out["pele_tot"] == pytest.approx(1.5, rel=EXACT)


def test_band_change_between_samples_and_crossings_are_exact():
    # temperature linear 293 -> 297 K over one hour (one interval); the upper bound steps from
    # 298 K to 295 K at 00:30 (between the samples): above it from 00:30 (T = 295 K, deviation
    # 0) to 01:00 (deviation 2 K) -> 0.5 * 2 K * 0.5 h = 0.5 K.h; the lower bound 294 K is
    # crossed at 00:15: below by 1 K -> 0 over a quarter hour = 0.125 K.h
    idx = pd.DatetimeIndex([T0, T0 + pd.Timedelta("1h")])
    frame = pd.DataFrame({"TZon_z": [293.0, 297.0], "PTot": [0.0, 0.0]}, index=idx)
    band = pd.DataFrame(
        {"TZonMin_z": [294.0, 294.0, 294.0], "TZonMax_z": [298.0, 295.0, 295.0]},
        index=T0 + pd.to_timedelta(["0min", "30min", "60min"]),
    )
    assert thermal_discomfort(frame, band)["z"] == pytest.approx(0.125 + 0.5, rel=EXACT)


def _constant(column: str, value: float) -> pd.DataFrame:
    """A bound held at ``value`` over the two hours of :func:`_held_run`."""
    return pd.DataFrame({column: [value, value]}, index=[T0, T0 + pd.Timedelta("2h")])


def test_gaps_and_nans_are_refused_or_counted_never_bridged():
    f = _held_run(60.0).assign(TZon_z=294.0)
    f.iloc[10, f.columns.get_loc("PTot")] = np.nan
    with pytest.raises(DataError, match=r"missing \(NaN\) sample between .*00:09.*00:10"):
        kpis(f)
    out = kpis(f, allow_gaps=True)
    # the one unknown minute (00:09 to 00:10, 1 kW) is left out, not bridged
    assert out["coverage"] == pytest.approx(119 / 120, rel=EXACT)
    assert out["ener_tot"] == pytest.approx(3.0 - 1.0 / 60, rel=EXACT)
    # a record with a hole: 10 minutes missing at 60-s sampling
    holed = _held_run(60.0).drop(_held_run(60.0).index[31:40]).assign(TZon_z=294.0)
    with pytest.raises(DataError, match="gap between"):
        kpis(holed, _constant("TZonMin_z", 293.0))
    out = kpis(holed, allow_gaps=True)
    assert out["coverage"] == pytest.approx(1 - 10 / 120, rel=EXACT)
    # a temperature NaN counts against the discomfort's coverage only
    hot = _held_run(60.0).assign(TZon_z=300.0)
    hot.iloc[5, hot.columns.get_loc("TZon_z")] = np.nan
    band = _constant("TZonMax_z", 298.0)
    with pytest.raises(DataError, match="TZon_z"):
        kpis(hot, band)
    out = kpis(hot, band, allow_gaps=True)
    # 2 K too warm over the known 118 of 120 minutes
    assert out["tdis_tot"] == pytest.approx(2.0 * 118 / 60, rel=EXACT)
    assert out["coverage"] == pytest.approx(118 / 120, rel=EXACT)


def test_peak_windows_count_from_the_start_or_on_the_clock():
    start = T0 + pd.Timedelta("5min")
    idx = pd.date_range(start, periods=31, freq="1min")
    power = pd.Series(0.0, index=idx)
    power.iloc[11:21] = 9000.0  # held 00:15 to 00:25 (samples 00:16 ... 00:25)
    # from the start: windows 00:05-00:20 (5 of 15 min at 9 kW) and 00:20-00:35 (5 of 15)
    assert peak_15min(power) == pytest.approx(3000.0, rel=EXACT)
    # clock quarter hours: 00:15-00:30 holds all 10 minutes
    assert peak_15min(power, origin="clock") == pytest.approx(6000.0, rel=EXACT)
    means = window_means(power)
    assert means.index[0] == start and len(means) == 2


def test_power_from_zone_heaters_and_missing_inputs():
    f = _frame().drop(columns="PTot")
    f["PHea_a"] = [500.0, 1000.0, 1500.0]
    f["PHea_b"] = [500.0, 1000.0, 1500.0]
    out = kpis(f, area=10.0)
    assert out["ener_tot"] == pytest.approx(0.25, rel=EXACT)
    assert out["tdis_tot"] is None and out["cost_tot"] is None and out["time_rat"] is None


def test_monthly_demand_charge_in_the_cost():
    # 2 kW all along, with a 15-min burst of 6 kW on 31 January and of 4 kW on 1 February:
    # billed per month (15 $/kW): 6 kW in January + 4 kW in February
    idx = pd.date_range("2017-01-31 00:00", "2017-02-01 23:00", freq="15min", tz="UTC")
    power = pd.Series(2000.0, index=idx)
    power[pd.Timestamp("2017-01-31 12:15", tz="UTC")] = 6000.0
    power[pd.Timestamp("2017-02-01 12:15", tz="UTC")] = 4000.0
    charge = DemandCharge(price=0.015, name="monthly")
    out = kpis(power.to_frame("PTot"), prices=0.0, demand_charges=[charge])
    assert out["cost_dem"] == pytest.approx(0.015 * (6000.0 + 4000.0), rel=EXACT)
    assert out["cost_tot"] == pytest.approx(out["cost_dem"], rel=EXACT)
    # one billing period for the run: only the larger peak
    whole = DemandCharge(price=0.015, billing="run")
    assert kpis(power.to_frame("PTot"), demand_charges=[whole])["cost_dem"] == pytest.approx(90.0)
    # a 75 % ratchet: February is billed at least 0.75 x 6 kW = 4.5 kW
    ratchet = DemandCharge(price=0.015, ratchet=0.75)
    bill = ratchet.bill(window_means(power.to_frame("PTot")["PTot"]))
    assert bill["billed"].tolist() == pytest.approx([6000.0, 4500.0])


def test_bad_kpi_input_is_named():
    f = _frame()
    with pytest.raises(DataError, match="area"):
        kpis(f, area=0.0)
    with pytest.raises(DataError, match="PTot or PHea"):
        kpis(f.drop(columns="PTot"))
    naive = f.copy()
    naive.index = naive.index.tz_localize(None)
    with pytest.raises(DataError, match="tz-aware"):
        kpis(naive)
    with pytest.raises(DataError, match="price"):
        kpis(f, prices=pd.DataFrame({"x": [1.0], "y": [2.0]}, index=f.index[:1]))
    # a price that starts after the first sample is not back-filled: the first half hour's
    # price is unknown, so the cost cannot be told
    with pytest.raises(DataError, match="'price' does not cover"):
        kpis(f, prices=pd.Series(1e-7, index=f.index[1:]))
    with pytest.raises(DataError, match="billing"):
        DemandCharge(price=0.01, billing="week")
    assert np.isfinite(kpis(f)["ener_tot"])
