"""Emulator: the FMU, its variables, the wiring of its inputs, and a simulation with progress."""

from __future__ import annotations

import pandas as pd
import streamlit as st

from app import cached, charts, state, steps, ui
from app import study as studies
from app import system as systems
from core.systems import check_runnable

PAGE = "emulator"
START_VALUE = "(start value)"
MEASURED = "Use measured data instead of an FMU"


def measured_view() -> None:
    """The measured data as the study's system: what was read, derived and noted, a plot."""
    st.subheader("Measured data as the system")
    st.caption(
        "The model is fitted on the recorded training period and validated on the held-out "
        "one (set both on **Model**); the heater signals are taken from the data. A recorded "
        "building cannot be driven, so the closed loops on **Control** run on the fitted model."
    )
    with ui.guard("checking the measured data"):
        now = studies.scenario()
        data = cached.measured_data(
            now.to_json(), studies.source_keys(now.system.source, now.model.parameters_source,
                                              now.model.source)
        )
        frame = data.frame
        c1, c2, c3 = st.columns(3)
        c1.metric("File", str(data.meta.get("file") or now.system.source))
        c2.metric("Rows on the study grid", f"{len(frame):,}")
        c3.metric("Sample step", f"{now.system.step / 60:g} min")
        from core.scenario.measured import PLANT_NOTE

        st.markdown("**What the runs do with them**")
        st.markdown("\n".join(f"- {n}" for n in [PLANT_NOTE, *data.notes]))
        for issue in data.meta.get("issues") or []:
            st.caption(str(issue))
        t_unit, p_unit = ui.unit_pickers(PAGE)
        shown = [c for c in frame.columns if c.startswith(("TZon_", "conHea_"))]
        st.plotly_chart(
            charts.timeseries(frame, shown, tz=tz, temp_unit=t_unit, power_unit=p_unit,
                              title="Measured zone temperatures and heater signals",
                              step_columns=[c for c in shown if c.startswith("conHea")]),
            width="stretch", key=state.widget_key(PAGE, "measured_plot"),
        )  # fmt: skip


st.title("Emulator")
if not ui.need_study():
    st.stop()

sc = studies.scenario()
tz = studies.site_tz()

st.caption(
    "The emulator is a simulation model of the building (an FMU, FMI 2.0 or 3.0) that stands in for "
    "the real one: the controller is tested against it. Without one, the study can run on "
    "measured data of the building instead."
)
OPTIONS = ["Sample three-zone emulator", "Upload an FMU", MEASURED]
now = 2 if systems.is_measured_system() else (0 if systems.fmu_is_sample() else 1)
use = st.radio(
    "System", OPTIONS, horizontal=True, index=now, key=state.widget_key(PAGE, "which"),
    help="Measured data: upload and keep them on **Building data** first.",
)  # fmt: skip
if use == MEASURED:
    if not systems.is_measured_system():
        with ui.guard("using the measured data"):
            systems.set_measured_system()
            state.flash("The measured data are now the study's system.")
            st.rerun()
        st.stop()
    measured_view()
    st.stop()
if use == "Upload an FMU":
    upload = st.file_uploader(
        "Upload an FMU (FMI 2.0 or 3.0, co-simulation or model exchange)",
        type=["fmu"],
        key=state.widget_key(PAGE, "fmu"),
        help=ui.upload_note("Functional Mock-up Units (.fmu)"),
    )
    st.caption(ui.upload_note("Functional Mock-up Units (.fmu)"))
    if upload is not None:
        with ui.guard(f"reading {upload.name}"):
            sha, name = cached.put_upload(upload, "fmu")
            uploaded = cached.inspect_fmu(str(cached.fmu_on_disk(sha, name)))  # a bad FMU fails
            check_runnable(uploaded)  # clocks, Scheduled Execution: refused with a sentence
            if systems.fmu_sha() != sha:
                systems.set_fmu(sha, name)
                state.flash(f"{name} is now the study's emulator.")
                st.rerun()
    elif systems.is_measured_system():
        st.info("Upload an FMU to use it instead of the measured data.")
        st.stop()
elif not systems.fmu_is_sample():
    with ui.guard("switching to the sample emulator"):
        systems.set_fmu_sample()
        st.rerun()

info = None
with ui.guard("inspecting the FMU"):
    info = cached.inspect_fmu(str(systems.fmu_path()))
if info is None:
    st.stop()
if info.unsupported:  # clocks, Scheduled Execution: say so and stop
    with ui.guard("checking the FMU"):
        check_runnable(info)
    st.stop()

