"""The steps of a study as plain functions (the runner and the app's wizard both call them).

Each takes the Scenario (and what earlier steps returned) and gives frames in base units on UTC
indexes: the weather and site, the study's time grid, the exogenous inputs (weather, internal
gains, prices), the comfort band and constraints, the RC model and the system. The steps of a
study on measured data (read the CSV, derive the controls, the fitted model as the plant) are in
:mod:`core.scenario.measured`.
"""

from __future__ import annotations

import io
import logging
from collections.abc import Callable
from math import gcd
from pathlib import Path

import pandas as pd

from core.errors import MPCStudioError, ScenarioError
from core.scenario.schema import Scenario

log = logging.getLogger(__name__)

Progress = Callable[[float, str], None]


def noop(fraction: float, message: str) -> None:
    """A progress callback that ignores its reports."""
    return None


def scaled(progress: Progress, lo: float, hi: float) -> Progress:
    """``progress`` seen through a sub-range: a step's 0..1 becomes ``lo..hi`` [1]."""
    return lambda f, m: progress(lo + (hi - lo) * min(max(float(f), 0.0), 1.0), m)


def study_span(scenario: Scenario, tz: str | None) -> tuple[pd.Timestamp, pd.Timestamp]:
    """UTC ``(start, end)`` covering every period of the study plus one horizon."""
    periods = [scenario.estimation.period, scenario.validation.period, scenario.control.period]
    bounds = [p.bounds(tz) for p in periods]
    start = min(b[0] for b in bounds)
    end = max(b[1] for b in bounds) + pd.Timedelta(seconds=scenario.control.horizon)
    return start, end


def read_csv_source(scenario: Scenario, inputs: dict[str, bytes], name: str, **read_kw):
    """Read CSV source ``name`` with its column map: ``(frame, metadata)`` (UTC, base units);
    ``read_kw`` are more keyword arguments of :func:`core.exodata.read_csv` (``resample``...)."""
    from core.exodata import read_csv

    source = scenario.sources[name]
    buffer = io.BytesIO(inputs[name])
    buffer.name = source.original_name or Path(source.path or name).name
    column_map = {col: (spec.variable, spec.unit) for col, spec in source.column_map.items()}
    return read_csv(
        buffer,
        column_map,
        time_column=source.time_column,
        time_format=source.time_format,
        tz=source.tz or scenario.site.tz,
        latitude=scenario.site.latitude,
        longitude=scenario.site.longitude,
        **read_kw,
    )


def read_weather(scenario: Scenario, inputs: dict[str, bytes]):
    """The weather source as ``(frame, metadata)``: an EPW (its header gives the site) or a CSV
    with a column map (then ``site`` must give latitude and longitude)."""
    from core.exodata import read_epw

    name = scenario.weather.source
    source = scenario.sources[name]
    if source.kind == "csv":
        return read_csv_source(scenario, inputs, name)
    year = source.year
    if year is None:
        year = pd.Timestamp(scenario.estimation.period.start).year
    buffer = io.BytesIO(inputs[name])
    buffer.name = source.original_name or Path(source.path or name).name
    return read_epw(buffer, year=year)


def site_of(scenario: Scenario, meta: dict) -> dict:
    """``latitude longitude tz elevation tz_offset_hours`` from the Scenario, else the weather
    header (the time zone from geography when neither names it)."""
    site = scenario.site
    lat = site.latitude if site.latitude is not None else meta.get("latitude")
    lon = site.longitude if site.longitude is not None else meta.get("longitude")
    if lat is None or lon is None:
        raise ScenarioError("site: latitude and longitude are unknown (not in the weather file)")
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


