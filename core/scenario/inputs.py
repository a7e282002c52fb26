"""The inputs of a study: from the Scenario's settings and files to frames and objects.

Each function takes the Scenario (and what an earlier one returned) and gives frames in base
units on UTC indexes: the weather and site, the study's time grid, the exogenous inputs (weather,
internal gains, prices), the comfort band and constraints, the RC model and the system. The
wizard's previews (tariff, loads, comfort band, prices used) call the same functions as the runs.
The inputs of a study on measured data (read the CSV, derive the controls, the fitted model as
the plant) are in :mod:`core.scenario.measured`. Nothing here runs a stage
(:mod:`core.scenario.stages`) or stores a record (:mod:`core.scenario.runner`).
"""

from __future__ import annotations

import io
import logging
from math import gcd
from pathlib import Path

import numpy as np
import pandas as pd

from core.errors import MPCStudioError, ScenarioError
from core.kinds import OBJECTIVE_UNITS
from core.scenario.fields import where
from core.scenario.schema import Scenario

log = logging.getLogger(__name__)


def periods_of(scenario: Scenario, which=("estimation", "validation", "control")) -> dict:
    """``{field: Period}`` of the named periods; a missing one is a :class:`ScenarioError`
    naming the page and field that set it."""
    out = {}
    for name in which:
        field = f"{name}.period"
        period = getattr(scenario, name).period
        if period is None:
            raise ScenarioError(
                f"{where(field)}: not set; pick its first and last day (periods default from "
                "the measured data once they are kept)"
            )
        out[field] = period
    return out


def study_span(scenario: Scenario, tz: str | None) -> tuple[pd.Timestamp, pd.Timestamp]:
    """UTC ``(start, end)`` covering every period the study has set plus one horizon."""
    which = [n for n in ("estimation", "validation", "control") if getattr(scenario, n).period]
    if not which:
        periods_of(scenario)  # raises, naming the training period
    bounds = [p.bounds(tz) for p in periods_of(scenario, which).values()]
    start = min(b[0] for b in bounds)
    end = max(b[1] for b in bounds) + pd.Timedelta(seconds=scenario.control.horizon)
    return start, end


def _source_buffer(scenario: Scenario, inputs: dict[str, bytes] | None, name: str, what: str):
    """``(buffer, label, reader keyword arguments)`` of CSV source ``name``."""
    if inputs is None or name not in inputs:
        raise ScenarioError(f"{what}: source {name!r} needs the input files (inputs=...)")
    source = scenario.sources[name]
    buffer = io.BytesIO(inputs[name])
    buffer.name = source.original_name or Path(source.path or name).name
    kw = dict(
        time_column=source.time_column,
        time_format=source.time_format,
        tz=source.tz or scenario.site.tz,
        latitude=scenario.site.latitude,
        longitude=scenario.site.longitude,
        sheet=source.sheet,
    )
    return buffer, f"sources.{name} ({buffer.name})", kw


def read_csv_source(scenario: Scenario, inputs: dict[str, bytes], name: str, **read_kw):
    """Read CSV source ``name`` with its column map: ``(frame, metadata)`` (UTC, base units);
    ``read_kw`` are more keyword arguments of :func:`core.exodata.read_csv` (``resample``...)."""
    from core.exodata import read_csv

    buffer, _, kw = _source_buffer(scenario, inputs, name, f"sources.{name}")
    source = scenario.sources[name]
    column_map = {col: (spec.variable, spec.unit) for col, spec in source.column_map.items()}
    return read_csv(buffer, column_map, **kw, **read_kw)


def _read_loads(scenario: Scenario, inputs: dict[str, bytes], name: str):
    """The internal-gains source ``name``: gains per floor area (``W/m2``, ``W/ft2``, as MPCPy's
    gain files are) are multiplied by the study's zone floor areas (``loads.zone_areas``)."""
    from core.exodata.readers import is_per_area, read_internal_loads

    source = scenario.sources[name]
    column_map = {col: (spec.variable, spec.unit) for col, spec in source.column_map.items()}
    if not any(is_per_area(unit) for _, unit in column_map.values()):
        return read_csv_source(scenario, inputs, name)
    buffer, _, kw = _source_buffer(scenario, inputs, name, f"sources.{name}")
    return read_internal_loads(buffer, column_map, zone_areas=dict(scenario.loads.zone_areas),
                               **kw)  # fmt: skip


