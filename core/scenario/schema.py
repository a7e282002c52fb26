"""The Scenario: one declarative, serialisable description of a whole study.

A Scenario is JSON on disk and in the store. Durations are seconds or strings pandas
understands (``"15min"``, ``"24h"``) and are kept as seconds [s]. Times are ISO 8601 strings; a
time without a UTC offset is the site's local clock (``site.tz``). Values carry their unit next
to them (``unit`` fields); :func:`core.scenario.run` converts them to base units.

Data sources are named in ``sources``; each is a stored file (``sha256``, kept in the store) or
a ``path`` relative to the scenario file (or, for a scenario without a file, to
``sample_data/``). ``"builtin:sample_fmu"`` as an FMU source means the project's sample
emulator (:func:`core.systems.sample_fmu_path`).

A Scenario is frozen: every change makes a new one, through the editing functions of
:mod:`core.scenario.edit` (or :meth:`Scenario.with_changes`). A study being set up may still
lack parts (no weather, no zones, no periods): it validates, and
:func:`core.scenario.stages.check_runnable` names the wizard page and field of what a run
still needs.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import pandas as pd
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from core.errors import ScenarioError
from core.kinds import CONSTRAINT_KINDS, PROBLEM_KINDS

SCHEMA_VERSION = 1
"""The Scenario schema version this code writes."""

SAMPLE_DATA = Path(__file__).resolve().parents[2] / "sample_data"
BUILTIN_SAMPLE_FMU = "builtin:sample_fmu"
BUILTIN_COOLING_FMU = "builtin:sample_fmu_cooling"
"""The sample emulator with a cooling heat pump per zone (``sample_fmu_path(cooling=True)``)."""
BUILTIN_FMUS = (BUILTIN_SAMPLE_FMU, BUILTIN_COOLING_FMU)
#: Longest duration a Scenario takes (horizon, steps) [s]: one leap year.
MAX_DURATION_S = 366 * 86400
#: Years a Scenario's times may fall in [year] (the EPW reader's study-year range).
YEAR_RANGE = (1900, 2100)
#: Longest IANA time-zone name accepted (the longest real one has 32 characters).
MAX_TZ_LENGTH = 64

MAX_ZONES = 50
"""The most zones a study may have."""
ZONE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$")
"""A zone name: 1 to 32 letters, digits, ``_`` or ``-``, starting with a letter or digit (it
becomes the suffix of variable names such as ``TZon_<zone>``)."""
ORIENTATIONS = ("Nor", "Eas", "Sou", "Wes")
"""Facade orientations (the suffix of the facade irradiance ``weaHGlo<orientation>``)."""
_ORIENTATION_WORDS = {
    spelling: code
    for code, word in zip(ORIENTATIONS, ("north", "east", "south", "west"), strict=True)
    for spelling in (code.lower(), word, word[0])
}


def _seconds(value: Any) -> float:
    if isinstance(value, bool):
        raise ValueError("expected a duration: seconds or a string like '15min'")
    if isinstance(value, int | float):
        seconds = float(value)
    elif isinstance(value, str):
        try:
            seconds = pd.Timedelta(value).total_seconds()
        except ValueError:
            raise ValueError(
                f"expected a duration: seconds or a string like '15min', found {value!r}"
            ) from None
    else:
        raise ValueError(f"expected a duration, found {type(value).__name__}")
    if not math.isfinite(seconds) or not seconds > 0:
        raise ValueError(f"a duration must be positive and finite, found {value!r}")
    if seconds > MAX_DURATION_S:
        raise ValueError(f"a duration must be at most 366 days ({MAX_DURATION_S} s)")
    if seconds < 1 or seconds != round(seconds):
        raise ValueError("a duration must be a whole number of seconds, 1 s or more")
    return seconds


def _timestamp(value: Any) -> str:
    if not isinstance(value, str):
        value = str(value)
    if len(value) > 64:
        raise ValueError("expected an ISO 8601 time like '2026-01-05T00:00' (at most 64 characters)")
    try:
        ts = pd.Timestamp(value)
    except (ValueError, OverflowError, TypeError):
        raise ValueError(
            f"expected an ISO 8601 time like '2026-01-05T00:00', found {value!r}"
        ) from None
    if ts is pd.NaT or not YEAR_RANGE[0] <= ts.year <= YEAR_RANGE[1]:
        raise ValueError(f"a time must fall in the years {YEAR_RANGE[0]} to {YEAR_RANGE[1]}")
    return value


def check_zone_name(value: str | None) -> str | None:
    """An IANA time-zone name that this machine knows (or None); raises ValueError."""
    if value is None:
        return value
    import zoneinfo

    if len(value) > MAX_TZ_LENGTH:
        raise ValueError(
            f"unknown IANA time zone ({len(value)} characters; names have at most "
            f"{MAX_TZ_LENGTH}, e.g. 'America/Chicago')"
        )
    try:
        zoneinfo.ZoneInfo(value)
    except (zoneinfo.ZoneInfoNotFoundError, ValueError, OSError):
        raise ValueError(f"unknown IANA time zone {value!r}") from None
    return value


Duration = Annotated[float, BeforeValidator(_seconds)]
"""A positive duration [s]; JSON accepts a number of seconds or a string like ``"24h"``."""
Time = Annotated[str, BeforeValidator(_timestamp)]
"""An ISO 8601 time; without an offset it is the site's local time."""


