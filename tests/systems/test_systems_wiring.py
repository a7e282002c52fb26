"""Input wiring by name or map, FMU units honoured, parameters, epoch and sample rates."""

from __future__ import annotations

import zipfile

import numpy as np
import pandas as pd
import pytest
from systems_helpers import constant_controls, synthetic_weather, zip_like

from core.errors import DataError, FMUError
from core.systems import FMUSystem

START = pd.Timestamp("2023-01-09 06:00", tz="UTC")
END = START + pd.Timedelta(hours=12)
TZON = ["TZon_wes", "TZon_hal", "TZon_eas"]


@pytest.fixture(scope="module")
def week():
    return synthetic_weather(START, 1, lambda t: 263.15 + 5 * np.sin(t / 20000), step=600)


@pytest.fixture(scope="module")
def celsius_fmu(emulator_fmu, tmp_path_factory):
    """The emulator whose description *declares* degC for the outdoor temperature input and
    the zone temperature outputs, while its C code still works in K. FMUSystem must convert
    K data to degC on the way in and degC to K on the way out, so feeding this FMU data that
    are 273.15 K warmer must give outputs exactly 273.15 K warmer than the original FMU."""
    with zipfile.ZipFile(emulator_fmu) as zf:
        xml = zf.read("modelDescription.xml").decode()
    xml = xml.replace(
        "<UnitDefinitions>",
        '<UnitDefinitions>\n    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>',
    )
    for name in ["weaTDryBul", *TZON]:
        head = xml.index(f'name="{name}"')
        unit = xml.index('unit="K"', head)
        xml = xml[:unit] + 'unit="degC"' + xml[unit + len('unit="K"') :]
    out = tmp_path_factory.mktemp("units") / "celsius.fmu"
    return zip_like(emulator_fmu, out, {"modelDescription.xml": xml.encode()})


def test_fmu_units_are_honoured(emulator_fmu, celsius_fmu, week):
    ctl = constant_controls(START, 0.3)
    with FMUSystem(emulator_fmu) as plain, FMUSystem(celsius_fmu) as celsius:
        ref = plain.simulate(START, END, week, ctl)
        shifted = week.assign(weaTDryBul=week["weaTDryBul"] + 273.15)
        got = celsius.simulate(START, END, shifted, ctl)
    np.testing.assert_allclose(got[TZON], ref[TZON] + 273.15, rtol=0, atol=1e-9)


def test_inputs_map_and_renamed_outputs(emulator_fmu, week):
    ctl = constant_controls(START, 0.3)
    renamed = week.rename(columns={"weaTDryBul": "outdoor"})
    with (
        FMUSystem(emulator_fmu) as a,
        FMUSystem(
            emulator_fmu,
            inputs_map={"weaTDryBul": "outdoor", "weaHHorIR": None},
            outputs=["TZon_wes", "PTot"],
            outputs_map={"TZon_wes": "west"},
        ) as b,
    ):
        ref = a.simulate(START, END, week.assign(weaHHorIR=0.0), ctl)
        got = b.simulate(START, END, renamed.drop(columns="weaHHorIR"), ctl)
    assert list(got.columns) == ["west", "PTot"]
    np.testing.assert_allclose(got["west"], ref["TZon_wes"], rtol=0, atol=1e-12)


def test_parameters_are_set(emulator_fmu, week):
    ctl = constant_controls(START, 1.0)
    with FMUSystem(emulator_fmu, parameters={"QHeaMax_wes": 500.0, "etaHea": 0.5}) as s:
        out = s.simulate(START, END, week, ctl)
    np.testing.assert_allclose(out["PHea_wes"], 1000.0)  # 500 W of heat at 50% efficiency
    # a (value, unit) pair is converted to the unit the FMU declares (hRoo [m], default 3 m):
    # 300 cm gives the default run exactly, 400 cm (a taller room) does not
    runs = {}
    for label, value in (("default", None), ("300 cm", (300.0, "cm")), ("400 cm", (400.0, "cm"))):
        params = {} if value is None else {"hRoo": value}
        with FMUSystem(emulator_fmu, parameters=params) as s:
            runs[label] = s.simulate(START, END, week, ctl)[TZON]
    pd.testing.assert_frame_equal(runs["300 cm"], runs["default"])
    assert (runs["400 cm"] - runs["default"]).abs().to_numpy().max() > 0.01  # [K]
    with pytest.raises(FMUError, match="no variable named 'nonsense'"):
        FMUSystem(emulator_fmu, parameters={"nonsense": 1.0})


def test_default_epoch_is_local_standard_new_year(emulator_fmu, week):
    """The sample FMU declares timZon = -21600 s, so FMU time 0 is 2023-01-01 06:00 UTC; an
    explicit naive epoch is read as local standard time."""
    with FMUSystem(emulator_fmu) as s:
        s.reset(START)
        assert s.epoch == pd.Timestamp("2023-01-01 06:00", tz="UTC")
        assert s.tz_offset_hours == -6.0
    with FMUSystem(emulator_fmu, epoch="2023-01-02 00:00") as s:
        s.reset(START)
        assert s.epoch == pd.Timestamp("2023-01-02 06:00", tz="UTC")  # naive = local standard


def test_output_sample_rates(emulator_fmu, week):
    ctl = constant_controls(START, 0.3)
    with FMUSystem(emulator_fmu, outputs={"TZon_wes": 3600, "PTot": None}) as s:
        out = s.simulate(START, END, week, ctl)
    assert len(out) == 12 * 6 + 1
    hourly = out["TZon_wes"].dropna()
    assert len(hourly) == 13 and (hourly.index.minute == 0).all()
    assert out["PTot"].notna().all()
    with (
        FMUSystem(emulator_fmu, outputs={"TZon_wes": 900}) as s,
        pytest.raises(DataError, match="multiple of the step"),
    ):
        s.reset(START)


def test_naive_start_is_rejected(emulator_fmu):
    with FMUSystem(emulator_fmu) as s, pytest.raises(DataError, match="start has no time zone"):
        s.reset(pd.Timestamp("2023-01-09"))


def test_time_zone_comes_from_the_fmu_clock(emulator_fmu):
    with FMUSystem(emulator_fmu, tz_offset_hours=-8) as s:
        assert s.tz_offset_hours == -6.0  # the FMU's own solar clock uses timZon
        assert "tz_offset_hours=-8 ignored" in s.warnings[0]
    with FMUSystem(emulator_fmu, parameters={"timZon": -28800.0}) as s:
        s.reset(START)
        assert s.tz_offset_hours == -8.0 and s.epoch == pd.Timestamp("2023-01-01 08:00", tz="UTC")
