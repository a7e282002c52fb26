"""Site and weather: upload an EPW or a weather CSV, map its columns, preview, see its issues."""

from __future__ import annotations

import streamlit as st

from app import cached, charts, mapping, state, ui
from app import study as studies
from core.exodata.formats import UPLOAD_TYPES

PAGE = "site"

st.title("Site and weather")
if not ui.need_study():
    st.stop()

site = {}
with ui.guard("reading the site"):
    site = studies.site()
c1, c2, c3 = st.columns(3)
c1.metric("Latitude [deg]", f"{site['latitude']:.3f}" if site.get("latitude") is not None else "-")
c2.metric(
    "Longitude [deg]", f"{site['longitude']:.3f}" if site.get("longitude") is not None else "-"
)
c3.metric("Time zone", site.get("tz") or "-")

kind = st.radio(
    "Weather source",
    ["EPW file", "Weather CSV"],
    horizontal=True,
    key=state.widget_key(PAGE, "kind"),
)
if kind == "EPW file":
    upload = st.file_uploader(
        "Upload an EPW weather file",
        type=["epw"],
        key=state.widget_key(PAGE, "epw"),
        help=ui.upload_note("EnergyPlus weather (.epw)"),
    )
    st.caption(ui.upload_note("EnergyPlus weather files (.epw)"))
    if upload is not None:
        with ui.guard(f"reading {upload.name}"):
            sha, name = cached.put_upload(upload, "epw")
            frame, meta = cached.read_epw(sha, name, studies.study_year())
            if studies.weather_sha() != sha:
                studies.set_weather_epw(sha, name, meta)
                state.flash(
                    f"The weather of {meta.get('city') or name} is now the study's weather."
                )
                st.rerun()
else:
    upload = st.file_uploader(
        "Upload a weather CSV",
        type=list(UPLOAD_TYPES),
        key=state.widget_key(PAGE, "csv"),
        help=ui.upload_note("Comma-separated values (.csv)"),
    )
    st.caption(ui.upload_note("Comma-separated values (.csv, .txt) with a header row"))
    if upload is not None:
        with ui.guard(f"reading {upload.name}"):
            sha, name = cached.put_upload(upload, "csv")
            cc1, cc2 = st.columns(2)
            lat = cc1.number_input(
                "Site latitude [deg]",
                -90.0,
                90.0,
                float(site.get("latitude") or 0.0),
                key=state.widget_key(PAGE, "lat"),
            )
            lon = cc2.number_input(
                "Site longitude [deg]",
                -180.0,
                180.0,
                float(site.get("longitude") or 0.0),
                key=state.widget_key(PAGE, "lon"),
            )
            chosen = mapping.mapping_ui(
                PAGE,
                sha,
                name,
                zones=studies.zones(),
                kinds=("weather",),
                site={"latitude": lat, "longitude": lon, "tz": site.get("tz")},
            )
            if chosen is not None:
                frame, meta = cached.read_csv(sha, name, *chosen.reader_args())
                mapping.issues_ui(meta, "weather CSV")
                if st.button(
                    "Use this weather for the study",
                    type="primary",
                    key=state.widget_key(PAGE, "use_csv"),
                ):
                    studies.set_weather_csv(sha, name, chosen, lat, lon)
                    st.rerun()

st.divider()
st.subheader("Weather of the study")
with ui.guard("loading the study's weather"):
    loaded = studies.weather()
    if loaded is None:
        st.info("No weather yet: upload an EPW or a CSV above.")
    else:
        frame, meta = loaded
        st.caption(studies.weather_label())
        if meta.get("issues") is not None:
            mapping.issues_ui(meta, "weather data")
        t_unit, p_unit = ui.unit_pickers(PAGE)
        options = [c for c in frame.columns if frame[c].notna().any()]
        default = [c for c in ("weaTDryBul", "weaHGloHor", "weaHDirNor") if c in options]
        picked = st.multiselect(
            "Series", options, default=default or options[:2], key=state.widget_key(PAGE, "cols")
        )
        start, end = studies.preview_window(frame.index, days=14, key=state.widget_key(PAGE, "w"))
        window = frame.loc[(frame.index >= start) & (frame.index < end)]
        st.plotly_chart(
            charts.timeseries(
                window, picked, tz=studies.site().get("tz"), temp_unit=t_unit, power_unit=p_unit
            ),
            width="stretch",
            key=state.widget_key(PAGE, "plot"),
        )