class _Model(BaseModel):
    # allow_inf_nan=False: Infinity/NaN in the JSON is refused for every number field
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Period(_Model):
    """A time span ``[start, end)``."""

    start: Time
    """Start, ISO 8601 (local site time when it has no offset)."""
    end: Time
    """End (exclusive)."""

    @model_validator(mode="after")
    def _ordered(self) -> Period:
        if not pd.Timestamp(self.start) < pd.Timestamp(self.end):
            raise ValueError(f"end ({self.end}) must be after start ({self.start})")
        return self

    def bounds(self, tz: str | None) -> tuple[pd.Timestamp, pd.Timestamp]:
        """``(start, end)`` as UTC timestamps; naive times are taken in ``tz`` (default UTC)."""
        out = []
        for text in (self.start, self.end):
            ts = pd.Timestamp(text)
            ts = ts.tz_localize(tz or "UTC") if ts.tz is None else ts
            out.append(ts.tz_convert("UTC"))
        return out[0], out[1]


class Site(_Model):
    """Where the building is. Fields left empty come from the weather file's header."""

    latitude: float | None = Field(None, ge=-90, le=90)
    """[deg] north positive."""
    longitude: float | None = Field(None, ge=-180, le=180)
    """[deg] east positive."""
    elevation: float | None = None
    """[m] above sea level."""
    tz: str | None = None
    """IANA time zone of the building clock (e.g. ``America/Chicago``)."""

    @field_validator("tz")
    @classmethod
    def _known_zone(cls, value: str | None) -> str | None:
        return check_zone_name(value)


class ColumnSpec(_Model):
    """Where a CSV column goes: a glossary variable and the column's unit."""

    variable: str
    unit: str


class DataSource(_Model):
    """One input file: stored (``sha256``) or on disk (``path``)."""

    kind: Literal["epw", "csv", "fmu", "parameters", "modelica"]
    """What the file is."""
    path: str | None = None
    """Relative to the scenario file (or ``sample_data/``), or ``builtin:sample_fmu`` (or
    ``builtin:sample_fmu_cooling``, the sample emulator with cooling)."""
    sha256: str | None = None
    """SHA-256 of a file kept in the store."""
    original_name: str | None = None
    """The file's name when it was uploaded (for display)."""
    column_map: dict[str, ColumnSpec] | None = None
    """CSV only: column -> (variable, unit)."""
    time_column: str | None = None
    """CSV only: the time column (default: the first)."""
    time_format: str | None = None
    """CSV only: strptime format of the time column (default: ISO 8601 / inferred)."""
    tz: str | None = Field(None, max_length=MAX_TZ_LENGTH)
    """CSV only: time zone of naive times (default: the site's)."""
    sheet: str | None = Field(None, max_length=MAX_TZ_LENGTH)
    """Workbook only (``.xlsx``, ``.xls``, ``.ods``): the sheet's name (default: the first)."""
    year: int | None = None
    """EPW only: the study year that replaces the years of the rows."""

    @model_validator(mode="after")
    def _one_location(self) -> DataSource:
        if (self.path is None) == (self.sha256 is None):
            raise ValueError("give exactly one of 'path' and 'sha256'")
        if self.sha256 is not None and (
            len(self.sha256) != 64 or any(c not in "0123456789abcdef" for c in self.sha256)
        ):
            raise ValueError(f"sha256 must be 64 lowercase hex digits, found {self.sha256!r}")
        if self.kind == "csv" and not self.column_map:
            raise ValueError("a CSV source needs a column_map")
        if self.path in BUILTIN_FMUS and self.kind != "fmu":
            raise ValueError(f"'{self.path}' is an FMU, but kind is {self.kind!r}")
        return self


