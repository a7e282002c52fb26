"""The study being edited: open, create, reopen and save Scenarios in the store.

A *study* is a store project; its current Scenario is the one saved last in that project. Every
change made on a page is saved at once (a new scenario row), so a page reload or a new browser
session reopens the study as the user left it. The rules of every edit are core's
(:mod:`core.scenario.edit`, pure functions ``Scenario -> Scenario``); this module only applies
them to the open study (:func:`apply`) and saves the result.
"""

from __future__ import annotations

from typing import Any

import pandas as pd
import streamlit as st

from app import cached, state
from core.datapaths import source_file
from core.errors import ScenarioError
from core.kinds import OBJECTIVE_UNITS
from core.scenario import SAMPLE_DATA, Scenario, edit
from core.scenario import inputs as study_inputs

SAMPLE_PROJECT = "Sample study"


def _sample_template(project: str = SAMPLE_PROJECT) -> Scenario:
    """A sample Scenario (``project``: the winter or the summer sample): from the store's
    preloaded project, else from its file in ``sample_data``."""
    from core.store.sample import SAMPLES

    store = cached.store()
    saved = store.scenarios(project=project)
    if not saved.empty:
        return store.load_scenario(int(saved["scenario_id"].min()))
    return Scenario.load(SAMPLE_DATA / SAMPLES[project])


def _open(scenario: Scenario, project: str) -> None:
    state.set_study(scenario, project)
    save()


def open_sample(summer: bool = False) -> None:
    """Open the sample study, or the summer one (every page filled in and runnable)."""
    from core.store.sample import SUMMER_PROJECT

    project = SUMMER_PROJECT if summer else SAMPLE_PROJECT
    _open(_sample_template(project), project)
    what = "The summer sample study" if summer else "The sample study"
    state.flash(f"{what} is open: every page is filled in and can be run.")


def start_new(name: str) -> None:
    """Start a blank study called ``name`` (:func:`core.scenario.edit.new_study`): no files,
    zones or periods; each page fills its part."""
    scenario = edit.new_study(name)
    if scenario.name in set(cached.store().projects()["name"]):
        raise ScenarioError(
            f"A study called '{scenario.name}' exists already: reopen it or pick a new name."
        )
    cached.store().create_project(scenario.name)
    _open(scenario, scenario.name)
    state.flash(f"Study '{scenario.name}' started: give its weather, data and zones page by page.")


def saved_studies() -> pd.DataFrame:
    """``study, versions, last saved`` of the studies in the store, newest first."""
    saved = cached.store().scenarios()
    if saved.empty:
        return pd.DataFrame(columns=["study", "versions", "last saved"])
    table = saved.groupby("project").agg(
        versions=("scenario_id", "size"), last=("created_at", "max")
    )
    table = table.sort_values("last", ascending=False).reset_index()
    return table.rename(columns={"project": "study", "last": "last saved"})


WIZARD_VERSION = "wizard"
"""Name of the Scenario versions the wizard saves. A run saves its own snapshot in the project
too (a re-run of an old run, a job that waited in the queue): reopening takes the wizard's."""


def _edited(saved: pd.DataFrame) -> pd.DataFrame:
    """The wizard's own versions among ``saved`` (all of them when it has none, e.g. a CLI run)."""
    mine = saved[saved["name"] == WIZARD_VERSION]
    return mine if not mine.empty else saved


def reopen(project: str) -> None:
    """Open the Scenario the wizard saved last in ``project``."""
    saved = cached.store().scenarios(project=project)
    if saved.empty:
        raise ScenarioError(f"No study called '{project}' is saved in the store.")
    _open(cached.store().load_scenario(int(_edited(saved)["scenario_id"].max())), project)
    state.flash(f"Study '{project}' reopened.")


def reopen_last() -> None:
    """Open the study saved last (a new session or a page reload); nothing on a fresh store.

    Opening a study saves it, so the wizard's last saved Scenario is the one the user had open.
    The sample the store preloads and the snapshots runs save are not the wizard's versions.
    """
    saved = cached.store().scenarios()
    saved = saved[saved["name"] == WIZARD_VERSION] if not saved.empty else saved
    if saved.empty:  # nothing the user opened (the preloaded sample is not)
        return
    row = saved.sort_values("scenario_id").iloc[-1]
    state.set_study(cached.store().load_scenario(int(row["scenario_id"])), str(row["project"]))


def save() -> int:
    """Save the edited Scenario as the latest version of its study; return the scenario id."""
    return cached.store().save_scenario(
        state.scenario(), project=state.study_name() or "Default", name=WIZARD_VERSION
    )


