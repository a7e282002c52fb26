"""Control: the problem, horizon and limits; open loop for a day or closed loop with progress."""

from __future__ import annotations

import json

import pandas as pd
import plotly.graph_objects as go
import streamlit as st

from app import cached, charts, results, state, steps, ui
from app import study as studies
from app import system as systems
from core.control import curves_from_kpis, equal_comfort, seeds_from_kpis, spread
from core.control.evaluation import study_defaults
from core.scenario import Scenario

PAGE = "control"
PROBLEMS = {
    "energy": "Least energy: use as little heating and cooling energy as comfort allows.",
    "cost": "Least cost: shift heating and cooling (pre-cooling) to cheap hours of the tariff.",
    "cost_demand": "Least cost with demand charges: also keep the billed peak power low.",
    "peak": "Least peak: keep the highest power draw as low as possible.",
}

def _tradeoff_figure(curves: pd.DataFrame, point) -> go.Figure:
    fig = go.Figure()
    names = {"mpc": "MPC (comfort weights)", "baseline": "thermostat (set-point offsets)"}
    for kind, label in names.items():
        part = curves[curves["controller"] == kind].sort_values("tdis_tot")
        text = [f"{kind} {s:g}" for s in part["setting"]]
        fig.add_trace(go.Scatter(x=part["tdis_tot"], y=part["cost_tot"], mode="lines+markers",
                                 name=label, text=text))  # fmt: skip
    if point.baseline_cost is not None:
        fig.add_trace(go.Scatter(x=[point.tdis, point.tdis], y=[point.cost, point.baseline_cost],
                                 mode="lines", name="saving at equal comfort",
                                 line={"dash": "dot"}))  # fmt: skip
    fig.update_layout(title="Savings-discomfort trade-off", xaxis_title="discomfort [K.h/zone]",
                      yaxis_title="cost [$/m2]")  # fmt: skip
    return fig


def _seed_figure(table: pd.DataFrame) -> go.Figure:
    fig = go.Figure()
    for hedge, row in table.iterrows():
        fig.add_trace(go.Scatter(
            x=[row["tdis_tot_median"]], y=[row["saving_pct_median"]], mode="markers",
            name=f"comfort margin {hedge:g} K at 24 h" if hedge else "no margin",
            error_x={"type": "data", "symmetric": False,
                     "array": [row["tdis_tot_p90"] - row["tdis_tot_median"]],
                     "arrayminus": [row["tdis_tot_median"] - row["tdis_tot_p10"]]},
            error_y={"type": "data", "symmetric": False,
                     "array": [row["saving_pct_p90"] - row["saving_pct_median"]],
                     "arrayminus": [row["saving_pct_median"] - row["saving_pct_p10"]]},
        ))  # fmt: skip
    fig.update_layout(title="Under forecast errors: median and 10-90 % range over seeds",
                      xaxis_title="discomfort [K.h/zone]",
                      yaxis_title="cost saving against the thermostat [%]")  # fmt: skip
    return fig


def _equal_comfort(run_id: int) -> None:
    """The trade-off curves and the seed spread of a run that has them (core computes)."""
    long = cached.kpis(run_id)
    run_sc = Scenario.from_json(cached.store().run_info(run_id)["scenario_json"])
    own = {"mpc": run_sc.control.comfort.soft_weight,
           "baseline": run_sc.control.baseline.options.get("offset", 0.5)}  # fmt: skip
    curves = curves_from_kpis(long, own)
    has_curves = (curves["controller"] == "baseline").sum() >= 2 and (
        curves["controller"] == "mpc"
    ).any()  # fmt: skip
    mine = curves[(curves["controller"] == "mpc") & (curves["setting"].isna()
                                                     | (curves["setting"] == own["mpc"]))]
    if has_curves and len(mine):
        st.markdown("**Savings at equal comfort**")
        point = equal_comfort(curves, float(mine["tdis_tot"].iloc[0]),
                              float(mine["cost_tot"].iloc[0]))  # fmt: skip
        (st.success if (point.saving_pct or point.bound_pct or 0) > 0 else st.warning)(
            point.sentence
        )
        st.plotly_chart(_tradeoff_figure(curves, point), width="stretch",
                        key=state.widget_key(PAGE, "tradeoff"))  # fmt: skip
    elif "baseline" in set(long["controller"]) if not long.empty else False:
        st.caption(
            "The saving above compares the controllers at unequal comfort. Tick *Also compare "
            "at equal comfort* before running to read the saving at equal discomfort."
        )
    seeds = seeds_from_kpis(long)
    if len(seeds):
        st.markdown("**Forecast uncertainty**")
        table = spread(seeds)
        st.plotly_chart(_seed_figure(table), width="stretch",
                        key=state.widget_key(PAGE, "seeds"))  # fmt: skip
        show = table.rename(columns=lambda c: c.replace("_", " "))
        st.dataframe(show, width="stretch")


MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


def _band_inputs(label: str, band, key: str, unit: str) -> tuple[float, float]:
    c1, c2 = st.columns(2)
    lo = c1.number_input(f"{label}: lower [{unit}]", value=float(band[0]), step=0.5,
                         key=state.widget_key(f"{PAGE}.season", f"{key}.lo"))  # fmt: skip
    hi = c2.number_input(f"{label}: upper [{unit}]", value=float(band[1]), step=0.5,
                         key=state.widget_key(f"{PAGE}.season", f"{key}.hi"))  # fmt: skip
    return lo, hi


def _seasons_ui() -> None:
    """Winter and summer comfort bands: the summer one in its months (cooling season)."""
    c = studies.scenario().control.comfort
    st.subheader("Comfort by season")
    st.caption(
        "The winter band holds all year unless a summer band is set; in the summer months the "
        "summer band holds (for the MPC, the thermostat and the KPIs). Occupied hours are those "
        "of **Building data**."
    )
    summer = c.summer
    shown = json.dumps(c.model_dump(mode="json"), sort_keys=True)
    names = ["winter.occ.lo", "winter.occ.hi", "winter.un.lo", "winter.un.hi", "summer.on",
             "summer.months", "summer.occ.lo", "summer.occ.hi", "summer.un.lo", "summer.un.hi"]
    state.refresh_widgets(f"{PAGE}.season", names, shown)
    with st.form(key=state.widget_key(PAGE, "seasons"), border=True):
        st.markdown("**Winter (heating season)**")
        w_occ = _band_inputs("Occupied", c.occupied, "winter.occ", c.unit)
        w_un = _band_inputs("Unoccupied", c.unoccupied, "winter.un", c.unit)
        st.markdown("**Summer (cooling season)**")
        on = st.checkbox("A summer band", value=summer is not None,
                         key=state.widget_key(f"{PAGE}.season", "summer.on"))  # fmt: skip
        from core.scenario.schema import SeasonBand

        band = summer or SeasonBand()
        months = st.multiselect(
            "Summer months", list(range(1, 13)), default=list(band.months),
            format_func=lambda m: MONTHS[m - 1], key=state.widget_key(f"{PAGE}.season", "summer.months"),
        )  # fmt: skip
        s_occ = _band_inputs("Summer occupied", band.occupied, "summer.occ", c.unit)
        s_un = _band_inputs("Summer unoccupied", band.unoccupied, "summer.un", c.unit)
        if st.form_submit_button("Apply the seasons"):
            with ui.guard("setting the comfort bands"):
                if (w_occ, w_un) != (tuple(c.occupied), tuple(c.unoccupied)):
                    studies.set_comfort(c.unit, w_occ, w_un, c.schedule, c.soft_weight,
                                        {z: v.model_dump() for z, v in c.zones.items()})  # fmt: skip
                studies.set_summer_comfort(months if on else None, s_occ, s_un)
                st.rerun()


st.title("Control")
if not ui.need_study():
    st.stop()

sc = studies.scenario()
tz = studies.site_tz()
ctl = sc.control