class Loads(_Model):
    """Internal gains: the office profile, or a CSV source."""

    kind: Literal["office", "source", "none"] = "office"
    zone_areas: dict[str, float] = Field(default_factory=dict)
    """[m2] floor area per zone (office profile; also the KPI area)."""
    peak_w_m2: float = Field(20.0, ge=0)
    """[W/m2] peak total internal gain (office profile)."""
    split: tuple[float, float, float] = (0.4, 0.4, 0.2)
    """[1] convective, radiative, latent fractions (office profile)."""
    source: str | None = None
    """Name of a CSV source with ``intConGai_<z>``... (kind ``source``)."""

    @model_validator(mode="after")
    def _consistent(self) -> Loads:
        if self.kind == "source" and not self.source:
            raise ValueError("loads of kind 'source' need 'source'")
        if any(a <= 0 for a in self.zone_areas.values()):
            raise ValueError("zone areas must be positive [m2]")
        return self


def _zone_names(zones: list[str], where: str = "zones") -> list[str]:
    bad = [z for z in zones if not isinstance(z, str) or not ZONE_NAME.match(z)]
    if bad:
        raise ValueError(
            f"zone name {bad[0]!r} is not valid: use 1 to 32 letters, digits, '_' or '-', "
            "starting with a letter or digit"
        )
    seen = set()
    for z in zones:
        if z in seen:
            raise ValueError(f"zone {z!r} is named twice in {where}")
        seen.add(z)
    return zones


class System(_Model):
    """What is controlled: an FMU emulator, or recorded measurements.

    A ``measured`` system is a CSV (a BMS export) with the zone temperatures fitted and the
    heater signals or heater powers (``conHea_<z>`` or ``PHea_<z>`` in its column map; the
    cooling ones ``conCoo_<z>`` or ``PCoo_<z>`` for cooled zones, a heat pump's power with the
    outdoor temperature ``weaTDryBul`` for its COP), maybe
    weather or internal gains; it is fitted and validated on, and the closed loops then run on
    the fitted model as the plant (see :mod:`core.scenario.measured`).
    """

    kind: Literal["fmu", "measured"] = "fmu"
    source: str | None = None
    """Name of the FMU source (``kind='fmu'``) or the measurements CSV (``'measured'``); None
    while the study has neither."""
    zones: list[str] = Field(default_factory=list, max_length=MAX_ZONES)
    """The building's zone names (1 to :data:`MAX_ZONES`; from the mapped columns, the FMU's
    variables, or typed), e.g. ``["north", "south"]``."""
    step: Duration = 600.0
    """[s] measurement sample interval (a measured CSV sampled otherwise is resampled to it)."""
    inputs_map: dict[str, str | None] | None = None
    """FMU only: FMU input name -> glossary name, when they differ; None keeps the FMU's start
    value (the input is not fed from data even if a column has its name)."""
    outputs: list[str] | None = None
    """FMU only: FMU outputs to record (default: all the FMU declares)."""
    parameters: dict[str, float] = Field(default_factory=dict)
    """FMU only: FMU parameter overrides (base units)."""

    @field_validator("zones")
    @classmethod
    def _valid_zones(cls, value: list[str]) -> list[str]:
        return _zone_names(value, "system.zones")


class ParameterSpec(_Model):
    """One row of a model parameter table (overrides the template's)."""

    name: str
    value: float | None = None
    free: bool | None = None
    minimum: float | None = None
    maximum: float | None = None
    unit: str | None = None
    """Unit of value/minimum/maximum (default: the parameter's base unit)."""


def _orientation(value: Any) -> Any:
    if isinstance(value, str):
        return _ORIENTATION_WORDS.get(value.strip().lower(), value)
    return value


class FacadeSpec(_Model):
    """An exterior facade of a zone."""

    orientation: Annotated[Literal["Nor", "Eas", "Sou", "Wes"], BeforeValidator(_orientation)]
    """Which way it faces (``Nor Eas Sou Wes``; ``north``, ``N``... are read as those)."""
    window_share: float = Field(0.3, ge=0, le=1)
    """[1] glazed share of the facade (0: no windows, no solar gains through it)."""


class COPSpec(_Model):
    """A heat pump's (or chiller's) coefficient of performance as a table of the outdoor
    temperature: ``COP = table(T_out)`` (+ ``zone_slope * (T_zone - zone_reference)``).

    Linear between the points and held beyond the ends. The outdoor temperature is forecast
    data, so the electric power ``P = Q / COP(T_out(t))`` has known time-varying coefficients
    and the MPC stays a linear program. A ``zone_slope`` makes the COP depend on the zone air
    temperature, a decision of the optimiser, which would make the problem nonlinear: it is
    approximated by evaluating the zone term at ``zone_reference`` (default: the middle of the
    occupied comfort band), and the run's notes say so.
    """

    points: list[tuple[float, float]] = Field(min_length=1, max_length=100)
    """``(outdoor temperature in unit, COP [1])`` pairs, temperatures strictly increasing."""
    unit: str = "degC"
    """Unit of the outdoor temperatures of ``points`` (and of ``zone_reference``)."""
    zone_slope: float | None = None
    """[1/K] change of the COP per kelvin of zone air temperature above ``zone_reference``
    (negative for heating, positive for cooling, as a rule); None: no zone dependence."""
    zone_reference: float | None = None
    """Zone air temperature, in ``unit``, at which the table holds and the zone term is
    evaluated (default: the middle of the occupied comfort band)."""

    @model_validator(mode="after")
    def _table(self) -> COPSpec:
        temps = [t for t, _ in self.points]
        if any(b <= a for a, b in itertools.pairwise(temps)):
            raise ValueError(
                f"points: the outdoor temperatures must be strictly increasing, found {temps}"
            )
        bad = [c for _, c in self.points if not 0 < c <= 50]
        if bad:
            raise ValueError(f"points: a COP must be above 0 and at most 50, found {bad[0]}")
        return self


