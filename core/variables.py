"""The glossary: canonical variable names, their quantity, base unit and meaning.

Readers, models, the optimiser, the store and the UI all speak these names. Weather variables use
the Modelica Buildings names (``weaTDryBul`` ...). Per-zone variables carry the zone after an
underscore: ``TZon_zone-1`` is ``TZon`` (zone air temperature) of zone ``zone-1``.
"""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import DataError
from core.units import QUANTITIES


@dataclass(frozen=True)
class Variable:
    """One glossary entry."""

    name: str
    """Canonical name, e.g. ``weaTDryBul``, or the per-zone stem ``TZon``."""
    quantity: str
    """Quantity name from :data:`core.units.QUANTITIES` (``temperature``, ``power`` ...)."""
    unit: str
    """Base unit of the quantity [-]."""
    description: str
    """One line for people; ``{zone}`` is replaced for per-zone variables."""
    kind: str
    """``weather``, ``zone``, ``gains``, ``control``, ``system``, ``price``, ``constraint``, ``site``."""
    zoned: bool = False
    """True when the name takes a zone suffix (``TZon_zone-1``)."""
    zone: str | None = None
    """The zone of a resolved per-zone variable."""
    minimum: float | None = None
    """Physical lower bound in base units, used by readers to flag outliers."""
    maximum: float | None = None
    """Physical upper bound in base units."""

    @property
    def label(self) -> str:
        """Description with the zone filled in."""
        return self.description.replace("{zone}", self.zone or "the zone")


def _v(name, quantity, description, kind, zoned=False, minimum=None, maximum=None) -> Variable:
    return Variable(
        name, quantity, QUANTITIES[quantity], description, kind, zoned, None, minimum, maximum
    )


