"""Model: an RC template, its zones and parameters, training and validation with a verdict."""

from __future__ import annotations

import streamlit as st

from app import cached, charts, results, state, steps, ui
from app import study as studies
from core.models import TEMPLATES

PAGE = "model"

st.title("Model")
if not ui.need_study():
    st.stop()

sc = studies.scenario()
tz = studies.site_tz()

st.subheader("Template")
names = list(TEMPLATES)
pick = st.selectbox(
    "RC template",
    names,
    index=names.index(sc.model.template) if sc.model.template in names else 0,
    format_func=lambda n: f"{n}: {TEMPLATES[n].title}",
    key=state.widget_key(PAGE, "template"),
)
template = TEMPLATES[pick]
st.markdown(f"**When to use it.** {template.when_to_use}")
st.code(template.diagram, language=None)
st.caption(f"Options: {template.options}")

zones = studies.zones()
if pick == "lbnl71t":
    model_zones = ["wes", "hal", "eas"]
    st.caption("Zones: wes, hal, eas (fixed by this template).")
elif pick == "multizone":
    # the widgets start from the study's own choice: Streamlit forgets a page's widgets when the
    # user leaves it, and a default here would rewrite the study on the next visit
    chosen = [z for z in studies.model_zones() if z in zones] or list(zones)
    model_zones = st.multiselect(
        "Zones", zones, default=chosen, key=state.widget_key(PAGE, "zones")
    )
else:
    current = studies.model_zones()[0] if pick == sc.model.template else zones[0]
    model_zones = [
        st.selectbox(
            "Zone",
            zones,
            index=zones.index(current) if current in zones else 0,
            key=state.widget_key(PAGE, "zone"),
        )
    ]

if pick != sc.model.template or studies.model_zones() != list(model_zones):
    with ui.guard("switching the template"):
        studies.set_template(pick, model_zones)
        st.rerun()

st.subheader("Parameters")
st.caption("Initial guesses and bounds used by the estimator; 'Free' ones are fitted. Base units.")
table = None
with ui.guard("building the parameter table"):
    table = studies.parameter_table()
if table is not None:
    edited = st.data_editor(
        table,
        disabled=["Unit", "Description"],
        width="stretch",
        key=state.widget_key(PAGE, f"params.{pick}"),
        column_config={
            "Value": st.column_config.NumberColumn("Guess", format="%.4g"),
            "Minimum": st.column_config.NumberColumn(format="%.4g"),
            "Maximum": st.column_config.NumberColumn(format="%.4g"),
        },
    )

st.subheader("Periods")
train_period = ui.period_input(
    "Training", *studies.period_days("estimation"), key=state.widget_key(PAGE, "train")
)
val_period = ui.period_input(
    "Validation", *studies.period_days("validation"), key=state.widget_key(PAGE, "val")
)

if st.button("Train the model", type="primary", key=state.widget_key(PAGE, "run")):
    with ui.guard("preparing the training"):
        if table is not None:
            studies.set_parameters(edited, table)
        studies.set_periods(train_period, val_period)
        ui.start_job(
            "train", "Training the model", steps.train, studies.scenario(), cached.store(),
            state.study_name(),
        )  # fmt: skip

job = ui.job_status("train")
run_id = results.last_training_run()
if run_id is not None:
    st.subheader("Results")
    with ui.guard("showing the training results"):
        from core.models import verdict

        metrics = cached.metrics(run_id)
        wide = metrics.pivot(index="output", columns="metric", values="value")
        judged = verdict(wide)
        (st.success if judged.passed else st.warning)(judged.sentence)
        notes = results.run_notes(run_id)
        if notes:
            st.markdown("**Notes on this training**")
            st.markdown("\n".join(f"- {n}" for n in notes))
        show = wide[[c for c in ("RMSE", "CVRMSE", "NMBE", "RMSE_24h") if c in wide]]
        st.dataframe(
            show.rename(columns={"RMSE": "RMSE [K]", "CVRMSE": "CV(RMSE) [%]", "NMBE": "NMBE [%]",
                                 "RMSE_24h": "RMSE 24 h ahead [K]"}),
            width="stretch",
        )  # fmt: skip
        params = cached.parameters(run_id)
        st.markdown("**Fitted parameters**")
        st.dataframe(params[["Value", "Minimum", "Maximum", "Free", "Unit"]], width="stretch")
        t_unit, p_unit = ui.unit_pickers(PAGE)
        measured = cached.series(run_id, "validation_measured")
        predicted = cached.series(run_id, "validation_predicted")
        for out in measured.columns:
            st.plotly_chart(
                charts.measured_vs_predicted(
                    measured[out].rename(out), predicted[out].rename(out), tz=tz,
                    temp_unit=t_unit, power_unit=p_unit, title=f"Validation: {out}",
                ),
                width="stretch", key=state.widget_key(PAGE, f"mvp.{out}"),
            )  # fmt: skip
elif job is None:
    st.info("No trained model yet: set the periods and press **Train the model**.")