def read_weather(scenario: Scenario, inputs: dict[str, bytes]):
    """The weather source as ``(frame, metadata)``: an EPW (its header gives the site) or a CSV
    with a column map (then ``site`` must give latitude and longitude)."""
    from core.exodata import read_epw

    name = scenario.weather.source
    if name is None:
        raise ScenarioError(f"{where('weather.source')}: the study has no weather yet; upload "
                            "an EPW or a weather CSV")  # fmt: skip
    source = scenario.sources[name]
    if source.kind == "csv":
        return read_csv_source(scenario, inputs, name)
    year = weather_year(scenario)
    buffer = io.BytesIO(inputs[name])
    buffer.name = source.original_name or Path(source.path or name).name
    return read_epw(buffer, year=year)


def weather_year(scenario: Scenario) -> int | None:
    """The year the EPW rows are put on: the source's ``year``, else the year of the first
    period the study has set, else None (the reader's default)."""
    source = scenario.sources.get(scenario.weather.source or "")
    if source is not None and source.year is not None:
        return source.year
    for name in ("estimation", "validation", "control"):
        period = getattr(scenario, name).period
        if period is not None:
            return pd.Timestamp(period.start).year
    return None


def site_of(scenario: Scenario, meta: dict) -> dict:
    """``latitude longitude tz elevation tz_offset_hours`` from the Scenario, else the weather
    header (the time zone from geography when neither names it)."""
    site = scenario.site
    lat = site.latitude if site.latitude is not None else meta.get("latitude")
    lon = site.longitude if site.longitude is not None else meta.get("longitude")
    if lat is None or lon is None:
        raise ScenarioError(
            f"{where('site')}: latitude and longitude are unknown (not in the weather file); "
            "type them"
        )
    tz = site.tz or meta.get("tz")
    if tz is None:
        from core.exodata import iana_zone

        tz = iana_zone(lat, lon)
    elevation = site.elevation if site.elevation is not None else meta.get("elevation") or 0.0
    return {"latitude": lat, "longitude": lon, "tz": tz, "elevation": elevation,
            "tz_offset_hours": meta.get("tz_offset_hours")}  # fmt: skip


def study_grid(scenario: Scenario, tz: str | None) -> pd.DatetimeIndex:
    """The study's UTC time grid: a step that divides both the sample and the control step."""
    step = gcd(round(scenario.system.step), round(scenario.control.step))
    start, end = study_span(scenario, tz)
    return pd.date_range(start, end, freq=pd.Timedelta(seconds=step), unit="us")


def on_grid(frame: pd.DataFrame, grid: pd.DatetimeIndex, what: str) -> pd.DataFrame:
    """``frame`` interpolated (in time) onto ``grid``; raises if it does not cover the grid."""
    if grid[0] < frame.index[0] or grid[-1] > frame.index[-1]:
        raise ScenarioError(
            f"{what} covers {frame.index[0]} to {frame.index[-1]}, but the study needs "
            f"{grid[0]} to {grid[-1]} (periods plus one horizon)"
        )
    numeric = frame.select_dtypes("number").dropna(axis=1, how="all")
    union = numeric.index.union(grid)
    out = numeric.reindex(union).interpolate(method="time", limit_area="inside").reindex(grid)
    gaps = out.columns[out.isna().any()]
    if len(gaps):
        # fields the file leaves empty (albedo, precipitation...); a needed one is then reported
        # as missing by the system or the model, by name
        log.info("%s: dropping columns with gaps in the study period: %s", what, list(gaps))
    return out.drop(columns=gaps)


def _weather_label(scenario: Scenario) -> str:
    source = scenario.sources.get(scenario.weather.source or "")
    if source is None:
        return "none"
    return source.original_name or Path(source.path or "weather").name