class PlantSpec(_Model):
    """A zone's heating or cooling plant: what it delivers [W thermal] and what it draws [W].

    ``ideal``: electric power = thermal power (COP 1); ``resistance``: electric power = thermal
    power / ``efficiency`` (heating only); ``heat_pump`` (a chiller when it cools): electric
    power = thermal power / COP(outdoor temperature), from ``cop``.
    """

    kind: Literal["ideal", "resistance", "heat_pump"] = "ideal"
    capacity: float | None = Field(None, gt=0)
    """[W] thermal capacity (heat delivered or removed at full signal); None: the template's
    guess from the floor area (heating: ``heater_capacity`` when that is given)."""
    efficiency: float = Field(1.0, gt=0, le=1)
    """[1] share of the electric power that becomes heat (``resistance``)."""
    cop: COPSpec | None = None
    """The COP curve (``heat_pump`` only, required there)."""

    @model_validator(mode="after")
    def _consistent(self) -> PlantSpec:
        if self.kind == "heat_pump" and self.cop is None:
            raise ValueError("a heat_pump plant needs its 'cop' curve")
        if self.kind != "heat_pump" and self.cop is not None:
            raise ValueError(f"'cop' is for a heat_pump plant; this one is {self.kind!r}")
        if self.kind != "resistance" and self.efficiency != 1.0:
            raise ValueError(f"'efficiency' is for a resistance plant; this one is {self.kind!r}")
        return self


class ZoneSpec(_Model):
    """What the model builder knows of one zone (its floor area is ``loads.zone_areas``)."""

    facades: list[FacadeSpec] | None = None
    """Exterior facades; ``[]``: an interior zone (no outdoor air); None: not described, taken
    as exterior walls without windows."""
    neighbours: list[str] = Field(default_factory=list)
    """Zones it shares a partition with (either side may name the other)."""
    heater_capacity: float | None = Field(None, gt=0)
    """[W] heater capacity (``QHeaMax_<zone>``); None: the template's guess from the area."""
    heating: PlantSpec | None = None
    """The heating plant; None: the template's electric heater (``heater_capacity``, COP 1),
    as before plants existed."""
    cooling: PlantSpec | None = None
    """The cooling plant (``ideal`` or ``heat_pump``: a chiller); None: the zone is not cooled."""
    simultaneous: bool = False
    """Allow heating and cooling in the same interval (False: the optimiser and the
    thermostat never do both at once in this zone)."""

    @model_validator(mode="after")
    def _cooling_kind(self) -> ZoneSpec:
        if self.cooling is not None and self.cooling.kind == "resistance":
            raise ValueError("cooling: a resistance cannot cool; use 'ideal' or 'heat_pump'")
        return self


class ModelSpec(_Model):
    """The RC model: a template, the zones as the builder sees them, options and overrides."""

    template: str = "multizone"
    """Name in :data:`core.models.TEMPLATES` (``1R1C``, ``2R2C``, ``envelope``, ``multizone``,
    or the sample building's ``lbnl71t``), or ``modelica``: the user's ``.mo`` (``source``)."""
    zones: dict[str, ZoneSpec] = Field(default_factory=dict)
    """Per-zone properties (facades, neighbours, heater capacity) of the study's zones; a zone
    left out is not described (see :class:`ZoneSpec`)."""
    options: dict[str, Any] = Field(default_factory=dict)
    """Keyword arguments of the template's builder (they win over what ``zones`` and
    ``loads.zone_areas`` imply)."""
    provenance: dict[str, str] = Field(default_factory=dict)
    """Where defaults came from: ``{Scenario field path: sentence}``, e.g.
    ``{"model.zones.z1.heater_capacity": "highest measured PHea_z1 in bms.csv: 3.2 kW"}``."""
    parameters: list[ParameterSpec] = Field(default_factory=list)
    """Overrides of the template's parameter table."""
    parameters_source: str | None = None
    """Name of a ``parameters`` source (MPCPy CSV) applied before ``parameters``."""
    source: str | None = None
    """Template ``modelica``: name of the ``modelica`` source (the user's ``.mo``)."""
    mapping: dict[str, str] = Field(default_factory=dict)
    """Template ``modelica``: {Modelica name: glossary name} for names that are not glossary
    names (inputs, states, outputs)."""