with st.form(key=state.widget_key(PAGE, "form"), border=True):
    st.subheader("Problem")
    kinds = list(PROBLEMS)
    problem = st.radio(
        "Objective", kinds, index=kinds.index(ctl.problem), format_func=lambda k: PROBLEMS[k],
        key=state.widget_key(PAGE, "problem"),
    )  # fmt: skip
    c1, c2, c3 = st.columns(3)
    horizon_h = c1.number_input("Horizon [h]", 0.0, None, ctl.horizon / 3600, step=1.0)
    step_min = c2.selectbox(
        "Step [min]", [5, 10, 15, 30, 60], index=[5, 10, 15, 30, 60].index(int(ctl.step / 60))
        if int(ctl.step / 60) in (5, 10, 15, 30, 60) else 2,
    )  # fmt: skip
    u_max = c3.number_input(
        "Heater limit, highest signal [1]", 0.0, 1.0, studies.heater_limit(), step=0.05,
        help="Equipment limit: the heaters' signal stays at or below this value (1 = full power).",
    )  # fmt: skip
    baseline = st.selectbox(
        "Baseline controller", ["thermostat", "none"],
        index=0 if ctl.baseline.kind == "thermostat" else 1,
        help="The thermostat heats to the lower comfort bound plus 0.5 K and cools zones "
        "with a cooling plant to the upper bound minus 0.5 K (PI control, at least 1 K apart; "
        "never both at once).",
    )  # fmt: skip
    period = ui.period_input(
        "Closed loop", *studies.period_days("control"), key=state.widget_key(PAGE, "period")
    )
    comfort = ctl.comfort
    st.caption(
        f"Comfort (set on **Building data**): {comfort.occupied[0]:g}-{comfort.occupied[1]:g} "
        f"{comfort.unit} occupied {comfort.schedule[0]:g}-{comfort.schedule[1]:g} h on "
        f"weekdays, {comfort.unoccupied[0]:g}-{comfort.unoccupied[1]:g} {comfort.unit} otherwise"
        + (f"; own set points for {', '.join(sorted(comfort.zones))}" if comfort.zones else "")
        + (
            f"; in {', '.join(MONTHS[m - 1] for m in comfort.summer.months)} "
            f"{comfort.summer.occupied[0]:g}-{comfort.summer.occupied[1]:g} {comfort.unit} "
            f"occupied, {comfort.summer.unoccupied[0]:g}-{comfort.summer.unoccupied[1]:g} "
            f"otherwise (summer)"
            if comfort.summer else ""
        )
        + ("; uploaded bounds where they have values" if comfort.source else "")
        + (
            f". Price of discomfort {comfort.soft_weight:g} {studies.weight_unit()}."
            if comfort.soft_weight
            else ". Hard comfort bounds (no price of discomfort set)."
        )
    )
    if st.form_submit_button("Apply the settings"):
        with ui.guard("setting the control problem"):
            studies.set_control(problem, horizon_h * 3600, step_min * 60, u_max, baseline, period)
            st.rerun()

_seasons_ui()

st.subheader("Run")
name = st.text_input(
    "Run name", value=f"{sc.name}: {ctl.problem} MPC", key=state.widget_key(PAGE, "name"),
    help="The run is saved in the store under this name (see **Compare**).",
)  # fmt: skip
c1, c2 = st.columns(2)
with c1:
    day = st.date_input(
        "Open-loop day (local date)", value=studies.period_days("control")[0],
        key=state.widget_key(PAGE, "day"),
    )  # fmt: skip
    if st.button("Run open loop for the day", key=state.widget_key(PAGE, "open")):
        with ui.guard("starting the open loop"):
            trained = results.last_training_run()
            if trained is None:
                st.warning(
                    "Train a model on the **Model** page first: the open loop plans with it."
                )
            else:
                start = pd.Timestamp(day).tz_localize(tz or "UTC").tz_convert("UTC")
                ui.start_job(
                    "control", f"Open loop: {name}", steps.open_loop, studies.scenario(),
                    cached.store(), trained, start, state.study_name(), name,
                )  # fmt: skip
with c2:
    st.caption(
        "The closed loop runs the whole study: it fits the model on the measured data, then "
        "runs MPC and the baseline on the fitted model (a recorded building cannot be driven)."
        if systems.is_measured_system()
        else "The closed loop runs the whole study: it emulates the training experiment, "
        "trains the model, then runs MPC and the baseline against the emulator over the period."
    )
    evaluate = st.checkbox(
        "Also compare at equal comfort and under forecast errors (slower)",
        value=bool(ctl.evaluation), key=state.widget_key(PAGE, "evaluate"),
        help="Runs MPC at other comfort weights and the thermostat at other set-point offsets "
        "(two trade-off curves, the saving read at equal discomfort), and MPC over 5 seeds of "
        "forecast errors with and without a comfort margin.",
    )  # fmt: skip
    if st.button("Run closed loop for the period", type="primary",
                 key=state.widget_key(PAGE, "closed")):  # fmt: skip
        with ui.guard("starting the closed loop"):
            run_sc = studies.scenario()
            if evaluate and not run_sc.control.evaluation:
                offset = run_sc.control.baseline.options.get("offset", 0.5)
                extra = study_defaults(run_sc.control.comfort.soft_weight, offset)
                run_sc = run_sc.with_changes({"control.evaluation": extra})
            elif not evaluate:
                run_sc = run_sc.with_changes({"control.evaluation": {}})
            ui.start_job(
                "control", f"Closed loop: {name}", steps.closed_loop, run_sc,
                cached.store(), state.study_name(), name,
            )  # fmt: skip

