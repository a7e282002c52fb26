"""The study being edited: open, create, reopen and save Scenarios in the store.

A *study* is a store project; its current Scenario is the one saved last in that project. Every
change made on a page is saved at once (a new scenario row), so a page reload or a new browser
session reopens the study as the user left it. Edits go through :meth:`Scenario.with_changes`,
so the Scenario is validated on every change and a wrong value is a sentence, not a crash.
"""

from __future__ import annotations

from typing import Any

import pandas as pd
import streamlit as st

from app import cached, state
from core.datapaths import source_file
from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario

SAMPLE_PROJECT = "Sample study"


def _sample_template() -> Scenario:
    """The sample Scenario: from the store's preloaded project, else from ``sample_data``."""
    store = cached.store()
    saved = store.scenarios(project=SAMPLE_PROJECT)
    if not saved.empty:
        return store.load_scenario(int(saved["scenario_id"].min()))
    return Scenario.load(SAMPLE_DATA / "sample_study.json")


def _open(scenario: Scenario, project: str) -> None:
    state.set_study(scenario, project)
    save()


def open_sample() -> None:
    """Open the sample study (every page filled in and runnable)."""
    _open(_sample_template(), SAMPLE_PROJECT)
    state.flash("The sample study is open: every page is filled in and can be run.")


def start_new(name: str) -> None:
    """Start a study called ``name`` from the sample's settings (each page then replaces them)."""
    name = (name or "").strip()
    if not name:
        raise ScenarioError("Give the new study a name (e.g. 'Office B, winter 2025').")
    if name in set(cached.store().projects()["name"]):
        raise ScenarioError(
            f"A study called '{name}' exists already: reopen it or pick a new name."
        )
    scenario = _sample_template().with_changes({"name": name, "description": ""})
    cached.store().create_project(name)
    _open(scenario, name)
    state.flash(f"Study '{name}' started from the sample's settings; replace them page by page.")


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


def change(changes: dict[str, Any]) -> Scenario:
    """Apply ``{dotted.path: value}`` to the edited Scenario, validate, save; return it."""
    current: Scenario = state.scenario()
    if current is None:
        raise ScenarioError("No study is open: open the sample study or start a new one.")
    updated = current.with_changes(changes)
    state.update_scenario(updated)
    save()
    return updated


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

WEATHER_SOURCE = "weather"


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
    change(
        {
            f"sources.{WEATHER_SOURCE}": {"kind": "epw", "sha256": sha, "original_name": name},
            "weather.source": WEATHER_SOURCE,
            "site": {
                "latitude": meta.get("latitude"),
                "longitude": meta.get("longitude"),
                "elevation": meta.get("elevation"),
                "tz": meta.get("tz"),
            },
        }
    )


def set_weather_csv(sha: str, name: str, chosen, latitude: float, longitude: float) -> None:
    """Make a stored, mapped weather CSV the study's weather, at the given site."""
    from core.exodata.epw import iana_zone

    tz = iana_zone(latitude, longitude) or (chosen.tz if chosen.tz != "from_geography" else None)
    change(
        {
            f"sources.{WEATHER_SOURCE}": _csv_source(sha, name, chosen),
            "weather.source": WEATHER_SOURCE,
            "site": {"latitude": latitude, "longitude": longitude, "elevation": None, "tz": tz},
        }
    )


def _csv_source(sha: str, name: str, chosen) -> dict:
    """A Scenario CSV source; "from the site's coordinates" is kept as the zone it resolves to
    (the run reads the file without the page's coordinates)."""
    tz = chosen.tz
    if tz == "from_geography" and chosen.latitude is not None:
        from core.exodata.epw import iana_zone

        tz = iana_zone(chosen.latitude, chosen.longitude) or tz
    return {
        "kind": "csv",
        "sha256": sha,
        "original_name": name,
        "column_map": {c: {"variable": v, "unit": u} for c, v, u in chosen.column_map},
        "time_column": chosen.time_column,
        "time_format": chosen.time_format,
        "tz": tz,
    }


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


def study_year() -> int:
    """Year the EPW rows are put on: the source's ``year``, else the training start's year."""
    sc = scenario()
    src = sc.sources[sc.weather.source]
    return src.year or pd.Timestamp(sc.estimation.period.start).year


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
    """``(start, end, step)`` of the first ``days`` days of the control period (UTC ISO, [s])."""
    sc = scenario()
    start, end = sc.control.period.bounds(site_tz())
    end = min(end, start + pd.Timedelta(days=days))
    return start.isoformat(), end.isoformat(), float(sc.control.step)


# -- building data -------------------------------------------------------------------------------


def set_office_loads(areas: dict[str, float], peak: float, split: tuple[float, ...]) -> None:
    change(
        {
            "loads": {
                "kind": "office",
                "zone_areas": {str(z): float(a) for z, a in areas.items()},
                "peak_w_m2": float(peak),
                "split": [float(s) for s in split],
            }
        }
    )


