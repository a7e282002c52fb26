"""The cooling variant of the sample emulator (``ThreeZoneCoolingEmulator``): the same building
with a cooling heat pump per zone. Checked against the winter emulator bit for bit when the
coolers are off, against the COP formula of EMULATOR.md exactly, and against a hand calculation
of the envelope at steady state."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from systems_helpers import ZONES, envelope_ua, synthetic_weather

from core.systems import FMUSystem, excitation, inspect_fmu, sample_fmu_path

START = pd.Timestamp("2023-07-10 06:00", tz="UTC")  # Monday 00:00 local standard time
TZON = [f"TZon_{z}" for z in ZONES]
HEATERS = [f"conHea_{z}" for z in ZONES]
COOLERS = [f"conCoo_{z}" for z in ZONES]


@pytest.fixture(scope="module")
def cooling_fmu():
    return sample_fmu_path(cooling=True)


def _defaults(fmu) -> dict:
    v = inspect_fmu(fmu).variables
    return dict(zip(v["name"], v["start"], strict=True))


def _controls(start, heat: float | dict = 0.0, cool: float | dict = 0.0) -> pd.DataFrame:
    def value(spec, z):
        return float(spec[z] if isinstance(spec, dict) else spec)

    row = {f"conHea_{z}": [value(heat, z)] for z in ZONES}
    row.update({f"conCoo_{z}": [value(cool, z)] for z in ZONES})
    return pd.DataFrame(row, index=pd.DatetimeIndex([start]))


def _cop(p: dict, tout):
    """EMULATOR.md: COP = etaCarCoo TEvaCoo / max(TOut + dTConCoo - TEvaCoo, dTLifMinCoo)."""
    lift = np.maximum(tout + p["dTConCoo"] - p["TEvaCoo"], p["dTLifMinCoo"])
    return p["etaCarCoo"] * p["TEvaCoo"] / lift


def test_cooling_fmu_passes_fmpy_validation_and_its_files_are_generated(cooling_fmu):
    """fmpy's validator accepts the cooling variant, and the committed model descriptions and
    headers of both variants are what generate.py writes (no hand edits, no stale files)."""
    import importlib.util
    import sys

    from fmpy.validation import validate_fmu

    from core.systems.sample import EMULATOR_DIR

    assert validate_fmu(str(cooling_fmu)) == []
    name = "_sample_emulator_generate"
    spec = importlib.util.spec_from_file_location(name, EMULATOR_DIR / "generate.py")
    generate = importlib.util.module_from_spec(spec)
    sys.modules[name] = generate  # dataclasses look their module up there
    try:
        spec.loader.exec_module(generate)
    finally:
        del sys.modules[name]
    for variant in generate.VARIANTS:
        xml = (variant.folder / "modelDescription.xml").read_text(encoding="utf-8")
        assert xml == generate.model_description(variant), variant.identifier
        header = (variant.folder / "emulator_vars.h").read_text(encoding="utf-8")
        assert header == generate.header(variant), variant.identifier


def test_interface_extends_the_winter_emulator(emulator_fmu, cooling_fmu):
    """Every winter variable keeps its name, causality and value reference; the cooling
    variant adds conCoo_<z> inputs, PCoo_<z> outputs and QCoo_<z> locals."""
    winter = inspect_fmu(emulator_fmu).variables.set_index("name")
    cool = inspect_fmu(cooling_fmu).variables.set_index("name")
    for col in ("causality", "value_reference"):
        pd.testing.assert_series_equal(cool.loc[winter.index, col], winter[col])
    added = set(cool.index) - set(winter.index)
    assert {*COOLERS, *(f"PCoo_{z}" for z in ZONES), *(f"QCoo_{z}" for z in ZONES)} <= added
    assert (cool.loc[COOLERS, "causality"] == "input").all()
    assert (cool.loc[[f"PCoo_{z}" for z in ZONES], "causality"] == "output").all()
    assert inspect_fmu(cooling_fmu).model_name == "ThreeZoneCoolingEmulator"


def test_coolers_off_is_the_winter_emulator_bit_for_bit(emulator_fmu, cooling_fmu, january):
    """Cooling off, the cooling variant is the winter emulator: same temperatures, heater and
    total powers to the last bit, in co-simulation and in model exchange."""
    exo, start, _, _ = january
    end = start + pd.Timedelta(hours=6)
    ctl = excitation(pd.date_range(start, end, freq="600s"), HEATERS, seed=4)
    cols = [*TZON, *(f"PHea_{z}" for z in ZONES), "PTot"]
    for interface in ("cs", "me"):
        with (
            FMUSystem(emulator_fmu, interface=interface) as winter,
            FMUSystem(cooling_fmu, interface=interface) as cool,
        ):
            a = winter.simulate(start, end, exo, ctl)
            b = cool.simulate(start, end, exo, ctl.assign(**dict.fromkeys(COOLERS, 0.0)))
        np.testing.assert_array_equal(b[cols].to_numpy(), a[cols].to_numpy())
        assert (b[[f"PCoo_{z}" for z in ZONES]] == 0).all().all()


def test_cooler_power_is_heat_over_the_cop_of_outdoor_temperature(cooling_fmu):
    """Outdoor temperature ramps from 0 to 45 degC (through the COP cap below 10 degC): at every
    recorded instant QCoo = signal x QCooMax and PCoo = QCoo / COP(TOut) with the COP formula of
    EMULATOR.md, to round-off; PTot adds heaters and coolers. One hand value: at 35 degC the
    COP is 0.45 x 283.15 / 35 = 3.6405."""
    p = _defaults(cooling_fmu)
    exo = synthetic_weather(START, 1, lambda t: 273.15 + 45.0 * t / 86400.0, step=600)
    u = {"wes": 0.3, "hal": 1.0, "eas": 0.55}
    outputs = ["weaTDryBul", "COPCoo", "PTot"]
    outputs += [f"{v}_{z}" for v in ("QCoo", "PCoo", "PHea") for z in ZONES]
    with FMUSystem(cooling_fmu, outputs=outputs, step=600) as system:
        out = system.simulate(
            START, START + pd.Timedelta(days=1), exo, _controls(START, 0.2, u), step=600
        )
    tout = out["weaTDryBul"].to_numpy()
    assert tout.min() < 273.15 + 1 and tout.max() > 273.15 + 44
    np.testing.assert_allclose(out["COPCoo"], _cop(p, tout), rtol=1e-13)
    assert _cop(p, 273.15 + 35.0) == pytest.approx(3.6405, abs=1e-4)
    assert (out["COPCoo"][tout < 273.15 + 10] == _cop(p, 283.15)).all()  # the lift cap
    for z in ZONES:
        np.testing.assert_allclose(out[f"QCoo_{z}"], u[z] * p[f"QCooMax_{z}"], rtol=1e-13)
        np.testing.assert_allclose(out[f"PCoo_{z}"], out[f"QCoo_{z}"] / out["COPCoo"], rtol=1e-12)
    powers = out[[f"PHea_{z}" for z in ZONES] + [f"PCoo_{z}" for z in ZONES]].sum(axis=1)
    np.testing.assert_allclose(out["PTot"], powers, rtol=1e-13)


def test_cooling_energy_balance_at_steady_state(cooling_fmu):
    """Constant 35 degC outdoors, sky and ground, no sun or gains, coolers at fixed signals:
    at steady state the heat removed equals the heat the envelope lets in,
    sum(QCoo) = sum_z UA_z (T_out - T_z), UA_z from the hand calculation of the constructions
    (tests/systems/systems_helpers.envelope_ua). As for the heating balance, only the radiative
    film (evaluated at the outer node, not at T_out) differs: 0.5 %."""
    TOut = 308.15
    u = {"wes": 0.5, "hal": 0.8, "eas": 0.6}
    days = 200
    exo = synthetic_weather(START, days, TOut, wind=3.0, step=3600)
    p = _defaults(cooling_fmu)
    x0 = {t: 297.0 for t in TZON}
    with FMUSystem(cooling_fmu, parameters={"TGro": TOut}, step=3600) as system:
        out = system.simulate(
            START, START + pd.Timedelta(days=days), exo, _controls(START, 0.0, u), step=3600,
            x_init=x0,
        )  # fmt: skip
    last = out.iloc[-1]
    assert (out[TZON].iloc[-25:].diff().abs().max() < 1e-4).all()  # steady
    removed = sum(u[z] * p[f"QCooMax_{z}"] for z in ZONES)
    gained = sum(envelope_ua(p, z, TOut, 3.0) * (TOut - last[f"TZon_{z}"]) for z in ZONES)
    assert gained == pytest.approx(removed, rel=5e-3)
    assert (last[TZON] < TOut - 2).all()
    np.testing.assert_allclose(last["PTot"], removed / _cop(p, TOut), rtol=1e-12)


def test_capacity_holds_the_offices_below_24C_in_the_july_heat(cooling_fmu):
    """The sizing of EMULATOR.md on the sample weather's hottest July days with office gains:
    full cooling keeps every zone below 24 degC; with the coolers off both offices pass 25 degC
    and the west office (afternoon sun) the top of the summer band, 26 degC."""
    from core.exodata import derive_weather, office_loads, read_epw
    from core.scenario import SAMPLE_DATA

    weather, meta = read_epw(SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw")
    start, end = START + pd.Timedelta(days=5), START + pd.Timedelta(days=7)  # 15-17 July
    window = weather.loc[start - pd.Timedelta(hours=2) : end + pd.Timedelta(hours=2)]
    window = derive_weather(window, meta["latitude"], meta["longitude"], meta["elevation"])
    idx = pd.date_range(window.index[0], window.index[-1], freq="600s")
    areas = {"wes": 25.0, "hal": 20.0, "eas": 25.0}
    exo = pd.concat([window, office_loads(idx, areas, tz=meta["tz"])], axis=1, sort=True)
    assert exo["weaTDryBul"].max() > 273.15 + 32  # a hot spell
    x0 = {t: 297.15 for t in TZON}
    with FMUSystem(cooling_fmu, outputs=TZON) as system:
        full = system.simulate(start, end, exo, _controls(start, 0.0, 1.0), x_init=x0)
        off = system.simulate(start, end, exo, _controls(start, 0.0, 0.0), x_init=x0)
    assert (full.iloc[1:].max() < 273.15 + 24).all(), full.max() - 273.15
    assert (off[["TZon_wes", "TZon_eas"]].max() > 273.15 + 25).all(), off.max() - 273.15
    assert off["TZon_wes"].max() > 273.15 + 26