def check_cover(scenario: Scenario, index: pd.DatetimeIndex, tz, what: str) -> None:
    """Raise a :class:`ScenarioError` naming the first period (and its page and field) that
    ``index`` (the stamps of a file, UTC) does not cover; the control period needs one
    horizon more. Times are the site's local clock."""
    if not len(index):
        raise ScenarioError(f"{what}: no rows")
    first, last = index.min(), index.max()
    horizon = pd.Timedelta(seconds=scenario.control.horizon)
    for name in ("estimation", "validation", "control"):
        period = getattr(scenario, name).period
        if period is None:
            continue
        p0, p1 = period.bounds(tz)
        need = p1 + horizon if name == "control" else p1
        if p0 < first or need > last:
            more = " and one horizon after it" if name == "control" else ""
            raise ScenarioError(
                f"{where(name + '.period')} ({_local(p0, tz)} to {_local(p1, tz)}, local "
                f"time{more}): {what} covers only {_local(first, tz)} to {_local(last, tz)}; "
                "move the period inside that span, or give data that cover it"
            )


def held_on_grid(series: pd.Series, grid: pd.DatetimeIndex) -> pd.Series:
    """``series`` on ``grid`` with each value held until the next stamp (the last one for one
    median spacing), NaN outside that span: the readers' rule for prices and bounds."""
    values = series.dropna().sort_index()
    out = pd.Series(np.nan, index=grid, name=series.name)
    if values.empty:
        return out
    step = values.index.to_series().diff().median() if len(values) > 1 else pd.Timedelta(0)
    held = values.reindex(values.index.union(grid)).ffill().reindex(grid)
    inside = (grid >= values.index[0]) & (grid < values.index[-1] + step)
    out[inside] = held[inside]
    return out


def _local(ts: pd.Timestamp, tz: str | None) -> str:
    return f"{ts.tz_convert(tz or 'UTC'):%Y-%m-%d %H:%M}"


def _coverage(scenario: Scenario, held: pd.DataFrame, label: str, field: str, tz, rest: str):
    """Check that the uploaded series ``held`` (NaN where it has no value) overlaps the
    closed-loop period; return the note saying where it applies and where ``rest`` does."""
    c0, c1 = periods_of(scenario, ["control"])["control.period"].bounds(tz)
    end = c1 + pd.Timedelta(seconds=scenario.control.horizon)
    need = held.index[(held.index >= c0) & (held.index < end)]
    has = held.notna().any(axis=1)
    if not has.any():
        raise ScenarioError(f"{field}: {label} hold no values on the study's time grid")
    first, last = has.index[has][0], has.index[has][-1]
    span = f"{_local(first, tz)} to {_local(last, tz)}"
    loop = has[(has.index >= c0) & (has.index < c1)]
    if not loop.any():
        raise ScenarioError(
            f"{field}: {label} cover {span} (local time), which misses the closed-loop period "
            f"({_local(c0, tz)} to {_local(c1, tz)}): give values for it, or remove the source"
        )
    note = f"{label} used from {span} (local time), {rest} elsewhere"
    missing = int((~has.reindex(need)).sum())
    if missing:
        hours = missing * pd.Timedelta(grid_step(held.index)).total_seconds() / 3600
        note += f"; it has no value for {hours:g} h of the closed loop and its horizon"
    return note


def grid_step(grid: pd.DatetimeIndex) -> pd.Timedelta:
    """The spacing of a regular grid."""
    return grid[1] - grid[0] if len(grid) > 1 else pd.Timedelta(0)


def uploaded_prices(scenario: Scenario, inputs, grid, tz, notes: list | None = None):
    """The ``control.prices.source`` price series held on ``grid`` [$/J] (NaN where it has no
    value), or None without a source; a note on where it applies is appended to ``notes``."""
    from core.exodata import read_prices

    name = scenario.control.prices.source if scenario.control.prices else None
    if name is None:
        return None
    field = "control.prices.source"
    buffer, label, kw = _source_buffer(scenario, inputs, name, field)
    column_map = {c: (m.variable, m.unit) for c, m in scenario.sources[name].column_map.items()}
    frame, _ = read_prices(buffer, column_map, **kw)
    if "price" not in frame:
        raise ScenarioError(
            f"{field}: {label} have no column mapped to price (the energy price); map the price "
            f"column to it (mapped: {', '.join(sorted(frame.columns)) or 'none'})"
        )
    held = held_on_grid(frame["price"], grid)
    note = _coverage(scenario, held.to_frame(), label, field, tz, "the tariff")
    if notes is not None:
        notes.append(f"energy price: {note}")
    return held


