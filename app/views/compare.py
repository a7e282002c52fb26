"""Compare: saved runs (filter, sort, delete), KPIs side by side, overlays, differing settings,
export and re-run."""

from __future__ import annotations

import io

import streamlit as st

from app import cached, charts, state, steps, ui
from app import study as studies
from core.errors import ScenarioError
from core.variables import label_with_code, plain_label

PAGE = "compare"

st.title("Compare")

runs = cached.runs()
if runs.empty:
    st.info("No run is saved yet: run a closed loop on the **Control** page and save it.")
    st.stop()

c1, c2, c3 = st.columns([2, 1, 1])
text = c1.text_input(
    "Filter by name", placeholder="part of a run name", key=state.widget_key(PAGE, "q")
)
projects = sorted(runs["project"].dropna().unique())
study_pick = c2.multiselect("Study", projects, key=state.widget_key(PAGE, "proj"))
status_pick = c3.multiselect(
    "Status", sorted(runs["status"].unique()), key=state.widget_key(PAGE, "status")
)
shown = runs
if text:
    shown = shown[shown["name"].str.contains(text, case=False, regex=False)]
if study_pick:
    shown = shown[shown["project"].isin(study_pick)]
if status_pick:
    shown = shown[shown["status"].isin(status_pick)]
cols = [c for c in ("run_id", "name", "project", "status", "started_at", "finished_at", "error")
        if c in shown.columns]  # fmt: skip
st.caption("Click a column header to sort.")
st.dataframe(shown[cols], hide_index=True, width="stretch", key=state.widget_key(PAGE, "table"))


def _label(run_id: int) -> str:
    row = runs[runs["run_id"] == run_id].iloc[0]
    return f"{run_id}: {row['name']}"


def _metric_label(name: str) -> str:
    """``TZon_zone-1/RMSE`` -> ``Zone air temperature (zone 1): RMSE``."""
    output, sep, metric = str(name).rpartition("/")
    return f"{plain_label(output)}: {metric}" if sep else str(name)


ids = [int(r) for r in shown["run_id"]]
with st.expander("Delete runs"):
    doomed = st.multiselect("Runs to delete", ids, format_func=_label,
                            key=state.widget_key(PAGE, "del"))  # fmt: skip
    sure = st.checkbox("Yes, delete them for good", key=state.widget_key(PAGE, "sure"))
    if st.button("Delete", disabled=not (doomed and sure), key=state.widget_key(PAGE, "delete")):
        with ui.guard("deleting runs"):
            for run_id in doomed:
                cached.store().delete_run(int(run_id))
            state.flash(f"Deleted {len(doomed)} run(s).")
            st.rerun()

succeeded = [i for i in ids if runs.loc[runs["run_id"] == i, "status"].iloc[0] == "succeeded"]
picked = st.multiselect(
    "Runs to compare", succeeded, default=succeeded[-2:] if len(succeeded) >= 2 else succeeded,
    format_func=_label, key=state.widget_key(PAGE, "pick"),
)  # fmt: skip
if not picked:
    st.info("Pick one or more runs to compare.")
    st.stop()

with ui.guard("comparing the runs"):
    comparison = cached.comparison(tuple(int(p) for p in picked))
    table = comparison.table
    labels = {rid: _label(rid) for rid in picked}

    st.subheader("KPIs side by side")
    kpi = table[table["section"] == "kpi"].copy()
    kpi.insert(0, "KPI", [plain_label(n) for n in kpi["name"]])
    kpi = kpi.rename(columns={"name": "code"}).set_index(["KPI", "unit"])[[*picked, "code"]]
    st.dataframe(kpi.rename(columns=labels), width="stretch")
    metric = table[table["section"] == "metric"].copy()
    metric["name"] = [_metric_label(n) for n in metric["name"]]
    metric = metric.set_index("name")[list(picked)]
    if not metric.empty:
        st.markdown("**Validation metrics**")
        st.dataframe(metric.rename(columns=labels), width="stretch")

    st.subheader("Settings")
    only_diff = st.toggle("Only the settings that differ", True, key=state.widget_key(PAGE, "d"))
    settings = table[table["section"] == "setting"]
    differing = settings.loc[settings["differs"], "name"].tolist()
    st.markdown("Settings that differ: " + (", ".join(f"`{n}`" for n in differing) or "none"))
    if only_diff:
        settings = settings[settings["differs"]]
    view = settings.set_index("name")[[*picked, "differs"]].rename(columns=labels)
    view = view.astype({c: str for c in view.columns if c != "differs"})
    st.dataframe(
        view.style.apply(
            lambda row: (
                ["background-color: rgba(255, 193, 7, 0.35)" if row["differs"] else ""] * len(row)
            ),
            axis=1,
        ),
        width="stretch",
    )

    st.subheader("Overlay")
    series = comparison.series
    if series.empty:
        st.caption("These runs have no time series.")
    else:
        names = list(dict.fromkeys(series.columns.get_level_values("series")))
        c1, c2 = st.columns(2)
        which = c1.selectbox(
            "Series", names, index=names.index("mpc") if "mpc" in names else 0,
            key=state.widget_key(PAGE, "series"),
        )  # fmt: skip
        variables = list(dict.fromkeys(series[which].columns.get_level_values("variable")))
        default = [v for v in variables if v.startswith("TZon_")][:1] or variables[:1]
        chosen = c2.multiselect(
            "Variables", variables, default=default, format_func=label_with_code,
            key=state.widget_key(PAGE, "vars"),
        )  # fmt: skip
        t_unit, p_unit = ui.unit_pickers(PAGE)
        for var in chosen:
            frame = comparison.overlay(var, which)
            st.plotly_chart(
                charts.overlay(frame, var, labels, tz=studies.site_tz_or_none(),
                               temp_unit=t_unit, power_unit=p_unit, title=f"{plain_label(var)} ({which})"),
                width="stretch", key=state.widget_key(PAGE, f"ov.{which}.{var}"),
            )  # fmt: skip

    st.subheader("Export and re-run")
    one = st.selectbox("Run", list(picked), format_func=_label, key=state.widget_key(PAGE, "one"))
    info = cached.store().run_info(int(one))
    names = cached.store().series_names(int(one))
    c1, c2, c3 = st.columns(3)
    if names:
        part = c1.selectbox("Series to export", names, key=state.widget_key(PAGE, "exp"))
        frame = cached.series(int(one), part)
        c1.download_button(
            "Download CSV", frame.to_csv().encode(), f"run{one}_{part}.csv", "text/csv",
            key=state.widget_key(PAGE, "csv"),
        )  # fmt: skip
        buf = io.BytesIO()
        frame.to_parquet(buf)
        c2.download_button(
            "Download Parquet", buf.getvalue(), f"run{one}_{part}.parquet",
            "application/octet-stream", key=state.widget_key(PAGE, "parquet"),
        )  # fmt: skip
    c3.download_button(
        "Download Scenario JSON", info["scenario_json"].encode(), f"run{one}_scenario.json",
        "application/json", key=state.widget_key(PAGE, "json"),
    )  # fmt: skip
    if st.button("Re-run this scenario", key=state.widget_key(PAGE, "rerun")):
        from core.scenario import Scenario

        if info.get("kind") == steps.TRAINING:
            raise ScenarioError("A training run is re-run from the **Model** page.")
        scenario = Scenario.from_json(info["scenario_json"], source=f"run {one}")
        ui.start_job(
            "rerun", f"Re-running {info['name']}", steps.closed_loop, scenario, cached.store(),
            info.get("project") or scenario.name, f"{info['name']} (re-run)",
        )  # fmt: skip
    ui.job_status("rerun")
