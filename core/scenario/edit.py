"""Editing a study: pure functions ``(Scenario, ...) -> Scenario`` for every change the wizard,
the CLI or a notebook makes.

A Scenario is frozen; each function returns a new, validated one and leaves its argument as it
was. The rules a change brings with it live here, once: a new FMU resets the wiring; a change of
zones carries the fitted outputs, the floor areas, the per-zone set points and model properties
along; kept measured data give the zones and the periods when the study has none; a default says
where it came from (``model.provenance``). A wrong value is a :class:`ScenarioError` whose
sentence names the wizard page and field (:func:`core.scenario.inputs.where`).

Policies
--------
* **Periods follow the data.** A new study has no periods. When measured data are kept and
  the study has no periods yet, training takes the first 70 % of their whole days, validation
  the rest, and the closed loop the same span as the data (local wall-clock days of the site).
* **Floor area asked once.** :func:`set_floor_area` splits a building's floor area evenly over
  its zones (or takes one per zone); the office loads, the KPIs (per m2) and the model builder's
  guesses all use it.
* **Heater capacity from the data.** :func:`defaults_from_measured` sets each zone's heater
  capacity to the highest heater power measured in it (rounded up to 100 W), unless the user
  typed one.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from core.errors import ScenarioError
from core.kinds import CONSTRAINT_KINDS, PROBLEM_KINDS
from core.scenario.fields import where
from core.scenario.schema import (
    BUILTIN_SAMPLE_FMU,
    MAX_ZONES,
    ZONE_NAME,
    DataSource,
    Scenario,
)

WEATHER = "weather"
"""Source name of the study's weather file."""
MEASURED = "measured"
"""Source name of the study's measured data (a BMS export)."""
EMULATOR = "emulator"
"""Source name of the study's FMU."""
LOADS = "loads"
PRICES = "prices"
COMFORT = "constraints"
TRAIN_SHARE = 0.7
"""Share of the measured span the training period takes by default (validation the rest)."""
DEFAULT_SOFT_WEIGHT = 3.6
"""A new study's price of discomfort, per K.h in the objective's unit (soft comfort bounds, so
a band the heaters cannot hold is a cost, not an infeasible problem)."""
SOFT_WEIGHT_NOTE = (
    "default: an hour one kelvin outside the comfort band weighs as much as 3.6 units of the "
    "objective ($3.60 for a cost problem)"
)

_HEATER_LIMIT = ("LTE", "conHea_")


def _apply(scenario: Scenario, changes: dict[str, Any]) -> Scenario:
    return scenario.with_changes(changes)


def _dump(model) -> Any:
    return model.model_dump(mode="json") if hasattr(model, "model_dump") else model


# -- a study ----------------------------------------------------------------------------------


def new_study(name: str, description: str = "") -> Scenario:
    """A blank study called ``name``: no files, zones or periods (each page fills its part)."""
    name = (name or "").strip()
    if not name:
        raise ScenarioError("Start > New study: give the study a name (e.g. 'Office B, 2025').")
    return Scenario.from_json({
        "name": name, "description": description,
        "control": {"comfort": {"soft_weight": DEFAULT_SOFT_WEIGHT}},
        "model": {"provenance": {"control.comfort.soft_weight": SOFT_WEIGHT_NOTE}},
    })  # fmt: skip


def rename(scenario: Scenario, name: str, description: str | None = None) -> Scenario:
    """The study under a new ``name`` (and ``description``)."""
    changes: dict[str, Any] = {"name": (name or "").strip()}
    if not changes["name"]:
        raise ScenarioError("Start > Study name: the name cannot be empty.")
    if description is not None:
        changes["description"] = description
    return _apply(scenario, changes)


# -- sources ----------------------------------------------------------------------------------


def csv_source(
    sha256: str,
    original_name: str,
    column_map: Mapping[str, tuple[str, str | None]] | Iterable[tuple[str, str, str | None]],
    time_column: str | None = None,
    time_format: str | None = None,
    tz: str | None = None,
    latitude: float | None = None,
    longitude: float | None = None,
) -> DataSource:
    """A stored CSV as a Scenario source. ``column_map``: ``{column: (variable, unit)}`` or
    ``(column, variable, unit)`` rows (rows without a variable are left out); ``tz``
    ``"from_geography"`` is kept as the IANA zone of ``latitude``/``longitude`` (the run reads
    the file without the page's coordinates)."""
    rows = (
        [(c, v, u) for c, (v, u) in column_map.items()]
        if isinstance(column_map, Mapping)
        else list(column_map)
    )
    mapped = {c: {"variable": v, "unit": u or _base_unit(v)} for c, v, u in rows if v}
    if not mapped:
        raise ScenarioError(
            f"{original_name}: no column is mapped to a variable; pick what each column "
            "measures in the mapping table"
        )
    if tz == "from_geography":
        tz = _zone_of(latitude, longitude) or tz
    return DataSource.model_validate(
        {"kind": "csv", "sha256": sha256, "original_name": original_name, "column_map": mapped,
         "time_column": time_column, "time_format": time_format, "tz": tz}
    )