def exogenous(
    scenario: Scenario, weather: pd.DataFrame, site: dict, grid, inputs: dict | None = None
) -> pd.DataFrame:
    """Weather (with solar position and facade irradiance), internal gains and the energy price
    on ``grid`` [base units]; ``inputs`` (the source bytes) are needed for CSV loads."""
    from core.exodata import derive_weather, office_loads, time_of_use
    from core.units import convert

    wea = derive_weather(weather, site["latitude"], site["longitude"], site["elevation"])
    exo = on_grid(wea, grid, "the weather")
    loads = scenario.loads
    if loads.kind == "office":
        gains = office_loads(grid, loads.zone_areas, loads.peak_w_m2, tuple(loads.split),
                             tz=site["tz"])  # fmt: skip
        exo = exo.join(gains)
    elif loads.kind == "source":
        if inputs is None:
            raise ScenarioError("loads.source: CSV loads need the input files (inputs=...)")
        gains, _ = read_csv_source(scenario, inputs, loads.source)
        exo = exo.join(on_grid(gains, grid, f"the loads ({loads.source})"))
    prices = scenario.control.prices
    base = float(convert(prices.base, prices.unit, "$/J"))
    windows = [tuple(w) for w in prices.windows]
    tariff = time_of_use(grid, base, windows, tz=site["tz"], weekdays_only=prices.weekdays_only)
    return exo.join(tariff)


def comfort(scenario: Scenario, grid, tz):
    """The comfort band ``TZonMin_<z> TZonMax_<z>`` [K] on ``grid``."""
    from core.exodata import comfort_band
    from core.units import convert

    c = scenario.control.comfort
    occupied = tuple(float(convert(v, c.unit, "K")) for v in c.occupied)
    unoccupied = tuple(float(convert(v, c.unit, "K")) for v in c.unoccupied)
    return comfort_band(grid, scenario.zones(), occupied, unoccupied, tuple(c.schedule), tz)


#: The display unit of the objective in ``Comfort.soft_weight``, per problem kind.
_OBJECTIVE_UNIT = {"energy": "kWh", "cost": "$", "cost_demand": "$", "peak": "kW"}


def comfort_weight(scenario: Scenario) -> float | None:
    """The comfort soft-bound weight in the optimiser's base units [objective base unit/(K.s)].

    ``Comfort.soft_weight`` is stated per K.h in the objective's display unit (kWh, $ or kW), so
    the same study means the same trade-off whatever the problem kind; None keeps hard bounds.
    """
    from core.units import base_unit, convert

    weight = scenario.control.comfort.soft_weight
    if weight is None:
        return None
    unit = _OBJECTIVE_UNIT[scenario.control.problem]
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


def build_model(scenario: Scenario, inputs: dict[str, bytes]):
    """The RC model: the template with its options, then the parameter overrides."""
    from core.models import TEMPLATES
    from core.units import convert

    spec = scenario.model
    if spec.template not in TEMPLATES:
        raise ScenarioError(
            f"model.template: unknown template {spec.template!r} "
            f"(expected one of {', '.join(TEMPLATES)})"
        )
    try:
        model = TEMPLATES[spec.template].build(**spec.options)
    except TypeError as err:
        raise ScenarioError(f"model.options: {err}") from None
    table = model.parameters.copy()
    if spec.parameters_source:
        from core.exodata import read_parameters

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


def build_system(scenario: Scenario, inputs: dict[str, bytes], scratch: Path, site: dict):
    """The emulator as an :class:`core.systems.FMUSystem` (its file written in ``scratch``)."""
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
    step = gcd(round(spec.step), round(scenario.control.step))
    return FMUSystem(path, inputs_map=spec.inputs_map, outputs=spec.outputs,
                     parameters=spec.parameters or None, step=step, **kwargs)  # fmt: skip


def initial_state(scenario: Scenario) -> dict[str, float]:
    """``{TZon_<z>: K}`` at the start of the closed loops (the same for MPC and baseline)."""
    from core.units import convert

    comfort = scenario.control.comfort
    value = scenario.control.initial_temperature
    if value is None:
        value = 0.5 * (comfort.occupied[0] + comfort.occupied[1])
    kelvin = float(convert(value, comfort.unit, "K"))
    return {f"TZon_{z}": kelvin for z in scenario.zones()}


def validation_frame(check) -> pd.DataFrame:
    """Measured outputs as is and the model's predictions as ``pred:<output>``."""
    series = getattr(check, "series", None) or {}
    parts = []
    if "measured" in series:
        parts.append(series["measured"])
    if "predicted" in series:
        parts.append(series["predicted"].add_prefix("pred:"))
    return numeric(pd.concat(parts, axis=1)) if parts else pd.DataFrame()


def numeric(frame: pd.DataFrame) -> pd.DataFrame:
    """The numeric columns of ``frame`` as float (what the store keeps)."""
    return frame.select_dtypes(include=["number", "bool"]).astype(float)
