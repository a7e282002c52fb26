"""Building data: internal loads, measured data, prices, comfort; each with a preview plot."""

from __future__ import annotations

import pandas as pd
import streamlit as st

from app import cached, charts, mapping, state, ui
from app import study as studies
from app import system as systems
from app.zones import floor_area_ui
from core.errors import ScenarioError

PAGE = "building"

st.title("Building data")
if not ui.need_study():
    st.stop()

sc = studies.scenario()
zones = studies.zones()
tz = studies.site_tz()
t_unit, p_unit = ui.unit_pickers(PAGE)
week = studies.preview_span(days=7)

loads_tab, measured_tab, prices_tab, comfort_tab = st.tabs(
    ["Internal loads", "Measured data", "Prices", "Comfort"]
)

with loads_tab:
    st.caption(
        "Heat from people, lights and plugs in each zone. Build it from a weekday office "
        "schedule, or upload a CSV of gains per zone."
    )
    how = st.radio(
        "Internal loads",
        ["Office schedule", "Upload a CSV"],
        index=1 if sc.loads.kind == "source" else 0,  # what the runs use now
        horizontal=True,
        key=state.widget_key(PAGE, "loads_how"),
    )
    if sc.loads.kind == "source":
        src = sc.sources.get(sc.loads.source or "")
        label = (src.original_name or src.path) if src is not None else sc.loads.source
        st.caption(f"The runs use the uploaded gains ({label}).")
    elif sc.loads.kind == "none":
        st.caption("The runs use no internal gains; the office schedule below would add them.")
    if how == "Office schedule" and not zones:
        st.info(
            "The study has no zones yet: they come from the measured data (next tab), the FMU "
            "(**Emulator**) or **Model** > Zones. The office schedule needs them.",
            icon=":material/info:",
        )
    elif how == "Office schedule" and set(zones) - set(sc.loads.zone_areas):
        st.caption("The office schedule is per floor area: give the building's first.")
        floor_area_ui(PAGE)
    elif how == "Office schedule":
        areas = pd.DataFrame(
            {"zone": list(zones), "area [m2]": [sc.loads.zone_areas.get(z) for z in zones]}
        )
        with st.form(key=state.widget_key(PAGE, "loads_form"), border=False):
            edited = st.data_editor(
                areas, hide_index=True, disabled=["zone"], key=state.widget_key(PAGE, "areas")
            )
            c1, c2, c3, c4 = st.columns(4)
            peak = c1.number_input("Peak gain [W/m2]", 0.0, None, float(sc.loads.peak_w_m2))
            conv = c2.number_input("Convective share [1]", 0.0, 1.0, float(sc.loads.split[0]))
            rad = c3.number_input("Radiative share [1]", 0.0, 1.0, float(sc.loads.split[1]))
            lat = c4.number_input("Latent share [1]", 0.0, 1.0, float(sc.loads.split[2]))
            if st.form_submit_button("Apply the office schedule"):
                with ui.guard("setting the internal loads"):
                    studies.set_office_loads(
                        dict(zip(edited["zone"], edited["area [m2]"], strict=True)),
                        peak,
                        (conv, rad, lat),
                    )
                    st.rerun()
        with ui.guard("building the internal loads"):
            gains = cached.office_loads(week, studies.scenario().loads.model_dump_json(), tz)
            st.plotly_chart(
                charts.timeseries(
                    gains,
                    tz=tz,
                    temp_unit=t_unit,
                    power_unit=p_unit,
                    title="Internal gains, first week",
                    step_columns=gains.columns,
                ),
                width="stretch",
                key=state.widget_key(PAGE, "loads_plot"),
            )
    else:
        got = mapping.mapped_csv_ui(
            PAGE, "loads_csv", "Upload internal gains (CSV)",
            "CSV with a time column and gains per zone", zones=zones, site=studies.site(),
            kinds=("gains",), what="loads CSV", map_key="loads",
            kept=mapping.kept_source(sc, "loads", studies.source_sha),
        )  # fmt: skip
        if got is not None:
            st.plotly_chart(
                charts.timeseries(got.frame, tz=tz, temp_unit=t_unit, power_unit=p_unit),
                width="stretch",
                key=state.widget_key(PAGE, "loads_csv_plot"),
            )
            if st.button("Use these loads", key=state.widget_key(PAGE, "use_loads")):
                studies.set_source_loads(got.sha, got.name, got.mapping)
                st.rerun()