def set_source_loads(sha: str, name: str, chosen) -> None:
    areas = scenario().loads.zone_areas
    change(
        {
            "sources.loads": _csv_source(sha, name, chosen),
            "loads": {"kind": "source", "source": "loads", "zone_areas": areas},
        }
    )


MEASURED_SOURCE = "measured"


def set_measured(sha: str, name: str, chosen) -> None:
    """Keep a mapped measurements CSV with the study (source ``measured``)."""
    change({f"sources.{MEASURED_SOURCE}": _csv_source(sha, name, chosen)})


def measured_label() -> str | None:
    src = scenario().sources.get(MEASURED_SOURCE)
    if src is None:
        return None
    mapped = ", ".join(f"{c} -> {s.variable} [{s.unit}]" for c, s in (src.column_map or {}).items())
    return f"{src.original_name} ({mapped})"


def set_prices(base, unit, weekdays_only, windows: pd.DataFrame, demand: pd.DataFrame) -> None:
    change(
        {
            "control.prices": {
                "base": float(base),
                "unit": unit,
                "weekdays_only": bool(weekdays_only),
                "windows": [[float(v) for v in row] for row in windows.itertuples(index=False)],
                "demand_charges": [
                    {
                        "price": float(p),
                        "unit": "$/kW",
                        "start_hour": float(a),
                        "end_hour": float(b),
                        "name": f"demand {i + 1}",
                    }
                    for i, (p, a, b) in enumerate(demand.itertuples(index=False))
                ],
            }
        }
    )


def set_comfort(unit, occupied, unoccupied, schedule, soft_weight, zones=None) -> None:
    """The study's band, its schedule [h], the soft weight (None: hard bounds) and per-zone set
    points ``{zone: {"occupied": (lo, hi) | None, "unoccupied": ...}}`` (the uploaded bounds,
    if any, stay)."""
    current = scenario().control.comfort
    own = {
        z: {k: None if v is None else [float(x) for x in v] for k, v in band.items()}
        for z, band in (zones or {}).items()
        if any(v is not None for v in band.values())
    }
    change(
        {
            "control.comfort": {
                "unit": unit,
                "occupied": [float(v) for v in occupied],
                "unoccupied": [float(v) for v in unoccupied],
                "schedule": [float(v) for v in schedule],
                "soft_weight": soft_weight,
                "zones": own,
                "source": current.source,
            }
        }
    )


#: The objective's unit of the comfort weight, per problem kind (core.scenario.steps).
WEIGHT_UNITS = {"energy": "kWh", "cost": "$", "cost_demand": "$", "peak": "kW"}


def weight_unit() -> str:
    """``$/(K.h)``, ``kWh/(K.h)`` or ``kW/(K.h)``: the unit of ``comfort.soft_weight``."""
    return f"{WEIGHT_UNITS[scenario().control.problem]}/(K.h)"


# -- model ---------------------------------------------------------------------------------------

_SINGLE_ZONE = ("1R1C", "2R2C", "envelope")


def model_zones() -> list[str]:
    """Zones the model covers (from its template options)."""
    spec = scenario().model
    if spec.template == "lbnl71t":
        return ["wes", "hal", "eas"]
    if spec.template == "multizone":
        return list(spec.options.get("zones") or zones())
    return [spec.options.get("zone") or zones()[0]]


def set_template(name: str, model_zones_: list[str]) -> None:
    """Use template ``name`` on ``model_zones_``; the fitted outputs follow the zones."""
    if not model_zones_:
        raise ScenarioError("Pick at least one zone for the model.")
    heater = scenario().model.options.get("heater", "signal")
    if name in _SINGLE_ZONE:
        options = {"zone": model_zones_[0], "heater": heater}
    elif name == "multizone":
        options = {"zones": list(model_zones_), "heater": heater}
    else:
        options = {"heater": heater}
        model_zones_ = ["wes", "hal", "eas"]
    model = scenario().model
    same = name == model.template and options == model.options
    change(
        {
            # a new template or zone starts from its own guesses; the same one keeps the user's
            "model": model.model_dump(mode="json")
            if same
            else {"template": name, "options": options, "parameters": []},
            "estimation.outputs": [f"TZon_{z}" for z in model_zones_],
        }
    )


def parameter_table() -> pd.DataFrame:
    """The template's parameter table with the study's overrides (base units)."""
    sc = scenario()
    return cached.parameter_table(sc.to_json(), source_keys(sc.model.parameters_source))