class Excitation(_Model):
    """Heater signals for the training experiment."""

    kind: Literal["prbs", "steps", "random"] = "prbs"
    seed: int = 0
    options: dict[str, Any] = Field(default_factory=dict)
    """Extra keyword arguments of :func:`core.systems.excitation`."""


class Estimation(_Model):
    """Training: the period, measured outputs and the excitation."""

    period: Period | None = None
    """The training period; None until set (or defaulted from the measured data)."""
    outputs: list[str] = Field(default_factory=list)
    """Measured outputs fitted, e.g. ``["TZon_north", "TZon_south"]``; empty: the air
    temperature of every zone of the model."""
    excitation: Excitation = Field(default_factory=Excitation)
    """Emulator studies only (measured data were recorded under their own signals)."""
    options: dict[str, Any] = Field(default_factory=dict)
    """Extra keyword arguments of :func:`core.models.estimate`."""


class Validation(_Model):
    """Validation on held-out data."""

    period: Period | None = None
    """The held-out period; None until set (or defaulted from the measured data)."""
    seed: int = 1
    """Seed of the validation excitation (differs from training; emulator studies only)."""


def _check_band(label: str, band) -> None:
    if band is not None and not band[0] < band[1]:
        raise ValueError(f"{label} band: lower bound {band[0]} must be below upper {band[1]}")


class ZoneComfort(_Model):
    """The set points of one zone, where they differ from the study's (in ``Comfort.unit``)."""

    occupied: tuple[float, float] | None = None
    """Lower and upper bound when occupied; None: the study's."""
    unoccupied: tuple[float, float] | None = None
    """Lower and upper bound when unoccupied; None: the study's."""
    summer_occupied: tuple[float, float] | None = None
    """Occupied band in the months of ``Comfort.summer``; None: the study's summer band."""
    summer_unoccupied: tuple[float, float] | None = None
    """Unoccupied band in the months of ``Comfort.summer``; None: the study's summer band."""

    @model_validator(mode="after")
    def _ordered(self) -> ZoneComfort:
        _check_band("occupied", self.occupied)
        _check_band("unoccupied", self.unoccupied)
        _check_band("summer occupied", self.summer_occupied)
        _check_band("summer unoccupied", self.summer_unoccupied)
        return self


class SeasonBand(_Model):
    """The comfort band of the cooling season (in ``Comfort.unit``), for the months it names."""

    months: list[int] = Field(default_factory=lambda: [5, 6, 7, 8, 9], min_length=1)
    """Months (1..12, local clock) in which this band applies instead of the winter one."""
    occupied: tuple[float, float] = (23.0, 26.0)
    unoccupied: tuple[float, float] = (16.0, 32.0)

    @model_validator(mode="after")
    def _ordered(self) -> SeasonBand:
        bad = [m for m in self.months if not 1 <= m <= 12]
        if bad:
            raise ValueError(f"months must be 1..12, found {bad[0]}")
        if len(set(self.months)) != len(self.months):
            raise ValueError(f"months names a month twice: {self.months}")
        _check_band("occupied", self.occupied)
        _check_band("unoccupied", self.unoccupied)
        return self


class Comfort(_Model):
    """Comfort band: occupied and unoccupied bounds on zone air temperature.

    ``occupied``/``unoccupied`` are the winter (heating season) band, the whole year when
    ``summer`` is None; ``summer`` replaces them in its months.
    """

    occupied: tuple[float, float] = (22.0, 25.0)
    unoccupied: tuple[float, float] = (16.0, 30.0)
    summer: SeasonBand | None = None
    """The cooling-season band and its months; None: one band all year."""
    unit: str = "degC"
    """Unit of the bounds above (and of ``zones``)."""
    zones: dict[str, ZoneComfort] = Field(default_factory=dict)
    """Per-zone set points that replace ``occupied``/``unoccupied`` for that zone."""
    source: str | None = None
    """Name of a CSV source of comfort bounds ``TZonMin_<z>``/``TZonMax_<z>`` (any temperature
    unit, read by :func:`core.exodata.read_constraints`): where it has values (each value holds
    until the next stamp) it replaces the set-point band of the zones it names, for the MPC,
    the baseline and the KPIs alike; elsewhere the set points apply (the run's notes say where).
    It must overlap the closed-loop period."""
    schedule: tuple[float, float] = (8.0, 18.0)
    """[h] occupied hours (local clock, weekdays)."""
    soft_weight: float | None = Field(None, gt=0)
    """Price of discomfort, per K.h outside the band, in the objective's own unit: [kWh/(K.h)]
    for ``energy``, [$/(K.h)] for ``cost`` and ``cost_demand``, [kW/(K.h)] for ``peak``. For
    example 3.6 $/(K.h) on a cost problem: an hour one kelvin too cold costs as much as $3.60 of
    energy. None means hard bounds."""

    @model_validator(mode="after")
    def _ordered(self) -> Comfort:
        _check_band("occupied", self.occupied)
        _check_band("unoccupied", self.unoccupied)
        return self


