"""Units: one pint registry for the whole project.

Inside ``core`` every value is in a base unit that follows the Modelica Standard Library (K, W, J,
Pa, s, m, kg, rad, 1 ...; prices in $/J and $/W). Units are converted only at the boundary: in the
readers (input) and in the UI or exports (display). This module parses the unit strings users type
in CSV headers and dropdowns (``degF``, ``Btuh``, ``inHg``, ``mph``, ``percent``, ``kWh``, ``$/kWh``,
``cents/kWh``, ``W/sf``, ``J/(kg.K)`` ...) and converts scalars, numpy arrays and pandas Series.

Conventions:

- ``Btu`` is the International Table British thermal unit (1055.05585262 J), as in ASHRAE;
  ``Btuh`` is Btu per hour.
- ``inwg`` (inch of water gauge) is the conventional 4 degC water column, 249.0889 Pa.
- ``inHg`` is pint's inch of mercury (3386.389 Pa); ``inH2O``, ``inWC`` mean ``inwg``.
- ``hp`` is the mechanical horsepower, 745.6999 W.
- ``sf``/``cf`` are square and cubic feet; ``cfm`` is cubic feet per minute.
- ``$``, ``USD`` and ``dollar`` are one currency unit; ``cents`` is 0.01 $. No exchange rates.
- ``.`` between unit names is a product (``m2.K``); a digit after a unit name is a power (``m2``).
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np
import pandas as pd
import pint

from core.errors import UnitError

ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
Q_ = ureg.Quantity

ureg.define("dollar = [currency] = USD")
ureg.define("cent = 0.01 dollar = cents")
ureg.define("Btuh = Btu / hour")
ureg.define("kBtuh = 1000 * Btu / hour")
ureg.define("kBtu = 1000 * Btu")
ureg.define("MBtu = 1e6 * Btu")
ureg.define("sf = foot ** 2")
ureg.define("cf = foot ** 3")
ureg.define("cfm = foot ** 3 / minute")
ureg.define("inwg = 249.0889 * pascal = inWC")
ureg.define("fc = lumen / foot ** 2 = footcandle_")
ureg.define("nt = candela / meter ** 2 = nit_")
ureg.define("ton_refrigeration = 12000 * Btu / hour = TR")

# Exact spellings users type that pint would read otherwise (``C`` is the coulomb in SI) or not at all.
_ALIASES: dict[str, str] = {
    "c": "degC",
    "°c": "degC",
    "deg c": "degC",
    "degc": "degC",
    "celsius": "degC",
    "f": "degF",
    "°f": "degF",
    "deg f": "degF",
    "degf": "degF",
    "fahrenheit": "degF",
    "r": "degR",
    "degr": "degR",
    "rankine": "degR",
    "k": "K",
    "kelvin": "K",
    "%": "percent",
    "pct": "percent",
    "-": "1",
    "": "1",
    "ratio": "1",
    "fraction": "1",
    "dimensionless": "1",
    "°": "deg",
    "degrees": "deg",
    "degree": "deg",
    "kw": "kW",
    "mw": "MW",
    "w": "W",
    "kwh": "kWh",
    "mwh": "MWh",
    "wh": "Wh",
    "btu/h": "Btuh",
    "btu/hr": "Btuh",
    "btuh": "Btuh",
    "kbtu/h": "kBtuh",
    "kbtu/hr": "kBtuh",
    "kbtuh": "kBtuh",
    "mbh": "kBtuh",
    "in hg": "inHg",
    "inhg": "inHg",
    "in wg": "inwg",
    "in. w.g.": "inwg",
    "in h2o": "inwg",
    "inh2o": "inwg",
    "inwc": "inwg",
    "mph": "mph",
    "kph": "km/h",
    "kmh": "km/h",
    "knots": "knot",
    "kt": "knot",
    "hr": "hour",
    "hrs": "hour",
    "sec": "s",
    "lux": "lx",
    "psi": "psi",
}

# Base units (Modelica SI); one per physical dimension. Angles and ratios share pint's empty
# dimensionality, so they are told apart by their root units.
BASE_UNITS: tuple[str, ...] = (
    "K", "W", "J", "Pa", "s", "m", "m2", "m3", "kg", "kg/s", "m3/s", "m/s", "rad", "1",
    "$", "$/J", "$/W", "W/m2", "J/m2", "lx", "cd/m2", "J/(kg.K)", "J/K", "J/(m2.K)", "K/W",
    "(m2.K)/W", "W/(m2.K)", "kg/m3", "kg/J", "W/K", "Hz", "A", "V",
)  # fmt: skip

# Quantity names the glossary and readers use, with their base unit.
QUANTITIES: dict[str, str] = {
    "temperature": "K",
    "temperature_difference": "K",
    "power": "W",
    "energy": "J",
    "pressure": "Pa",
    "time": "s",
    "length": "m",
    "area": "m2",
    "volume": "m3",
    "mass": "kg",
    "mass_flow": "kg/s",
    "volume_flow": "m3/s",
    "velocity": "m/s",
    "angle": "rad",
    "ratio": "1",
    "currency": "$",
    "energy_price": "$/J",
    "power_price": "$/W",
    "power_flux": "W/m2",
    "energy_intensity": "J/m2",
    "illuminance": "lx",
    "luminance": "cd/m2",
    "specific_heat": "J/(kg.K)",
    "heat_capacity": "J/K",
    "areal_heat_capacity": "J/(m2.K)",
    "thermal_resistance": "K/W",
    "areal_thermal_resistance": "(m2.K)/W",
    "heat_transfer_coefficient": "W/(m2.K)",
    "thermal_conductance": "W/K",
    "density": "kg/m3",
    "emission_factor": "kg/J",
    "aperture": "m2",
}

_POWER_AFTER_NAME = re.compile(r"(?<=[A-Za-z)])([0-9]+)(?![0-9]*\.[0-9])")
_DOT_PRODUCT = re.compile(r"(?<=[A-Za-z0-9)])\.(?=[A-Za-z(])")


def _normalise(text: str) -> str:
    """Rewrite a user's unit string into pint syntax."""
    raw = str(text).strip()
    alias = _ALIASES.get(raw.lower())
    if alias is not None:
        raw = alias
    s = raw.replace("²", "2").replace("³", "3").replace("·", ".").replace("×", "*")
    s = s.replace("$", "dollar ").replace("€", "dollar ")
    s = re.sub(r"\bcents?\b", "cent", s)
    s = re.sub(r"\s+/", "/", s)
    s = re.sub(r"/\s+", "/", s)
    s = s.strip()
    s = _DOT_PRODUCT.sub("*", s)
    s = _POWER_AFTER_NAME.sub(r"**\1", s)
    return s or "1"