def set_parameters(edited: pd.DataFrame, original: pd.DataFrame) -> None:
    """Keep the rows the user changed as parameter overrides (base units)."""
    cols = ["Value", "Minimum", "Maximum", "Free"]
    rows = []
    for name in edited.index:
        new, old = edited.loc[name, cols], original.loc[name, cols]
        if not new.equals(old):
            rows.append(
                {"name": str(name), "value": float(new["Value"]), "minimum": float(new["Minimum"]),
                 "maximum": float(new["Maximum"]), "free": bool(new["Free"])}
            )  # fmt: skip
    if rows:
        kept = {p.name: p.model_dump() for p in scenario().model.parameters}
        kept.update({r["name"]: r for r in rows})
        change({"model.parameters": list(kept.values())})


def period_days(which: str) -> tuple:
    """Local first day and length [days] of the ``estimation``/``validation``/``control`` period."""
    sc = scenario()
    period = sc.control.period if which == "control" else getattr(sc, which).period
    start, end = period.bounds(site_tz())
    tz = site_tz() or "UTC"
    days = max(1, round((end - start).total_seconds() / 86400))
    return start.tz_convert(tz).date(), days


def _period(first_day, days) -> dict:
    if first_day is None or not days or days < 1:
        raise ScenarioError("Pick a first day and at least one day for each period.")
    start = pd.Timestamp(first_day)
    end = start + pd.Timedelta(days=int(days))
    return {"start": start.strftime("%Y-%m-%dT%H:%M"), "end": end.strftime("%Y-%m-%dT%H:%M")}


def set_periods(train: tuple, val: tuple) -> None:
    """Training and validation periods from ``(local first day, days)`` pairs."""
    change({"estimation.period": _period(*train), "validation.period": _period(*val)})


# -- control -------------------------------------------------------------------------------------


def heater_limit() -> float:
    """The highest heater signal allowed by an ``LTE`` constraint on ``conHea_*`` [1]."""
    limits = [
        c.value for c in scenario().control.constraints
        if c.kind == "LTE" and c.variable.startswith("conHea_") and c.value is not None
    ]  # fmt: skip
    return float(min(limits)) if limits else 1.0


def set_control(problem, horizon_s, step_s, u_max, baseline, period) -> None:
    """Problem kind, horizon [s], step [s], heater limit [1], baseline and closed-loop period."""
    others = [
        c.model_dump() for c in scenario().control.constraints
        if not (c.kind == "LTE" and c.variable.startswith("conHea_"))
    ]  # fmt: skip
    if u_max < 1.0:
        others += [
            {"variable": f"conHea_{z}", "kind": "LTE", "value": float(u_max)} for z in zones()
        ]
    change(
        {
            "control.problem": problem,
            "control.horizon": float(horizon_s),
            "control.step": float(step_s),
            "control.constraints": others,
            "control.baseline.kind": baseline,
            "control.period": _period(*period),
        }
    )


def site_tz_or_none() -> str | None:
    """The open study's time zone, or ``None`` when no study is open."""
    found = state.scenario()
    return found.site.tz if found is not None else None


PRICE_SOURCE = "prices"


def set_price_source(sha: str, name: str, chosen) -> None:
    """Keep a mapped price CSV with the study (source ``prices``) and price energy with it."""
    change(
        {
            f"sources.{PRICE_SOURCE}": _csv_source(sha, name, chosen),
            "control.prices.source": PRICE_SOURCE,
        }
    )


def uses_price_source() -> bool:
    return scenario().control.prices.source is not None


def use_price_source(use: bool) -> None:
    """Price energy with the kept price series (``True``) or with the tariff (``False``)."""
    change({"control.prices.source": PRICE_SOURCE if use else None})


def price_label() -> str | None:
    src = scenario().sources.get(PRICE_SOURCE)
    return None if src is None else str(src.original_name)


CONSTRAINTS_SOURCE = "constraints"


def set_constraints_source(sha: str, name: str, chosen) -> None:
    """Keep a mapped CSV of comfort bounds with the study (source ``constraints``) and use it."""
    change(
        {
            f"sources.{CONSTRAINTS_SOURCE}": _csv_source(sha, name, chosen),
            "control.comfort.source": CONSTRAINTS_SOURCE,
        }
    )


def uses_constraints_source() -> bool:
    return scenario().control.comfort.source is not None


def use_constraints_source(use: bool) -> None:
    """Bound comfort with the kept bounds where they have values (``True``) or not."""
    change({"control.comfort.source": CONSTRAINTS_SOURCE if use else None})


def source_keys(*names: str | None) -> tuple[tuple[str, str], ...]:
    """``((source, sha256), ...)`` of the named sources of the study (for cached calls)."""
    sc = scenario()
    return tuple((n, source_sha(n)[0]) for n in names if n and n in sc.sources)


def constraints_label() -> str | None:
    src = scenario().sources.get(CONSTRAINTS_SOURCE)
    return None if src is None else str(src.original_name)