class DemandChargeSpec(_Model):
    """A demand charge on the peak power in a daily window."""

    price: float = Field(ge=0)
    unit: str = "$/kW"
    start_hour: float = Field(0.0, ge=0, le=24)
    end_hour: float = Field(24.0, ge=0, le=24)
    name: str = "demand"


class Prices(_Model):
    """Energy tariff: a base price and time-of-use windows, optional demand charges."""

    base: float = Field(ge=0)
    unit: str = "$/kWh"
    """Unit of ``base``."""
    windows: list[tuple[float, float, float]] = Field(default_factory=list)
    """``(start_h, end_h, factor)`` local clock hours and multiplier."""
    weekdays_only: bool = False
    demand_charges: list[DemandChargeSpec] = Field(default_factory=list)
    source: str | None = None
    """Name of a CSV source with a ``price`` column (read by :func:`core.exodata.read_prices`,
    e.g. in cents/kWh): where it has values (each holds until the next stamp) it is the energy
    price of the MPC and the cost KPIs instead of the tariff above, which fills the rest (the
    run's notes say where). It must overlap the closed-loop period. Demand charges still apply."""


class ConstraintSpec(_Model):
    """An extra constraint (beyond the comfort band) on a glossary variable."""

    variable: str
    kind: Literal[CONSTRAINT_KINDS]  # type: ignore[valid-type]
    value: float | None = None
    unit: str | None = None
    """Unit of ``value`` (default: the variable's base unit; per second for rate bounds)."""
    weight: float | None = None


class Baseline(_Model):
    """The controller the MPC is compared with."""

    kind: Literal["thermostat", "none"] = "thermostat"
    options: dict[str, Any] = Field(default_factory=dict)
    """Keyword arguments of :class:`core.control.Thermostat` [K for temperatures]: ``offset``
    (heating set point above the lower bound), ``cooling_offset`` (cooling set point below the
    upper bound), ``min_gap`` (the least deadband between the heating and the cooling set
    point), ``mode``, ``deadband`` (hysteresis width)... Zones with a cooling plant are cooled."""


class Control(_Model):
    """The control problem and the closed loop."""

    problem: Literal[PROBLEM_KINDS] = "cost"  # type: ignore[valid-type]
    horizon: Duration = 86400.0
    """[s] prediction horizon."""
    step: Duration = 900.0
    """[s] control step."""
    period: Period | None = None
    """The closed-loop period; None until set (or defaulted from the measured data)."""
    comfort: Comfort = Field(default_factory=Comfort)
    prices: Prices | None = None
    """The tariff; None until set (a ``cost`` problem needs one)."""
    constraints: list[ConstraintSpec] = Field(default_factory=list)
    baseline: Baseline = Field(default_factory=Baseline)
    forecast_noise: float = Field(0.0, ge=0)
    """[K] standard deviation of the weather forecast error."""
    estimator: Literal["kalman", "none"] = "kalman"
    """State estimate each step: a Kalman filter on the measured zone temperatures, or none
    (trust the model from the initial temperature)."""
    initial_temperature: float | None = None
    """Zone air temperature at the start of both closed loops, in ``comfort.unit``; default the
    middle of the occupied band."""
    options: dict[str, Any] = Field(default_factory=dict)
    """Extra keyword arguments of :class:`core.optimization.Problem`."""
    evaluation: dict[str, Any] = Field(default_factory=dict)
    """Keyword arguments of :class:`core.control.Evaluation`: extra closed loops for the
    savings-discomfort trade-off (``weights``, ``offsets``) and forecast uncertainty
    (``seeds``, ``hedge``...); none by default."""

    @model_validator(mode="after")
    def _horizon(self) -> Control:
        if self.horizon < self.step:
            raise ValueError(
                f"horizon ({self.horizon:g} s) must be at least one step ({self.step:g} s)"
            )
        if self.horizon % self.step:
            raise ValueError(
                f"horizon ({self.horizon:g} s) must be a whole number of steps ({self.step:g} s):"
                f" {self.horizon / self.step:.4g} steps (it is never rounded silently)"
            )
        return self


class Weather(_Model):
    """The weather source."""

    source: str | None = None
    """Name of an ``epw`` (or weather ``csv``) source; None until one is given."""


