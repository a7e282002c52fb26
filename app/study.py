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
        raise ScenarioError(f"A study called '{name}' exists already: reopen it or pick a new name.")
    scenario = _sample_template().with_changes({"name": name, "description": ""})
    cached.store().create_project(name)
    _open(scenario, name)
    state.flash(f"Study '{name}' started from the sample's settings; replace them page by page.")


def saved_studies() -> pd.DataFrame:
    """``study, versions, last saved`` of the studies in the store, newest first."""
    saved = cached.store().scenarios()
    if saved.empty:
        return pd.DataFrame(columns=["study", "versions", "last saved"])
    table = saved.groupby("project").agg(versions=("scenario_id", "size"), last=("created_at", "max"))
    table = table.sort_values("last", ascending=False).reset_index()
    return table.rename(columns={"project": "study", "last": "last saved"})


def reopen(project: str) -> None:
    """Open the Scenario saved last in ``project``."""
    saved = cached.store().scenarios(project=project)
    if saved.empty:
        raise ScenarioError(f"No study called '{project}' is saved in the store.")
    state.set_study(cached.store().load_scenario(int(saved["scenario_id"].max())), project)
    state.flash(f"Study '{project}' reopened.")


def save() -> int:
    """Save the edited Scenario as the latest version of its study; return the scenario id."""
    return cached.store().save_scenario(state.scenario(), project=state.study_name() or "Default")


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
    return {
        "kind": "csv",
        "sha256": sha,
        "original_name": name,
        "column_map": {c: {"variable": v, "unit": u} for c, v, u in chosen.column_map},
        "time_column": chosen.time_column,
        "time_format": chosen.time_format,
        "tz": chosen.tz,
    }


def weather() -> tuple[pd.DataFrame, dict] | None:
    """The study's weather frame (UTC, base units) and its reader metadata."""
    src = weather_source()
    if src is None:
        return None
    return source_frame(scenario().weather.source)


def source_frame(name: str) -> tuple[pd.DataFrame, dict]:
    """Read source ``name`` of the study with the reader its kind needs (cached)."""
    src = scenario().sources[name]
    if src.sha256 is not None:
        file_name = src.original_name or name
        if src.kind == "epw":
            return cached.read_epw(src.sha256, file_name)
        spec = tuple((c, s.variable, s.unit) for c, s in (src.column_map or {}).items())
        sc = scenario()
        return cached.read_csv(
            src.sha256, file_name, spec, src.time_column, src.time_format,
            src.tz or site_tz() or "UTC", sc.site.latitude, sc.site.longitude,
        )  # fmt: skip
    return cached.read_source_path(scenario().to_json(), str(scenario().base_dir), name)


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