def uploaded_bounds(scenario: Scenario, inputs, grid, tz, notes: list | None = None):
    """The ``control.comfort.source`` bounds ``TZonMin_<z>``/``TZonMax_<z>`` held on ``grid``
    [K] (NaN where they have no value), or None without a source. The CSV is read by
    :func:`core.exodata.read_constraints` (a lower bound is ``GTE`` on ``TZon_<z>``, an upper
    one ``LTE``); a note on where they apply is appended to ``notes``."""
    from core.exodata import read_constraints
    from core.variables import split_zone

    name = scenario.control.comfort.source
    if name is None:
        return None
    field = "control.comfort.source"
    buffer, label, kw = _source_buffer(scenario, inputs, name, field)
    kinds = {"TZonMin": "GTE", "TZonMax": "LTE"}
    columns, constraint_map = [], {}
    for col, spec in scenario.sources[name].column_map.items():
        base, zone = split_zone(spec.variable)
        if base not in kinds or zone not in scenario.zones():
            raise ScenarioError(
                f"sources.{name}.column_map.{col}: maps to {spec.variable}, but comfort bounds "
                f"are TZonMin_<zone> or TZonMax_<zone> of the zones {', '.join(scenario.zones())}"
            )
        constraint_map[col] = (f"TZon_{zone}", kinds[base], spec.unit)
        columns.append(spec.variable)
    found, _ = read_constraints(buffer, constraint_map, **kw)
    held = pd.DataFrame(
        {var: held_on_grid(c.value, grid) for var, c in zip(columns, found, strict=True)},
        index=grid,
    )
    zones = sorted({split_zone(c)[1] for c in columns})
    note = _coverage(scenario, held, label, field, tz, "the set points")
    if notes is not None:
        notes.append(f"comfort bounds of {', '.join(zones)}: {note}")
    return held


def exogenous(
    scenario: Scenario,
    weather: pd.DataFrame,
    site: dict,
    grid,
    inputs: dict | None = None,
    notes: list | None = None,
) -> pd.DataFrame:
    """Weather (with solar position and facade irradiance), internal gains and the energy price
    on ``grid`` [base units]; ``inputs`` (the source bytes) are needed for CSV loads and an
    uploaded price series (``control.prices.source``, which replaces the tariff where it has
    values); sentences on what uploaded series replaced are appended to ``notes``."""
    from core.exodata import derive_weather

    wea = derive_weather(weather, site["latitude"], site["longitude"], site["elevation"])
    check_cover(scenario, wea.index, site["tz"], f"the weather ({_weather_label(scenario)})")
    exo = on_grid(wea, grid, "the weather")
    loads = scenario.loads
    if loads.kind == "office":
        exo = exo.join(office_gains(scenario, grid, site["tz"]))
    elif loads.kind == "source":
        if inputs is None:
            raise ScenarioError("loads.source: CSV loads need the input files (inputs=...)")
        gains, meta = _read_loads(scenario, inputs, loads.source)
        what = f"the internal loads ({meta.get('file') or loads.source})"
        check_cover(scenario, gains.index, site["tz"], what)
        exo = exo.join(on_grid(gains, grid, what))
    if scenario.control.prices is None:
        return exo
    return exo.join(prices_used(scenario, grid, site["tz"], inputs, notes))


def floor_areas(scenario: Scenario) -> dict[str, float]:
    """``{zone: m2}`` of every zone of the study (``loads.zone_areas``); a zone without one is
    a :class:`ScenarioError` naming the page and field."""
    areas = scenario.loads.zone_areas
    missing = [z for z in scenario.zones() if z not in areas]
    if missing or not scenario.zones():
        raise ScenarioError(
            f"{where('loads.zone_areas')}: no floor area for zone(s) "
            f"{', '.join(missing) or '(the study has no zones yet)'}; give the floor area of "
            "the building once (it is split over the zones) or of each zone [m2]"
        )
    return {z: float(areas[z]) for z in scenario.zones()}


def office_gains(scenario: Scenario, index: pd.DatetimeIndex, tz: str | None) -> pd.DataFrame:
    """The office internal-gain profile of ``loads`` on ``index`` [W] (``intConGai_<z>``
    ``intRadGai_<z>`` ``intLatGai_<z>`` per zone): what the runs use and the loads preview
    shows."""
    from core.exodata import office_loads

    loads = scenario.loads
    return office_loads(index, floor_areas(scenario), loads.peak_w_m2, tuple(loads.split), tz=tz)