class Scenario(_Model):
    """A whole study: site, data, system, model, estimation, validation and control."""

    schema_version: int = SCHEMA_VERSION
    """Version of this schema the JSON was written with."""
    name: str = Field(min_length=1)
    description: str = ""
    site: Site = Field(default_factory=Site)
    sources: dict[str, DataSource] = Field(default_factory=dict)
    """Input files by name."""
    weather: Weather = Field(default_factory=Weather)
    loads: Loads = Field(default_factory=Loads)
    system: System = Field(default_factory=System)
    model: ModelSpec = Field(default_factory=ModelSpec)
    estimation: Estimation = Field(default_factory=Estimation)
    validation: Validation = Field(default_factory=Validation)
    control: Control = Field(default_factory=Control)

    _base_dir: Path | None = PrivateAttr(default=None)

    @field_validator("schema_version")
    @classmethod
    def _supported(cls, value: int) -> int:
        if value > SCHEMA_VERSION:
            raise ValueError(
                f"written by a newer MPC Studio (schema_version {value}; this one reads up to "
                f"{SCHEMA_VERSION})"
            )
        if value < 1:
            raise ValueError(f"schema_version must be 1 or more, found {value}")
        return value

    @model_validator(mode="after")
    def _references(self) -> Scenario:
        def need(name: str | None, kinds: tuple[str, ...], where: str) -> None:
            if name is None:
                return
            if name not in self.sources:
                raise ValueError(
                    f"{where} names source {name!r}, which is not in sources "
                    f"({', '.join(self.sources) or 'none'})"
                )
            if self.sources[name].kind not in kinds:
                raise ValueError(
                    f"{where} source {name!r} must be of kind {' or '.join(kinds)}, "
                    f"found {self.sources[name].kind!r}"
                )

        need(self.weather.source, ("epw", "csv"), "weather")
        need(self.loads.source, ("csv",), "loads")
        need(self.system.source, ("fmu",) if self.system.kind == "fmu" else ("csv",), "system")
        need(self.model.parameters_source, ("parameters",), "model")
        need(self.model.source, ("modelica",), "model")
        if self.control.prices is not None:
            need(self.control.prices.source, ("csv",), "control.prices")
        need(self.control.comfort.source, ("csv",), "control.comfort")
        zones = set(self.system.zones)
        for where, named in (
            ("control.comfort.zones", self.control.comfort.zones),
            ("model.zones", self.model.zones),
            ("loads.zone_areas", self.loads.zone_areas),
        ):
            unknown = sorted(set(named) - zones)
            if unknown:
                raise ValueError(
                    f"{where} names zone(s) {', '.join(unknown)} that the study does not have "
                    f"({', '.join(self.system.zones) or 'no zones yet'})"
                )
        for zone, spec in self.model.zones.items():
            unknown = sorted(set(spec.neighbours) - zones)
            if unknown or zone in spec.neighbours:
                raise ValueError(
                    f"model.zones.{zone}.neighbours: {', '.join(unknown) or zone} is not another "
                    f"zone of the study ({', '.join(self.system.zones)})"
                )
        _check_zones(self)
        return self

    # -- JSON ---------------------------------------------------------------------------------

    @classmethod
    def from_json(cls, data: str | bytes | dict, *, source: str = "scenario") -> Scenario:
        """Parse and validate a Scenario from JSON text or a dict; raises :class:`ScenarioError`.

        Bytes must be UTF-8 (JSON's encoding); JSON nested deeper than Python can parse, and
        ``Infinity``/``NaN`` numbers, are refused with a sentence.
        """
        if isinstance(data, bytes | bytearray):
            try:
                data = bytes(data).decode("utf-8-sig")
            except UnicodeDecodeError as err:
                raise ScenarioError(
                    f"{source}: not UTF-8 text (byte {err.start} is {data[err.start]:#04x}); "
                    "save the scenario as UTF-8 JSON"
                ) from None
        try:
            if isinstance(data, str):
                try:
                    data = json.loads(data)
                except json.JSONDecodeError as err:
                    raise ScenarioError(
                        f"{source}, line {err.lineno}, column {err.colno}: invalid JSON ({err.msg})"
                    ) from None
            if not isinstance(data, dict):
                raise ScenarioError(
                    f"{source}: expected a JSON object, found {type(data).__name__}"
                )
            _check_document(data, source)
            return cls.model_validate(data)
        except ValidationError as err:
            raise scenario_error(err, source) from None
        except RecursionError:
            raise ScenarioError(
                f"{source}: the JSON is nested too deeply to be a Scenario"
            ) from None

    @classmethod
    def load(cls, path: str | Path) -> Scenario:
        """Read a Scenario file; relative source paths are then taken from its folder."""
        path = Path(path)
        try:
            text = path.read_bytes()
        except OSError as err:
            raise ScenarioError(f"cannot read scenario file {path}: {err.strerror}") from None
        scenario = cls.from_json(text, source=str(path))
        scenario._base_dir = path.resolve().parent
        return scenario

    def to_json(self, indent: int | None = 2) -> str:
        """The Scenario as JSON text."""
        return self.model_dump_json(indent=indent)

    def save(self, path: str | Path) -> Path:
        """Write the Scenario as JSON to ``path``."""
        path = Path(path)
        path.write_text(self.to_json() + "\n")
        return path

    @property
    def base_dir(self) -> Path:
        """Folder relative source paths are taken from (the file's folder, else sample_data)."""
        return self._base_dir or SAMPLE_DATA

    def with_base_dir(self, base_dir: str | Path | None) -> Scenario:
        """This Scenario with relative paths taken from ``base_dir`` (the folder is not a
        setting: it says where the files of ``path`` sources are)."""
        self._base_dir = None if base_dir is None else Path(base_dir)
        return self

    def with_changes(self, changes: dict[str, Any]) -> Scenario:
        """A validated copy with ``{dotted.field.path: value}`` changed (for sweeps).

        ``control.horizon``, ``control.prices.windows``, ``sources.weather.path``... A path that
        does not exist in the schema raises :class:`ScenarioError`.
        """
        data = self.model_dump(mode="json")
        for path, value in changes.items():
            node = data
            parts = path.split(".")
            for i, part in enumerate(parts):
                if not isinstance(node, dict) or (part not in node and i < len(parts) - 1):
                    raise ScenarioError(
                        f"{path}: no such field in the Scenario (stopped at "
                        f"{'.'.join(parts[: i + 1])!r})"
                    )
                if i == len(parts) - 1:
                    node[part] = value
                else:
                    node = node[part]
        out = Scenario.from_json(data, source=f"scenario with {', '.join(changes)}")
        out._base_dir = self._base_dir
        return out

    def zones(self) -> list[str]:
        """The zone names of the system."""
        return list(self.system.zones)