def _base_unit(variable: str) -> str:
    from core.variables import base_unit_of

    return base_unit_of(variable)


def _zone_of(latitude, longitude) -> str | None:
    if latitude is None or longitude is None:
        return None
    from core.exodata import iana_zone

    return iana_zone(latitude, longitude)


def attach_source(scenario: Scenario, name: str, source: DataSource | dict) -> Scenario:
    """The study with file ``source`` kept under ``name`` (replacing one of that name)."""
    return _apply(scenario, {f"sources.{name}": _dump(source)})


def detach_source(scenario: Scenario, name: str) -> Scenario:
    """The study without source ``name``; what used it falls back: CSV loads to the office
    profile, an uploaded price series to the tariff, uploaded comfort bounds to the set
    points, the weather to none. The system's own source cannot be detached (pick another
    system first)."""
    if name not in scenario.sources:
        return scenario
    if scenario.system.source == name:
        raise ScenarioError(
            f"{where('system.source')}: '{name}' is the study's system; pick another system "
            "before removing it"
        )
    data = scenario.model_dump(mode="json")
    del data["sources"][name]
    if data["loads"].get("source") == name:
        data["loads"].update(kind="office", source=None)
    if data["control"]["prices"] and data["control"]["prices"].get("source") == name:
        data["control"]["prices"]["source"] = None
    if data["control"]["comfort"].get("source") == name:
        data["control"]["comfort"]["source"] = None
    if data["weather"].get("source") == name:
        data["weather"]["source"] = None
    if data["model"].get("parameters_source") == name:
        data["model"]["parameters_source"] = None
    return _validated(scenario, data)


def _validated(scenario: Scenario, data: dict) -> Scenario:
    out = Scenario.from_json(data, source=f"study '{scenario.name}'")
    return out.with_base_dir(scenario._base_dir)


def set_source_tz(scenario: Scenario, name: str, tz: str | None) -> Scenario:
    """The time zone of CSV source ``name``'s naive stamps (None: the site's); e.g. a weather
    CSV written in UTC."""
    if name not in scenario.sources or scenario.sources[name].kind != "csv":
        raise ScenarioError(f"sources.{name}: no CSV of that name in the study")
    if tz == "from_geography":
        tz = _zone_of(scenario.site.latitude, scenario.site.longitude)
    return _apply(scenario, {f"sources.{name}.tz": tz})


# -- weather and site -------------------------------------------------------------------------


def set_weather_epw(scenario: Scenario, sha256: str, original_name: str, meta: dict) -> Scenario:
    """A stored EPW as the study's weather; the site (latitude, longitude, elevation, time
    zone) comes from its header (``meta``: :func:`core.exodata.read_epw`'s metadata)."""
    source = {"kind": "epw", "sha256": sha256, "original_name": original_name}
    site = {k: meta.get(k) for k in ("latitude", "longitude", "elevation", "tz")}
    return _apply(scenario, {f"sources.{WEATHER}": source, "weather.source": WEATHER,
                             "site": site})  # fmt: skip


def set_weather_csv(scenario: Scenario, source: DataSource | dict, latitude: float,
                    longitude: float) -> Scenario:  # fmt: skip
    """A mapped weather CSV as the study's weather, at the given site (its time zone from
    geography, else the CSV's own)."""
    source = DataSource.model_validate(_dump(source))
    tz = _zone_of(latitude, longitude) or (source.tz if source.tz != "from_geography" else None)
    return _apply(
        scenario,
        {f"sources.{WEATHER}": _dump(source), "weather.source": WEATHER,
         "site": {"latitude": latitude, "longitude": longitude, "elevation": None, "tz": tz}},
    )  # fmt: skip


def set_site(scenario: Scenario, **site) -> Scenario:
    """``latitude longitude elevation tz`` of the site (a None keeps the weather header's)."""
    unknown = set(site) - {"latitude", "longitude", "elevation", "tz"}
    if unknown:
        raise ScenarioError(f"site: unknown field(s) {', '.join(sorted(unknown))}")
    return _apply(scenario, {f"site.{k}": v for k, v in site.items()})


# -- zones --------------------------------------------------------------------------------------