def tariff(scenario: Scenario, index: pd.DatetimeIndex, tz: str | None) -> pd.DataFrame:
    """The time-of-use tariff of ``control.prices`` on ``index``: ``price`` [$/J]."""
    from core.exodata import time_of_use
    from core.units import convert

    prices = scenario.control.prices
    if prices is None:
        raise ScenarioError(f"{where('control.prices')}: no tariff is set; give a base price")
    base = float(convert(prices.base, prices.unit, "$/J"))
    windows = [tuple(w) for w in prices.windows]
    return time_of_use(index, base, windows, tz=tz, weekdays_only=prices.weekdays_only)


def prices_used(scenario: Scenario, index, tz, inputs=None, notes: list | None = None):
    """The energy price the runs use on ``index``: ``price`` [$/J], the uploaded series
    (``control.prices.source``) where it has values, else the tariff; notes on where the
    upload applies are appended to ``notes``."""
    out = tariff(scenario, index, tz)
    uploaded = uploaded_prices(scenario, inputs, index, tz, notes)
    if uploaded is not None:
        out["price"] = uploaded.fillna(out["price"])
    return out


def comfort(scenario: Scenario, grid, tz, inputs: dict | None = None, notes: list | None = None):
    """The comfort band ``TZonMin_<z> TZonMax_<z>`` [K] on ``grid``: each zone's set points
    (``comfort.zones``, else the study's; in the local months of ``comfort.summer`` its band
    and the zones' summer set points), replaced by uploaded bounds (``comfort.source``,
    which needs ``inputs``) where they have values; notes on that are appended to ``notes``."""
    from core.exodata import comfort_band
    from core.units import convert

    c = scenario.control.comfort

    def kelvin(band):
        return tuple(float(convert(v, c.unit, "K")) for v in band)

    parts = []
    summer = c.summer
    if summer is not None:
        local = grid.tz_convert(tz) if tz else grid
        in_summer = np.isin(np.asarray(local.month), summer.months)
    for zone in scenario.zones():
        own = c.zones.get(zone)
        occupied = kelvin(own.occupied if own and own.occupied else c.occupied)
        unoccupied = kelvin(own.unoccupied if own and own.unoccupied else c.unoccupied)
        winter = comfort_band(grid, [zone], occupied, unoccupied, tuple(c.schedule), tz)
        if summer is not None and in_summer.any():
            occ = kelvin(own.summer_occupied if own and own.summer_occupied else summer.occupied)
            unocc = kelvin(
                own.summer_unoccupied if own and own.summer_unoccupied else summer.unoccupied
            )
            hot = comfort_band(grid, [zone], occ, unocc, tuple(c.schedule), tz)
            winter = winter.where(np.repeat(~in_summer[:, None], winter.shape[1], axis=1), hot)
        parts.append(winter)
    band = pd.concat(parts, axis=1)
    uploaded = uploaded_bounds(scenario, inputs, grid, tz, notes)
    if uploaded is not None:
        for col in uploaded.columns:
            band[col] = uploaded[col].fillna(band[col])
        zones = scenario.zones()
        bad = [z for z in zones if (band[f"TZonMin_{z}"] >= band[f"TZonMax_{z}"]).any()]
        if bad:
            raise ScenarioError(
                f"control.comfort.source: with the uploaded bounds the lower comfort bound of "
                f"{bad[0]} reaches its upper bound; check the file's values and units"
            )
    return band


def comfort_weight(scenario: Scenario) -> float | None:
    """The comfort soft-bound weight in the optimiser's base units [objective base unit/(K.s)].

    ``Comfort.soft_weight`` is stated per K.h in the objective's display unit (kWh, $ or kW), so
    the same study means the same trade-off whatever the problem kind; None keeps hard bounds.
    """
    from core.units import base_unit, convert

    weight = scenario.control.comfort.soft_weight
    if weight is None:
        return None
    unit = OBJECTIVE_UNITS[scenario.control.problem]
    return float(convert(weight, f"{unit}/(K*h)", f"{base_unit(unit)}/(K*s)"))