c1, c2, c3, c4, c5 = st.columns([3, 1, 1, 1, 1])
c1.metric("Model", info.model_name)
c2.metric("FMI", info.fmi_version)
c3.metric("Inputs", len(info.wireable_inputs))
c4.metric("Outputs", len(info.wireable_outputs))
c5.metric("States", info.number_of_states)

st.subheader("Variables")
query = st.text_input(
    "Search variables", placeholder="name, unit or description", key=state.widget_key(PAGE, "q")
)
table = info.variables[
    ["name", "causality", "variability", "type", "dimensions", "unit", "start", "description"]
]
if query:
    text = table.astype(str).apply(lambda col: col.str.contains(query, case=False, regex=False))
    table = table[text.any(axis=1)]
st.dataframe(table, hide_index=True, width="stretch", height=260)

st.subheader("Wiring")
st.caption(
    "Each FMU input is fed from a data column of the study (weather, internal gains, heater "
    f"signals), pre-filled by name. '{START_VALUE}' leaves it at the FMU's start value. "
    "Arrays are wired element by element (`u[1]`, `u[2]`...); strings, binaries and clocks "
    "are listed above but cannot be wired."
)
available = systems.data_columns()
current = sc.system.inputs_map or {}
rows = []
for name in info.wireable_inputs:
    if name in current:  # the study's own choice; None is "(start value)"
        guess = current[name] or START_VALUE
    else:
        guess = name if name in available else START_VALUE
    rows.append({"FMU input": name, "data column": guess})
wiring = st.data_editor(
    pd.DataFrame(rows, columns=["FMU input", "data column"]),
    hide_index=True,
    disabled=["FMU input"],
    width="stretch",
    key=state.widget_key(PAGE, f"wiring.{systems.fmu_key()}"),
    column_config={
        "data column": st.column_config.SelectboxColumn(
            "data column", options=[START_VALUE, *available], required=True
        )
    },
)
c1, c2 = st.columns([3, 1])
recordable = info.wireable_outputs
outputs = c1.multiselect(
    "Measured outputs",
    recordable,
    default=[o for o in (sc.system.outputs or recordable) if o in recordable],
    key=state.widget_key(PAGE, "outputs"),
)
rates = {"1 min": 60, "5 min": 300, "10 min": 600, "15 min": 900, "30 min": 1800, "1 h": 3600}
rate_label = next((k for k, v in rates.items() if v == sc.system.step), "10 min")
rate = c2.selectbox(
    "Sample rate", list(rates), index=list(rates).index(rate_label), key=state.widget_key(PAGE, "r")
)
if st.button("Save the wiring", key=state.widget_key(PAGE, "save_wiring")):
    with ui.guard("saving the wiring"):
        systems.set_wiring(dict(zip(wiring["FMU input"], wiring["data column"], strict=True)),
                           outputs, rates[rate], START_VALUE)  # fmt: skip
        st.success("Wiring saved.")

st.subheader("Simulate")
e0, _ = sc.estimation.period.bounds(tz)
c1, c2, c3 = st.columns(3)
day = c1.date_input(
    "From (local date)", value=e0.tz_convert(tz or "UTC").date(), key=state.widget_key(PAGE, "d")
)
days = c2.number_input("Days", 1, 14, 2, key=state.widget_key(PAGE, "days"))
signal = c3.selectbox(
    "Heater signals",
    ["prbs", "steps", "0", "0.5", "1"],
    help="'prbs' and 'steps' are the training excitations; a number holds every heater at it.",
    key=state.widget_key(PAGE, "signal"),
)
if st.button("Simulate", type="primary", key=state.widget_key(PAGE, "run")):
    start = pd.Timestamp(day).tz_localize(tz or "UTC").tz_convert("UTC")
    end = start + pd.Timedelta(days=int(days))
    ui.start_job(
        "emulate", f"Simulating {int(days)} day(s)", steps.emulate, sc, cached.store(), start, end,
        signal, state.study_name(),
    )  # fmt: skip

job = ui.job_status("emulate")
if job is not None and job.status == "done":
    with ui.guard("showing the simulation"):
        frame = cached.dataset(int(job.result))
        t_unit, p_unit = ui.unit_pickers(PAGE)
        shown = [c for c in frame.columns if c.startswith(("TZon_", "PHea_", "PTot", "conHea_"))]
        st.plotly_chart(
            charts.timeseries(frame, shown, tz=tz, temp_unit=t_unit, power_unit=p_unit,
                              title="Emulator outputs", step_columns=[c for c in shown
                                                                      if c.startswith("conHea")]),
            width="stretch", key=state.widget_key(PAGE, "plot"),
        )  # fmt: skip
