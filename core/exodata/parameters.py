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
    """A cell as a float: empty (or ``nan``/``none``) is NaN, allowed only where not
    ``required``; ``-inf`` is allowed only as a Minimum and ``inf`` only as a Maximum (no
    bound); any other non-finite number is refused."""
    text = str(text).strip()
    empty = text == "" or text.lower() in ("nan", "none")
    if empty and not required:
        return np.nan
    try:
        value = np.nan if empty else float(text)
    except ValueError:
        raise DataError(
            "a parameter value is not a number",
            file=name,
            line=line,
            column=column,
            expected="a number",
            found=repr(text[:40]),
        ) from None
    if np.isfinite(value):
        return value
    if (column == "Minimum" and value == -np.inf) or (column == "Maximum" and value == np.inf):
        return value
    raise DataError(
        "a parameter value is empty" if text == "" else "a parameter value is not finite",
        file=name,
        line=line,
        column=column,
        expected="a finite number" + {"Minimum": " or -inf", "Maximum": " or inf"}.get(column, ""),
        found="an empty cell" if text == "" else repr(text[:40]),
    )


def _check_physical(pname, unit, base, row, name, line) -> None:
    """Negative covariance (a variance) and absolute temperatures below 0 K are refused."""
    if row["Covariance"] < 0:
        raise DataError(
            f"parameter '{pname}' has a negative Covariance (a variance)",
            file=name,
            line=line,
            column="Covariance",
            expected="a number >= 0 or an empty cell",
            found=f"{row['Covariance']:g}",
        )
    if base != "K" or "delta" in unit.lower():
        return
    for c in ("Value", "Minimum", "Maximum"):
        if row[c] < 0:  # NaN and -inf minimum (no bound) compare False / are skipped below
            if c == "Minimum" and row[c] == -np.inf:
                continue
            raise DataError(
                f"parameter '{pname}' is a temperature below absolute zero",
                file=name,
                line=line,
                column=c,
                expected="a temperature >= 0 K (-273.15 degC)",
                found=f"{row[c]:g} K",
            )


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
        for c in ("Value", "Minimum", "Maximum", "Covariance"):
            if np.isfinite(vals[c]) and not np.isfinite(row[c]):
                raise DataError(
                    f"parameter '{pname}' is too large once converted to {base}",
                    file=name,
                    line=line,
                    column=c,
                    expected=f"a number whose value in {base} is finite",
                    found=f"{vals[c]:g} {unit}",
                )
        _check_physical(pname, unit, base, row, name, line)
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
