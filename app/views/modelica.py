"""Model page, template "Your Modelica model": upload a ``.mo`` (and its parameter table), see
its states, inputs, outputs, parameters and wiring, map the names the glossary lacks.

Called from ``app/views/model.py`` (``modelica_ui(page)``); every computation is a core call
(:mod:`core.scenario.modelica`), every error shows its sentence (file and line).
"""

from __future__ import annotations

import pandas as pd
import streamlit as st

from app import cached, state, ui
from app import study as studies
from core.scenario import modelica as mo

TITLE = "modelica: your own model (a Modelica .mo file)"
WHEN = (
    "You have the building's equations: a flat Modelica model with explicit equations "
    "der(x) = ... for its states and y = ... for its outputs (heater powers PHea_<zone>). Inputs "
    "named from the glossary (conHea_<zone>, weaTDryBul, intConGai_<zone>...) are wired by "
    "name; map the others below. A linear model runs as the templates do (exact "
    "discretisation, LP); a nonlinear one (a COP that depends on the temperature) is fitted "
    "by least squares and controlled by IPOPT."
)


@st.cache_data(show_spinner="Reading the Modelica model...", max_entries=8)
def _summary(scenario_json: str, keys: tuple[tuple[str, str], ...]) -> dict:
    from core.scenario import Scenario

    sc = Scenario.from_json(scenario_json)
    return mo.summary(sc, {name: cached.file_bytes(sha) for name, sha in keys})


@st.cache_data(show_spinner=False, max_entries=8)
def _declared(sha: str, name: str) -> pd.DataFrame:
    return mo.declared_names(cached.file_bytes(sha), name)


def _keys() -> tuple[tuple[str, str], ...]:
    sc = studies.scenario()
    return studies.source_keys(sc.model.source, sc.model.parameters_source)


def modelica_ui(page: str) -> bool:
    """The upload panel; True when the study's model is a Modelica model that compiles."""
    st.markdown(f"**When to use it.** {WHEN}")
    sc = studies.scenario()
    upload = st.file_uploader(
        "Upload a Modelica model (.mo)",
        type=["mo"],
        key=state.widget_key(page, "mo"),
        help=ui.upload_note("Modelica models (.mo)"),
    )
    params = st.file_uploader(
        "Upload its parameter table (MPCPy CSV: Name, Free, Value, Minimum, Maximum, Unit)",
        type=["csv"],
        key=state.widget_key(page, "mo_params"),
        help=ui.upload_note("CSV"),
    )
    if st.button("Use the sample building's model (lbnl71t.mo)", key=state.widget_key(page, "mo_sample")):
        with ui.guard("using the sample Modelica model"):
            studies.apply(mo.set_modelica_sample)
            state.flash("The sample building's Modelica model is now the study's model.")
            st.rerun()
    # an upload is applied once (the widget keeps its file over reruns: the sample button or
    # another page's change must not be undone by it)
    applied = state.widget_key(page, "mo_applied")
    applied_p = state.widget_key(page, "mo_params_applied")
    if upload is not None:
        with ui.guard(f"reading {upload.name}"):
            sha, name = cached.put_upload(upload, "modelica")
            if st.session_state.get(applied) != ("mo", sha):
                st.session_state[applied] = ("mo", sha)
                st.session_state.pop(applied_p, None)  # a table in its uploader goes with it
                studies.apply(mo.set_modelica, sha, name)
                state.flash(f"{name} is now the study's model.")
                st.rerun()
    if params is not None and sc.model.template == "modelica":
        with ui.guard(f"reading {params.name}"):
            sha, name = cached.put_upload(params, "parameters")
            if st.session_state.get(applied_p) != sha:
                st.session_state[applied_p] = sha
                studies.apply(mo.set_modelica_parameters, sha, name)
                state.flash(f"{name} is now the table of the model's parameters.")
                st.rerun()
    if sc.model.template != "modelica" or not sc.model.source:
        st.info("Upload a .mo file (or use the sample building's) to make it the study's model.")
        return False
    src = sc.sources[sc.model.source]
    label = src.original_name or sc.model.source
    st.caption(f"Model file: {label}" + (
        f"; parameters: {sc.sources[sc.model.parameters_source].original_name}"
        if sc.model.parameters_source else "; no parameter table: every parameter keeps its "
        ".mo value, fixed (upload a table to mark some Free)"))  # fmt: skip
    info = None
    with ui.guard(f"reading {label}"):
        info = _summary(sc.to_json(), _keys())
    if info is None:
        _mapping_ui(page, sc)
        return False
    st.success(info["path_note"])
    if info.get("zones_note"):
        st.warning(info["zones_note"])
    cols = st.columns(4)
    for col, (title, key) in zip(cols, (("States", "states"), ("Controls", "controls"),
                                        ("Disturbances", "disturbances"), ("Outputs", "outputs")),
                                 strict=True):  # fmt: skip
        col.markdown(f"**{title}**")
        col.markdown("\n".join(f"- `{n}`" for n in info[key]) or "none")
    st.markdown("**Wiring** (Modelica name, its role, the glossary name it is, its line)")
    st.dataframe(info["wiring"], width="stretch", hide_index=True)
    _mapping_ui(page, sc)
    return True


def _mapping_ui(page: str, sc) -> None:
    """A table to map Modelica names to glossary names (kept in ``model.mapping``)."""
    src = sc.sources[sc.model.source]
    names = None
    with ui.guard("listing the model's names"):
        sha, name = studies.source_sha(sc.model.source)
        names = _declared(sha, src.original_name or name)
    if names is None or names.empty:
        return
    with st.expander("Map names to the glossary", expanded=False):
        table = names.assign(Glossary=[sc.model.mapping.get(n, "") for n in names["Modelica"]])
        edited = st.data_editor(
            table[["Modelica", "Role", "Line", "Glossary"]],
            disabled=["Modelica", "Role", "Line"],
            hide_index=True,
            width="stretch",
            key=state.widget_key(page, "mo_mapping"),
        )
        if st.button("Apply the mapping", key=state.widget_key(page, "mo_map")):
            with ui.guard("mapping the model's names"):
                mapping = dict(zip(edited["Modelica"], edited["Glossary"].fillna(""), strict=True))
                studies.apply(mo.set_mapping, mapping)
                st.rerun()
