"""Start: what MPC Studio does; open the sample study, start a new one, reopen a saved one."""

from __future__ import annotations

import streamlit as st

from app import cached, state, ui
from app import study as studies

PAGE = "start"

st.title("MPC Studio")
st.markdown(
    "MPC Studio finds the cheapest way to keep a building comfortable. "
    "You give it the weather, the building's data and a simulation model (an FMU); "
    "it trains a simple thermal model of the building and uses it to plan heating "
    "hours ahead (model predictive control). "
    "It then compares that plan with an ordinary thermostat in comfort, energy and money, "
    "and keeps every run so you can compare them."
)

left, right = st.columns(2)

with left, st.container(border=True):
    st.subheader("Sample study")
    st.caption(
        "A three-zone office (west, hall, east) in Chicago with a time-of-use tariff: every "
        "page is filled in and can be run."
    )
    if st.button("Open the sample study", type="primary", key=state.widget_key(PAGE, "sample")):
        with ui.guard("opening the sample study"):
            studies.open_sample()
            st.rerun()
    st.caption(
        "The same offices in a Chicago July, cooled by heat pumps, with a peak-hour tariff and "
        "a demand charge: pre-cooling and peak cutting."
    )
    if st.button("Open the summer sample study", key=state.widget_key(PAGE, "sample_summer")):
        with ui.guard("opening the summer sample study"):
            studies.open_sample(summer=True)
            st.rerun()

with right, st.container(border=True):
    st.subheader("New study")
    name = st.text_input(
        "Name", placeholder="e.g. Office B, winter 2025", key=state.widget_key(PAGE, "new_name")
    )
    if st.button("Start a new study", key=state.widget_key(PAGE, "new")):
        with ui.guard("starting a new study"):
            studies.start_new(name)
            st.rerun()

with st.container(border=True):
    st.subheader("Reopen a saved study")
    with ui.guard("listing the saved studies"):
        saved = studies.saved_studies()
        if saved.empty:
            st.caption("No study has been saved yet.")
        else:
            st.dataframe(saved, hide_index=True, width="stretch")
            pick = st.selectbox(
                "Study", saved["study"].tolist(), key=state.widget_key(PAGE, "reopen_pick")
            )
            if st.button("Reopen", key=state.widget_key(PAGE, "reopen")):
                with ui.guard(f"reopening '{pick}'"):
                    studies.reopen(pick)
                    st.rerun()

if state.scenario() is not None:
    st.info(
        f"Open study: **{state.study_name()}**. Continue with **Site and weather** in the "
        "menu on the left.",
        icon=":material/arrow_forward:",
    )
st.caption(f"Store: `{cached.store().path}`")