def zones_in(names: Mapping | Iterable) -> list[str]:
    """The zones named by glossary variables, in first-seen order: the values of a column map
    (``{column: (variable, unit)}`` or ``ColumnSpec``) or a list of names (FMU variables)."""
    from core.variables import split_zone

    if isinstance(names, Mapping):
        names = [v[0] if isinstance(v, tuple | list) else getattr(v, "variable", v)
                 for v in names.values()]  # fmt: skip
    out: list[str] = []
    for name in names:
        zone = split_zone(str(name))[1]
        if zone and zone not in out:
            out.append(zone)
    return out


def check_zones(zones: Sequence[str]) -> list[str]:
    """``zones`` as a list, or a :class:`ScenarioError` on the Zones field (1 to 50 distinct
    valid names)."""
    zones = [str(z).strip() for z in zones]
    label = where("system.zones")
    if not 1 <= len(zones) <= MAX_ZONES:
        raise ScenarioError(f"{label}: give 1 to {MAX_ZONES} zones, found {len(zones)}")
    for z in zones:
        if not ZONE_NAME.match(z):
            raise ScenarioError(
                f"{label}: zone name {z!r} is not valid: use 1 to 32 letters, digits, '_' or "
                "'-', starting with a letter or digit"
            )
    dup = [z for i, z in enumerate(zones) if z in zones[:i]]
    if dup:
        raise ScenarioError(f"{label}: zone {dup[0]!r} is named twice")
    return zones


def set_zones(scenario: Scenario, zones: Sequence[str]) -> Scenario:
    """The study's zones (1 to 50). What names zones follows: the fitted outputs (the air
    temperature of each zone), floor areas, per-zone set points and model properties of
    removed zones are dropped; a one-zone template keeps its zone if it is still there."""
    zones = check_zones(zones)
    keep = set(zones)
    data = scenario.model_dump(mode="json")
    data["system"]["zones"] = zones
    data["loads"]["zone_areas"] = {
        z: a for z, a in data["loads"]["zone_areas"].items() if z in keep
    }
    data["control"]["comfort"]["zones"] = {
        z: v for z, v in data["control"]["comfort"]["zones"].items() if z in keep
    }
    model = data["model"]
    model["zones"] = {
        z: {**v, "neighbours": [n for n in v.get("neighbours", []) if n in keep]}
        for z, v in model["zones"].items()
        if z in keep
    }
    model["provenance"] = {
        k: v for k, v in model["provenance"].items() if _zone_of_path(k) in keep | {None}
    }
    options = model["options"]
    if "zone" in options and options["zone"] not in keep:
        options.pop("zone")
    if "zones" in options:
        options.pop("zones")
    changed = set(zones) != set(scenario.zones())
    if changed:
        data["estimation"]["outputs"] = []  # the air temperature of every zone of the model
    data["control"]["constraints"] = [
        c for c in data["control"]["constraints"]
        if _zone_of_variable(c["variable"]) in keep | {None}
    ]  # fmt: skip
    if changed and scenario.model.template not in _ZONED:
        model.update(template="multizone", options={"heater": options.get("heater", "signal")},
                     parameters=[])  # fmt: skip
    return _validated(scenario, data)


_ZONED = ("1R1C", "2R2C", "envelope", "multizone")


def _zone_of_variable(name: str) -> str | None:
    from core.variables import split_zone

    return split_zone(name)[1]


def _zone_of_path(path: str) -> str | None:
    match = re.match(r"^(?:model\.zones|loads\.zone_areas)\.([^.]+)", path)
    return match.group(1) if match else None


def set_floor_area(
    scenario: Scenario,
    total_m2: float | None = None,
    areas: Mapping[str, float] | None = None,
    provenance: str | None = None,
) -> Scenario:
    """Floor areas [m2]: ``total_m2`` for the whole building (split evenly over the zones) or
    ``areas`` per zone (merged over the ones set). ``provenance`` says where they came from
    (default: typed by the user)."""
    zones = scenario.zones()
    label = where("loads.zone_areas")
    if not zones:
        raise ScenarioError(f"{label}: the study has no zones yet; give the zones first")
    if (total_m2 is None) == (areas is None):
        raise ScenarioError(f"{label}: give the building's floor area or one per zone")
    if total_m2 is not None:
        if not (math.isfinite(total_m2) and total_m2 > 0):
            raise ScenarioError(f"{label}: the floor area must be positive, found {total_m2} m2")
        new = dict.fromkeys(zones, float(total_m2) / len(zones))
        note = provenance or f"building floor area {total_m2:g} m2 split evenly over the zones"
    else:
        bad = {z: a for z, a in areas.items() if not (math.isfinite(a) and a > 0)}
        unknown = sorted(set(areas) - set(zones))
        if bad or unknown:
            what = f"zone {unknown[0]!r} is not a zone of the study" if unknown else (
                f"the floor area of {next(iter(bad))} must be positive, found "
                f"{next(iter(bad.values()))} m2")  # fmt: skip
            raise ScenarioError(f"{label}: {what}")
        new = {**scenario.loads.zone_areas, **{z: float(a) for z, a in areas.items()}}
        note = provenance or "typed by the user"
    marks = {f"loads.zone_areas.{z}": note for z in (areas or new)}
    return _apply(scenario, {"loads.zone_areas": new,
                             "model.provenance": {**scenario.model.provenance, **marks}})


