"""Parameter tables (MPCPy CSV) and the readers of loads, controls, prices and constraints."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, UnitError
from core.exodata import (
    read_constraints,
    read_controls,
    read_internal_loads,
    read_other_inputs,
    read_parameters,
    read_prices,
    write_parameters,
)

DATA = Path(__file__).resolve().parents[1] / "data" / "exodata"
TZ = "America/Chicago"


def test_read_parameters_base_units():
    table = read_parameters(DATA / "rc_parameters_mpcpy.csv")
    assert list(table.columns) == ["Free", "Value", "Minimum", "Maximum", "Covariance", "Unit"]
    c = table.loc["heatCapacitor.C"]
    # 3000 kJ/K = 3e6 J/K; the variance scales with the square of 1000
    assert (c.Value, c.Minimum, c.Maximum, c.Covariance, c.Unit) == (3e6, 1e6, 1e7, 1e8, "J/K")
    assert bool(c.Free) is True
    t0 = table.loc["zone.T0"]
    # degC -> K is an offset: values shift by 273.15, the variance does not change
    assert t0.Value == pytest.approx(293.15) and t0.Covariance == pytest.approx(0.25)
    u = table.loc["window.U"]
    assert not u.Free and np.isnan(u.Minimum) and np.isnan(u.Covariance)
    assert table.loc["heater.eta", "Unit"] == "1"


def test_parameters_round_trip_and_display_units(tmp_path):
    table = read_parameters(DATA / "rc_parameters_mpcpy.csv")
    text = write_parameters(table)
    again = read_parameters(io.StringIO(text))
    pd.testing.assert_frame_equal(table, again, rtol=1e-9)
    path = tmp_path / "out.csv"
    write_parameters(table, path, units={"heatCapacitor.C": "kJ/K", "zone.T0": "degC"})
    back = pd.read_csv(path).set_index("Name")
    assert back.loc["heatCapacitor.C", "Value"] == pytest.approx(3000)
    assert back.loc["heatCapacitor.C", "Covariance"] == pytest.approx(100)
    assert back.loc["zone.T0", "Value"] == pytest.approx(20)
    assert back.loc["zone.T0", "Unit"] == "degC"
    pd.testing.assert_frame_equal(read_parameters(path), table, rtol=1e-9)


def _params(tmp_path, rows: str):
    path = tmp_path / "p.csv"
    path.write_text("Name,Free,Value,Minimum,Maximum,Covariance,Unit\n" + rows)
    return path


@pytest.mark.parametrize(
    "rows, error, fragment, line, column",
    [
        ("C,True,abc,1,2,,J/K\n", DataError, "not a number", 2, "Value"),
        ("C,maybe,1,0,2,,J/K\n", DataError, "boolean", 2, "Free"),
        ("C,True,1,0,2,,J/furlong\n", UnitError, "furlong", 2, "Unit"),
        ("C,True,5,0,2,,J/K\n", DataError, "outside its bounds", 2, "Value"),
        ("C,True,1,3,2,,J/K\n", DataError, "Minimum above Maximum", 2, None),
        ("C,True,1,0,2,,J/K\nC,True,1,0,2,,J/K\n", DataError, "twice", 3, "Name"),
        ("C,True,,0,2,,J/K\n", DataError, "empty", 2, "Value"),
    ],
)
def test_parameter_errors(tmp_path, rows, error, fragment, line, column):
    with pytest.raises(error) as err:
        read_parameters(_params(tmp_path, rows))
    assert fragment in str(err.value)
    assert err.value.line == line and err.value.column == column
    assert err.value.file == "p.csv"


def test_parameter_wrong_kind_of_file():
    with pytest.raises(DataError) as err:
        read_parameters(DATA / "messy_utc.csv")
    assert "not a parameter table" in str(err.value) and err.value.column == "Name"


def test_parameters_from_dataframe():
    frame = pd.DataFrame(
        {
            "Name": ["R"],
            "Free": [True],
            "Value": [2.0],
            "Minimum": [1.0],
            "Maximum": [3.0],
            "Covariance": [np.nan],
            "Unit": ["K/kW"],
        }
    )
    table = read_parameters(frame)
    assert table.loc["R", "Value"] == pytest.approx(0.002) and table.loc["R", "Unit"] == "K/W"


def test_read_internal_loads_and_kind_check():
    mapping = {
        "conv_w": ("intConGai_wes", "W"),
        "rad_w": ("intRadGai_wes", "W"),
        "lat_w": ("intLatGai_wes", "W"),
        "conv_e": ("intConGai_eas", "W"),
    }
    df, _ = read_internal_loads(DATA / "internal_loads_2zones.csv", mapping, tz=TZ)
    assert df.index[0] == pd.Timestamp("2024-01-08 13:00", tz="UTC")
    assert df["intLatGai_wes"].tolist() == [50.0, 400.0, 400.0]
    with pytest.raises(DataError) as err:
        read_internal_loads(DATA / "internal_loads_2zones.csv", {"conv_w": ("TZon_wes", "K")})
    assert err.value.column == "conv_w" and "not an internal load" in str(err.value)


def test_read_prices_units():
    mapping = {
        "Energy price [$/kWh]": ("price", "$/kWh"),
        "Demand price [$/kW]": ("priceDem", "$/kW"),
    }
    df, _ = read_prices(DATA / "prices_tou.csv", mapping, tz=TZ)
    assert df["price"].iloc[1] == pytest.approx(0.50 / 3.6e6)
    assert df["priceDem"].iloc[0] == pytest.approx(0.015)
    with pytest.raises(DataError, match="not a price"):
        read_prices(DATA / "prices_tou.csv", {"Energy price [$/kWh]": ("PTot", "kW")}, tz=TZ)


def test_read_controls_from_dataframe():
    idx = pd.date_range("2024-01-01", periods=3, freq="1h", tz="UTC")
    frame = pd.DataFrame({"u": [0.0, 50.0, 100.0]}, index=idx)
    df, _ = read_controls(frame, {"u": ("conHea_wes", "percent")})
    assert df["conHea_wes"].tolist() == [0.0, 0.5, 1.0]
    with pytest.raises(DataError, match="not a control"):
        read_controls(frame, {"u": ("weaTDryBul", "degC")})
    other, _ = read_other_inputs(frame, {"u": ("PTot", "kW")})
    assert other["PTot"].iloc[2] == 100000.0


def test_read_constraints_bounds_rates_and_soft():
    cmap = {
        "Tmin_wes": ("TZon_wes", "GTE", "degC"),
        "Tmax_wes": ("TZon_wes", "sLTE", "degC", 10.0),
        "Qmax_wes": ("QHea_wes", "LTE", "kW"),
        "dTmax": ("TZon_wes", "dLTE", "K/h"),
    }
    cons, meta = read_constraints(DATA / "constraints_wes.csv", cmap, tz=TZ)
    kinds = [(c.variable, c.kind) for c in cons]
    assert kinds == [
        ("TZon_wes", "GTE"),
        ("TZon_wes", "sLTE"),
        ("QHea_wes", "LTE"),
        ("TZon_wes", "dLTE"),
    ]
    lo, hi, qmax, rate = cons
    assert lo.value.iloc[1] == pytest.approx(294.15)
    assert lo.value.index[1] == pd.Timestamp("2024-01-08 14:00", tz="UTC")
    assert hi.weight == 10.0 and hi.value.iloc[1] == pytest.approx(297.15)
    assert qmax.value.iloc[0] == 5000.0
    assert rate.value.iloc[0] == pytest.approx(2 / 3600)  # 2 K/h in K/s
    assert meta["constraints"]["dTmax"]["kind"] == "dLTE"
    init, _ = read_constraints(
        DATA / "constraints_wes.csv", {"Tmin_wes": ("TZon_wes", "initial", "degC")}, tz=TZ
    )
    assert init[0].value == pytest.approx(288.15)


def test_read_constraints_errors():
    path = DATA / "constraints_wes.csv"
    with pytest.raises(DataError, match="unknown constraint kind"):
        read_constraints(path, {"Tmin_wes": ("TZon_wes", "between", "degC")}, tz=TZ)
    with pytest.raises(UnitError) as err:
        read_constraints(path, {"Tmin_wes": ("TZon_wes", "GTE", "kW")}, tz=TZ)
    assert err.value.column == "Tmin_wes"
    with pytest.raises(UnitError) as err:
        read_constraints(path, {"dTmax": ("TZon_wes", "dLTE", "kW")}, tz=TZ)
    assert err.value.column == "dTmax"
    with pytest.raises(DataError, match="weight"):
        read_constraints(path, {"Tmax_wes": ("TZon_wes", "sLTE", "degC")}, tz=TZ)
