"""LBNL 71T (third-party measurements from MPCPy): the files read as they are, and a fit on
1 to 3 January predicts the held-out 3 January about as well as it fits the training days.

MPCPy published training RMSEs of 0.342 / 0.331 / 0.422 K (wes / hal / eas) for its grey-box
model on the same data. The EPW's first row is 01:00 local on 1 January (hour-ending stamps),
so the training starts at 01:00 (the 1 January midnight row is helper "harden"'s fix).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from core.exodata import derive_weather, read_controls, read_csv, read_epw, read_internal_loads
from core.models import estimate, multizone, validate

AREAS = {"wes": 13.7954, "hal": 9.09792, "eas": 13.7954}  # [m2] MPCPy's model (README)
TZ = "America/Chicago"
OUTPUTS = [f"TZon_{z}" for z in AREAS]


def _local(text: str) -> pd.Timestamp:
    return pd.Timestamp(text, tz=TZ).tz_convert("UTC")


@pytest.fixture(scope="module")
def lbnl(shared_data):
    folder = shared_data / "lbnl71t"
    gains_map = {
        f"int{k}_{z}": (f"int{k}Gai_{z}", "W/m2") for k in ("Rad", "Con", "Lat") for z in AREAS
    }
    gains, gmeta = read_internal_loads(
        folder / "sampleCSV.csv", gains_map, zone_areas=AREAS, tz=TZ
    )
    controls, _ = read_controls(
        folder / "ControlCSV_0.csv", {f"conHeat_{z}": (f"conHea_{z}", None) for z in AREAS}, tz=TZ
    )
    meas_map = {f"{z}Tdb_mea": (f"TZon_{z}", "K") for z in AREAS}
    meas_map.update({f"{z}Phvac_mea": (f"PHea_{z}", "W") for z in AREAS})
    meas_map["Ptot_mea"] = ("PTot", "W")
    meas, mmeta = read_csv(folder / "RealMeasurements_est.csv", meas_map, tz=TZ)
    weather, wmeta = read_epw(shared_data / "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw",
                              year=2015)
    weather = derive_weather(weather, wmeta["latitude"], wmeta["longitude"], wmeta["elevation"])
    held = gains.reindex(weather.index.union(gains.index)).interpolate("time")
    exo = pd.concat([weather, held.reindex(weather.index)], axis=1).dropna(
        subset=list(gains.columns)
    )
    return meas, mmeta, gains, gmeta, controls, exo


def test_the_three_files_read_without_workarounds(lbnl, shared_data):
    meas, _, gains, gmeta, controls, _ = lbnl
    # 12-hour clock ("01/01/15 12:00 AM") read by the default inference, local -> UTC
    assert meas.index[0] == _local("2015-01-01 00:00")
    assert meas.index[-1] == _local("2015-01-04 00:00")
    assert (np.diff(meas.index.asi8) == 1800 * 10**9).all()  # uniform 30 min, 145 rows
    assert len(meas) == 145
    # noon is "12:00 PM" in the file (line 26): the PM half of the clock lands at 12:00 local
    lines = (shared_data / "lbnl71t" / "RealMeasurements_est.csv").read_text().splitlines()
    row = lines[25].split(",")
    assert row[0] == "01/01/15 12:00 PM"
    assert meas.at[_local("2015-01-01 12:00"), "TZon_wes"] == pytest.approx(float(row[-1]))
    # gains per floor area: 0.4 W/m2 convective at night in the west zone = 5.518 W
    assert gains.at[_local("2015-01-01 00:00"), "intConGai_wes"] == pytest.approx(0.4 * 13.7954)
    assert gmeta["per_area"]["intCon_hal"]["area_m2"] == AREAS["hal"]
    assert (controls.to_numpy() == 0).all()  # the zones float


def test_fit_on_two_days_predicts_the_held_out_third(lbnl):
    meas, _, _, _, controls, exo = lbnl
    # the hall warms above both neighbours by day, so it gets sun: it has windows too (the
    # `lbnl71t` template gives it none and then misses the held-out day by 2 K)
    model = multizone(
        ("wes", "hal", "eas"),
        exterior={"wes": "Wes", "hal": "Nor", "eas": "Eas"},
        adjacency=(("wes", "hal"), ("hal", "eas")),
        area=AREAS,
        name="lbnl71t",
    )
    t0, t1, t2 = _local("2015-01-01 01:00"), _local("2015-01-03 00:00"), _local("2015-01-04 00:00")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bound hits on free-floating data are expected
        fit = estimate(model, meas, exo, (t0, t1), OUTPUTS, controls)
    val = validate(fit.model, meas, exo, (t1, t2), OUTPUTS, x0=fit.x_end, controls=controls)
    train = np.array([fit.rmse[o] for o in OUTPUTS])
    held = val.metrics.loc[OUTPUTS, "RMSE"].to_numpy()
    # measured: train 0.18 / 0.16 / 0.47 K (eas: the start-up transient of the record), held
    # out 0.19 / 0.12 / 0.18 K; MPCPy's training RMSEs are 0.342 / 0.331 / 0.422 K. The bars
    # leave ~50 % room for solver and platform differences.
    assert (held < 0.35).all(), held
    assert held.mean() <= 1.2 * train.mean(), (train, held)
