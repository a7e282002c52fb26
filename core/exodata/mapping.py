"""Propose a column map (variable and unit per column) from column names and sample values.

The proposal is a starting point the UI shows for the user to confirm, never applied silently.
A unit written in the name (``TemperatureF``, ``Wind SpeedMPH``, ``Power [kW]``, ``T (°C)``) wins,
then one written in most cells (``55 °F``, ``12 mph``); otherwise the unit is judged from the values (relative humidity 0..100 is percent, 0..1 is a
fraction; temperatures above 200 are kelvin, above 45 Fahrenheit, else Celsius; pressure near 30
is inHg, near 1000 hPa, near 100 kPa, near 100000 Pa).
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from core.errors import UnitError
from core.exodata._clean import CELL_ALIASES, DEFAULT_REPLACE, NA_TOKENS, NUMBER_UNIT
from core.exodata._timeparse import _TIME_NAMES, _TIME_PREFIX
from core.units import base_unit, parse_unit
from core.variables import GLOSSARY, is_known

_BRACKET = re.compile(r"^(.*?)[\s_]*[\[(]\s*([^\])]+?)\s*[\])]\s*$")
# name suffixes that are units, longest first (matched on the lower-cased, unspaced name)
_SUFFIX_UNITS = (
    ("watts/m^2", "W/m2"),
    ("w/m^2", "W/m2"),
    ("w/m2", "W/m2"),
    ("degrees", "deg"),
    ("$/kwh", "$/kWh"),
    ("percent", "percent"),
    ("km/h", "km/h"),
    ("kmh", "km/h"),
    ("mph", "mph"),
    ("m/s", "m/s"),
    ("knots", "knot"),
    ("kwh", "kWh"),
    ("hpa", "hPa"),
    ("kpa", "kPa"),
    ("mbar", "mbar"),
    ("degc", "degC"),
    ("degf", "degF"),
    ("kw", "kW"),
    ("in", "inHg"),
    ("pa", "Pa"),
    ("%", "percent"),
    ("f", "degF"),
    ("c", "degC"),
    ("k", "K"),
    ("w", "W"),
)
# (pattern on the normalised name, variable); first match wins.
_PATTERNS: tuple[tuple[str, str | None], ...] = (
    (r"gust", None),
    (r"dew", "weaTDewPoi"),
    (r"wet ?bulb", "weaTWetBul"),
    (r"(sky|cloud) ?(sky )?cover|cloud", "weaNTot"),
    (r"wind ?dir|winddeg|^wd$", "weaWinDir"),
    (r"wind ?(speed|spd)|^ws$|^wind$", "weaWinSpe"),
    (r"humid|^rh$|relhum|^hum", "weaRelHum"),
    (r"press|baro|^slp$|^pres$|^patm$", "weaPAtm"),
    (r"direct|dni|dirnor", "weaHDirNor"),
    (r"diffuse|dhi|difhor", "weaHDifHor"),
    (r"global|ghi|solar|irradiance|glohor|pyrano|radiation", "weaHGloHor"),
    (r"infrared|hhorir", "weaHHorIR"),
    (r"price|tariff|\$", "price"),
    (r"precip|rain", "weaLiqPre"),
    (r"visib", "weaVis"),
    (
        r"(outdoor|outside|ambient|^oa|^out|dry ?bulb|air ?temp|^temp|^t$|^t ?out|^oat)",
        "weaTDryBul",
    ),
    (r"(power|demand|^kw$|^load$|electric|puissance|leistung)", "PTot"),
)


_CANONICAL = {"f": "degF", "°f": "degF", "c": "degC", "°c": "degC", "k": "K", "%": "percent"}
_CANONICAL |= {"°": "deg", "mph": "mph", "kw": "kW", "w": "W"}


def _normalise(name: str) -> str:
    text = re.sub(r"[_\-]+", " ", str(name)).strip().lower()
    return re.sub(r"\s+", " ", text)


def _split_unit(name: str) -> tuple[str, str | None]:
    """``'Wind SpeedMPH'`` -> ``('wind speed', 'mph')``; ``'T (°C)'`` -> ``('t', 'degC')``."""
    m = _BRACKET.match(str(name))
    if m:
        try:
            parse_unit(m.group(2))
            unit = m.group(2).strip()
            return _normalise(m.group(1)), _CANONICAL.get(unit.lower(), unit)
        except UnitError:
            pass
    low = _normalise(name)
    compact = low.replace(" ", "")
    for suffix, unit in _SUFFIX_UNITS:
        if compact.endswith(suffix) and len(compact) > len(suffix):
            stem = compact[: -len(suffix)]
            # a one-letter suffix is a unit only after a recognisable word (TemperatureF)
            after_word = re.search(r"(temp|temperature|point|bulb|t)$", stem)
            if len(suffix) == 1 and suffix not in ("%", "w") and not after_word:
                continue
            return low[: len(low) - len(suffix)].strip() if low.endswith(suffix) else stem, unit
    return low, None


def _numbers(values) -> np.ndarray:
    series = pd.Series(list(values) if values is not None else [], dtype=object).astype(str)
    number = series.str.strip().str.extract(NUMBER_UNIT)[0]  # "55 °F" -> "55"
    series = number.where(number.notna(), series)
    nums = pd.to_numeric(series.str.replace(",", ".", regex=False), errors="coerce")
    nums = nums.to_numpy(dtype=float)
    return nums[np.isfinite(nums) & ~np.isin(nums, (-9999.0, -999.0))]


def _mostly_text(values) -> bool:
    """True when most cells that are not missing-tokens are not numbers."""
    cells = [str(v).strip() for v in values]
    cells = [c for c in cells if c.lower() not in NA_TOKENS and c.lower() not in DEFAULT_REPLACE]
    if not cells:
        return False
    return _numbers(cells).size < 0.5 * len(cells)


def _unit_in_cells(values) -> str | None:
    """The unit most cells write after their number (``55 °F`` -> ``degF``), if most do."""
    cells = pd.Series([str(v).strip() for v in values or []], dtype=object)
    written = cells.str.extract(NUMBER_UNIT)[1].dropna()
    if written.empty or len(written) < 0.5 * len(cells):
        return None
    unit = str(written.mode().iloc[0])
    try:
        parse_unit(unit)
    except UnitError:
        return None
    return _CANONICAL.get(unit.lower(), unit)


def _unit_from_values(variable: str, nums: np.ndarray) -> str | None:
    if variable is None:
        return None
    stem = variable.split("_")[0]
    quantity = GLOSSARY[stem].quantity if stem in GLOSSARY else None
    if nums.size == 0:
        return GLOSSARY[stem].unit if stem in GLOSSARY else None
    med, top = float(np.median(nums)), float(np.max(nums))
    if quantity == "temperature":
        return "K" if med > 200 else ("degF" if top > 45 else "degC")
    if stem == "weaRelHum" or stem == "weaNTot":
        return "percent" if top > 1.5 else "1"
    if quantity == "pressure":
        for lo, hi, unit in ((20, 35, "inHg"), (80, 110, "kPa"), (700, 1100, "hPa")):
            if lo <= med <= hi:
                return unit
        return "Pa"
    if stem == "weaWinDir":
        return "deg" if top > 6.3 else "rad"
    if stem == "price":
        return "$/kWh" if med > 1e-4 else "$/J"
    if stem == "PTot":
        return "kW" if med < 1000 else "W"
    return GLOSSARY[stem].unit if stem in GLOSSARY else None


def suggest_mapping(columns, sample=None) -> dict[str, tuple[str | None, str | None]]:
    """Propose ``{column: (variable or None, unit or None)}`` for a table's columns.

    Parameters
    ----------
    columns : list of str
        Column names as in the file.
    sample : DataFrame or dict, optional
        Some rows of the table (values may be text such as ``Calm`` or ``-``).

    Returns
    -------
    dict
        Time columns and unrecognised columns get ``(None, unit-in-name or None)``.
    """
    out: dict[str, tuple[str | None, str | None]] = {}
    used: set[str] = set()
    for col in columns:
        values = None
        if sample is not None and col in sample:
            values = sample[col]
            values = values.tolist() if hasattr(values, "tolist") else list(values)
        if _TIME_NAMES.match(str(col)) or _TIME_PREFIX.match(str(col)):
            out[col] = (None, None)
            continue
        if is_known(str(col).strip()):
            name = str(col).strip()
            out[col] = (name, GLOSSARY[name.split("_")[0]].unit)
            used.add(name)
            continue
        stem, unit = _split_unit(col)
        variable = None
        for pattern, var in _PATTERNS:
            if re.search(pattern, stem):
                variable = var
                break
        if variable in used:
            variable = None
        nums = _numbers(values)
        if values and _mostly_text(values):
            variable = None  # mostly text (e.g. "West", "Calm"): not a numeric signal
        if unit == "inHg" and variable != "weaPAtm":
            unit = "in"
        if unit == "mph" and variable == "weaVis":
            unit = "mi"
        if variable is None and unit is not None and "PTot" not in used:
            try:
                if base_unit(unit) == "W":
                    variable = "PTot"  # an unnamed power column: the building's meter
            except UnitError:
                pass
        if variable is not None and unit is None:
            unit = _unit_in_cells(values)
            if unit is not None and variable.split("_")[0] == "weaPAtm":
                unit = CELL_ALIASES.get(unit, unit)  # Weather Underground's "in" is inHg
        if variable is not None and unit is None:
            unit = _unit_from_values(variable, nums)
        if variable is not None:
            used.add(variable)
        out[col] = (variable, unit)
    return out