def constraints(scenario: Scenario, band: pd.DataFrame) -> list:
    """Comfort constraints (soft when ``comfort.soft_weight``) plus the extra ones, base units."""
    from core.exodata import Constraint, comfort_constraints
    from core.units import convert
    from core.variables import base_unit_of

    out = comfort_constraints(band, comfort_weight(scenario))
    for i, spec in enumerate(scenario.control.constraints):
        value = spec.value
        if value is not None and spec.unit:
            target = base_unit_of(spec.variable)
            if spec.kind in ("dGTE", "dLTE"):
                target = f"{target}/s"
            try:
                value = float(convert(value, spec.unit, target))
            except MPCStudioError as err:
                raise ScenarioError(f"control.constraints.{i}.unit: {err}") from None
        out.append(Constraint(spec.variable, spec.kind, value, spec.weight))
    return out


def demand_charges(scenario: Scenario, tz) -> list:
    """The tariff's demand charges as :class:`core.exodata.DemandCharge` [$/W]."""
    from core.exodata import DemandCharge
    from core.units import convert

    return [
        DemandCharge(float(convert(d.price, d.unit, "$/W")), d.start_hour, d.end_hour, tz, d.name)
        for d in scenario.control.prices.demand_charges
    ]


def zone_properties(scenario: Scenario) -> dict:
    """``{zone: core.models.ZoneProperties}`` of the study's zones: floor area
    (``loads.zone_areas``), facades, neighbours (either side naming the other) and heater
    capacity (``model.zones``)."""
    from core.models.templates import ZoneProperties

    areas = floor_areas(scenario)
    out = {}
    for zone in scenario.zones():
        spec = scenario.model.zones.get(zone)
        facades = None
        if spec is not None and spec.facades is not None:
            facades = tuple((f.orientation, float(f.window_share)) for f in spec.facades)
        neighbours = tuple(
            n for n in scenario.zones()
            if n != zone and (
                (spec is not None and n in spec.neighbours)
                or zone in getattr(scenario.model.zones.get(n), "neighbours", ())
            )
        )  # fmt: skip
        q_max = spec.heater_capacity if spec is not None else None
        heating = cooling = None
        if spec is not None:
            heating = plant_of(scenario, spec.heating, f"model.zones.{zone}.heating")
            cooling = plant_of(scenario, spec.cooling, f"model.zones.{zone}.cooling")
        out[zone] = ZoneProperties(areas[zone], facades, neighbours, q_max, heating, cooling)
    return out


def plant_of(scenario: Scenario, spec, field: str):
    """A :class:`core.models.plants.Plant` from a ``PlantSpec`` (None for None): the COP table
    in kelvin, its zone reference by default the middle of the occupied band (the summer one
    for a cooling plant of a study with a summer band)."""
    from core.models.plants import Plant, cop_curve
    from core.units import convert

    if spec is None:
        return None
    curve = None
    if spec.cop is not None:
        c = scenario.control.comfort
        band = c.summer.occupied if field.endswith("cooling") and c.summer else c.occupied
        middle = float(convert(0.5 * (band[0] + band[1]), c.unit, "K"))
        try:
            curve = cop_curve(spec.cop.points, spec.cop.unit, spec.cop.zone_slope,
                              spec.cop.zone_reference, default_reference=middle)  # fmt: skip
        except MPCStudioError as err:
            raise ScenarioError(f"{where(field)}.cop.unit: {err}") from None
    return Plant(spec.kind, spec.capacity, spec.efficiency, curve)


def plant_notes(scenario: Scenario) -> list[str]:
    """Sentences on the plants the run should state (a COP with a zone term is approximated)."""
    from core.models.plants import ZONE_TERM_NOTE

    out = []
    for zone, spec in scenario.model.zones.items():
        for which in ("heating", "cooling"):
            plant = getattr(spec, which)
            if plant is not None and plant.cop is not None and plant.cop.zone_slope:
                out.append(f"model.zones.{zone}.{which}.cop.zone_slope: {ZONE_TERM_NOTE}")
    return out


def cooled_zones(model) -> tuple[str, ...]:
    """The zones of ``model`` with a cooling signal ``conCoo_<z>`` (what a thermostat cools)."""
    return tuple(z for z in model.zones if f"conCoo_{z}" in model.controls)


