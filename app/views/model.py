"""model page (being built)."""

import streamlit as st

st.title("model")
st.info("This page is being built.")
