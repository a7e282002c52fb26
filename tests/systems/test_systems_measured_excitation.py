"""MeasuredSystem replays records; excitation builds PRBS and step signals."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import read_csv
from core.systems import MeasuredSystem, excitation, mls

IDX = pd.date_range("2024-03-01", periods=49, freq="30min", tz="UTC")
HEATERS = ["conHea_wes", "conHea_hal", "conHea_eas"]


@pytest.fixture()
def record():
    t = np.arange(len(IDX))
    return pd.DataFrame({"TZon_wes": 293.0 + 0.01 * t, "PTot": 100.0 * t}, index=IDX)


def test_measured_replay_in_steps_matches_the_record(record):
    system = MeasuredSystem(record)
    system.reset(IDX[0])
    parts = [system.advance(IDX[0] + pd.Timedelta(hours=h)) for h in range(2, 25, 2)]
    pd.testing.assert_frame_equal(pd.concat(parts), record)
    assert system.time == IDX[-1]
    pd.testing.assert_frame_equal(system.simulate(IDX[2], IDX[6]), record.iloc[2:7])


def test_measured_controls_are_recorded_not_applied(record):
    system = MeasuredSystem(record, outputs=["TZon_wes"])
    assert system.applies_controls is False
    system.reset(IDX[0])
    ctl = pd.DataFrame({"conHea_wes": [1.0]}, index=IDX[:1])
    out = system.advance(IDX[4], controls=ctl)
    np.testing.assert_array_equal(out["TZon_wes"], record["TZon_wes"].iloc[:5])
    assert len(system.ignored_controls) == 1
    pd.testing.assert_frame_equal(system.ignored_controls[0], ctl)


def test_measured_system_from_a_csv_through_the_reader():
    """A building's CSV (local Chicago times, degC and kW) through read_csv into a system:
    replayed in UTC and base units (K, W)."""
    text = (
        "Timestamp,T west (degC),Meter (kW)\n"
        "2024-01-08 08:00,20.0,1.5\n2024-01-08 08:30,20.5,2.0\n"
        "2024-01-08 09:00,21.0,2.5\n2024-01-08 09:30,21.5,1.0\n"
    )
    data, _ = read_csv(
        io.StringIO(text),
        {"T west (degC)": ("TZon_wes", "degC"), "Meter (kW)": ("PTot", "kW")},
        tz="America/Chicago",
    )
    system = MeasuredSystem(data)
    start = pd.Timestamp("2024-01-08 14:00", tz="UTC")  # 08:00 CST
    system.reset(start)
    first = system.advance(start + pd.Timedelta("30min"))
    rest = system.advance(start + pd.Timedelta("90min"))
    np.testing.assert_allclose(first["TZon_wes"], [293.15, 293.65])
    np.testing.assert_allclose(rest["PTot"], [2500.0, 1000.0])
    assert rest.index[-1] == pd.Timestamp("2024-01-08 15:30", tz="UTC")


def test_measured_bad_use(record):
    with pytest.raises(DataError, match="lack requested outputs"):
        MeasuredSystem(record, outputs=["TZon_eas"])
    system = MeasuredSystem(record)
    with pytest.raises(DataError, match="outside the recorded data"):
        system.reset(IDX[0] - pd.Timedelta(days=1))
    system.reset(IDX[0])
    with pytest.raises(DataError, match="outside the recorded data"):
        system.advance(IDX[-1] + pd.Timedelta(hours=1))
    with pytest.raises(DataError, match="time-zone aware"):
        MeasuredSystem(record.tz_localize(None))


@pytest.mark.parametrize("bits", [5, 6, 7, 8, 9, 10, 11])
def test_mls_is_maximum_length(bits):
    """A maximum-length sequence of n bits has period 2^n - 1 with 2^(n-1) ones, and its
    circular autocorrelation (as +-1) is -1 at every nonzero lag (the defining property)."""
    seq = mls(bits)
    n = 2**bits - 1
    assert len(seq) == n and seq.sum() == 2 ** (bits - 1)
    s = 2.0 * seq - 1.0
    auto = np.array([np.dot(s, np.roll(s, k)) for k in range(1, n)])
    np.testing.assert_array_equal(auto, -1.0)


def test_prbs_excitation():
    idx = pd.date_range("2024-01-01", periods=6 * 24 * 14, freq="10min", tz="UTC")
    sig = excitation(idx, HEATERS, seed=4, hold=3600)
    assert list(sig.columns) == HEATERS and sig.index.equals(idx)
    assert set(np.unique(sig.to_numpy())) == {0.0, 1.0}
    for col in HEATERS:
        runs = np.diff(np.flatnonzero(np.diff(sig[col].to_numpy()) != 0))
        assert runs.min() >= 6  # at least one hour of 10-minute samples between switches
        assert 0.35 < sig[col].mean() < 0.65
    corr = np.corrcoef(sig.to_numpy().T)
    assert np.abs(corr[np.triu_indices(3, 1)]).max() < 0.2  # shifted MLS: nearly uncorrelated
    pd.testing.assert_frame_equal(sig, excitation(idx, HEATERS, seed=4, hold=3600))
    assert not sig.equals(excitation(idx, HEATERS, seed=5, hold=3600))


def test_step_excitation():
    idx = pd.date_range("2024-01-01", periods=6 * 24 * 3, freq="10min", tz="UTC")
    sig = excitation(idx, HEATERS, kind="steps", seed=0, step_hold=6 * 3600)
    assert set(np.unique(sig.to_numpy())) == {0.0, 0.25, 0.5, 0.75, 1.0}
    first = sig.iloc[: 6 * 6]
    assert (first.nunique() == 1).all()  # held for six hours
    assert sig["conHea_wes"].iloc[0] != sig["conHea_hal"].iloc[0]  # staggered


def test_excitation_bad_input():
    idx = pd.date_range("2024-01-01", periods=10, freq="10min", tz="UTC")
    with pytest.raises(DataError, match="unknown excitation kind"):
        excitation(idx, HEATERS, kind="chirp")
    with pytest.raises(DataError, match="tz-aware"):
        excitation(idx.tz_localize(None), HEATERS)
