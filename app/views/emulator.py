"""emulator page (being built)."""

import streamlit as st

st.title("emulator")
st.info("This page is being built.")