# fmt: off
_ENTRIES: tuple[Variable, ...] = (
    # Weather (Modelica Buildings names)
    _v("weaTDryBul", "temperature", "Outdoor dry-bulb temperature", "weather", False, 203.15, 343.15),
    _v("weaTDewPoi", "temperature", "Outdoor dew-point temperature", "weather", False, 183.15, 323.15),
    _v("weaTWetBul", "temperature", "Outdoor wet-bulb temperature", "weather", False, 203.15, 333.15),
    _v("weaTBlaSky", "temperature", "Black-body sky temperature", "weather", False, 150.0, 330.0),
    _v("weaRelHum", "ratio", "Outdoor relative humidity", "weather", False, 0.0, 1.0),
    _v("weaPAtm", "pressure", "Atmospheric pressure", "weather", False, 31000.0, 120000.0),
    _v("weaHGloHor", "power_flux", "Global horizontal irradiance", "weather", False, 0.0, 1500.0),
    _v("weaHDirNor", "power_flux", "Direct normal irradiance", "weather", False, 0.0, 1400.0),
    _v("weaHDifHor", "power_flux", "Diffuse horizontal irradiance", "weather", False, 0.0, 800.0),
    _v("weaHHorIR", "power_flux", "Horizontal infrared radiation from the sky", "weather", False, 0.0,
       700.0),
    _v("weaHExtHor", "power_flux", "Extraterrestrial horizontal irradiance", "weather", False, 0.0, 1500.0),
    _v("weaHExtNor", "power_flux", "Extraterrestrial direct normal irradiance", "weather", False, 0.0,
       1500.0),
    _v("weaHGloWes", "power_flux", "Total irradiance on a vertical facade facing west", "weather", False,
       0.0, 1500.0),
    _v("weaHGloEas", "power_flux", "Total irradiance on a vertical facade facing east", "weather", False,
       0.0, 1500.0),
    _v("weaHGloSou", "power_flux", "Total irradiance on a vertical facade facing south", "weather", False,
       0.0, 1500.0),
    _v("weaHGloNor", "power_flux", "Total irradiance on a vertical facade facing north", "weather", False,
       0.0, 1500.0),
    _v("weaIllGloHor", "illuminance", "Global horizontal illuminance", "weather", False, 0.0, 200000.0),
    _v("weaIllDirNor", "illuminance", "Direct normal illuminance", "weather", False, 0.0, 200000.0),
    _v("weaIllDifHor", "illuminance", "Diffuse horizontal illuminance", "weather", False, 0.0, 200000.0),
    _v("weaLumZen", "luminance", "Zenith luminance", "weather", False, 0.0, 100000.0),
    _v("weaWinSpe", "velocity", "Wind speed", "weather", False, 0.0, 60.0),
    _v("weaWinDir", "angle", "Wind direction, from north, clockwise", "weather", False, 0.0, 6.2832),
    _v("weaNTot", "ratio", "Total sky cover", "weather", False, 0.0, 1.0),
    _v("weaNOpa", "ratio", "Opaque sky cover", "weather", False, 0.0, 1.0),
    _v("weaVis", "length", "Horizontal visibility", "weather", False, 0.0, 200000.0),
    _v("weaCelHei", "length", "Ceiling height (cloud base)", "weather", False, 0.0, 100000.0),
    _v("weaPreWatCon", "length", "Precipitable water", "weather", False, 0.0, 0.2),
    _v("weaAerOptDep", "ratio", "Aerosol optical depth", "weather", False, 0.0, 5.0),
    _v("weaSnoDep", "length", "Snow depth", "weather", False, 0.0, 10.0),
    _v("weaDaySinSno", "time", "Time since last snowfall", "weather", False, 0.0, None),
    _v("weaAlb", "ratio", "Ground albedo", "weather", False, 0.0, 1.0),
    _v("weaLiqPre", "length", "Liquid precipitation depth over the period", "weather", False, 0.0, 1.0),
    _v("weaLiqPreRat", "time", "Liquid precipitation quantity (duration over the period)", "weather", False, 0.0, 86400.0),
    _v("weaSolZen", "angle", "Solar zenith angle", "weather", False, 0.0, 3.1416),
    _v("weaSolAlt", "angle", "Solar altitude angle", "weather", False, -1.5708, 1.5708),
    _v("weaSolAzi", "angle", "Solar azimuth angle, from north, clockwise", "weather", False, 0.0, 6.2832),
    # Internal gains, per zone
    _v("intConGai", "power", "Convective internal gains in zone {zone}", "gains", True, 0.0, None),
    _v("intRadGai", "power", "Radiative internal gains in zone {zone}", "gains", True, 0.0, None),
    _v("intLatGai", "power", "Latent internal gains in zone {zone}", "gains", True, 0.0, None),
    _v("intGai", "power", "Total internal gains in zone {zone}", "gains", True, 0.0, None),
    _v("occ", "ratio", "Occupancy fraction of zone {zone}", "gains", True, 0.0, 1.0),
    # Zone and system signals, per zone
    _v("TZon", "temperature", "Air temperature of zone {zone}", "zone", True, 223.15, 343.15),
    _v("TMas", "temperature", "Interior mass temperature of zone {zone}", "zone", True, 223.15, 343.15),
    _v("TWal", "temperature", "Exterior wall node temperature of zone {zone}", "zone", True, 203.15,
       353.15),
    _v("TSla", "temperature", "Floor slab temperature of zone {zone}", "zone", True, 223.15, 343.15),
    _v("RHZon", "ratio", "Relative humidity of zone {zone}", "zone", True, 0.0, 1.0),
    _v("conHea", "ratio", "Heater control signal of zone {zone} (0 off, 1 full)", "control", True, 0.0,
       1.0),
    _v("conCoo", "ratio", "Cooling control signal of zone {zone} (0 off, 1 full)", "control", True, 0.0,
       1.0),
    _v("QHea", "power", "Heat delivered to zone {zone}", "control", True, 0.0, None),
    _v("QCoo", "power", "Heat removed from zone {zone}", "control", True, 0.0, None),
    _v("PHea", "power", "Heater electric power of zone {zone}", "system", True, 0.0, None),
    _v("PCoo", "power", "Cooling electric power of zone {zone}", "system", True, 0.0, None),
    _v("TSet", "temperature", "Heating setpoint of zone {zone}", "control", True, 223.15, 343.15),
    _v("TSetCoo", "temperature", "Cooling setpoint of zone {zone}", "control", True, 223.15, 343.15),
    # Totals
    _v("PTot", "power", "Total electric power of the building", "system", False, None, None),
    _v("PEle", "power", "Metered electric power", "system", False, None, None),
    _v("PGas", "power", "Metered gas power", "system", False, 0.0, None),
    _v("ETot", "energy", "Total energy", "system", False, None, None),
    # Prices and emissions
    _v("price", "energy_price", "Energy price", "price", False, None, None),
    _v("priceDem", "power_price", "Demand charge price", "price", False, 0.0, None),
    _v("emiFac", "emission_factor", "Emission factor of electricity", "price", False, 0.0, None),
    # Constraints, per zone
    _v("TZonMin", "temperature", "Lower comfort bound of zone {zone}", "constraint", True, 223.15, 343.15),
    _v("TZonMax", "temperature", "Upper comfort bound of zone {zone}", "constraint", True, 223.15, 343.15),
)
# fmt: on

