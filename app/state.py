"""The one module that names Streamlit session-state keys.

Pages never write ``st.session_state[...]`` with a literal key: they call the accessors here, so
the state of a study is in one place. What the user edits is a :class:`core.scenario.Scenario`
(the *study*); it is saved to the store under a name. The open study's name is also in the
page's address (``?study=...``): a reload of that page, or its bookmark, continues with it,
while a new browser session at the bare address starts on Start with the list of studies
(never with whatever someone else saved last).
"""

from __future__ import annotations

import os
from typing import Any

import streamlit as st

from core.exodata import formats as _formats

# Session keys (one place).
SCENARIO = "scenario"  # the Scenario being edited
STUDY = "study_name"  # the name it is saved under in the store
TEMP_UNIT = "display_temperature_unit"  # "degC" | "degF"
POWER_UNIT = "display_power_unit"  # "kW" | "kBtuh"
JOB_IDS = "job_ids"  # {kind: job id} started from this session
FLASH = "flash"  # one message shown once on the next run (e.g. after a save)
BOOTED = "booted"  # the session has looked for the study named in its address
URL_STUDY = "study"  # query parameter of the page's address: the study this browser has open

TEMP_UNITS = ("degC", "degF")
POWER_UNITS = ("kW", "kBtuh")

MAX_UPLOAD_MB = _formats.MAX_UPLOAD_MB
"""Upload limit [MB] (core setting, env MPC_STUDIO_MAX_UPLOAD_MB); the same number is in
app/.streamlit/config.toml (server.maxUploadSize)."""


def db_path() -> str | None:
    """Path of the store file: ``$MPC_STUDIO_DB`` or the store's own default (``None``)."""
    return os.environ.get("MPC_STUDIO_DB") or None


def init() -> None:
    """Give every key its default once per session."""
    ss = st.session_state
    ss.setdefault(SCENARIO, None)
    ss.setdefault(STUDY, None)
    ss.setdefault(TEMP_UNIT, TEMP_UNITS[0])
    ss.setdefault(POWER_UNIT, POWER_UNITS[0])
    ss.setdefault(JOB_IDS, {})
    ss.setdefault(FLASH, None)
    ss.setdefault(BOOTED, False)


def scenario() -> Any:
    """The Scenario being edited, or ``None`` before a study is opened."""
    return st.session_state.get(SCENARIO)


def study_name() -> str | None:
    return st.session_state.get(STUDY)


def set_study(scenario_obj: Any, name: str | None) -> None:
    """Make ``scenario_obj`` the study being edited (saved as ``name``)."""
    st.session_state[SCENARIO] = scenario_obj
    st.session_state[STUDY] = name


def update_scenario(scenario_obj: Any) -> None:
    """Replace the edited Scenario (after a validated change)."""
    st.session_state[SCENARIO] = scenario_obj


def booted() -> bool:
    return bool(st.session_state.get(BOOTED))


def mark_booted() -> None:
    st.session_state[BOOTED] = True


def remembered_study() -> str | None:
    """The study named in this browser's address (``?study=...``), if any."""
    value = st.query_params.get(URL_STUDY)
    return str(value) if value else None


def remember_study(name: str | None) -> None:
    """Put the open study's name in the address, so a reload continues with it."""
    if name and st.query_params.get(URL_STUDY) != name:
        st.query_params[URL_STUDY] = name
    elif not name and URL_STUDY in st.query_params:
        del st.query_params[URL_STUDY]


def temp_unit() -> str:
    return st.session_state.get(TEMP_UNIT, TEMP_UNITS[0])


def power_unit() -> str:
    return st.session_state.get(POWER_UNIT, POWER_UNITS[0])


def job_id(kind: str) -> str | None:
    """Id of the last job of ``kind`` started from this session."""
    return st.session_state[JOB_IDS].get(kind)


def set_job_id(kind: str, value: str) -> None:
    st.session_state[JOB_IDS][kind] = value


def flash(message: str | None = None) -> str | None:
    """Set a one-shot message (with ``message``) or pop it (without)."""
    if message is not None:
        st.session_state[FLASH] = message
        return None
    return st.session_state.pop(FLASH, None)


def refresh_widgets(page: str, names: list[str], signature: str) -> None:
    """Forget the values of widgets ``names`` of ``page`` when what they show (``signature``)
    changed since the last run, so they start again from the study (a widget keeps what it
    was given first, even when the study changed under it)."""
    seen = widget_key(page, "_shown")
    if st.session_state.get(seen) != signature:
        for name in names:
            st.session_state.pop(widget_key(page, name), None)
        st.session_state[seen] = signature


def widget_key(page: str, name: str) -> str:
    """Key of a widget: ``<page>.<name>``, so keys of different pages never clash."""
    return f"{page}.{name}"