def set_zone(
    scenario: Scenario,
    zone: str,
    *,
    facades: Sequence[tuple[str, float]] | str | None = "keep",
    neighbours: Sequence[str] | str = "keep",
    heater_capacity_w: float | str | None = "keep",
    provenance: str | None = None,
) -> Scenario:
    """One zone's model properties: exterior ``facades`` as ``(orientation, window share
    [1])`` pairs (``[]``: an interior zone, None: not described), ``neighbours`` (the zones it
    shares a partition with; the other side is updated to match) and ``heater_capacity_w``
    [W] (None: the template's guess). ``"keep"`` leaves a property as it is; ``provenance``
    marks the values given (default: typed by the user)."""
    if zone not in scenario.zones():
        raise ScenarioError(
            f"{where('model.zones')}: {zone!r} is not a zone of the study "
            f"({', '.join(scenario.zones()) or 'none yet'})"
        )
    specs = {z: s.model_dump(mode="json") for z, s in scenario.model.zones.items()}
    own = specs.setdefault(zone, {"facades": None, "neighbours": [], "heater_capacity": None})
    marks = {}
    note = provenance or "typed by the user"
    if facades != "keep":
        own["facades"] = (
            None if facades is None
            else [{"orientation": o, "window_share": float(w)} for o, w in facades]
        )  # fmt: skip
        marks[f"model.zones.{zone}.facades"] = note
    if neighbours != "keep":
        wanted = list(dict.fromkeys(neighbours))
        bad = [n for n in wanted if n == zone or n not in scenario.zones()]
        if bad:
            raise ScenarioError(
                f"{where('model.zones')}: the neighbours of {zone} must be other zones of the "
                f"study, found {bad[0]!r}"
            )
        own["neighbours"] = wanted
        for other in scenario.zones():
            if other == zone:
                continue
            spec = specs.setdefault(other, {"facades": None, "neighbours": [],
                                            "heater_capacity": None})  # fmt: skip
            has = zone in spec["neighbours"]
            if other in wanted and not has:
                spec["neighbours"].append(zone)
            elif other not in wanted and has:
                spec["neighbours"].remove(zone)
        marks[f"model.zones.{zone}.neighbours"] = note
    if heater_capacity_w != "keep":
        if heater_capacity_w is not None and not (
            math.isfinite(heater_capacity_w) and heater_capacity_w > 0
        ):
            raise ScenarioError(
                f"{where('model.zones')}: the heater capacity of {zone} must be positive [W], "
                f"found {heater_capacity_w}"
            )
        own["heater_capacity"] = heater_capacity_w
        marks[f"model.zones.{zone}.heater_capacity"] = note
    return _apply(scenario, {"model.zones": specs,
                             "model.provenance": {**scenario.model.provenance, **marks}})


def defaults_from_measured(scenario: Scenario, frame: pd.DataFrame, file: str = "the data"):
    """Defaults the measured data imply (``frame``: UTC, base units, glossary columns, e.g.
    :func:`core.exodata.read_csv`'s): each zone's heater capacity is its highest measured
    heater power ``PHea_<z>`` rounded up to 100 W, unless the user typed one. Each default
    says where it came from in ``model.provenance``."""
    out = scenario
    for zone in scenario.zones():
        column = f"PHea_{zone}"
        if column not in frame or not frame[column].notna().any():
            continue
        key = f"model.zones.{zone}.heater_capacity"
        if scenario.model.provenance.get(key) == "typed by the user":
            continue
        peak = float(frame[column].max())
        if not peak > 0:
            continue
        capacity = math.ceil(peak / 100.0) * 100.0
        note = f"highest measured heater power in {file}: {peak / 1000:.2f} kW, rounded up"
        out = set_zone(out, zone, heater_capacity_w=capacity, provenance=note)
    return out


def set_provenance(scenario: Scenario, field: str, note: str) -> Scenario:
    """Record where the value of ``field`` (a Scenario field path) came from."""
    return _apply(scenario, {"model.provenance": {**scenario.model.provenance, field: note}})


def provenance(scenario: Scenario) -> dict[str, str]:
    """``{field path: where its value came from}`` of the defaults and typed values."""
    return dict(scenario.model.provenance)


