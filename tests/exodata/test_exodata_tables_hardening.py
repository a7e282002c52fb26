"""Parameter tables and constraints: the bad values found by fuzzing (issue 13) are refused."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError
from core.exodata import Constraint, read_constraints, read_parameters

HEADER = "Name,Free,Value,Minimum,Maximum,Covariance,Unit\n"


def _table(rows: str) -> bytes:
    return (HEADER + rows).encode()


# (case, row, column in the error, fragment of the sentence)
BAD_PARAMETERS = [
    ("value nan", "C,True,nan,0,10,,J/K\n", "Value", "not finite"),
    ("value inf", "C,True,inf,0,,,J/K\n", "Value", "not finite"),
    ("value -inf", "C,True,-inf,,10,,J/K\n", "Value", "not finite"),
    ("minimum inf", "C,True,1,inf,,,J/K\n", "Minimum", "not finite"),
    ("maximum -inf", "C,True,1,,-inf,,J/K\n", "Maximum", "not finite"),
    ("covariance inf", "C,True,1,0,10,inf,J/K\n", "Covariance", "not finite"),
    ("negative covariance", "C,True,1,0,10,-0.5,J/K\n", "Covariance", "negative Covariance"),
    ("value below 0 K", "T0,False,-300,,,,degC\n", "Value", "below absolute zero"),
    ("minimum -500 degC", "T0,True,20,-500,40,,degC\n", "Minimum", "below absolute zero"),
    ("maximum below 0 K", "T0,True,-280,-290,-275,,degC\n", "Value", "below absolute zero"),
    # found by the long hypothesis run: finite in its unit, inf in base units
    ("value overflows in m", "L,True,1e306,,,,furlong\n", "Value", "too large once converted"),
    ("covariance overflows", "L,True,0,,,1e304,furlong\n", "Covariance", "too large once"),
]


@pytest.mark.parametrize(
    "rows, column, fragment", [c[1:] for c in BAD_PARAMETERS], ids=[c[0] for c in BAD_PARAMETERS]
)
def test_bad_parameter_values_are_refused(rows, column, fragment):
    with pytest.raises(DataError) as err:
        read_parameters(_table(rows))
    assert err.value.line == 2 and err.value.column == column
    assert fragment in str(err.value) and err.value.expected and err.value.found


def test_unbounded_and_empty_cells_are_kept():
    table = read_parameters(_table("C,True,5,-inf,inf,,J/K\nT0,False,20,,,0.25,degC\n"))
    assert table.at["C", "Minimum"] == -np.inf and table.at["C", "Maximum"] == np.inf
    assert np.isnan(table.at["C", "Covariance"])
    assert table.at["T0", "Value"] == pytest.approx(293.15)
    assert table.at["T0", "Covariance"] == pytest.approx(0.25)  # K^2 = degC^2 (scale 1)


def test_temperature_difference_may_be_negative():
    table = read_parameters(_table("dT,True,-300,-400,0,,delta_degC\n"))
    assert table.at["dT", "Value"] == pytest.approx(-300.0)


def test_a_dataframe_with_nan_value_is_refused():
    frame = pd.DataFrame(
        {"Name": ["C"], "Free": [True], "Value": [np.nan], "Minimum": [0.0], "Maximum": [1.0],
         "Covariance": [np.nan], "Unit": ["J/K"]}
    )  # fmt: skip
    with pytest.raises(DataError) as err:
        read_parameters(frame)
    assert err.value.column == "Value"


UTC = pd.date_range("2026-01-05", periods=3, freq="1h", tz="UTC")

BAD_CONSTRAINTS = [
    ("weight '10' (string)", dict(kind="sGTE", value=293.15, weight="10"), "weight"),
    ("weight True", dict(kind="sLTE", value=297.15, weight=True), "weight"),
    ("weight nan", dict(kind="sGTE", value=293.15, weight=float("nan")), "weight"),
    ("weight -1", dict(kind="sGTE", value=293.15, weight=-1.0), "weight"),
    ("weight inf", dict(kind="sGTE", value=293.15, weight=float("inf")), "weight"),
    ("weight '10' on a hard bound", dict(kind="GTE", value=293.15, weight="10"), "weight"),
    ("bound -500 degC", dict(kind="GTE", value=-226.85), "absolute zero"),
    ("series below 0 K", dict(kind="LTE", value=pd.Series([290.0, -1.0, 295.0], UTC)), "absolute"),
    ("bound nan", dict(kind="GTE", value=float("nan")), "no value"),
    ("bound -inf", dict(kind="GTE", value=float("-inf")), "infinite"),
    ("series with inf", dict(kind="LTE", value=pd.Series([290.0, np.inf, 1.0], UTC)), "infinite"),
    ("value True", dict(kind="GTE", value=True), "bad value"),
    ("value '20'", dict(kind="GTE", value="20"), "bad value"),
]


@pytest.mark.parametrize(
    "kw, fragment", [c[1:] for c in BAD_CONSTRAINTS], ids=[c[0] for c in BAD_CONSTRAINTS]
)
def test_bad_constraints_are_typed_errors(kw, fragment):
    with pytest.raises(DataError) as err:
        Constraint("TZon_a", **kw)
    assert fragment in str(err.value) and "TZon_a" in str(err.value)


def test_good_constraints_still_build():
    assert Constraint("TZon_a", "sGTE", 293.15, 10).weight == 10
    assert Constraint("TZon_a", "dLTE", -0.001).value == -0.001  # a rate may be negative
    assert Constraint("QHea_a", "GTE", -5.0).value == -5.0  # only temperatures have 0 K
    band = pd.Series([290.0, np.nan, 295.0], UTC)  # NaN: no bound at that instant
    assert Constraint("TZon_a", "GTE", band).values_on(UTC[[0, 2]]).tolist() == [290.0, 295.0]


def test_read_constraints_weight_as_text_is_refused():
    frame = pd.DataFrame({"time": UTC, "Tmin": [20.0, 21.0, 22.0]})
    with pytest.raises(DataError) as err:
        read_constraints(frame, {"Tmin": ("TZon_a", "sGTE", "degC", "10")}, time_column="time")
    assert "weight" in str(err.value) and "'10'" in str(err.value)


def test_read_constraints_never_keeps_a_bound_below_absolute_zero():
    """-500 degC in a bound column: refused, or left empty by the CSV bounds policy; never
    kept as -226.85 K."""
    frame = pd.DataFrame({"time": UTC, "Tmin": [20.0, -500.0, 22.0]})
    try:
        cons, _ = read_constraints(frame, {"Tmin": ("TZon_a", "GTE", "degC")}, time_column="time")
    except DataError as err:
        assert "absolute zero" in str(err) or "Tmin" in str(err)
    else:
        assert np.isnan(cons[0].value.iloc[1]) or cons[0].value.iloc[1] >= 0
