"""Demand charges per billing period: the loop's running peak resets each month, and the KPIs
bill each month's peak (a two-month case: 20:00 on 31 January to 06:00 on 1 February, local
time, heating to the night bound in -5 degC weather)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.control import ModelSystem, run_closed_loop, window_means
from core.exodata import DemandCharge, comfort_band, comfort_constraints, time_of_use
from core.models import two_r_two_c
from core.optimization import Problem

TZ = "America/Chicago"
START = pd.Timestamp("2017-02-01 02:00", tz="UTC")  # 20:00 local, 31 January


def test_monthly_demand_charge_resets_and_is_billed_per_month():
    m = two_r_two_c(zone="zon", area=40.0, heater="signal")
    idx = pd.date_range(START - pd.Timedelta("1h"), START + pd.Timedelta("3D"), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    ex = pd.DataFrame(
        {
            "weaTDryBul": 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4)),
            "intConGai_zon": 0.0,
            "intRadGai_zon": 0.0,
        },
        index=idx,
    ).join(time_of_use(idx, 0.1 / 3.6e6, [], TZ))
    band = comfort_band(idx, ["zon"], (295.15, 298.15), (289.15, 303.15), (8, 18), TZ)
    x0 = {"TZon_zon": 289.5, "TMas_zon": 289.5}
    charge = DemandCharge(price=15.0 / 1000.0, tz=TZ, name="monthly")  # 15 $/kW, every hour
    problem = Problem(m, "cost_demand", 8, 1800.0, comfort_constraints(band, soft_weight=1e-3),
                      [charge])  # fmt: skip
    end = START + pd.Timedelta("10h")
    res = run_closed_loop(ModelSystem(m, x0, output_step=300.0), m, problem, ex, START, end,
                          estimator="plant", x_init=x0)  # fmt: skip
    u = res.controls["conHea_zon"]
    month = charge.period(u.index)
    # independent: the peak known at step k is the largest 4 kW * u_j over the earlier steps j
    # of the same local month (the plant's power is the signal times its 4 kW heater)
    step_power = 4000.0 * u.to_numpy()
    expected = np.zeros(len(u))
    for k in range(1, len(u)):
        same = month[:k] == month[k]
        expected[k] = step_power[:k][same].max() if same.any() else 0.0
    got = res.steps["peak:monthly"].reindex(u.index).to_numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-6)
    first_feb = int(np.argmax(month == "2017-02"))
    assert got[first_feb - 1] > 1000.0 and got[first_feb] == 0.0  # reset at local midnight
    # the KPIs bill each month's largest 15-min mean, by hand from the 5-min record
    k = res.kpis(band, ex["price"], area=40.0)
    means = window_means(res.measurements["PTot"])
    local_month = means.index.tz_convert(TZ).month
    by_hand = sum(charge.price * means[local_month == mo].max() for mo in (1, 2))
    assert k["cost_dem"] == pytest.approx(by_hand / 40.0, rel=1e-9)
    # one peak for the run instead would bill only the larger month
    whole = DemandCharge(price=charge.price, tz=TZ, billing="run")
    single = res.kpis(band, ex["price"], area=40.0, demand_charges=[whole])["cost_dem"]
    assert single == pytest.approx(charge.price * means.max() / 40.0, rel=1e-9) and single < (
        k["cost_dem"]
    )  # fmt: skip