def keep_measured(scenario: Scenario, source: DataSource | dict, span: tuple | None = None,
                  step_s: float | None = None) -> Scenario:  # fmt: skip
    """Keep a mapped measurements CSV with the study (source ``measured``). The study's zones
    come from its mapped columns when it has none (and then the sample interval from the
    data's ``step_s`` [s], when given); when the study has no periods yet and the data's
    ``span`` (first, last stamp; UTC) is given, the periods default from it (see *Periods
    follow the data*)."""
    source = DataSource.model_validate(_dump(source))
    if source.kind != "csv":
        raise ScenarioError(f"{where('sources.measured')}: measured data must be a CSV")
    out = attach_source(scenario, MEASURED, source)
    found = zones_in(source.column_map)
    if not scenario.zones():
        if not found:
            raise ScenarioError(
                f"{where('sources.measured')}: no column of {source.original_name} is mapped "
                "to a zone variable (a zone air temperature, heater power or signal), so the "
                "study's zones are unknown; map the zone temperature columns"
            )
        out = set_zones(out, found)
        if step_s is not None and step_s > 0:
            out = _apply(out, {"system.step": float(step_s)})
            out = set_provenance(out, "system.step", f"the sample interval of "
                                 f"{source.original_name}: {step_s:g} s")  # fmt: skip
    if span is not None and all(
        getattr(out, n).period is None for n in ("estimation", "validation", "control")
    ):
        out = default_periods(out, span[0], span[1])
    return out


# -- the model ------------------------------------------------------------------------------------


def set_template(scenario: Scenario, name: str, zone: str | None = None) -> Scenario:
    """Use template ``name``; a one-zone template on ``zone`` (default the first). A new
    template (or zone) starts from its own parameter guesses; the same one keeps the user's
    overrides. The fitted outputs follow the model's zones."""
    from core.models import TEMPLATES

    if name not in TEMPLATES:
        raise ScenarioError(
            f"{where('model.template')}: unknown template {name!r} "
            f"(expected one of {', '.join(TEMPLATES)})"
        )
    current = scenario.model
    heater = current.options.get("heater", "signal")
    options: dict[str, Any] = {"heater": heater}
    if name in ("1R1C", "2R2C", "envelope"):
        if zone is not None and zone not in scenario.zones():
            raise ScenarioError(f"{where('model.zones')}: {zone!r} is not a zone of the study")
        if zone is not None:
            options["zone"] = zone
    same = name == current.template and options == current.options
    if same:
        return scenario
    outputs: list[str] = []
    if name in ("1R1C", "2R2C", "envelope") and scenario.zones():
        outputs = [f"TZon_{zone or scenario.zones()[0]}"]
    return _apply(scenario, {"model.template": name, "model.options": options,
                             "model.parameters": [], "estimation.outputs": outputs})


def set_parameters(scenario: Scenario, rows: Iterable[Mapping[str, Any]]) -> Scenario:
    """Parameter overrides merged by name: rows of ``name`` and any of ``value minimum maximum
    free unit`` (base units unless ``unit``)."""
    kept = {p.name: p.model_dump(mode="json") for p in scenario.model.parameters}
    for row in rows:
        kept[str(row["name"])] = {**kept.get(str(row["name"]), {}), **dict(row)}
    return _apply(scenario, {"model.parameters": list(kept.values())})


def parameter_changes(edited: pd.DataFrame, original: pd.DataFrame) -> list[dict]:
    """The rows of a parameter table the user changed, as :func:`set_parameters` rows
    (``Value Minimum Maximum Free`` columns, base units)."""
    cols = ["Value", "Minimum", "Maximum", "Free"]
    rows = []
    for name in edited.index:
        new, old = edited.loc[name, cols], original.loc[name, cols]
        if not new.equals(old):
            rows.append({"name": str(name), "value": float(new["Value"]),
                         "minimum": float(new["Minimum"]), "maximum": float(new["Maximum"]),
                         "free": bool(new["Free"])})  # fmt: skip
    return rows


# -- periods ------------------------------------------------------------------------------------

PERIODS = {"training": "estimation", "validation": "validation", "control": "control"}
"""The periods by the names the wizard uses -> Scenario section."""


def _iso(ts) -> str:
    return pd.Timestamp(ts).strftime("%Y-%m-%dT%H:%M")


def _local_naive(ts, tz: str | None) -> pd.Timestamp:
    ts = pd.Timestamp(ts)
    if ts.tz is not None:
        ts = ts.tz_convert(tz or "UTC").tz_localize(None)
    return ts


def set_period(scenario: Scenario, which: str, start, end) -> Scenario:
    """Period ``which`` (``training``, ``validation`` or ``control``) from ``start`` to ``end``:
    naive times are the site's local clock; tz-aware ones are converted to it."""
    if which not in PERIODS:
        raise ScenarioError(f"unknown period {which!r} (expected {', '.join(PERIODS)})")
    field = f"{PERIODS[which]}.period"
    tz = scenario.site.tz
    s, e = _local_naive(start, tz), _local_naive(end, tz)
    if not s < e:
        raise ScenarioError(f"{where(field)}: the end ({_iso(e)}) must be after the start "
                            f"({_iso(s)})")  # fmt: skip
    return _apply(scenario, {field: {"start": _iso(s), "end": _iso(e)}})