job = ui.job_status("control")
saved = results.control_runs()
if not saved:
    if job is None:
        st.info("No control run yet for this study.")
    st.stop()

st.subheader("Results")
run_id = st.selectbox(
    "Run",
    list(saved),
    format_func=lambda r: f"{r}: {saved[r]}",
    key=state.widget_key(PAGE, f"run.{next(iter(saved))}"),  # a new run shows first
)
with ui.guard("showing the control results"):
    info = results.run_summary(run_id)
    st.caption(f"Run {run_id}: **{info['name']}**, finished {info['finished']}.")
    t_unit, p_unit = ui.unit_pickers(PAGE)
    if "mpc" in info["series"]:
        frame = cached.series(run_id, "mpc")
        exo = cached.series(run_id, "exogenous") if "exogenous" in info["series"] else None
        if exo is not None:
            # prices and bounds are held: each stored value until the next, onto the fine record
            held = exo[[c for c in exo.columns if c not in frame.columns]]
            frame = frame.join(held.reindex(frame.index, method="ffill"), how="left")
        zones = studies.zones()
        temps = [f"TZon_{z}" for z in zones if f"TZon_{z}" in frame]
        band = [(f"TZonMin_{z}", f"TZonMax_{z}") for z in zones[:1] if f"TZonMin_{z}" in frame]
        st.plotly_chart(
            charts.timeseries(frame, temps, band=band, tz=tz, temp_unit=t_unit,
                              title="Zone temperatures and the comfort band (MPC)"),
            width="stretch", key=state.widget_key(PAGE, "fig13"),
        )  # fmt: skip
        powers = [c for c in frame.columns if c.startswith(("PHea_", "PCoo_"))]
        cooled = any(c.startswith("PCoo_") for c in powers)
        what = "Heating and cooling power" if cooled else "Heater power"
        st.plotly_chart(
            charts.timeseries(frame, [*powers, "price"], tz=tz, power_unit=p_unit,
                              title=f"{what} and energy price (MPC)",
                              step_columns=["price"]),
            width="stretch", key=state.widget_key(PAGE, "fig14"),
        )  # fmt: skip
        if "baseline" in info["series"]:
            base = cached.series(run_id, "baseline")
            both = pd.DataFrame({"MPC": frame.get("PTot"), "baseline": base.get("PTot")})
            st.plotly_chart(
                charts.overlay(both, "PTot", {}, tz=tz, power_unit=p_unit,
                               title="Total power: MPC and baseline"),
                width="stretch", key=state.widget_key(PAGE, "ptot"),
            )  # fmt: skip
    if "open_loop" in info["series"]:
        plan = cached.series(run_id, "open_loop")
        zones = studies.zones()
        temps = [f"TZon_{z}" for z in zones if f"TZon_{z}" in plan]
        band = [(f"TZonMin_{z}", f"TZonMax_{z}") for z in zones[:1] if f"TZonMin_{z}" in plan]
        st.plotly_chart(
            charts.timeseries(plan, temps, band=band, tz=tz, temp_unit=t_unit,
                              title="Open-loop plan: predicted zone temperatures"),
            width="stretch", key=state.widget_key(PAGE, "plan_t"),
        )  # fmt: skip
        controls = [c for c in plan.columns
                    if c.startswith(("conHea_", "PHea_", "conCoo_", "PCoo_"))]  # fmt: skip
        cooled = any(c.startswith(("conCoo_", "PCoo_")) for c in controls)
        st.plotly_chart(
            charts.timeseries(plan, [*controls, "price"], tz=tz, power_unit=p_unit,
                              title="Open-loop plan: " + ("heating, cooling and price" if cooled
                                                          else "heaters and price"),
                              step_columns=[*controls, "price"]),
            width="stretch", key=state.widget_key(PAGE, "plan_u"),
        )  # fmt: skip
    notes = results.run_notes(run_id)
    if notes:
        st.markdown("**Notes on this run**")
        st.markdown("\n".join(f"- {n}" for n in notes))
    kpis = results.kpi_table(run_id)
    if kpis is not None:
        st.markdown("**KPIs (BOPTEST definitions)**")
        st.dataframe(kpis, width="stretch")
        found = results.summary(run_id)
        if found:
            sentence, good = found
            (st.success if good else st.warning)(sentence)
    _equal_comfort(run_id)

