"""BOPTEST KPIs against values computed by hand (trapezoidal rule over the samples)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import kpis, peak_15min, thermal_discomfort
from core.errors import DataError

J_PER_KWH = 3.6e6


def _frame():
    idx = pd.date_range("2017-01-02 00:00", periods=3, freq="30min", tz="UTC")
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
    price = pd.Series([0.1, 0.3, 0.3], index=f.index) / J_PER_KWH  # [$/J]
    out = kpis(
        f,
        _band(f.index),
        price,
        area=10.0,
        emission_factor=0.5 / J_PER_KWH,
        step=900.0,
        control_times=[1.0, 3.0],
    )
    # zone a: deviations 1, 0, 1 K at 30-min spacing -> (0.5 + 0.5) * 0.5 h = 0.5 K.h; b: 0
    assert thermal_discomfort(f, _band(f.index)) == {"a": pytest.approx(0.5), "b": 0.0}
    assert out["tdis_tot"] == pytest.approx(0.25)  # per zone
    # energy: (1500 + 2500) W * 1800 s = 7.2 MJ = 2 kWh over 10 m2
    assert out["ener_tot"] == pytest.approx(0.2)
    # cost: ((100 + 600)/2 + (600 + 900)/2) $.W/kWh * 0.5 h / 1000 = 0.55 $ over 10 m2
    assert out["cost_tot"] == pytest.approx(0.055)
    # emissions: 2 kWh * 0.5 kg/kWh = 1 kg over 10 m2
    assert out["emis_tot"] == pytest.approx(0.1)
    # one sample per 15-min bin: the largest bin mean is the 3 kW sample
    assert out["pele_tot"] == pytest.approx(0.3)
    assert out["time_rat_tot"] == pytest.approx(2.0 / 900.0)


def test_peak_uses_quarter_hour_means():
    idx = pd.date_range("2017-01-02 00:00", periods=6, freq="5min", tz="UTC")
    power = pd.Series([0.0, 0.0, 6000.0, 0.0, 0.0, 0.0], index=idx)
    # bin 00:00-00:15 holds 0, 0, 6000 -> mean 2000 W (not the 6000 W spike)
    assert peak_15min(power) == pytest.approx(2000.0)


def test_power_from_zone_heaters_and_missing_inputs():
    f = _frame().drop(columns="PTot")
    f["PHea_a"] = [500.0, 1000.0, 1500.0]
    f["PHea_b"] = [500.0, 1000.0, 1500.0]
    out = kpis(f, area=10.0)
    assert out["ener_tot"] == pytest.approx(0.2)
    assert out["tdis_tot"] is None and out["cost_tot"] is None and out["time_rat_tot"] is None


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
    assert np.isfinite(kpis(f)["ener_tot"])