def set_period_days(scenario: Scenario, which: str, first_day, days: int) -> Scenario:
    """Period ``which`` over ``days`` whole local days from ``first_day``."""
    field = f"{PERIODS.get(which, which)}.period"
    if first_day is None or not days or int(days) < 1:
        raise ScenarioError(f"{where(field)}: pick a first day and at least one day")
    start = pd.Timestamp(first_day).normalize()
    return set_period(scenario, which, start, start + pd.Timedelta(days=int(days)))


def default_periods(scenario: Scenario, first, last, train_share: float = TRAIN_SHARE):
    """Training on the first ``train_share`` of the data's whole local days (at least one),
    validation on the rest, the closed loop on the same span as the data; ``first``/``last``
    are the data's first and last stamps (tz-aware, or the site's local clock). Data shorter
    than two whole days are split at the hour instead."""
    tz = scenario.site.tz
    s, e = _local_naive(first, tz), _local_naive(last, tz)
    day0, day1 = s.ceil("D"), e.floor("D")
    days = int((day1 - day0) / pd.Timedelta(days=1))
    if days >= 2:
        n_train = min(max(1, round(days * train_share)), days - 1)
        split = day0 + pd.Timedelta(days=n_train)
        t0, t1 = day0, day1
    else:
        t0, t1 = s.ceil("h"), e.floor("h")
        hours = int((t1 - t0) / pd.Timedelta(hours=1))
        if hours < 2:
            raise ScenarioError(
                f"{where('sources.measured')}: the data cover {_iso(s)} to {_iso(e)}, too short "
                "to train and validate a model on (at least two hours)"
            )
        split = t0 + pd.Timedelta(hours=min(max(1, round(hours * train_share)), hours - 1))
    out = set_period(scenario, "training", t0, split)
    out = set_period(out, "validation", split, t1)
    return set_period(out, "control", t0, t1)


# -- control ------------------------------------------------------------------------------------


def heater_limit(scenario: Scenario) -> float:
    """The highest heater signal an ``LTE`` constraint on ``conHea_*`` allows [1]."""
    limits = [
        c.value for c in scenario.control.constraints
        if c.kind == _HEATER_LIMIT[0] and c.variable.startswith(_HEATER_LIMIT[1])
        and c.value is not None
    ]  # fmt: skip
    return float(min(limits)) if limits else 1.0


def set_control(
    scenario: Scenario,
    problem: str | None = None,
    horizon_s: float | None = None,
    step_s: float | None = None,
    heater_limit: float | None = None,
    baseline: str | None = None,
    estimator: str | None = None,
) -> Scenario:
    """Problem kind, horizon [s], control step [s], heater limit [1] (an ``LTE`` bound on each
    zone's heater signal below 1; 1 removes it), baseline and state estimator; None keeps."""
    changes: dict[str, Any] = {}
    if problem is not None:
        if problem not in PROBLEM_KINDS:
            raise ScenarioError(
                f"{where('control.problem')}: unknown problem {problem!r} (expected one of "
                f"{', '.join(PROBLEM_KINDS)})"
            )
        changes["control.problem"] = problem
    if horizon_s is not None:
        changes["control.horizon"] = float(horizon_s)
    if step_s is not None:
        changes["control.step"] = float(step_s)
    if baseline is not None:
        changes["control.baseline.kind"] = baseline
    if estimator is not None:
        changes["control.estimator"] = estimator
    if heater_limit is not None:
        if not 0 < heater_limit <= 1:
            raise ScenarioError(
                f"Control > Problem > Heater limit: must be above 0 and at most 1, found "
                f"{heater_limit}"
            )
        others = [
            c.model_dump(mode="json") for c in scenario.control.constraints
            if not (c.kind == _HEATER_LIMIT[0] and c.variable.startswith(_HEATER_LIMIT[1]))
        ]  # fmt: skip
        if heater_limit < 1.0:
            others += [{"variable": f"conHea_{z}", "kind": "LTE", "value": float(heater_limit)}
                       for z in scenario.zones()]  # fmt: skip
        changes["control.constraints"] = others
    return _apply(scenario, changes) if changes else scenario


