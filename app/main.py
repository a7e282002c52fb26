"""MPC Studio: the Streamlit entry script (``streamlit run app/main.py``).

One ``st.navigation`` router over the wizard's pages in ``app/views``. Every page runs under
:func:`app.ui.guard`, so a user sees a sentence, never a traceback.
"""

from __future__ import annotations

import streamlit as st

from app import state, ui
from app import study as studies

st.set_page_config(page_title="MPC Studio", page_icon=":material/thermostat:", layout="wide")
state.init()

if not state.booted():
    # A reload continues with the study named in this browser's address; a new session at the
    # bare address starts on Start with the list of studies.
    state.mark_booted()
    remembered = state.remembered_study()
    if remembered:
        with ui.guard(f"reopening the study '{remembered}'"):
            studies.reopen(remembered)

PAGES = [
    st.Page("views/start.py", title="Start", icon=":material/home:", default=True),
    st.Page("views/site.py", title="Site and weather", icon=":material/partly_cloudy_day:"),
    st.Page("views/building.py", title="Building data", icon=":material/apartment:"),
    st.Page("views/emulator.py", title="Emulator", icon=":material/memory:"),
    st.Page("views/model.py", title="Model", icon=":material/schema:"),
    st.Page("views/control.py", title="Control", icon=":material/tune:"),
    st.Page("views/compare.py", title="Compare", icon=":material/compare_arrows:"),
]
page = st.navigation(PAGES)

state.remember_study(state.study_name())  # (also after a page change, which clears the address)

with st.sidebar:
    name = state.study_name()
    st.caption(f"Study: **{name}**" if name else "No study open")

message = state.flash()
if message:
    st.success(message, icon=":material/check:")

with ui.guard(f"showing the page '{page.title}'"):
    page.run()