with measured_tab:
    st.caption(
        "Recorded zone temperatures, heater powers or meter data of the building. Map each "
        "column to a variable and its unit; the issues found are listed below the table."
    )
    got = mapping.mapped_csv_ui(
        PAGE, "measured_csv", "Upload measured data (CSV)", "CSV with a time column",
        zones=zones, site=studies.site(), kinds=("zone", "system", "control", "weather"),
        what="measured data", map_key="measured",
        kept=mapping.kept_source(sc, studies.MEASURED_SOURCE, studies.source_sha),
    )  # fmt: skip
    if got is not None:
        st.metric("Rows read", f"{len(got.frame):,}")
        st.plotly_chart(
            charts.timeseries(
                got.frame, tz=tz, temp_unit=t_unit, power_unit=p_unit, title="Measured data"
            ),
            width="stretch",
            key=state.widget_key(PAGE, "measured_plot"),
        )
        if st.button(
            "Keep as the study's measured data", key=state.widget_key(PAGE, "use_measured")
        ):
            with ui.guard("keeping the measured data"):
                # the zones, the periods and the heater capacities default from these data
                studies.set_measured(
                    got.sha, got.name, got.mapping,
                    span=(got.frame.index[0], got.frame.index[-1]), frame=got.frame,
                )  # fmt: skip
                st.toast("Measured data kept with the study.")
                st.rerun()
    kept = studies.measured_label()
    if kept:
        st.caption(f"Kept with the study: {kept}")
        if systems.is_measured_system():
            st.info(
                "These measured data are the study's system: the model is fitted on them and "
                "the closed loops run on the fitted model (see **Emulator**).",
                icon=":material/check:",
            )
        else:
            st.info(
                "Not used by the runs yet: the study's system is an emulator. To fit the model "
                "on these data instead, pick 'Use measured data instead of an FMU' on the "
                "**Emulator** page.",
                icon=":material/info:",
            )

with prices_tab:
    prices = sc.control.prices
    with st.expander("Upload a price series (CSV)", expanded=studies.price_label() is not None):
        got = mapping.mapped_csv_ui(
            PAGE, "prices_csv", "Upload energy prices (CSV)",
            "CSV with a time column and a price column (e.g. cents/kWh)", zones=zones,
            site=studies.site(), kinds=("price",), what="price CSV", map_key="prices",
            kept=mapping.kept_source(sc, studies.PRICE_SOURCE, studies.source_sha),
        )  # fmt: skip
        if got is not None:
            st.plotly_chart(
                charts.timeseries(got.frame, tz=tz, title="Uploaded prices",
                                  step_columns=got.frame.columns),
                width="stretch", key=state.widget_key(PAGE, "prices_csv_plot"),
            )  # fmt: skip
            if st.button("Keep these prices with the study",
                         key=state.widget_key(PAGE, "use_prices")):  # fmt: skip
                studies.set_price_source(got.sha, got.name, got.mapping)
                st.toast("Price series kept with the study.")
                st.rerun()
        kept = studies.price_label()
        if kept:
            st.caption(f"Kept with the study: {kept}.")
    if studies.price_label():
        options = [f"the uploaded series ({studies.price_label()})", "the tariff below"]
        picked = st.radio(
            "Energy price of the runs", options, index=0 if studies.uses_price_source() else 1,
            horizontal=True, key=state.widget_key(PAGE, "price_from"),
            help="Where the uploaded series has no value (before its first or after its last "
            "stamp), the tariff fills in; the run's notes say where.",
        )  # fmt: skip
        if (picked == options[0]) != studies.uses_price_source():
            with ui.guard("switching the energy price"):
                studies.use_price_source(picked == options[0])
                st.rerun()
    st.caption(
        "A time-of-use tariff: a base price, windows (local clock hours) where it is "
        "multiplied, and optional demand charges on the peak power in a daily window."
    )
    with st.form(key=state.widget_key(PAGE, "prices_form"), border=False):
        c1, c2, c3 = st.columns(3)
        base = c1.number_input(
            "Base price", 0.0, None, None if prices is None else float(prices.base),
            format="%.4f", placeholder="e.g. 0.12",
        )  # fmt: skip
        unit = c2.selectbox(
            "Unit", ["$/kWh", "cents/kWh"],
            index=0 if prices is None or prices.unit == "$/kWh" else 1,
        )  # fmt: skip
        weekdays = c3.checkbox("Windows on weekdays only", bool(prices and prices.weekdays_only))
        windows = st.data_editor(
            pd.DataFrame(
                (prices.windows if prices else None) or [],
                columns=["start [h]", "end [h]", "factor [1]"],
            ),
            num_rows="dynamic",
            hide_index=True,
            key=state.widget_key(PAGE, "windows"),
        )
        st.markdown("Demand charges")
        demand = st.data_editor(
            pd.DataFrame(
                [(d.price, d.start_hour, d.end_hour) for d in (prices.demand_charges
                                                                 if prices else [])],
                columns=["price [$/kW]", "start [h]", "end [h]"],
            ),
            num_rows="dynamic",
            hide_index=True,
            key=state.widget_key(PAGE, "demand"),
        )
        if st.form_submit_button("Apply the tariff"):
            with ui.guard("setting the tariff"):
                if base is None:
                    raise ScenarioError("Building data > Prices: type the base price first.")
                studies.set_prices(base, unit, weekdays, windows.dropna(), demand.dropna())
                st.rerun()
    now = studies.scenario()
    if now.control.prices is None:
        st.caption(
            "No energy price yet: the least-energy and least-peak problems need none; the "
            "cost problems and the cost KPI need a tariff or an uploaded series."
        )
    else:
        with ui.guard("building the price series"):
            price, notes = cached.price_used(
                week, now.to_json(), studies.source_keys(now.control.prices.source)
            )
            used = (f"uploaded series {studies.price_label()}" if now.control.prices.source
                    else "tariff")  # fmt: skip
            st.plotly_chart(
                charts.timeseries(
                    price, tz=tz, title=f"Energy price the runs use ({used}), first week",
                    step_columns=["price"],
                ),
                width="stretch",
                key=state.widget_key(PAGE, "price_plot"),
            )  # fmt: skip
            for note in notes:
                st.caption(f"The runs use the {note}.")
            if now.control.prices.demand_charges:
                st.caption(
                    "Demand charges: "
                    + "; ".join(
                        f"{d.price:g} {d.unit} on the peak between {d.start_hour:g} h and "
                        f"{d.end_hour:g} h"
                        for d in now.control.prices.demand_charges
                    )
                )