@lru_cache(maxsize=512)
def parse_unit(text: str) -> pint.Unit:
    """Parse a unit string as users type it (``degF``, ``Btuh``, ``$/kWh``, ``W/(m2.K)`` ...).

    Raises :class:`~core.errors.UnitError` naming the string when pint does not know it.
    """
    s = _normalise(text)
    try:
        unit = ureg.parse_units(s)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, ValueError,
            AttributeError, TypeError, AssertionError) as exc:  # fmt: skip
        raise UnitError(
            f"unknown unit '{text}'",
            expected="a unit such as K, degC, degF, W, kW, Btuh, kWh, Pa, inHg, m/s, mph, percent, $/kWh",
            found=repr(text),
        ) from exc
    except Exception as exc:  # pint's tokenizer raises assorted errors on garbage
        raise UnitError(f"unknown unit '{text}'", found=repr(text)) from exc
    return unit


def _root_key(unit: pint.Unit) -> str:
    _, root = ureg.get_root_units(unit)
    return str(root)


@lru_cache(maxsize=1)
def _base_by_root() -> dict[str, str]:
    return {_root_key(parse_unit(b)): b for b in BASE_UNITS}


@lru_cache(maxsize=512)
def base_unit(unit_or_quantity: str) -> str:
    """The base unit for a unit string (``degF`` -> ``K``) or a quantity name (``power`` -> ``W``)."""
    if unit_or_quantity in QUANTITIES:
        return QUANTITIES[unit_or_quantity]
    unit = parse_unit(unit_or_quantity)
    key = _root_key(unit)
    try:
        return _base_by_root()[key]
    except KeyError:
        raise UnitError(
            f"unit '{unit_or_quantity}' has no base unit in MPC Studio's unit set",
            expected="one of " + ", ".join(BASE_UNITS),
            found=f"a unit of dimension {unit.dimensionality}",
        ) from None


def check_quantity(unit: str, quantity: str, *, column: str | None = None) -> None:
    """Raise :class:`UnitError` unless ``unit`` measures ``quantity`` (e.g. ``degF`` is a temperature)."""
    if quantity not in QUANTITIES:
        raise UnitError(
            f"unknown quantity '{quantity}'", expected="one of " + ", ".join(QUANTITIES)
        )
    want = QUANTITIES[quantity]
    try:
        got = base_unit(unit)
    except UnitError as exc:
        raise UnitError(
            exc.message, column=column, expected=exc.expected, found=exc.found
        ) from None
    if got != want:
        raise UnitError(
            f"unit '{unit}' does not measure {quantity.replace('_', ' ')}",
            column=column,
            expected=f"a unit convertible to {want}",
            found=f"'{unit}' (a unit of {got})",
        )


def convert(value, from_unit: str, to_unit: str):
    """Convert ``value`` from one unit to another.

    ``value`` may be a scalar, a sequence, a numpy array or a pandas Series/DataFrame; the result
    has the same kind (a Series keeps its index and name). Offset units (degC, degF) convert as
    absolute temperatures. Raises :class:`UnitError` for unknown units or a dimension mismatch.
    """
    src = parse_unit(from_unit)
    dst = parse_unit(to_unit)
    if src == dst:
        return value.copy() if hasattr(value, "copy") else value
    if _root_key(src) != _root_key(dst):  # (angles and ratios share pint's empty dimension)
        raise UnitError(
            f"cannot convert '{from_unit}' to '{to_unit}'",
            expected=f"a unit of dimension {dst.dimensionality}",
            found=f"'{from_unit}' of dimension {src.dimensionality}",
        )
    if isinstance(value, pd.Series):
        out = Q_(value.to_numpy(dtype=float), src).to(dst).magnitude
        return pd.Series(out, index=value.index, name=value.name)
    if isinstance(value, pd.DataFrame):
        out = Q_(value.to_numpy(dtype=float), src).to(dst).magnitude
        return pd.DataFrame(out, index=value.index, columns=value.columns)
    if np.isscalar(value):
        return float(Q_(float(value), src).to(dst).magnitude)
    return np.asarray(Q_(np.asarray(value, dtype=float), src).to(dst).magnitude)


def to_base(values, unit: str, quantity: str | None = None, *, column: str | None = None):
    """Convert ``values`` in ``unit`` to their base unit; returns ``(converted, base_unit)``.

    With ``quantity`` given, the unit must measure it (a temperature column in ``kW`` is an error).
    """
    if quantity is not None:
        check_quantity(unit, quantity, column=column)
    target = base_unit(unit)
    return convert(values, unit, target), target


def from_base(values, unit: str):
    """Convert ``values`` from their base unit to a display ``unit``."""
    return convert(values, base_unit(unit), unit)