def apply(fn, *args, **kwargs) -> Scenario:
    """Apply the core edit ``fn(scenario, *args, **kwargs)`` (:mod:`core.scenario.edit`) to the
    open study, keep and save the result; return it."""
    updated = fn(scenario(), *args, **kwargs)
    state.update_scenario(updated)
    save()
    return updated


def change(changes: dict[str, Any]) -> Scenario:
    """Apply ``{dotted.path: value}`` to the edited Scenario, validate, save; return it."""
    return apply(Scenario.with_changes, changes)


def scenario() -> Scenario:
    found = state.scenario()
    if found is None:
        raise ScenarioError("No study is open: open the sample study or start a new one.")
    return found


def zones() -> tuple[str, ...]:
    return tuple(scenario().zones())


def site() -> dict:
    """``latitude, longitude, elevation, tz`` of the study (from the weather when unset)."""
    sc = scenario()
    out = sc.site.model_dump()
    if out.get("latitude") is None or out.get("tz") is None:
        loaded = weather()
        if loaded is not None:
            meta = loaded[1]
            for key in ("latitude", "longitude", "elevation", "tz"):
                if out.get(key) is None and meta.get(key) is not None:
                    out[key] = meta[key]
    return out


# -- weather ---------------------------------------------------------------------------------

WEATHER_SOURCE = edit.WEATHER


def weather_source():
    sc = scenario()
    return sc.sources.get(sc.weather.source)


def weather_sha() -> str | None:
    src = weather_source()
    return src.sha256 if src is not None else None


def weather_label() -> str:
    src = weather_source()
    if src is None:
        return "no weather"
    return f"{src.kind.upper()} file {src.original_name or src.path}"


def set_weather_epw(sha: str, name: str, meta: dict) -> None:
    """Make a stored EPW the study's weather; the site comes from its header."""
    apply(edit.set_weather_epw, sha, name, meta)


def set_weather_csv(sha: str, name: str, chosen, latitude: float, longitude: float) -> None:
    """Make a stored, mapped weather CSV the study's weather, at the given site."""
    apply(edit.set_weather_csv, _csv_source(sha, name, chosen), latitude, longitude)


def _csv_source(sha: str, name: str, chosen):
    """The Scenario source of a mapped CSV (``chosen``: the mapping page's choice)."""
    return edit.csv_source(sha, name, list(chosen.column_map), chosen.time_column,
                           chosen.time_format, chosen.tz, chosen.latitude,
                           chosen.longitude, chosen.sheet)  # fmt: skip


def weather() -> tuple[pd.DataFrame, dict] | None:
    """The study's weather frame (UTC, base units) and its reader metadata."""
    src = weather_source()
    if src is None:
        return None
    return source_frame(scenario().weather.source)


def source_sha(name: str) -> tuple[str, str]:
    """``(sha256, file name)`` of source ``name``; a file on disk is put in the store first."""
    sc = scenario()
    src = sc.sources[name]
    if src.sha256 is not None:
        return src.sha256, src.original_name or name
    path = source_file(sc, src.path, f"sources.{name}.path", cached.store())  # allowed roots only
    return cached.put_path(str(path), src.kind), path.name


def study_year() -> int | None:
    """Year the EPW rows are put on (:func:`core.scenario.inputs.weather_year`)."""
    return study_inputs.weather_year(scenario())


def source_frame(name: str) -> tuple[pd.DataFrame, dict]:
    """Read source ``name`` of the study with the reader its kind needs (cached)."""
    sc = scenario()
    src = sc.sources[name]
    sha, file_name = source_sha(name)
    if src.kind == "epw":
        return cached.read_epw(sha, file_name, study_year())
    spec = tuple((c, s.variable, s.unit) for c, s in (src.column_map or {}).items())
    return cached.read_csv(
        sha,
        file_name,
        spec,
        src.time_column,
        src.time_format,
        src.tz or site_tz() or "UTC",
        sc.site.latitude,
        sc.site.longitude,
    )


def site_tz() -> str | None:
    return scenario().site.tz


def preview_window(index: pd.DatetimeIndex, days: int, key: str) -> tuple[pd.Timestamp, ...]:
    """A date-range picker over ``index`` (site's local dates); returns UTC ``(start, end)``."""
    tz = site_tz() or "UTC"
    local = index.tz_convert(tz)
    first, last = local.min().date(), local.max().date()
    default_end = min(last, (local.min() + pd.Timedelta(days=days)).date())
    picked = st.date_input(
        "Dates shown", value=(first, default_end), min_value=first, max_value=last, key=key
    )
    if not isinstance(picked, tuple) or len(picked) != 2:
        picked = (first, default_end)
    start = pd.Timestamp(picked[0]).tz_localize(tz).tz_convert("UTC")
    end = (pd.Timestamp(picked[1]) + pd.Timedelta(days=1)).tz_localize(tz).tz_convert("UTC")
    return start, end