GLOSSARY: dict[str, Variable] = {v.name: v for v in _ENTRIES}
"""Every known name (per-zone variables under their stem, e.g. ``TZon``)."""


def split_zone(name: str) -> tuple[str, str | None]:
    """Split ``TZon_zone-1`` into ``("TZon", "zone-1")``; a name without a zone gives ``(name, None)``."""
    if name in GLOSSARY:
        return name, None
    stem, sep, zone = name.partition("_")
    if sep and zone and stem in GLOSSARY and GLOSSARY[stem].zoned:
        return stem, zone
    return name, None


def is_known(name: str) -> bool:
    """True when ``name`` is a glossary name or a per-zone name of one."""
    stem, zone = split_zone(name)
    entry = GLOSSARY.get(stem)
    return entry is not None and (zone is not None) == entry.zoned


def lookup(name: str) -> Variable:
    """The glossary entry for ``name`` (``TZon_zone-1`` resolves to ``TZon`` with ``zone="zone-1"``).

    Raises :class:`~core.errors.DataError` for a name the glossary does not know.
    """
    stem, zone = split_zone(name)
    entry = GLOSSARY.get(stem)
    if entry is None or (entry.zoned and zone is None):
        hint = " (per-zone variables need a zone, e.g. TZon_zone-1)" if entry is not None else ""
        raise DataError(
            f"unknown variable '{name}'{hint}",
            expected="a glossary name such as weaTDryBul, weaHGloHor, TZon_<zone>, PHea_<zone>, price",
            found=repr(name),
        )
    if zone is None:
        return entry
    return Variable(
        entry.name + "_" + zone,
        entry.quantity,
        entry.unit,
        entry.description,
        entry.kind,
        True,
        zone,
        entry.minimum,
        entry.maximum,
    )


def base_unit_of(name: str) -> str:
    """Base unit of a glossary variable (``TZon_zone-1`` -> ``K``)."""
    return lookup(name).unit


def names(kind: str | None = None, zones: tuple[str, ...] = ()) -> list[str]:
    """Glossary names, optionally of one ``kind``; per-zone stems are expanded over ``zones``."""
    out: list[str] = []
    for v in _ENTRIES:
        if kind is not None and v.kind != kind:
            continue
        if v.zoned:
            out.extend(f"{v.name}_{z}" for z in zones)
        else:
            out.append(v.name)
    return out


# -- plain labels (what a person reads in the UI, instead of or beside the code) ---------------

