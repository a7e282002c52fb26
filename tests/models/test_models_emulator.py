"""The three-zone template against the sample emulator FMU on real Chicago January weather.

Published reference (MPCPy paper, LBNL71T): RMSE 0.27-0.40 K in training, 0.18-0.58 K in
validation. Bars from the issue: <= 0.3 K training and <= 0.5 K validation on every zone.
"""

from __future__ import annotations

import pandas as pd
import pytest

from core.exodata import derive_weather, office_loads, read_epw
from core.models import estimate, lbnl71t, validate, verdict
from core.models.templates import SAMPLE_AREAS
from core.systems import FMUSystem, excitation, sample_fmu_path

ZONES = ("wes", "hal", "eas")
OUTPUTS = [f"TZon_{z}" for z in ZONES]


@pytest.fixture(scope="module")
def january(chicago_epw):
    """Emulated 10-minute data, 1-4 January (local standard time, UTC-6), PRBS heaters."""
    weather, meta = read_epw(chicago_epw, year=2026)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    start = pd.Timestamp("2026-01-01 07:00", tz="UTC")  # first EPW record, 01:00 local
    end = pd.Timestamp("2026-01-05 06:00", tz="UTC")
    index = pd.date_range(start, end, freq="600s")
    wx = weather.reindex(weather.index.union(index)).interpolate("time").reindex(index)
    exo = pd.concat([wx, office_loads(index, SAMPLE_AREAS, tz=meta["tz"])], axis=1)
    controls = excitation(index, [f"conHea_{z}" for z in ZONES], kind="prbs", seed=0)
    with FMUSystem(sample_fmu_path()) as system:
        meas = system.simulate(start, end, exo, controls, step=600)
    split = pd.Timestamp("2026-01-04 06:00", tz="UTC")  # 4 January 00:00 local
    return meas, exo, controls, (start, split), (split, end)


def test_three_zone_template_fits_the_emulator(january):
    meas, exo, controls, train, val = january
    fit = estimate(lbnl71t(), meas, exo, train, OUTPUTS, controls)
    assert not fit.warnings, fit.warnings
    for o in OUTPUTS:
        assert fit.rmse[o] <= 0.3, fit.rmse
    res = validate(fit.model, meas, exo, val, OUTPUTS, x0=fit.x_end, controls=controls)
    assert (res.metrics["RMSE"] <= 0.5).all(), res.metrics
    assert (res.metrics["RMSE_24h"] <= 0.5).all(), res.metrics
    assert verdict(res).passed
    print("\ntraining RMSE [K]:", {k: round(v, 3) for k, v in fit.rmse.items()})
    print("validation:\n", res.metrics.round(3).to_string())
    print(f"estimation time {fit.time_s:.2f} s, {fit.iterations} iterations, {fit.status}")
