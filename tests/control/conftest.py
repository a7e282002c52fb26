"""The sample study of the control tests: Chicago January, the three-zone emulator, a fitted
LBNL71T-like RC model (fitted once per session on a PRBS heater experiment)."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import pandas as pd
import pytest

from core.exodata import derive_weather, office_loads, read_epw, time_of_use
from core.models import estimate, lbnl71t
from core.systems import FMUSystem, excitation, sample_fmu_path

TZ = "America/Chicago"
ZONE_AREAS = {"wes": 25.0, "hal": 20.0, "eas": 25.0}  # [m2], the emulator's AFlo_<z>
Q_MAX = {"wes": 1850.0, "hal": 1070.0, "eas": 1850.0}  # [W], the emulator's QHeaMax_<z>
BASE_PRICE = 0.12 / 3.6e6  # 0.12 $/kWh in [$/J]
TRAIN = (pd.Timestamp("2017-01-01 12:00", tz="UTC"), pd.Timestamp("2017-01-04 12:00", tz="UTC"))


@pytest.fixture(scope="session")
def sample_study(chicago_epw):
    """Exogenous data for January 2017 (weather, office loads, time-of-use price x5 from 18:00
    to 21:00 local), the emulator FMU and the RC model fitted on 1-4 January emulator data."""
    weather, meta = read_epw(chicago_epw, year=2017)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    weather = weather.loc["2017-01-01":"2017-02-01"]
    ex = weather.join(office_loads(weather.index, ZONE_AREAS, tz=TZ))
    ex = ex.join(time_of_use(ex.index, BASE_PRICE, [(18.0, 21.0, 5.0)], TZ))
    fmu = sample_fmu_path()
    controls = [f"conHea_{z}" for z in ZONE_AREAS]
    grid = pd.date_range(*TRAIN, freq="10min")
    u_train = excitation(grid, controls, kind="prbs", seed=0)
    with FMUSystem(fmu, step=600.0) as system:
        meas = system.simulate(TRAIN[0], TRAIN[1], ex, u_train, step=600.0)
    outputs = [f"TZon_{z}" for z in ZONE_AREAS]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # bound hits are reported in fit.warnings
        fit = estimate(lbnl71t(q_max=Q_MAX), meas, ex, TRAIN, outputs, controls=u_train)
    return SimpleNamespace(
        exogenous=ex,
        fmu=fmu,
        model=fit.model,
        fit=fit,
        tz=TZ,
        zones=tuple(ZONE_AREAS),
        area=sum(ZONE_AREAS.values()),
    )
