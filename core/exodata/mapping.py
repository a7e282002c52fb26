"""Propose a column map (variable and unit per column) from column names and sample values.

The proposal is a starting point the UI shows for the user to confirm, never applied silently.

Units. A unit written in the name (``TemperatureF``, ``Wind SpeedMPH``, ``Power [kW]``,
``T (°C)``, a column called ``kW``) wins, then one written in most cells (``55 °F``, ``12 mph``);
otherwise the unit is judged from the values (relative humidity 0..100 is percent, 0..1 is a
fraction; temperatures above 200 are kelvin, above 45 Fahrenheit, else Celsius; pressure near 30
is inHg, near 1000 hPa, near 100 kPa, near 100000 Pa; powers below 1000 are kW).

Building-automation names. A BMS export names its points by a zone or equipment label and a
signal: ``Zone 1 Space Temp (°F)``, ``North Office Zone Temp``, ``RTU-1 Htg kW``,
``VAV-2 Reheat Valve %``, ``Zone 2 Clg Setpoint``, ``OA Temp``, ``Main Meter kW``. The signal
words give the variable (zone air temperature, heating or cooling power, set point, valve
signal, occupancy, outdoor air, the building meter); supply, return and mixed air, dampers,
fans, flows and statuses are recognised and left unmapped (the glossary has no such variable).
The label gives the zone: ``Zone 1`` becomes ``zone-1``, ``North Office`` ``north-office``
(zone names are letters, digits and ``-``). An
equipment label (``RTU-1``) is paired with the zone of the same number, else with the only zone,
else with the zones in order when there are as many of each; otherwise it names its own zone.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from core.errors import UnitError
from core.exodata._clean import CELL_ALIASES, DEFAULT_REPLACE, NA_TOKENS, NUMBER_UNIT
from core.exodata._timeparse import _TIME_NAMES, _TIME_PREFIX
from core.units import base_unit, parse_unit
from core.variables import GLOSSARY, is_known, split_zone

DEFAULT_ZONE = "zone-1"
"""Zone of a per-zone signal whose name carries no zone label (``Space Temp``, ``Heating kW``)."""

_BRACKET = re.compile(r"^(.*?)[\s_]*[\[(]\s*([^\])]+?)\s*[\])]\s*$")
# name suffixes that are units, longest first (matched on the lower-cased, unspaced name)
_SUFFIX_UNITS = (
    ("watts/m^2", "W/m2"),
    ("w/m^2", "W/m2"),
    ("w/m2", "W/m2"),
    ("degrees", "deg"),
    ("$/kwh", "$/kWh"),
    ("percent", "percent"),
    ("kbtu/h", "kBtuh"),
    ("btu/h", "Btuh"),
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
    ("°c", "degC"),
    ("°f", "degF"),
    ("kw", "kW"),
    ("in", "inHg"),
    ("pa", "Pa"),
    ("%", "percent"),
    ("f", "degF"),
    ("c", "degC"),
    ("k", "K"),
    ("w", "W"),
)
# a whole column name that is a unit (``kW``): only these, so ``In`` or ``C`` stay names
_WHOLE_UNITS = {"kw": "kW", "w": "W", "kwh": "kWh", "degf": "degF", "degc": "degC", "%": "percent"}
_WHOLE_UNITS |= {"°f": "degF", "°c": "degC", "btu/h": "Btuh", "kbtu/h": "kBtuh"}
# (pattern on the normalised name, variable) for weather and prices; first match wins.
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
_CANONICAL |= {"kbtu/h": "kBtuh", "btu/h": "Btuh", "°": "deg", "mph": "mph", "kw": "kW", "w": "W", "deg f": "degF", "deg c": "degC"}

# -- building-automation vocabulary (tokens after :func:`_tokens`) --------------------------------

_SYNONYMS = {
    "temperature": "temp", "tmp": "temp", "t": "temp", "zn": "zone", "znt": "zone temp",
    "zat": "zone temp", "spc": "space", "rm": "room", "indoor": "zone", "htg": "heat",
    "heating": "heat", "reheat": "heat", "rht": "heat", "heater": "heat", "clg": "cool",
    "cooling": "cool", "chw": "cool", "hw": "heat", "hhw": "heat", "stpt": "setpoint", "sp": "setpoint", "spt": "setpoint",
    "setpt": "setpoint", "sepoint": "setpoint", "vlv": "valve", "dmpr": "damper", "dpr": "damper",
    "sts": "status", "stat": "status", "oa": "outdoor", "osa": "outdoor", "outside": "outdoor",
    "ambient": "outdoor", "out": "outdoor", "oat": "outdoor temp", "sa": "supply",
    "sat": "supply temp", "dat": "supply temp", "discharge": "supply", "da": "supply",
    "ra": "return", "rat": "return temp", "ma": "mixed", "mat": "mixed temp", "pwr": "power",
    "kw": "power", "demand": "power", "rh": "humidity", "humid": "humidity", "hum": "humidity",
    "occ": "occupancy", "occupied": "occupancy", "bldg": "building", "whole": "building",
    "main": "meter", "mtr": "meter", "elec": "electric", "cmd": "command", "sig": "signal",
}  # fmt: skip
_ZONE_WORDS = {"zone", "space", "room"}
_EQUIPMENT = {
    "rtu", "ahu", "vav", "fcu", "hp", "uh", "bb", "baseboard", "radiator", "boiler", "furnace",
    "unit", "heat pump", "crac", "mau", "doas", "erv", "hrv", "vrf", "cuh", "rad", "ihp",
}  # fmt: skip
_FILLER = {
    "temp", "air", "the", "of", "avg", "average", "actual", "value", "pv", "reading", "sensor",
    "present", "current", "measured", "meas", "elec", "electric", "power", "energy", "input",
    "total", "level", "position", "pos", "output", "signal", "command", "percent", "pct",
}  # fmt: skip
_KEYWORDS = {
    "heat", "cool", "setpoint", "valve", "damper", "status", "outdoor", "supply", "return",
    "mixed", "humidity", "occupancy", "building", "meter", "gas", "set", "point",
}  # fmt: skip
# points a BMS has that the glossary has no variable for: recognised, left unmapped
_NO_VARIABLE = {
    "supply", "return", "mixed", "damper", "fan", "pump", "flow", "cfm", "co2", "ppm", "static",
    "duct", "filter", "voc", "status", "alarm", "fault", "enable", "mode", "lighting", "lights",
    "plug", "receptacle", "elevator", "speed", "freq", "hz", "vfd", "amps", "volts", "runtime",
}  # fmt: skip
_ZONED_SIGNALS = {"TZon", "TSet", "TSetCoo", "RHZon", "occ"}  # name the zones
_EQUIPMENT_SIGNALS = {"PHea", "PCoo", "conHea", "conCoo"}  # follow the zones


def _normalise(name: str) -> str:
    text = re.sub(r"[_\-]+", " ", str(name)).strip().lower()
    return re.sub(r"\s+", " ", text)


def _canonical(unit: str) -> str:
    return _CANONICAL.get(unit.strip().lower(), unit.strip())


def _strip_suffix(name: str, suffix: str) -> str:
    """``name`` without its last characters that spell ``suffix`` (spaces and ``_-`` skipped)."""
    i = len(name)
    for ch in reversed(suffix):
        while i > 0 and name[i - 1] in " _-":
            i -= 1
        if i == 0 or name[i - 1].lower() != ch:
            return name
        i -= 1
    return name[:i].rstrip(" _-")


def _split_unit_raw(name: str) -> tuple[str, str | None]:
    """``'Wind SpeedMPH'`` -> ``('Wind Speed', 'mph')``; ``'kW'`` -> ``('', 'kW')`` (case kept)."""
    text = str(name).strip()
    if text.lower().replace(" ", "") in _WHOLE_UNITS:
        return "", _WHOLE_UNITS[text.lower().replace(" ", "")]
    m = _BRACKET.match(text)
    if m:
        try:
            parse_unit(m.group(2))
            return m.group(1).strip(), _canonical(m.group(2))
        except UnitError:
            pass
    compact = re.sub(r"[\s_\-]+", "", text.lower())
    for suffix, unit in _SUFFIX_UNITS:
        if compact.endswith(suffix) and len(compact) > len(suffix):
            stem = compact[: -len(suffix)]
            # a one-letter suffix is a unit only after a recognisable word (TemperatureF)
            after_word = re.search(r"(temp|temperature|point|bulb|t|°)$", stem)
            if len(suffix) == 1 and suffix not in ("%", "w") and not after_word:
                continue
            if suffix == "w" and not re.search(r"[\s_\-(]w$", text.lower()):
                continue  # "Flow", "Window": a W glued to a word is a letter, not watts
            return _strip_suffix(text, suffix).rstrip("°").strip(), unit
    return text, None


def _split_unit(name: str) -> tuple[str, str | None]:
    """``'Wind SpeedMPH'`` -> ``('wind speed', 'mph')``; ``'T (°C)'`` -> ``('t', 'degC')``."""
    stem, unit = _split_unit_raw(name)
    return _normalise(stem), unit


def _tokens(stem: str) -> list[str]:
    """Words of a point name: camel case and letter-digit runs split, synonyms resolved."""
    text = re.sub(r"([a-z])([A-Z])", r"\1 \2", stem)
    text = re.sub(r"([A-Za-z])(\d)", r"\1 \2", text)
    text = re.sub(r"(\d)([A-Za-z])", r"\1 \2", text)
    words = re.split(r"[\s_\-:./\\|,;#]+", text.lower())
    out: list[str] = []
    for word in words:
        if word:
            out.extend(_SYNONYMS.get(word, word).split())
    # "set point" is one word; "heat pump" is equipment
    joined = " ".join(out).replace("set point", "setpoint").replace("heat pump", "heatpump")
    return joined.split()


def _label(tokens: list[str]) -> list[str]:
    """The zone or equipment label in ``tokens``: what is left after the signal words.

    ``zone``, ``space`` and ``room`` stay when a number or a one-letter id follows (``Zone 1``,
    ``Room B``), else they are signal words (``North Office Zone Temp``).
    """
    kept: list[str] = []
    for i, word in enumerate(tokens):
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ""
        if word in _ZONE_WORDS:
            if nxt.isdigit() or (len(nxt) == 1 and nxt.isalpha()):
                kept.append("zone" if word == "zone" else word)
            continue
        if word in _FILLER or word in _KEYWORDS or word in _NO_VARIABLE:
            continue
        kept.append(word)
    return kept


def _power_like(unit: str | None) -> bool:
    if unit is None:
        return False
    try:
        return base_unit(unit) == "W"
    except UnitError:
        return False


def _temperature_like(unit: str | None) -> bool:
    if unit is None:
        return False
    try:
        return base_unit(unit) == "K"
    except UnitError:
        return False


def _bms_signal(tokens: list[str], unit: str | None) -> tuple[str | None, bool] | None:
    """``(variable stem or None, recognised)`` for a building-automation point, or ``None`` when
    the name is not one (then the weather patterns decide)."""
    words = set(tokens)
    label = _label(tokens)
    zoned = bool(words & _ZONE_WORDS) or bool(label)
    heat, cool = "heat" in words, "cool" in words
    temp = "temp" in words or _temperature_like(unit)
    if words & {"dew", "wet", "wetbulb", "wind", "gust", "solar", "ghi", "dni", "dhi", "price"}:
        return None
    if "occupancy" in words:
        return "occ", True
    if "setpoint" in words:
        if words & {"supply", "return", "mixed", "static", "duct", "flow", "co2"}:
            return None, True
        return ("TSetCoo" if cool and not heat else "TSet"), True
    if words & {"valve"} or (words & {"output", "signal", "command"} and unit == "percent"):
        if cool and not heat:
            return "conCoo", True
        return ("conHea" if heat else None), True
    if words & _NO_VARIABLE:
        return None, True
    if "humidity" in words:
        if "outdoor" in words:
            return "weaRelHum", True
        return ("RHZon", True) if zoned else None
    if "outdoor" in words and temp:
        return "weaTDryBul", True
    if _power_like(unit) or words & {"power", "energy", "meter", "gas"}:
        if not (_power_like(unit) or unit is None):
            return None, False  # kWh and the like: an energy count, not a power
        if "gas" in words:
            return "PGas", True
        if heat and not cool:
            return "PHea", True
        if cool and not heat:
            return "PCoo", True
        if heat or cool:
            return None, True  # a heat pump's total: neither heating nor cooling alone
        if words & {"building", "meter"} or not label:
            return "PTot", True
        return None, True  # a power of some equipment that is not the building's meter
    if temp and zoned:
        if "slab" in words:
            return "TSla", True
        return "TZon", True
    return None


def _numbers(values) -> np.ndarray:
    """The numbers among ``values``: ``1.2E3`` is 1200, ``55 °F`` is 55, ``21,5`` is 21.5."""
    series = pd.Series(list(values) if values is not None else [], dtype=object).astype(str)
    series = series.str.strip()
    plain = pd.to_numeric(series.str.replace(",", ".", regex=False), errors="coerce")
    number = series.str.extract(NUMBER_UNIT)[0]  # "55 °F" -> "55"
    with_unit = pd.to_numeric(number.str.replace(",", ".", regex=False), errors="coerce")
    nums = plain.where(plain.notna(), with_unit).to_numpy(dtype=float)
    return nums[np.isfinite(nums) & ~np.isin(nums, (-9999.0, -999.0))]


def _mostly_text(values) -> bool:
    """True when most cells that are not missing-tokens are not numbers."""
    cells = [str(v).strip() for v in values]
    cells = [c for c in cells if c.lower() not in NA_TOKENS and c.lower() not in DEFAULT_REPLACE]
    if not cells:
        return False
    return _numbers(cells).size < 0.5 * len(cells)


def _unit_in_cells(values) -> str | None:
    """The unit most cells write after their number (``55 °F`` -> ``degF``), if most do.

    A cell that is a number as it stands (``1.2E3``) writes no unit.
    """
    cells = pd.Series([str(v).strip() for v in values or []], dtype=object)
    plain = pd.to_numeric(cells.str.replace(",", ".", regex=False), errors="coerce")
    written = cells[plain.isna()].str.extract(NUMBER_UNIT)[1].dropna()
    if written.empty or len(written) < 0.5 * len(cells):
        return None
    unit = str(written.mode().iloc[0])
    try:
        parse_unit(unit)
    except UnitError:
        return None
    return _canonical(unit)


def _unit_from_values(variable: str, nums: np.ndarray) -> str | None:
    if variable is None:
        return None
    stem = split_zone(variable)[0]
    quantity = GLOSSARY[stem].quantity if stem in GLOSSARY else None
    if nums.size == 0:
        return GLOSSARY[stem].unit if stem in GLOSSARY else None
    med, top = float(np.median(nums)), float(np.max(nums))
    if quantity == "temperature":
        return "K" if med > 200 else ("degF" if top > 45 else "degC")
    if quantity == "ratio":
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
    if quantity == "power":
        return "kW" if med < 1000 else "W"
    return GLOSSARY[stem].unit if stem in GLOSSARY else None


def _slug(words: list[str]) -> str:
    return "-".join(re.sub(r"[^a-z0-9]+", "", w) for w in words if re.sub(r"[^a-z0-9]+", "", w))


def _number_of(words: list[str]) -> tuple[int, ...]:
    return tuple(int(w) for w in words if w.isdigit())


def _zone_names(points: dict[str, tuple[str, list[str]]]) -> dict[str, str]:
    """``{column: zone}`` for per-zone points ``{column: (stem, label words)}`` (module doc)."""
    zone_of: dict[str, str] = {}
    zones: list[str] = []
    for col, (stem, label) in points.items():
        if stem in _ZONED_SIGNALS or not (set(label) & _EQUIPMENT):
            name = _slug(label) or DEFAULT_ZONE
            zone_of[col] = name
            if stem in _ZONED_SIGNALS and name not in zones:
                zones.append(name)
    equipment = [c for c, (stem, label) in points.items() if c not in zone_of]
    labels = list(dict.fromkeys(_slug(points[c][1]) for c in equipment))
    by_number = {_number_of(z.split("-")): z for z in zones if _number_of(z.split("-"))}
    for col in equipment:
        label = points[col][1]
        number = _number_of(label)
        if number and number in by_number:
            zone_of[col] = by_number[number]
        elif len(zones) == 1:
            zone_of[col] = zones[0]
        elif zones and len(labels) == len(zones):
            zone_of[col] = zones[labels.index(_slug(label))]
        else:
            zone_of[col] = _slug(label) or DEFAULT_ZONE
    # a point without a label (``Heating kW``) belongs to the only zone there is
    for col, (stem, label) in points.items():
        if not label and stem not in _ZONED_SIGNALS and len(zones) == 1:
            zone_of[col] = zones[0]
    return zone_of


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
        Time columns and unrecognised columns get ``(None, unit-in-name or None)``. Per-zone
        variables carry the zone read from the name (``TZon_zone-1``, ``PHea_north-office``).
    """
    found: dict[str, tuple[str | None, str | None]] = {}
    zoned: dict[str, tuple[str, list[str]]] = {}
    for col in columns:
        values = None
        if sample is not None and col in sample:
            values = sample[col]
            values = values.tolist() if hasattr(values, "tolist") else list(values)
        if _TIME_NAMES.match(str(col)) or _TIME_PREFIX.match(str(col)):
            found[col] = (None, None)
            continue
        if is_known(str(col).strip()):
            name = str(col).strip()
            found[col] = (name, GLOSSARY[split_zone(name)[0]].unit)
            continue
        raw_stem, unit = _split_unit_raw(col)
        stem = _normalise(raw_stem)
        tokens = _tokens(raw_stem)
        variable: str | None = None
        bms = _bms_signal(tokens, unit)
        if bms is not None:
            variable = bms[0]
        else:
            for pattern, var in _PATTERNS:
                if re.search(pattern, stem):
                    variable = var
                    break
        if values and _mostly_text(values):
            variable = None  # mostly text (e.g. "West", "Calm", "ON"): not a numeric signal
        if unit == "inHg" and variable != "weaPAtm":
            unit = "in"
        if unit == "mph" and variable == "weaVis":
            unit = "mi"
        if variable is None and bms is None and _power_like(unit):
            variable = "PTot"  # an unnamed power column: the building's meter
        if variable is not None and unit is None:
            unit = _unit_in_cells(values)
            if unit is not None and variable == "weaPAtm":
                unit = CELL_ALIASES.get(unit, unit)  # Weather Underground's "in" is inHg
        if variable is not None and unit is None:
            unit = _unit_from_values(variable, _numbers(values))
        if variable is not None and GLOSSARY[variable].zoned:
            zoned[col] = (variable, _label(tokens))
        found[col] = (variable, unit)
    zone_of = _zone_names(zoned)
    out: dict[str, tuple[str | None, str | None]] = {}
    used = {str(c).strip() for c in columns if is_known(str(c).strip())}
    for col in columns:
        variable, unit = found[col]
        if variable is not None and col in zone_of:
            variable = f"{variable}_{zone_of[col]}"
        if variable is not None and not is_known(str(col).strip()):
            if variable in used:
                variable = None  # the first column of a variable gets it
            else:
                used.add(variable)
        out[col] = (variable, unit)
    return out


def zones_of(mapping: dict[str, tuple[str | None, str | None]]) -> list[str]:
    """The zones a suggested (or chosen) mapping names, in column order."""
    found = (split_zone(v)[1] for v, _u in mapping.values() if v)
    return list(dict.fromkeys(z for z in found if z))