def preview_span(days: int = 7) -> tuple[str, str, float]:
    """``(start, end, step)`` of the first ``days`` days of the control period (UTC ISO, [s]);
    a study without one yet previews the first days of its weather."""
    sc = scenario()
    if sc.control.period is None:
        loaded = weather()
        if loaded is None:
            raise ScenarioError(
                "Control > Problem > Control period: not set yet, and the study has no weather "
                "to preview; give the weather (Site and weather) or the measured data first."
            )
        index = loaded[0].index
        start, end = index[0], index[-1]
    else:
        start, end = sc.control.period.bounds(site_tz())
    end = min(end, start + pd.Timedelta(days=days))
    return start.isoformat(), end.isoformat(), float(sc.control.step)


# -- building data -------------------------------------------------------------------------------


def set_office_loads(areas: dict[str, float], peak: float, split: tuple[float, ...]) -> None:
    sc = edit.set_floor_area(scenario(), areas={str(z): float(a) for z, a in areas.items()})
    apply(lambda _: edit.set_office_loads(sc, peak, split))


def set_floor_area(total_m2: float | None = None, areas: dict | None = None) -> None:
    """The building's floor area once (split over the zones) or one per zone [m2]."""
    apply(edit.set_floor_area, total_m2, areas)


def set_source_loads(sha: str, name: str, chosen) -> None:
    apply(edit.set_source_loads, _csv_source(sha, name, chosen))


MEASURED_SOURCE = edit.MEASURED


def set_measured(sha: str, name: str, chosen, span=None, frame=None) -> None:
    """Keep a mapped measurements CSV with the study (source ``measured``): the zones come
    from its columns when the study has none, the periods from its ``span`` (first, last UTC
    stamps) when it has none, heater capacities from ``frame`` (the data read, base units)."""
    step = None
    if frame is not None and len(frame.index) > 1:
        step = float(frame.index.to_series().diff().median().total_seconds())
    sc = edit.keep_measured(scenario(), _csv_source(sha, name, chosen), span, step)
    if frame is not None:
        sc = edit.defaults_from_measured(sc, frame, name)
    apply(lambda _: sc)


def measured_label() -> str | None:
    src = scenario().sources.get(MEASURED_SOURCE)
    if src is None:
        return None
    mapped = ", ".join(f"{c} -> {s.variable} [{s.unit}]" for c, s in (src.column_map or {}).items())
    return f"{src.original_name} ({mapped})"


def set_prices(base, unit, weekdays_only, windows: pd.DataFrame, demand: pd.DataFrame) -> None:
    apply(edit.set_prices, base, unit, weekdays_only,
          [tuple(row) for row in windows.itertuples(index=False)],
          [tuple(row) for row in demand.itertuples(index=False)])  # fmt: skip


def set_comfort(unit, occupied, unoccupied, schedule, soft_weight, zones=None) -> None:
    """The study's band, its schedule [h], the soft weight (None: hard bounds) and per-zone set
    points ``{zone: {"occupied": (lo, hi) | None, "unoccupied": ...}}`` (the uploaded bounds,
    if any, stay)."""
    apply(edit.set_comfort, unit, occupied, unoccupied, schedule, soft_weight, zones)


#: The objective's unit of the comfort weight, per problem kind (core.kinds).
WEIGHT_UNITS = OBJECTIVE_UNITS


def weight_unit() -> str:
    """``$/(K.h)``, ``kWh/(K.h)`` or ``kW/(K.h)``: the unit of ``comfort.soft_weight``."""
    return f"{WEIGHT_UNITS[scenario().control.problem]}/(K.h)"


# -- model ---------------------------------------------------------------------------------------

def model_zones() -> list[str]:
    """Zones the model covers (:func:`core.scenario.inputs.model_zones`)."""
    return study_inputs.model_zones(scenario())


def set_template(name: str, model_zones_: list[str] | None = None) -> None:
    """Use template ``name`` (a one-zone template on the first of ``model_zones_``)."""
    zone = model_zones_[0] if model_zones_ and name in ("1R1C", "2R2C", "envelope") else None
    apply(edit.set_template, name, zone)


def set_zones(zones: list[str]) -> None:
    """The study's zones (1 to 50 names): :func:`core.scenario.edit.set_zones`."""
    apply(edit.set_zones, zones)


def set_plant(zone: str, which: str, plant, simultaneous: bool | None = None) -> None:
    """One zone's heating or cooling plant: :func:`core.scenario.edit.set_plant`."""
    apply(edit.set_plant, zone, which, plant, simultaneous)


