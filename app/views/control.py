"""control page (being built)."""

import streamlit as st

st.title("control")
st.info("This page is being built.")