#: Deepest nesting of objects and lists a Scenario may have (the schema itself needs about 6).
MAX_DEPTH = 32


def _check_document(data: dict, source: str) -> None:
    """Refuse documents nested deeper than :data:`MAX_DEPTH` and non-finite numbers anywhere
    (also in free ``options``), walked without recursion."""
    stack: list[tuple[Any, int, str]] = [(data, 1, "")]
    while stack:
        node, depth, where = stack.pop()
        if depth > MAX_DEPTH:
            raise ScenarioError(
                f"{source}: the JSON is nested too deeply to be a Scenario (more than "
                f"{MAX_DEPTH} levels)"
            )
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, child in items:
            path = f"{where}.{key}" if where else str(key)
            if isinstance(child, float) and not math.isfinite(child):
                raise ScenarioError(
                    f"{source}: invalid Scenario: {path}: numbers must be finite (found {child})"
                )
            if isinstance(child, dict | list | tuple):
                stack.append((child, depth + 1, path))


def _check_zones(scenario: Scenario) -> None:
    """Zone names used by the estimation, the loads and the constraints are the system's."""
    from core.variables import split_zone

    zones = set(scenario.system.zones)

    def check(field: str, names) -> None:
        for name in names:
            _, zone = split_zone(name)
            if zone is not None and zone not in zones:
                raise ValueError(
                    f"{field} names zone {zone!r} ({name}) that the system does not have "
                    f"({', '.join(scenario.system.zones)})"
                )

    check("estimation.outputs", scenario.estimation.outputs)
    check("control.constraints", [c.variable for c in scenario.control.constraints])
    extra = sorted(set(scenario.loads.zone_areas) - zones)
    if extra:
        raise ValueError(
            f"loads.zone_areas names zone(s) {', '.join(extra)} that the system does not have "
            f"({', '.join(scenario.system.zones)})"
        )


def scenario_error(err: ValidationError, source: str = "scenario") -> ScenarioError:
    """A :class:`ScenarioError` naming each wrong field by its dotted path and why."""
    lines = []
    fields = []
    for item in err.errors():
        path = ".".join(str(p) for p in item["loc"]) or "(top level)"
        message = item["msg"]
        if item["type"] == "extra_forbidden":
            message = "unknown field"
        elif message.startswith("Value error, "):
            message = message[len("Value error, ") :]
        found = item.get("input")
        if item["type"] not in ("missing", "extra_forbidden") and not isinstance(found, dict):
            text = repr(found)
            message += f" (found {text if len(text) <= 80 else text[:77] + '...'})"
        lines.append(f"{path}: {message}")
        fields.append(path)
    error = ScenarioError(f"{source}: invalid Scenario: " + "; ".join(lines))
    error.fields = fields
    return error
