"""Cooling in the closed loop: the heating-and-cooling thermostat, and a summer MPC with a
demand charge against it (issue 16). The plant is the RC model itself (ModelSystem)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import ModelSystem, Thermostat, run_baseline, run_closed_loop
from core.exodata import DemandCharge, comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.models.plants import COPCurve, Plant
from core.optimization import Problem

TZ = "America/Chicago"
START = pd.Timestamp("2017-07-10 05:00", tz="UTC")  # local midnight, a Monday
CURVE = COPCurve((293.15, 308.15), (4.5, 2.5))  # 20 degC: 4.5, 35 degC: 2.5


def _summer(days: float, t_mean: float, swing: float):
    """A 2R2C zone cooled by a heat pump (3 kW thermal) and heated by an ideal heater, under an
    outdoor temperature peaking at 15:00 local time."""
    model = two_r_two_c(
        zone="zon", area=40.0, heater="signal", q_max=2000.0,
        heating=Plant("ideal", 2000.0), cooling=Plant("heat_pump", 3000.0, curve=CURVE),
    )  # fmt: skip
    idx = pd.date_range(START, START + pd.Timedelta(days=days + 1.5), freq="15min")
    hours = (idx - START).total_seconds().to_numpy() / 3600.0
    ex = pd.DataFrame(
        {
            "weaTDryBul": t_mean + swing * np.cos(2 * np.pi * (hours - 15.0) / 24.0),
            "intConGai_zon": 200.0,
            "intRadGai_zon": 200.0,
        },
        index=idx,
    )
    band = comfort_band(idx, ["zon"], (296.15, 299.15), (291.15, 303.15), (8, 18), TZ)
    return model, ex, band


def test_the_thermostat_heats_and_cools_with_a_deadband_never_both():
    model, ex, band = _summer(1.0, 295.15, 9.0)  # 13 to 31 degC: cold nights, hot afternoons
    x0 = {"TZon_zon": 297.0, "TMas_zon": 297.0}
    therm = Thermostat(band, offset=0.5, cooling_zones=("zon",), cooling_offset=0.5)
    res = run_baseline(
        ModelSystem(model, x0, output_step=120.0), therm, ex, START,
        START + pd.Timedelta(days=1), 600.0, x_init=x0,
    )  # fmt: skip
    u = res.controls
    both = (u["conHea_zon"] > 0) & (u["conCoo_zon"] > 0)
    assert not both.any()
    assert (u["conHea_zon"] > 0.05).any() and (u["conCoo_zon"] > 0.05).any()  # it does both
    k = res.kpis(band, area=40.0)
    assert k["tdis_tot"] < 0.5  # [K.h] the band is kept (a PI tracks inside it)
    occupied = band["TZonMax_zon"] < 300.0
    t = res.measurements["TZon_zon"]
    hot = t[occupied.reindex(t.index, method="ffill")]
    assert hot.max() < 299.15 + 0.3
    # the set points keep the deadband, even on a band narrower than it
    t0 = START + pd.Timedelta(hours=10)
    assert therm.setpoints(t0, "zon") == pytest.approx((296.65, 298.65))
    narrow = band.assign(TZonMax_zon=band["TZonMin_zon"] + 0.5)
    tight = Thermostat(narrow, offset=0.0, cooling_zones=("zon",), cooling_offset=0.0)
    lo, hi = tight.setpoints(t0, "zon")
    assert hi - lo == pytest.approx(1.0) and 0.5 * (lo + hi) == pytest.approx(296.15 + 0.25)


def test_summer_mpc_with_a_demand_charge_precools_and_beats_the_thermostat():
    model, ex, band = _summer(1.0, 300.15, 6.0)  # 21 to 33 degC
    price = time_of_use(ex.index, 0.10 / 3.6e6, [(12.0, 18.0, 3.0)], TZ)["price"]
    charge = DemandCharge(price=15.0 / 1000, start_hour=12, end_hour=18, tz=TZ, name="summer",
                          billing="run")  # fmt: skip
    x0 = {"TZon_zon": 298.0, "TMas_zon": 298.0}
    start, end = START + pd.Timedelta(hours=5), START + pd.Timedelta(hours=19)  # 05-19 h local
    problem = Problem(model, "cost_demand", 48, 900.0, comfort_constraints(band),
                      demand_charges=[charge])  # fmt: skip
    mpc = run_closed_loop(
        ModelSystem(model, x0, output_step=120.0), model, problem, ex, start, end,
        estimator="plant", x_init=x0, prices={"price": price},
    )  # fmt: skip
    base = run_baseline(
        ModelSystem(model, x0, output_step=120.0),
        Thermostat(band, offset=0.5, cooling_zones=("zon",), cooling_offset=0.3),
        ex, start, end, 600.0, x_init=x0,
    )  # fmt: skip
    k_mpc = mpc.kpis(band, price, area=40.0, demand_charges=[charge])
    k_base = base.kpis(band, price, area=40.0, demand_charges=[charge])
    # equal comfort: MPC keeps the hard band at its nodes (a few mK between them)
    assert k_mpc["tdis_tot"] <= k_base["tdis_tot"] + 0.05
    assert k_mpc["cost_tot"] < 0.9 * k_base["cost_tot"]
    assert k_mpc["cost_dem"] < k_base["cost_dem"]
    # pre-cooling: colder than the thermostat keeps it just before the expensive window
    local = mpc.measurements.index.tz_convert(TZ)
    before = (local.hour == 11) & (local.day_of_week < 5)
    t_mpc = mpc.measurements["TZon_zon"][before].mean()
    t_base = base.measurements["TZon_zon"].reindex(mpc.measurements.index)[before].mean()
    assert t_mpc < t_base - 0.5
    assert t_mpc < 297.5  # well under the upper bound 26 degC
    u = mpc.controls
    assert not ((u["conHea_zon"] > 1e-6) & (u["conCoo_zon"] > 1e-6)).any()
    # the record's electric power is the heat pump's: thermal / COP(outdoor) + the heater's
    rec = mpc.measurements
    assert {"PCoo_zon", "PHea_zon", "PTot"} <= set(rec.columns)
    assert np.allclose(rec["PTot"], rec["PCoo_zon"] + rec["PHea_zon"], equal_nan=True)
    t_out = np.interp(rec.index.asi8, ex.index.asi8, ex["weaTDryBul"].to_numpy())
    thermal = 3000.0 * u["conCoo_zon"].reindex(rec.index, method="ffill").shift(1)
    assert np.allclose(rec["PCoo_zon"][1:], (thermal / CURVE.cop(t_out))[1:], rtol=1e-9)
