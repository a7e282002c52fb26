"""Model: an RC template, its zones and parameters, training and validation with a verdict."""

from __future__ import annotations

import streamlit as st

from app import cached, charts, results, state, steps, ui
from app import study as studies
from app.plants import plants_ui
from app.views.modelica import TITLE as MODELICA_TITLE
from app.views.modelica import modelica_ui
from app.zones import zones_ui
from core.models import TEMPLATES
from core.variables import plain_label, zone_label

ONE_ZONE = ("1R1C", "2R2C", "envelope")

PAGE = "model"

st.title("Model")
if not ui.need_study():
    st.stop()

tz = studies.site_tz()

zones_ui(PAGE)
if studies.scenario().model.template != "modelica":  # a Modelica model brings its own plants
    plants_ui(PAGE)
sc = studies.scenario()
zones = list(studies.zones())

st.subheader("Template")
names = [*TEMPLATES, "modelica"]  # the templates, or the user's own Modelica model
pick = st.selectbox(
    "RC template",
    names,
    index=names.index(sc.model.template) if sc.model.template in names else 0,
    format_func=lambda n: MODELICA_TITLE if n == "modelica" else f"{n}: {TEMPLATES[n].title}",
    key=state.widget_key(PAGE, "template"),
)
if pick == "modelica":
    if not modelica_ui(PAGE):
        st.stop()
    sc = studies.scenario()
else:
    template = TEMPLATES[pick]
    st.markdown(f"**When to use it.** {template.when_to_use}")
    st.code(template.diagram, language=None)
    st.caption(f"Options: {template.options}")

if not zones:
    st.stop()  # the sentence above says where the zones come from
if pick in ONE_ZONE:
    # the widget starts from the study's own choice: Streamlit forgets a page's widgets when the
    # user leaves it, and a default here would rewrite the study on the next visit
    current = sc.model.options.get("zone") if pick == sc.model.template else zones[0]
    model_zones = [
        st.selectbox(
            "Zone",
            zones,
            index=zones.index(current) if current in zones else 0,
            format_func=zone_label,
            key=state.widget_key(PAGE, "zone"),
        )
    ]
else:
    model_zones = zones
    with ui.guard("listing the model's zones"):
        if pick == sc.model.template:
            model_zones = studies.model_zones()
        st.caption("Zones: " + ", ".join(zone_label(z) for z in model_zones) + ".")

if pick != "modelica" and (pick != sc.model.template or (
    pick in ONE_ZONE and [sc.model.options.get("zone")] != model_zones
)):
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
                    temp_unit=t_unit, power_unit=p_unit, title=f"Validation: {plain_label(out)}",
                ),
                width="stretch", key=state.widget_key(PAGE, f"mvp.{out}"),
            )  # fmt: skip
elif job is None:
    st.info("No trained model yet: set the periods and press **Train the model**.")