def simultaneous_zones(scenario: Scenario) -> tuple[str, ...]:
    """The zones allowed to heat and cool at once (``model.zones.<z>.simultaneous``)."""
    return tuple(z for z, spec in scenario.model.zones.items() if spec.simultaneous)


#: Templates built from the study's zones (the others, like the sample's, fix their own).
ZONED_TEMPLATES = ("1R1C", "2R2C", "envelope", "multizone")


MODELICA = "modelica"
"""``model.template`` of a study whose model is the user's ``.mo`` (``model.source``)."""


def modelica_model_of(scenario: Scenario, inputs: dict[str, bytes]):
    """The study's Modelica model (:func:`core.models.modelica_model.modelica_model`) from the
    ``model.source`` file, wired by ``model.mapping``; errors name the page and the line."""
    from core.errors import ModelError
    from core.models.modelica_model import modelica_model

    spec = scenario.model
    if not spec.source:
        raise ScenarioError(
            f"{where('model.source')}: the Modelica template needs a .mo file; upload one"
        )
    if spec.source not in inputs:
        raise ScenarioError(f"{where('model.source')}: the Modelica file '{spec.source}' was "
                            "not given (keep it in the study's sources)")  # fmt: skip
    src = scenario.sources[spec.source]
    name = src.original_name or (src.path.rsplit("/", 1)[-1] if src.path else spec.source)
    table = None
    if spec.parameters_source in inputs:  # a row naming no parameter of the .mo is refused
        table = io.BytesIO(inputs[spec.parameters_source])
        table.name = scenario.sources[spec.parameters_source].original_name or spec.parameters_source
    try:
        return modelica_model(inputs[spec.source], table, mapping=spec.mapping, file=name)
    except ModelError as err:
        raise ScenarioError(f"{where('model.source')}: {err}") from None


def template_model(scenario: Scenario, inputs: dict[str, bytes] | None = None):
    """The RC model of the template, before the parameter overrides: built for the study's
    zones and their properties (:func:`core.models.templates.from_zones`), or, for a template
    that fixes its own zones (or a ``multizone`` whose options name its ``zones``), from its
    options alone."""
    from core.errors import ModelError
    from core.models import TEMPLATES
    from core.models.templates import from_zones

    spec = scenario.model
    if spec.template == MODELICA:
        return modelica_model_of(scenario, inputs or {})
    if spec.template not in TEMPLATES:
        raise ScenarioError(
            f"{where('model.template')}: unknown template {spec.template!r} "
            f"(expected one of {', '.join(TEMPLATES)})"
        )
    options = dict(spec.options)
    own_zones = spec.template not in ZONED_TEMPLATES or (
        spec.template == "multizone" and "zones" in options
    )
    planted = [z for z, zs in spec.zones.items() if zs.heating is not None or zs.cooling is not None]
    if own_zones and planted:
        raise ScenarioError(
            f"{where(f'model.zones.{planted[0]}')}: heating and cooling plants are built by the "
            f"templates {', '.join(ZONED_TEMPLATES)} from the study's zones; the template "
            f"{spec.template!r}{' with its own zones in model.options' if spec.template == 'multizone' else ''}"
            " fixes its own heaters and zones: pick one of those templates to give plants"
        )
    try:
        if spec.template == "multizone" and "zones" in options:
            # the zones and their walls written out as the builder's own arguments
            return TEMPLATES[spec.template].build(**options)
        if spec.template in ZONED_TEMPLATES:
            if not scenario.zones():
                raise ScenarioError(
                    f"{where('system.zones')}: the study has no zones yet; they come from the "
                    "mapped measured columns, the FMU's variables, or are typed"
                )
            heater = options.pop("heater", "signal")
            return from_zones(spec.template, zone_properties(scenario), heater, **options)
        return TEMPLATES[spec.template].build(**options)
    except TypeError as err:
        raise ScenarioError(f"model.options: {err}") from None
    except ModelError as err:
        raise ScenarioError(f"{where('model.zones')}: {err}") from None