def set_summer_comfort(months, occupied, unoccupied) -> None:
    """The cooling-season band (no months: none): :func:`core.scenario.edit.set_summer_comfort`."""
    apply(edit.set_summer_comfort, months, occupied, unoccupied)


def set_zone(zone: str, **properties) -> None:
    """One zone's facades, neighbours, heater capacity: :func:`core.scenario.edit.set_zone`."""
    apply(edit.set_zone, zone, **properties)


def provenance() -> dict[str, str]:
    """Where each default of the study came from (field path -> sentence)."""
    return edit.provenance(scenario())


def parameter_table() -> pd.DataFrame:
    """The template's parameter table with the study's overrides (base units)."""
    sc = scenario()
    return cached.parameter_table(
        sc.to_json(), source_keys(sc.model.parameters_source, sc.model.source)
    )


def set_parameters(edited: pd.DataFrame, original: pd.DataFrame) -> None:
    """Keep the rows the user changed as parameter overrides (base units)."""
    rows = edit.parameter_changes(edited, original)
    if rows:
        apply(edit.set_parameters, rows)


def period_days(which: str) -> tuple:
    """Local first day and length [days] of the ``estimation``/``validation``/``control``
    period; ``(None, 1)`` when it is not set yet."""
    sc = scenario()
    period = sc.control.period if which == "control" else getattr(sc, which).period
    if period is None:
        return None, 1
    start, end = period.bounds(site_tz())
    tz = site_tz() or "UTC"
    days = max(1, round((end - start).total_seconds() / 86400))
    return start.tz_convert(tz).date(), days


def set_periods(train: tuple, val: tuple) -> None:
    """Training and validation periods from ``(local first day, days)`` pairs."""
    sc = edit.set_period_days(scenario(), "training", *train)
    apply(lambda _: edit.set_period_days(sc, "validation", *val))


# -- control -------------------------------------------------------------------------------------


def heater_limit() -> float:
    """The highest heater signal allowed by an ``LTE`` constraint on ``conHea_*`` [1]."""
    return edit.heater_limit(scenario())


def set_control(problem, horizon_s, step_s, u_max, baseline, period) -> None:
    """Problem kind, horizon [s], step [s], heater limit [1], baseline and closed-loop period."""
    sc = edit.set_control(scenario(), problem, horizon_s, step_s, u_max, baseline)
    apply(lambda _: edit.set_period_days(sc, "control", *period))


def site_tz_or_none() -> str | None:
    """The open study's time zone, or ``None`` when no study is open."""
    found = state.scenario()
    return found.site.tz if found is not None else None


PRICE_SOURCE = edit.PRICES


def set_price_source(sha: str, name: str, chosen) -> None:
    """Keep a mapped price CSV with the study (source ``prices``) and price energy with it."""
    sc = edit.attach_source(scenario(), PRICE_SOURCE, _csv_source(sha, name, chosen))
    apply(lambda _: edit.use_source(sc, "prices", PRICE_SOURCE))


def uses_price_source() -> bool:
    prices = scenario().control.prices
    return prices is not None and prices.source is not None


def use_price_source(use: bool) -> None:
    """Price energy with the kept price series (``True``) or with the tariff (``False``)."""
    apply(edit.use_source, "prices", PRICE_SOURCE if use else None)


def price_label() -> str | None:
    src = scenario().sources.get(PRICE_SOURCE)
    return None if src is None else str(src.original_name)


CONSTRAINTS_SOURCE = edit.COMFORT


def set_constraints_source(sha: str, name: str, chosen) -> None:
    """Keep a mapped CSV of comfort bounds with the study (source ``constraints``) and use it."""
    sc = edit.attach_source(scenario(), CONSTRAINTS_SOURCE, _csv_source(sha, name, chosen))
    apply(lambda _: edit.use_source(sc, "comfort", CONSTRAINTS_SOURCE))


def uses_constraints_source() -> bool:
    return scenario().control.comfort.source is not None


def use_constraints_source(use: bool) -> None:
    """Bound comfort with the kept bounds where they have values (``True``) or not."""
    apply(edit.use_source, "comfort", CONSTRAINTS_SOURCE if use else None)


def source_keys(*names: str | None) -> tuple[tuple[str, str], ...]:
    """``((source, sha256), ...)`` of the named sources of the study (for cached calls)."""
    sc = scenario()
    return tuple((n, source_sha(n)[0]) for n in names if n and n in sc.sources)


def constraints_label() -> str | None:
    src = scenario().sources.get(CONSTRAINTS_SOURCE)
    return None if src is None else str(src.original_name)