def add_constraint(scenario: Scenario, variable: str, kind: str, value: float | None = None,
                   unit: str | None = None, weight: float | None = None) -> Scenario:  # fmt: skip
    """One more constraint on a glossary variable (``kind`` in
    :data:`core.kinds.CONSTRAINT_KINDS`)."""
    if kind not in CONSTRAINT_KINDS:
        raise ScenarioError(f"control.constraints: unknown kind {kind!r} (expected one of "
                            f"{', '.join(CONSTRAINT_KINDS)})")  # fmt: skip
    rows = [c.model_dump(mode="json") for c in scenario.control.constraints]
    rows.append({"variable": variable, "kind": kind, "value": value, "unit": unit,
                 "weight": weight})  # fmt: skip
    return _apply(scenario, {"control.constraints": rows})


def set_comfort(scenario: Scenario, unit: str, occupied, unoccupied, schedule,
                soft_weight: float | None, zones: Mapping | None = None,
                summer: Any = "keep") -> Scenario:  # fmt: skip
    """The comfort band (``occupied``/``unoccupied`` bounds in ``unit``: the winter band, or
    the whole year's without a summer band), its weekday ``schedule`` [h], the soft weight
    (None: hard bounds), per-zone set points ``{zone: {"occupied": (lo, hi) | None,
    "unoccupied": ..., "summer_occupied": ..., "summer_unoccupied": ...}}`` and the ``summer``
    band (a ``SeasonBand`` or its dict ``{months, occupied, unoccupied}``; None: one band all
    year; ``"keep"``: as it is); an uploaded bounds file stays."""
    own = {
        z: {k: None if v is None else [float(x) for x in v] for k, v in band.items()}
        for z, band in (zones or {}).items()
        if any(v is not None for v in band.values())
    }
    return _apply(scenario, {"control.comfort": {
        "unit": unit,
        "occupied": [float(v) for v in occupied],
        "unoccupied": [float(v) for v in unoccupied],
        "schedule": [float(v) for v in schedule],
        "soft_weight": soft_weight,
        "zones": own,
        "source": scenario.control.comfort.source,
        "summer": _dump(scenario.control.comfort.summer if summer == "keep" else summer),
    }})  # fmt: skip


def set_summer_comfort(scenario: Scenario, months=None, occupied=None,
                       unoccupied=None) -> Scenario:  # fmt: skip
    """The cooling-season band in ``comfort.unit``: ``months`` (1..12, local clock) and its
    occupied and unoccupied bounds; ``months`` None or empty removes it (one band all
    year)."""
    if not months:
        return _apply(scenario, {"control.comfort.summer": None})
    band = {"months": sorted(int(m) for m in months)}
    if occupied is not None:
        band["occupied"] = [float(v) for v in occupied]
    if unoccupied is not None:
        band["unoccupied"] = [float(v) for v in unoccupied]
    return _apply(scenario, {"control.comfort.summer": band})


def set_plant(scenario: Scenario, zone: str, which: str, plant: Any,
              simultaneous: bool | None = None) -> Scenario:  # fmt: skip
    """Zone ``zone``'s ``which`` (``"heating"`` or ``"cooling"``) plant: a ``PlantSpec``, its
    dict (``{kind, capacity [W thermal], efficiency, cop: {points: [(T_out, COP)], unit}}``)
    or None (heating: the template's heater; cooling: none); ``simultaneous`` allows heating
    and cooling at once in the zone (None: as it is)."""
    if which not in ("heating", "cooling"):
        raise ScenarioError(f"{where('model.zones')}: a plant is 'heating' or 'cooling', "
                            f"found {which!r}")  # fmt: skip
    if zone not in scenario.zones():
        raise ScenarioError(
            f"{where('model.zones')}: {zone!r} is not a zone of the study "
            f"({', '.join(scenario.zones()) or 'none yet'})"
        )
    specs = {z: sp.model_dump(mode="json") for z, sp in scenario.model.zones.items()}
    own = specs.setdefault(zone, {"facades": None, "neighbours": [], "heater_capacity": None})
    own[which] = _dump(plant)
    if simultaneous is not None:
        own["simultaneous"] = bool(simultaneous)
    return _apply(scenario, {"model.zones": specs})

def set_prices(scenario: Scenario, base: float, unit: str = "$/kWh", weekdays_only=False,
               windows: Iterable = (), demand_charges: Iterable = ()) -> Scenario:  # fmt: skip
    """The tariff: ``base`` price in ``unit``, time-of-use ``windows`` ``(start_h, end_h,
    factor)`` (local hours), demand charges ``(price [$/kW], start_h, end_h)``; an uploaded
    price series stays in use."""
    current = scenario.control.prices
    return _apply(scenario, {"control.prices": {
        "base": float(base),
        "unit": unit,
        "weekdays_only": bool(weekdays_only),
        "windows": [[float(v) for v in w] for w in windows],
        "demand_charges": [
            {"price": float(p), "unit": "$/kW", "start_hour": float(a), "end_hour": float(b),
             "name": f"demand {i + 1}"}
            for i, (p, a, b) in enumerate(demand_charges)
        ],
        "source": current.source if current is not None else None,
    }})  # fmt: skip