def build_model(scenario: Scenario, inputs: dict[str, bytes]):
    """The RC model: the template for the study's zones (:func:`template_model`), then the
    parameter table of ``model.parameters_source`` and the overrides ``model.parameters``."""
    from core.units import convert

    spec = scenario.model
    model = template_model(scenario, inputs)
    table = model.parameters.copy()
    if spec.parameters_source:
        from core.exodata import read_parameters

        if spec.parameters_source not in inputs:
            raise ScenarioError(
                f"model.parameters_source: the parameter table '{spec.parameters_source}' was "
                "not given (keep it in the study's sources, or remove parameters_source)"
            )
        buffer = io.BytesIO(inputs[spec.parameters_source])
        buffer.name = spec.parameters_source
        given = read_parameters(buffer)
        for name in given.index:
            if name in table.index:
                table.loc[name, ["Free", "Value", "Minimum", "Maximum"]] = given.loc[
                    name, ["Free", "Value", "Minimum", "Maximum"]
                ]
    for i, row in enumerate(spec.parameters):
        if row.name not in table.index:
            raise ScenarioError(
                f"model.parameters.{i}.name: {row.name!r} is not a parameter of "
                f"{spec.template} (it has {', '.join(table.index)})"
            )
        unit = table.at[row.name, "Unit"]
        for field, column in (("value", "Value"), ("minimum", "Minimum"), ("maximum", "Maximum")):
            value = getattr(row, field)
            if value is not None:
                table.at[row.name, column] = (
                    float(convert(value, row.unit, unit)) if row.unit else float(value)
                )
        if row.free is not None:
            table.at[row.name, "Free"] = bool(row.free)
    return model.with_table(table)


def fitted_outputs(scenario: Scenario, model) -> list[str]:
    """The outputs the fit uses: ``estimation.outputs``, else the model's zone air
    temperatures ``TZon_<z>``."""
    if scenario.estimation.outputs:
        return list(scenario.estimation.outputs)
    return [o for o in model.outputs if o.startswith("TZon_")]


def build_system(scenario: Scenario, inputs: dict[str, bytes], scratch: Path, site: dict):
    """The emulator as an :class:`core.systems.FMUSystem` (its file written in ``scratch``)."""
    from core.control.kpis import RECORD_STEP
    from core.systems import FMUSystem

    spec = scenario.system
    if spec.kind != "fmu":
        raise ScenarioError(
            f"system.kind: a {spec.kind!r} system has no emulator to build; its data are read "
            "by core.scenario.measured.read_measured"
        )
    path = scratch / "system.fmu"
    path.write_bytes(inputs[spec.source])
    kwargs = {}
    if site.get("tz_offset_hours") is not None:
        kwargs["tz_offset_hours"] = site["tz_offset_hours"]
    # the closed loops record the emulator at least every RECORD_STEP for exact KPIs
    step = gcd(round(spec.step), round(scenario.control.step), round(RECORD_STEP))
    return FMUSystem(path, inputs_map=spec.inputs_map, outputs=spec.outputs,
                     parameters=spec.parameters or None, step=step, **kwargs)  # fmt: skip


def initial_state(scenario: Scenario) -> dict[str, float]:
    """``{TZon_<z>: K}`` at the start of the closed loops (the same for MPC and baseline):
    ``control.initial_temperature``, else the middle of the occupied band of the season the
    control period starts in."""
    from core.units import convert

    comfort = scenario.control.comfort
    value = scenario.control.initial_temperature
    if value is None:
        band = comfort.occupied
        period = scenario.control.period
        if comfort.summer is not None and period is not None:
            start = pd.Timestamp(period.start)  # the month on the clock the period names
            if start.month in comfort.summer.months:
                band = comfort.summer.occupied
        value = 0.5 * (band[0] + band[1])
    kelvin = float(convert(value, comfort.unit, "K"))
    return {f"TZon_{z}": kelvin for z in scenario.zones()}


def model_zones(scenario: Scenario) -> list[str]:
    """The zones the model covers (its ``TZon_<z>`` states), without reading any file (and,
    for the templates built from the study's zones, without needing their floor areas)."""
    from core.variables import split_zone

    spec = scenario.model
    options = spec.options
    if spec.template == MODELICA:  # its zones are the study's (the .mo is read by build_model)
        return list(scenario.zones())
    if spec.template == "multizone":
        return list(options.get("zones") or scenario.zones())
    if spec.template in ZONED_TEMPLATES:
        zone = options.get("zone") or (scenario.zones() or [None])[0]
        return [zone] if zone else []
    model = template_model(scenario)
    return [split_zone(s)[1] for s in model.states if s.startswith("TZon_")]