#: Short plain names of the glossary entries; per-zone ones get the zone in brackets.
PLAIN: dict[str, str] = {
    "weaTDryBul": "Outdoor air temperature",
    "weaTDewPoi": "Outdoor dew point",
    "weaTWetBul": "Outdoor wet-bulb temperature",
    "weaTBlaSky": "Sky temperature",
    "weaRelHum": "Outdoor humidity",
    "weaPAtm": "Air pressure",
    "weaHGloHor": "Sunshine on the ground (global)",
    "weaHDirNor": "Direct sunshine",
    "weaHDifHor": "Diffuse sunshine",
    "weaHHorIR": "Infrared from the sky",
    "weaHExtHor": "Sunshine above the atmosphere (horizontal)",
    "weaHExtNor": "Sunshine above the atmosphere (direct)",
    "weaHGloWes": "Sunshine on west facades",
    "weaHGloEas": "Sunshine on east facades",
    "weaHGloSou": "Sunshine on south facades",
    "weaHGloNor": "Sunshine on north facades",
    "weaIllGloHor": "Daylight (global)",
    "weaIllDirNor": "Daylight (direct)",
    "weaIllDifHor": "Daylight (diffuse)",
    "weaLumZen": "Sky brightness overhead",
    "weaWinSpe": "Wind speed",
    "weaWinDir": "Wind direction",
    "weaNTot": "Cloud cover",
    "weaNOpa": "Opaque cloud cover",
    "weaVis": "Visibility",
    "weaCelHei": "Cloud base height",
    "weaPreWatCon": "Precipitable water",
    "weaAerOptDep": "Aerosol optical depth",
    "weaSnoDep": "Snow depth",
    "weaDaySinSno": "Time since last snowfall",
    "weaAlb": "Ground reflectance",
    "weaLiqPre": "Rain",
    "weaLiqPreRat": "Rain duration",
    "weaSolZen": "Sun angle from overhead",
    "weaSolAlt": "Sun height",
    "weaSolAzi": "Sun direction",
    "intConGai": "Internal gains, convective",
    "intRadGai": "Internal gains, radiative",
    "intLatGai": "Internal gains, latent",
    "intGai": "Internal gains",
    "occ": "Occupancy",
    "TZon": "Zone air temperature",
    "TMas": "Zone mass temperature",
    "TWal": "Wall temperature",
    "TSla": "Floor slab temperature",
    "RHZon": "Zone humidity",
    "conHea": "Heating signal",
    "conCoo": "Cooling signal",
    "QHea": "Heat delivered",
    "QCoo": "Heat removed",
    "PHea": "Heating power",
    "PCoo": "Cooling power",
    "TSet": "Heating set point",
    "TSetCoo": "Cooling set point",
    "PTot": "Building electric power (meter)",
    "PEle": "Metered electric power",
    "PGas": "Gas power",
    "ETot": "Total energy",
    "price": "Energy price",
    "priceDem": "Demand charge",
    "emiFac": "Emission factor",
    "TZonMin": "Lowest comfortable temperature",
    "TZonMax": "Highest comfortable temperature",
}

#: Plain names of the KPIs (BOPTEST's names as the keys).
KPI_PLAIN: dict[str, str] = {
    "tdis_tot": "Thermal discomfort",
    "idis_tot": "Air quality discomfort",
    "ener_tot": "Energy use",
    "cost_tot": "Operational cost",
    "emis_tot": "Emissions",
    "pele_tot": "Peak electric power",
    "pgas_tot": "Peak gas power",
    "pdih_tot": "Peak district heating power",
    "time_rat": "Computation time ratio",
    "time_rat_tot": "Computation time ratio",  # runs stored before BOPTEST's name
    "cost_dem": "Demand charges (in the cost)",
    "coverage": "Record coverage",
}

#: Plain names of the controllers a run compares.
CONTROLLER_PLAIN: dict[str, str] = {"mpc": "MPC", "baseline": "Baseline"}


def zone_label(zone: str) -> str:
    """A zone name as people read it: ``north-office`` -> ``north office``."""
    return str(zone).replace("-", " ").replace("_", " ")


def plain_label(name: str) -> str:
    """The plain name of a glossary variable or a KPI, without its code.

    ``TZon_zone-1`` -> ``Zone air temperature (zone 1)``; ``tdis_tot`` -> ``Thermal discomfort``;
    ``mpc/tdis_tot`` -> ``Thermal discomfort (MPC)``. A name neither knows is returned as is.
    """
    name = str(name)
    if name in KPI_PLAIN:
        return KPI_PLAIN[name]
    head, sep, tail = name.partition("/")
    if sep and tail in KPI_PLAIN:
        return f"{KPI_PLAIN[tail]} ({CONTROLLER_PLAIN.get(head, head)})"
    stem, zone = split_zone(name)
    if stem not in PLAIN or not is_known(name):
        return name
    return PLAIN[stem] if zone is None else f"{PLAIN[stem]} ({zone_label(zone)})"


def label_with_code(name: str) -> str:
    """``Zone air temperature (zone 1) · TZon_zone-1`` (a dropdown entry: both, plain first)."""
    plain = plain_label(name)
    return name if plain == name else f"{plain} · {name}"
