"""Parameter tables in MPCPy's CSV format: ``Name,Free,Value,Minimum,Maximum,Covariance,Unit``.

On read, values, bounds and covariance are converted to base units (covariance, a variance, by
the square of the unit's scale factor); the ``Unit`` column then holds the base unit. On write,
``units={name: unit}`` converts chosen parameters back to a display unit.
"""

from __future__ import annotations

import io
import os

import numpy as np
import pandas as pd

from core.errors import DataError, UnitError
from core.exodata._source import PathOrBuffer, read_text
from core.exodata.tabular import _parse_table
from core.units import base_unit, convert

COLUMNS = ("Name", "Free", "Value", "Minimum", "Maximum", "Covariance", "Unit")
_TRUE = {"true", "1", "yes", "y", "t", "free"}
_FALSE = {"false", "0", "no", "n", "f", "fixed", ""}


def _scale(unit: str, base: str) -> float:
    """Multiplicative factor of a unit to its base (for differences and variances)."""
    return float(convert(1.0, unit, base) - convert(0.0, unit, base))


def _number(text: str, name: str, line: int, column: str, required: bool) -> float:
    text = str(text).strip()
    if text == "" or text.lower() in ("nan", "none", "-inf", "inf", "+inf"):
        if required and text == "":
            raise DataError(
                "a parameter value is empty",
                file=name,
                line=line,
                column=column,
                expected="a number",
                found="an empty cell",
            )
        return float(text) if text.lower() in ("-inf", "inf", "+inf") else np.nan
    try:
        return float(text)
    except ValueError:
        raise DataError(
            "a parameter value is not a number",
            file=name,
            line=line,
            column=column,
            expected="a number",
            found=repr(text),
        ) from None


def read_parameters(path_or_buffer: PathOrBuffer | pd.DataFrame) -> pd.DataFrame:
    """Read an MPCPy parameter table into base units.

    Returns
    -------
    DataFrame
        Indexed by ``Name``; columns ``Free`` (bool), ``Value Minimum Maximum Covariance``
        (float, base units, NaN where empty) and ``Unit`` (base unit).
    """
    if isinstance(path_or_buffer, pd.DataFrame):
        table = path_or_buffer.reset_index() if "Name" not in path_or_buffer else path_or_buffer
        table = table.astype(str).replace({"nan": "", "None": ""})
        name = "<DataFrame>"
        lines = np.arange(len(table)) + 1  # "line" = row number for a DataFrame
    else:
        text, name, _ = read_text(path_or_buffer)
        table, lines, _, _ = _parse_table(text, name, ",", ".")
    table.columns = [str(c).strip() for c in table.columns]
    lower = {c.lower(): c for c in table.columns}
    missing = [c for c in COLUMNS if c.lower() not in lower]
    if missing:
        raise DataError(
            "this is not a parameter table",
            file=name,
            line=1,
            column=missing[0],
            expected="columns " + ",".join(COLUMNS),
            found=",".join(table.columns),
        )
    rows = []
    seen: dict[str, int] = {}
    for i, rec in enumerate(table.to_dict("records")):
        line = int(lines[i])
        get = {c: str(rec[lower[c.lower()]]).strip() for c in COLUMNS}
        pname = get["Name"]
        if not pname:
            raise DataError("a parameter has no name", file=name, line=line, column="Name")
        if pname in seen:
            raise DataError(
                f"parameter '{pname}' appears twice",
                file=name,
                line=line,
                column="Name",
                expected="unique names",
                found=f"also on line {seen[pname]}",
            )
        seen[pname] = line
        free_text = get["Free"].lower()
        if free_text not in _TRUE | _FALSE:
            raise DataError(
                "the Free flag is not a boolean",
                file=name,
                line=line,
                column="Free",
                expected="True or False",
                found=repr(get["Free"]),
            )
        unit = get["Unit"] or "1"
        try:
            base = base_unit(unit)
        except UnitError as exc:
            raise UnitError(
                exc.message, file=name, line=line, column="Unit", expected=exc.expected,
                found=exc.found,
            ) from None  # fmt: skip
        vals = {
            c: _number(get[c], name, line, c, required=c == "Value")
            for c in ("Value", "Minimum", "Maximum", "Covariance")
        }
        lo, hi, value = vals["Minimum"], vals["Maximum"], vals["Value"]
        if not np.isnan(lo) and not np.isnan(hi) and lo > hi:
            raise DataError(
                f"parameter '{pname}' has Minimum above Maximum",
                file=name,
                line=line,
                expected="Minimum <= Maximum",
                found=f"{lo} > {hi}",
            )
        if (not np.isnan(lo) and value < lo) or (not np.isnan(hi) and value > hi):
            raise DataError(
                f"parameter '{pname}' has a Value outside its bounds",
                file=name,
                line=line,
                column="Value",
                expected=f"between {lo} and {hi}",
                found=str(value),
            )
        factor = _scale(unit, base)
        row = {"Name": pname, "Free": free_text in _TRUE}
        for c in ("Value", "Minimum", "Maximum"):
            row[c] = float(convert(vals[c], unit, base)) if np.isfinite(vals[c]) else vals[c]
        row["Covariance"] = vals["Covariance"] * factor**2
        row["Unit"] = base
        rows.append(row)
    if not rows:
        raise DataError("the parameter table has no rows", file=name, expected="one row or more")
    return pd.DataFrame(rows).set_index("Name")[list(COLUMNS[1:])]


def write_parameters(
    table: pd.DataFrame,
    path_or_buffer: str | os.PathLike | io.TextIOBase | None = None,
    units: dict[str, str] | None = None,
) -> str:
    """Write a parameter table (base units) in MPCPy's CSV format; return the CSV text.

    Parameters
    ----------
    table : DataFrame
        As returned by :func:`read_parameters` (indexed by ``Name``).
    path_or_buffer : path or text buffer, optional
        Where to write; the text is returned either way.
    units : dict, optional
        ``{name: display unit}`` for parameters to write in another unit than their base.
    """
    units = units or {}
    frame = table.reset_index() if "Name" not in table.columns else table.copy()
    out = []
    for rec in frame.to_dict("records"):
        base = str(rec.get("Unit") or "1")
        unit = units.get(rec["Name"], base)
        factor = _scale(base, unit)
        row = {"Name": rec["Name"], "Free": bool(rec["Free"])}
        for c in ("Value", "Minimum", "Maximum"):
            v = float(rec[c])
            row[c] = float(convert(v, base, unit)) if np.isfinite(v) else v
        row["Covariance"] = float(rec["Covariance"]) * factor**2
        row["Unit"] = unit
        out.append(row)
    text = pd.DataFrame(out, columns=list(COLUMNS)).to_csv(index=False, float_format="%.12g")
    text = text.replace(",nan", ",")
    if isinstance(path_or_buffer, str | os.PathLike):
        with open(path_or_buffer, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
    elif path_or_buffer is not None:
        path_or_buffer.write(text)
    return text