with comfort_tab:
    comfort = sc.control.comfort
    st.caption(
        "The band each zone's air temperature must stay in: one band when occupied (weekdays "
        "in the schedule hours, local time), a wider one when not."
    )
    with st.form(key=state.widget_key(PAGE, "comfort_form"), border=False):
        unit = st.segmented_control("Unit", ["degC", "degF"], default=comfort.unit)
        c1, c2, c3, c4 = st.columns(4)
        occ_lo = c1.number_input("Occupied, lowest", value=float(comfort.occupied[0]))
        occ_hi = c2.number_input("Occupied, highest", value=float(comfort.occupied[1]))
        un_lo = c3.number_input("Unoccupied, lowest", value=float(comfort.unoccupied[0]))
        un_hi = c4.number_input("Unoccupied, highest", value=float(comfort.unoccupied[1]))
        c5, c6, c7 = st.columns(3)
        h0 = c5.number_input("Occupied from [h]", 0.0, 24.0, float(comfort.schedule[0]))
        h1 = c6.number_input("Occupied until [h]", 0.0, 24.0, float(comfort.schedule[1]))
        weight_unit = studies.weight_unit()
        soft = c7.number_input(
            f"Price of discomfort [{weight_unit}]", 0.0, value=comfort.soft_weight,
            placeholder="empty = hard bounds", key=state.widget_key(PAGE, "soft_weight"),
            help=f"What one kelvin-hour outside the band costs in the objective's unit "
            f"({weight_unit} for the '{sc.control.problem}' problem set on **Control**). "
            "3.6 is a sensible start: an hour 1 K too cold weighs as much as $3.60 of energy "
            "(or 3.6 kWh, or 3.6 kW of peak). Larger keeps comfort tighter; 0 or empty makes "
            "the band hard bounds, which an optimiser may find infeasible.",
        )  # fmt: skip
        st.markdown("Per-zone set points (empty: the band above)")
        own_bands = {}
        for z in zones:
            own = comfort.zones.get(z)
            occ = own.occupied if own and own.occupied else (None, None)
            unocc = own.unoccupied if own and own.unoccupied else (None, None)
            cols = st.columns([1, 2, 2, 2, 2], vertical_alignment="center")
            cols[0].markdown(f"`{z}`")
            vals = [
                col.number_input(f"{label}, {z}", value=v, key=state.widget_key(PAGE, f"{z}.{i}"))
                for i, (col, label, v) in enumerate(zip(
                    cols[1:], ["Occupied, lowest", "Occupied, highest", "Unoccupied, lowest",
                               "Unoccupied, highest"], [*occ, *unocc], strict=True))
            ]  # fmt: skip
            own_bands[z] = {"occupied": vals[:2], "unoccupied": vals[2:]}
        if st.form_submit_button("Apply the comfort band"):
            with ui.guard("setting the comfort band"):
                zoned = {}
                for z, parts in own_bands.items():
                    zoned[z] = {}
                    for which, (lo, hi) in parts.items():
                        if (lo is None) != (hi is None):
                            raise ScenarioError(
                                f"Zone {z}, {which}: give both the lowest and the highest "
                                "temperature, or neither (then the band above applies)."
                            )
                        zoned[z][which] = None if lo is None else (lo, hi)
                studies.set_comfort(
                    unit or comfort.unit, (occ_lo, occ_hi), (un_lo, un_hi), (h0, h1),
                    soft or None, zoned,
                )  # fmt: skip
                st.rerun()
    if not zones:
        st.caption("The band is drawn per zone once the study has zones.")
    else:
        with ui.guard("building the comfort band"):
            now = studies.scenario()
            band, notes = cached.band_used(
                week, now.to_json(), studies.source_keys(now.control.comfort.source)
            )
            shown = st.selectbox("Zone shown", zones, key=state.widget_key(PAGE, "band_zone"))
            st.plotly_chart(
                charts.timeseries(
                    band,
                    [],
                    band=[(f"TZonMin_{shown}", f"TZonMax_{shown}")],
                    tz=tz,
                    temp_unit=t_unit,
                    title=f"Comfort band of zone {shown}",
                ),
                width="stretch",
                key=state.widget_key(PAGE, "comfort_plot"),
            )
            own = sorted(z for z in now.control.comfort.zones)
            st.caption(
                "Every zone has the band above."
                if not own
                else f"Own set points: {', '.join(own)}; the other zones have the band above."
            )
            for note in notes:
                st.caption(f"The runs use the {note}.")
    with st.expander("Upload constraints (CSV)", expanded=studies.constraints_label() is not None):
        got = mapping.mapped_csv_ui(
            PAGE, "constraints_csv", "Upload comfort bounds per zone (CSV)",
            "CSV with a time column and TZonMin_<zone> / TZonMax_<zone>", zones=zones,
            site=studies.site(), kinds=("constraint",), what="constraints CSV",
            map_key="constraints",
            kept=mapping.kept_source(sc, studies.CONSTRAINTS_SOURCE, studies.source_sha),
        )  # fmt: skip
        if got is not None:
            frame = got.frame
            pairs = [(f"TZonMin_{z}", f"TZonMax_{z}") for z in zones
                     if f"TZonMin_{z}" in frame and f"TZonMax_{z}" in frame]  # fmt: skip
            st.plotly_chart(
                charts.timeseries(frame, [c for c in frame.columns
                                          if c not in {x for p in pairs for x in p}],
                                  band=pairs[:1], tz=tz, temp_unit=t_unit,
                                  title="Uploaded constraints"),
                width="stretch", key=state.widget_key(PAGE, "constraints_plot"),
            )  # fmt: skip
            if st.button("Keep these constraints with the study",
                         key=state.widget_key(PAGE, "use_constraints")):  # fmt: skip
                studies.set_constraints_source(got.sha, got.name, got.mapping)
                st.toast("Constraints kept with the study.")
                st.rerun()
        kept = studies.constraints_label()
        if kept:
            on = st.toggle(
                f"Bound comfort with {kept} where it has values", studies.uses_constraints_source(),
                key=state.widget_key(PAGE, "bounds_on"),
                help="The uploaded bounds replace the set points of the zones they name, for "
                "the MPC, the baseline and the discomfort KPI; elsewhere the set points apply.",
            )  # fmt: skip
            if on != studies.uses_constraints_source():
                with ui.guard("switching the uploaded bounds"):
                    studies.use_constraints_source(on)
                    st.rerun()
