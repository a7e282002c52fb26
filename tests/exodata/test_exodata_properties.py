"""Property tests (hypothesis) of read_epw, read_parameters and Constraint: for any input, a
result that keeps the data contract, or a core.errors error; never another exception, never a
silent wrong value. Profiles in tests/conftest.py (``MPC_STUDIO_HYPOTHESIS=long``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.errors import DataError, MPCStudioError
from core.exodata import Constraint, read_epw, read_parameters
from core.exodata.epw import YEAR_RANGE
from core.variables import is_known, lookup

SAMPLE = (
    Path(__file__).resolve().parents[2] / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
)
_LINES = SAMPLE.read_text().splitlines()
TWO_DAYS = [*_LINES[:7], "DATA PERIODS,1,1,Data,Sunday, 1/ 1, 1/ 2", *_LINES[8:56]]

TOKENS = st.one_of(
    st.sampled_from(["", " ", "nan", "NaN", "inf", "-inf", "+inf", '"', "'", "1e400", "-1e400",
                     "-999", "-9999", "99.9", "999", "9999", "0", "-0", "1.5", "0.5", "abc",
                     "1,5", "1_0", "0x10", "1e5", "—", "\t3", "3 ", "-725.85", "60", "24", "13"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**7), 10**7).map(str),
    st.text(alphabet=st.characters(codec="latin-1", exclude_characters="\n\r,"), max_size=6),
)  # fmt: skip

CELL = st.tuples(st.just("cell"), st.integers(0, 47), st.integers(1, 35), TOKENS)
HEADER = st.tuples(st.just("header"), st.sampled_from([(0, 6), (0, 7), (0, 8), (0, 9), (7, 2),
                                                       (7, 4), (7, 5), (7, 6)]), TOKENS)  # fmt: skip
ROWS = st.tuples(st.sampled_from(["drop", "dup", "cut"]), st.integers(0, 47), st.integers(0, 80))
LINE = st.tuples(st.just("line"), st.integers(0, 55), st.text(max_size=40))
OPS = st.lists(st.one_of(CELL, CELL, CELL, HEADER, ROWS, LINE), min_size=1, max_size=4)
YEARS = st.one_of(st.none(), st.integers(-10, 3100), st.sampled_from([2024.0, 2024.5, True, "2024"]))


def _apply(ops) -> tuple[list[str], dict[int, str]]:
    """The mutated lines, and ``{row: token}`` of field 7 (dry bulb) when only cells changed."""
    lines = list(TWO_DAYS)
    dry = {}
    for op in ops:
        kind = op[0]
        if kind == "cell":
            _, row, field, token = op
            if 8 + row >= len(lines):
                continue
            fields = lines[8 + row].split(",")
            if field > len(fields):
                continue
            fields[field - 1] = token
            lines[8 + row] = ",".join(fields)
            if field == 7:
                dry[row] = token
        elif kind == "header":
            _, (line, field), token = op
            fields = lines[line].split(",")
            if field < len(fields):
                fields[field] = token
            lines[line] = ",".join(fields)
        elif kind == "drop":
            del lines[8 + min(op[1], len(lines) - 9)]
        elif kind == "dup" and 8 + op[1] < len(lines):
            lines.insert(8 + op[1], lines[8 + op[1]])
        elif kind == "cut" and 8 + op[1] < len(lines):
            lines[8 + op[1]] = lines[8 + op[1]][: op[2]]
        elif kind == "line":
            lines[min(op[1], len(lines) - 1)] = op[2]
    return lines, dry


def _expected_dry_bulb(token: str) -> float | None:
    """The reader's answer for a dry-bulb cell by hand: the EPW missing code (>= 99.9 degC) and
    blanks are NaN, values far outside the glossary range NaN, near ones clipped; None when the
    cell must be an error."""
    text = token.strip()
    if text == "":
        return math.nan
    try:
        value = float(pd.to_numeric(text))
    except (ValueError, TypeError):
        return None
    if not math.isfinite(value):
        return None
    if value >= 99.9 - 1e-9:
        return math.nan
    kelvin = value + 273.15
    var = lookup("weaTDryBul")
    tol = 0.05 * (var.maximum - var.minimum)
    if kelvin < var.minimum - tol or kelvin > var.maximum + tol:
        return math.nan
    return min(max(kelvin, var.minimum), var.maximum)


def check_weather_contract(df: pd.DataFrame, meta: dict) -> None:
    """The data contract of a weather frame (docs/CONTRACTS.md)."""
    assert isinstance(df.index, pd.DatetimeIndex) and str(df.index.tz) == "UTC"
    assert len(df) > 0 and df.index.is_monotonic_increasing and df.index.is_unique
    assert YEAR_RANGE[0] <= meta["year"] <= YEAR_RANGE[1]
    for col in df.columns:
        assert is_known(col), col
        values = df[col].to_numpy(dtype=float)
        assert not np.isinf(values).any(), col
        var = lookup(col)
        finite = values[~np.isnan(values)]
        if var.minimum is not None:
            assert (finite >= var.minimum - 1e-9).all(), col
        if var.maximum is not None:
            assert (finite <= var.maximum + 1e-9).all(), col


@pytest.mark.slow
@given(ops=OPS, year=YEARS)
def test_read_epw_keeps_the_contract_or_raises_a_data_error(ops, year):
    lines, dry = _apply(ops)
    text = "\n".join(lines).encode("latin-1", errors="replace")
    try:
        df, meta = read_epw(text, year=year)
    except DataError as err:
        assert str(err) and err.message
        return
    check_weather_contract(df, meta)
    only_cells = all(op[0] == "cell" and op[2] > 5 for op in ops)
    if only_cells and year is None and len(df) == 48:
        for row, token in dry.items():
            want = _expected_dry_bulb(token)
            assert want is not None, f"{token!r} should have been refused"
            got = df["weaTDryBul"].iloc[row]
            assert (math.isnan(want) and math.isnan(got)) or got == pytest.approx(want), token


# ---- parameter tables ------------------------------------------------------------------------

NUMBER_CELLS = st.one_of(
    st.sampled_from(["", "nan", "inf", "-inf", "abc", "1e400", "-1", "0", "1e6", "-300", "300"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
ROW = st.tuples(
    st.sampled_from(["C", "R", "T0", "x y", "", "C"]),
    st.sampled_from(["True", "False", "maybe", "1", ""]),
    NUMBER_CELLS, NUMBER_CELLS, NUMBER_CELLS, NUMBER_CELLS,
    st.sampled_from(["J/K", "K/W", "degC", "K", "delta_degC", "furlong", "", "kW", "1"]),
)  # fmt: skip


@given(rows=st.lists(ROW, min_size=0, max_size=4))
def test_read_parameters_keeps_the_contract_or_raises(rows):
    text = "Name,Free,Value,Minimum,Maximum,Covariance,Unit\n" + "".join(
        ",".join(r) + "\n" for r in rows
    )
    try:
        table = read_parameters(text.encode())
    except DataError:
        return
    assert table.index.is_unique and len(table) == len(rows)
    assert list(table.columns) == ["Free", "Value", "Minimum", "Maximum", "Covariance", "Unit"]
    for name, row in table.iterrows():
        assert np.isfinite(row["Value"]), name
        lo = -np.inf if np.isnan(row["Minimum"]) else row["Minimum"]
        hi = np.inf if np.isnan(row["Maximum"]) else row["Maximum"]
        assert lo <= row["Value"] <= hi and lo != np.inf and hi != -np.inf, name
        cov = row["Covariance"]
        assert np.isnan(cov) or (np.isfinite(cov) and cov >= 0), name
        if row["Unit"] == "K":
            src = next(r for r in rows if r[0].strip() == name)
            if "delta" not in src[6]:
                assert row["Value"] >= 0 and (np.isnan(row["Minimum"]) or row["Minimum"] >= 0
                                              or row["Minimum"] == -np.inf)  # fmt: skip


WEIGHTS = st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 9),
                    st.sampled_from(["10", True, False, b"1", [1]]))  # fmt: skip
VALUES = st.one_of(
    st.none(), st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(["20", True]),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=3, max_size=3),
)  # fmt: skip
INDEX = pd.date_range("2026-01-05", periods=3, freq="1h", tz="UTC")


@given(
    variable=st.sampled_from(["TZon_a", "QHea_a", "PTot", "notaglossaryname"]),
    kind=st.sampled_from(["GTE", "LTE", "sGTE", "sLTE", "dGTE", "dLTE", "initial", "final",
                          "cyclic", "between"]),
    value=VALUES,
    weight=WEIGHTS,
)  # fmt: skip
def test_constraint_is_valid_or_a_data_error(variable, kind, value, weight):
    if isinstance(value, list):
        value = pd.Series(value, index=INDEX)
    try:
        c = Constraint(variable, kind, value, weight)
    except MPCStudioError:
        return
    if c.soft:
        assert isinstance(c.weight, int | float) and math.isfinite(c.weight) and c.weight > 0
    if kind != "cyclic":
        values = np.atleast_1d(c.value.to_numpy(float) if isinstance(c.value, pd.Series)
                               else float(c.value))  # fmt: skip
        assert not np.isinf(values).any()
        if variable == "TZon_a" and kind not in ("dGTE", "dLTE"):
            assert not (values < 0).any()
