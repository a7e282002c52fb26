"""The sample emulator through FMUSystem: physics sanity against independent answers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from systems_helpers import HEATERS, ZONES, constant_controls, envelope_ua, synthetic_weather

from core.systems import FMUSystem, excitation, inspect_fmu

START = pd.Timestamp("2023-01-09 06:00", tz="UTC")  # Monday 00:00 local standard time (UTC-6)
TZON = [f"TZon_{z}" for z in ZONES]


def _defaults(fmu) -> dict:
    v = inspect_fmu(fmu).variables
    return dict(zip(v["name"], v["start"], strict=True))


def test_january_week_real_weather(emulator_fmu, january):
    exo, start, end, _ = january
    ctl = excitation(pd.date_range(start, end, freq="600s"), HEATERS, seed=1)
    with FMUSystem(emulator_fmu) as system:
        out = system.simulate(start, end, exo, ctl, step=600)
    assert out.index[0] == start and out.index[-1] == end and len(out) == 7 * 144 + 1
    assert str(out.index.tz) == "UTC"
    assert list(out.columns) == [*TZON, "PHea_wes", "PHea_hal", "PHea_eas", "PTot"]
    # physically plausible for a heated office in a Chicago January [K]
    assert out[TZON].min().min() > 273.15 + 5 and out[TZON].max().max() < 273.15 + 40
    # heater power follows the PRBS signal exactly: P = u * QHeaMax / etaHea
    p = _defaults(emulator_fmu)
    for z in ZONES:
        held = ctl[f"conHea_{z}"].reindex(out.index, method="ffill").shift(1).iloc[1:]
        np.testing.assert_allclose(out[f"PHea_{z}"].iloc[1:], held * p[f"QHeaMax_{z}"], rtol=1e-12)
    np.testing.assert_allclose(out["PTot"], out[["PHea_wes", "PHea_hal", "PHea_eas"]].sum(axis=1))


def test_facade_irradiance_agrees_with_pvlib(emulator_fmu, january):
    """The FMU computes its own sun position and Hay-Davies facade irradiance in C; core.exodata
    uses pvlib (Perez). Two sky models on the same data agree within ~10% on weekly totals and
    correlate tightly in time; a sign or azimuth error would fail both checks."""
    exo, start, end, _ = january
    outputs = ["HFac_wes", "HFac_eas", "HFac_hal"]
    with FMUSystem(emulator_fmu, outputs=outputs) as system:
        out = system.simulate(start, end, exo, constant_controls(start, 0.0), step=600)
    pv = exo[["weaHGloWes", "weaHGloEas", "weaHGloNor"]].interpolate(method="time")
    pv = pv.reindex(out.index)
    for ours, theirs in zip(outputs, pv.columns, strict=True):
        ratio = out[ours].sum() / pv[theirs].sum()
        assert 0.85 < ratio < 1.15, (ours, ratio)
        assert np.corrcoef(out[ours], pv[theirs])[0, 1] > 0.95


def test_heater_off_drifts_toward_outdoor_with_lag(emulator_fmu):
    """Free floating under a 24 h sinusoid of outdoor temperature (no sun, no gains): the zones
    cool from 21 C toward the outdoor/ground mean, and in the periodic regime they follow the
    outdoor swing late and damped. A massive envelope must lag by more than an hour and less
    than half a period (12 h: a first-order system lags at most 6 h, multi-layer walls more),
    and damp the swing (amplitude ratio < 0.5)."""
    period = 86400.0
    exo = synthetic_weather(
        START, 30, lambda t: 273.15 + 5 * np.sin(2 * np.pi * t / period), step=600
    )
    x0 = {t: 294.15 for t in TZON}
    with FMUSystem(emulator_fmu, step=600) as system:
        out = system.simulate(
            START, START + pd.Timedelta(days=30), exo, constant_controls(START, 0.0), x_init=x0
        )
    daily = out[TZON].resample("1D").mean()
    assert (daily.diff().iloc[1:8] < 0).all().all()  # cooling in the first week
    assert (daily.iloc[-1] > 273.15).all() and (daily.iloc[-1] < daily.iloc[0] - 5).all()
    last = out.iloc[-3 * 144 - 1 : -1]  # three whole periods of the periodic regime
    t = (last.index - START).total_seconds().to_numpy()
    phasor = np.exp(-2j * np.pi * t / period)
    tout = 273.15 + 5 * np.sin(2 * np.pi * t / period)
    ref = (tout * phasor).sum()
    for col in TZON:
        resp = (last[col].to_numpy() * phasor).sum()
        lag_h = (np.angle(ref) - np.angle(resp)) % (2 * np.pi) / (2 * np.pi) * 24
        gain = abs(resp) / abs(ref)
        assert 1.0 < lag_h < 12.0, (col, lag_h)
        assert 0.005 < gain < 0.5, (col, gain)


def test_heater_on_warms_every_zone(emulator_fmu, january):
    exo, start, _, _ = january
    end = start + pd.Timedelta(days=2)
    with FMUSystem(emulator_fmu) as system:
        cold = system.simulate(start, end, exo, constant_controls(start, 0.0))
        warm = system.simulate(start, end, exo, constant_controls(start, 1.0))
        one = system.simulate(
            start,
            end,
            exo,
            constant_controls(start, {"conHea_wes": 1.0, "conHea_hal": 0.0, "conHea_eas": 0.0}),
        )
    diff = warm[TZON] - cold[TZON]
    assert (diff.iloc[0] == 0).all()
    assert (diff.iloc[1:] > 0).all().all()
    assert (diff.iloc[-1] > 5).all()  # 1-2 kW into ~25 m2 rooms for two days
    # heating only the west office warms it most, the hall next (shares a wall), the east least
    d1 = (one[TZON] - cold[TZON]).iloc[-1]
    assert d1["TZon_wes"] > d1["TZon_hal"] > d1["TZon_eas"] > 0


def test_morning_sun_warms_east_afternoon_sun_warms_west(emulator_fmu, january):
    """The building is symmetric east-west with equal gains, so T_eas - T_wes isolates the
    sun: it rises through the morning (east window lit) and falls through the afternoon."""
    exo, start, end, _ = january
    with FMUSystem(emulator_fmu) as system:
        out = system.simulate(start, end, exo, constant_controls(start, 0.0))
    d = (out["TZon_eas"] - out["TZon_wes"]).to_frame("d")
    d["hour"] = (d.index - pd.Timedelta(hours=6)).hour  # local standard time
    by_hour = d.groupby("hour")["d"].mean()
    assert by_hour[11] - by_hour[7] > 0.2
    assert by_hour[17] - by_hour[12] < -0.2


def test_heater_energy_balance_at_steady_state(emulator_fmu):
    """Constant -10 C outdoors, sky and ground, no sun or gains, heaters held at fixed
    signals: at steady state all heat delivered leaves through the envelope, so
    sum(QHea) = sum_z UA_z (T_z - T_out) with UA_z from a hand calculation of the
    constructions. The only approximation is the radiative film coefficient, which the FMU
    evaluates at the outer node instead of T_out (< 2 K apart, a film of < 2% of the wall
    resistance), so 0.5% is a safe tolerance. Interzone flows cancel in the sum."""
    TOut = 263.15
    u = {"conHea_wes": 0.6, "conHea_hal": 0.5, "conHea_eas": 0.7}
    days = 200
    exo = synthetic_weather(START, days, TOut, wind=3.0, step=3600)
    p = _defaults(emulator_fmu)
    x0 = {t: 290.0 for t in TZON}
    with FMUSystem(emulator_fmu, parameters={"TGro": TOut}, step=3600) as system:
        out = system.simulate(
            START,
            START + pd.Timedelta(days=days),
            exo,
            constant_controls(START, u),
            step=3600,
            x_init=x0,
        )
    last = out.iloc[-1]
    assert (out[TZON].iloc[-25:].diff().abs().max() < 1e-4).all()  # steady
    heat = sum(u[f"conHea_{z}"] * p[f"QHeaMax_{z}"] for z in ZONES)
    loss = sum(envelope_ua(p, z, TOut, 3.0) * (last[f"TZon_{z}"] - TOut) for z in ZONES)
    assert loss == pytest.approx(heat, rel=5e-3)
    np.testing.assert_allclose(last["PTot"], heat / p["etaHea"])


def test_heater_capacity_holds_22C_at_minus_20C_with_modest_margin(emulator_fmu):
    """Design night: -20 C, sky 10 K colder, 5 m/s wind, no sun or gains, ground at 10 C.
    Full power holds every zone above 22 C; 70% of it does not (so the MPC must matter)."""
    days = 150
    exo = synthetic_weather(START, days, 253.15, TSky=243.15, wind=5.0, step=3600)
    end = START + pd.Timedelta(days=days)
    x0 = {t: 295.0 for t in TZON}
    with FMUSystem(emulator_fmu, outputs=TZON, step=3600) as system:
        full = system.simulate(
            START, end, exo, constant_controls(START, 1.0), step=3600, x_init=x0
        ).iloc[-1]
        part = system.simulate(
            START, end, exo, constant_controls(START, 0.7), step=3600, x_init=x0
        ).iloc[-1]
    assert (full > 273.15 + 23).all(), full - 273.15
    assert (full < 273.15 + 32).all(), full - 273.15
    assert (part < 273.15 + 22).all(), part - 273.15


@pytest.mark.parametrize("interface", ["cs", "me"])
def test_stepping_equals_one_long_run(emulator_fmu, january, interface):
    exo, start, _, _ = january
    end = start + pd.Timedelta(days=2)
    ctl = excitation(pd.date_range(start, end, freq="600s"), HEATERS, seed=3)
    with FMUSystem(emulator_fmu, interface=interface) as system:
        whole = system.simulate(start, end, exo, ctl)
        system.reset(start)
        parts = []
        t = start
        while t < end:
            t = t + pd.Timedelta(hours=4)
            parts.append(system.advance(t, exo, ctl))
        assert system.time == end
    stepped = pd.concat(parts)
    pd.testing.assert_index_equal(stepped.index, whole.index)
    # identical grid, inputs and solver restarts: only float round-off may differ
    np.testing.assert_allclose(stepped.to_numpy(), whole.to_numpy(), rtol=0, atol=1e-9)


def test_co_simulation_and_model_exchange_agree(emulator_fmu, january):
    """RK4 at 60 s (CS) and CVode at rtol 1e-6 (ME) solve the same ODE; both errors are far
    below 0.01 K for time constants of minutes and more."""
    exo, start, end, _ = january
    ctl = excitation(pd.date_range(start, end, freq="600s"), HEATERS, seed=2)
    with (
        FMUSystem(emulator_fmu, interface="cs") as cs,
        FMUSystem(emulator_fmu, interface="me") as me,
    ):
        a = cs.simulate(start, end, exo, ctl)
        b = me.simulate(start, end, exo, ctl)
    assert np.abs(a[TZON] - b[TZON]).max().max() < 0.01
    np.testing.assert_allclose(a["PTot"], b["PTot"])