def use_source(scenario: Scenario, what: str, name: str | None) -> Scenario:
    """Use the kept CSV ``name`` (None: none) as the energy price series (``what='prices'``)
    or the comfort bounds (``'comfort'``) where it has values."""
    if name is not None and name not in scenario.sources:
        raise ScenarioError(f"sources.{name}: no such file is kept with the study")
    if what == "prices":
        if scenario.control.prices is None:
            raise ScenarioError(
                f"{where('control.prices')}: set the tariff first (it prices the hours the "
                "series does not cover)"
            )
        return _apply(scenario, {"control.prices.source": name})
    if what == "comfort":
        return _apply(scenario, {"control.comfort.source": name})
    raise ScenarioError(f"unknown use {what!r} (expected 'prices' or 'comfort')")


def set_office_loads(scenario: Scenario, peak_w_m2: float, split=(0.4, 0.4, 0.2)) -> Scenario:
    """Internal gains from the office profile: ``peak_w_m2`` [W/m2] of floor, split
    convective/radiative/latent [1]."""
    return _apply(scenario, {"loads.kind": "office", "loads.source": None,
                             "loads.peak_w_m2": float(peak_w_m2),
                             "loads.split": [float(s) for s in split]})  # fmt: skip


def set_source_loads(scenario: Scenario, source: DataSource | dict) -> Scenario:
    """Internal gains from a mapped CSV (kept as source ``loads``)."""
    out = attach_source(scenario, LOADS, source)
    return _apply(out, {"loads.kind": "source", "loads.source": LOADS})


# -- the system ---------------------------------------------------------------------------------


def set_fmu(scenario: Scenario, sha256: str, original_name: str,
            variable_names: Iterable[str] | None = None) -> Scenario:  # fmt: skip
    """A stored FMU as the study's emulator. A new FMU resets the wiring (inputs map, outputs,
    FMU parameters): the old FMU's names mean nothing to it. A study without zones takes the
    zones the FMU's ``variable_names`` name (``TZon_<z>``, ``conHea_<z>``...)."""
    out = _apply(scenario, {
        f"sources.{EMULATOR}": {"kind": "fmu", "sha256": sha256, "original_name": original_name},
        **_system("fmu", EMULATOR),
    })  # fmt: skip
    found = zones_from_fmu(variable_names or ())
    return set_zones(out, found) if found and not scenario.zones() else out


def set_sample_fmu(scenario: Scenario) -> Scenario:
    """The project's sample emulator as the study's system (wiring reset); a study without
    zones takes the sample building's (:data:`core.models.sample.SAMPLE_ZONES`)."""
    from core.models.sample import SAMPLE_ZONES

    out = _apply(scenario, {f"sources.{EMULATOR}": {"kind": "fmu", "path": BUILTIN_SAMPLE_FMU},
                            **_system("fmu", EMULATOR)})  # fmt: skip
    return out if scenario.zones() else set_zones(out, list(SAMPLE_ZONES))


def _system(kind: str, source: str) -> dict:
    return {"system.kind": kind, "system.source": source, "system.inputs_map": None,
            "system.outputs": None, "system.parameters": {}}  # fmt: skip


def use_measured_system(scenario: Scenario) -> Scenario:
    """The measured data kept with the study as its system: the model is fitted on them and
    the closed loops run on the fitted model."""
    if MEASURED not in scenario.sources:
        raise ScenarioError(
            f"{where('sources.measured')}: no measured data are kept with the study; upload "
            "and map them there, then press 'Keep as the study's measured data'"
        )
    return _apply(scenario, _system("measured", MEASURED))


def set_wiring(scenario: Scenario, inputs_map: Mapping[str, str | None],
               outputs: Sequence[str], step_s: float | None = None) -> Scenario:  # fmt: skip
    """The FMU's wiring: FMU input -> data column where the names differ (None: the input
    keeps its start value, even if a column has its name), the outputs recorded and the
    sample step [s]."""
    if not outputs:
        raise ScenarioError("Emulator > Outputs: pick at least one measured output of the FMU")
    if scenario.system.kind != "fmu":
        raise ScenarioError(f"{where('system.source')}: the study's system is not an FMU")
    changes: dict[str, Any] = {
        "system.inputs_map": {k: v for k, v in inputs_map.items() if v != k} or None,
        "system.outputs": list(outputs),
    }
    if step_s is not None:
        changes["system.step"] = float(step_s)
    return _apply(scenario, changes)


def zones_from_fmu(variable_names: Iterable[str]) -> list[str]:
    """The zones an FMU's variables name (``TZon_<z>``, ``conHea_<z>``...)."""
    return zones_in(list(variable_names))
