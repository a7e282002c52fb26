"""Zones and model properties: the study's zones and, per zone, what the RC model builder knows
(floor area, exterior facades and their windows, neighbours, heater capacity), each value with
where it came from. Every change goes through ``core.scenario.edit`` (via :mod:`app.study`)."""

from __future__ import annotations

import json

import streamlit as st

from app import state, ui
from app import study as studies
from core.variables import zone_label

#: Orientation codes of the model builder and how the page says them.
FACADES = {"Nor": "North", "Eas": "East", "Sou": "South", "Wes": "West"}
NOT_DESCRIBED = "not described (outside walls, no windows)"
INTERIOR = "interior (no outside wall)"
FACADES_BELOW = "the facades picked here"


def _where(prov: dict[str, str], path: str, default: str) -> str:
    return prov.get(path, default)


def zone_list_ui(page: str) -> None:
    """The study's zone names: one line, comma-separated; a change renames or adds zones."""
    current = list(studies.zones())
    with st.form(key=state.widget_key(page, "zones_form"), border=False):
        typed = st.text_input(
            "Zones (comma-separated)",
            ", ".join(current),
            key=state.widget_key(page, "zone_names"),
            help="Names of letters, digits, '-' or '_' (1 to 50 zones). They come from the "
            "mapped columns of the measured data or from the FMU; a zone dropped here loses "
            "its properties and set points.",
        )
        if st.form_submit_button("Set the zones"):
            with ui.guard("setting the zones"):
                wanted = [z.strip() for z in typed.split(",") if z.strip()]
                if wanted != current:
                    studies.set_zones(wanted)
                    st.rerun()


def floor_area_ui(page: str) -> None:
    """The building's floor area once, split evenly over the zones."""
    sc = studies.scenario()
    total = sum(sc.loads.zone_areas.values()) or None
    c1, c2 = st.columns([2, 1], vertical_alignment="bottom")
    area = c1.number_input(
        "Floor area of the building [m2]", min_value=0.0, value=total, step=10.0,
        placeholder="e.g. 400", key=state.widget_key(page, "total_area"),
        help="Split evenly over the zones; change a zone's own area below. The office loads, "
        "the model's guesses and the per-area KPIs use it.",
    )  # fmt: skip
    if c2.button("Split over the zones", key=state.widget_key(page, "split_area")):
        with ui.guard("setting the floor area"):
            if not area:
                st.warning("Type the floor area of the building first.")
            else:
                studies.set_floor_area(total_m2=float(area))
                st.rerun()


def _facade_kind(facades) -> str:
    if facades is None:
        return NOT_DESCRIBED
    return INTERIOR if not facades else FACADES_BELOW


def zone_properties_ui(page: str) -> None:
    """One block per zone: area, outside walls, windows, neighbours, heater capacity."""
    sc = studies.scenario()
    zones = list(studies.zones())
    prov = studies.provenance()
    shown = json.dumps(
        [sc.model.model_dump(mode="json")["zones"], sc.loads.zone_areas, prov], sort_keys=True
    )
    parts = ("area", "walls", "faces", "share", "nbrs", "cap")
    state.refresh_widgets(page, [f"{z}.{p}" for z in zones for p in parts], shown)
    with st.form(key=state.widget_key(page, "zone_props"), border=False):
        picked: dict[str, dict] = {}
        for z in zones:
            spec = sc.model.zones.get(z)
            facades = spec.facades if spec is not None else None
            neighbours = list(spec.neighbours) if spec is not None else []
            capacity = spec.heater_capacity if spec is not None else None
            area = sc.loads.zone_areas.get(z)
            share = (
                sum(f.window_share for f in facades) / len(facades) * 100 if facades else 30.0
            )
            with st.container(border=True):
                st.markdown(f"**{zone_label(z)}** (`{z}`)")
                c1, c2, c3 = st.columns(3)
                new_area = c1.number_input(
                    f"Floor area of {z} [m2]", min_value=0.0, value=area, step=5.0,
                    key=state.widget_key(page, f"{z}.area"),
                )  # fmt: skip
                c1.caption(_where(prov, f"loads.zone_areas.{z}", "not given yet"))
                kinds = [NOT_DESCRIBED, INTERIOR, FACADES_BELOW]
                kind = c2.selectbox(
                    f"Outside walls of {z}", kinds, index=kinds.index(_facade_kind(facades)),
                    key=state.widget_key(page, f"{z}.walls"),
                )  # fmt: skip
                faces = c2.multiselect(
                    f"Facades of {z}", list(FACADES),
                    default=[f.orientation for f in facades or []],
                    format_func=FACADES.get, key=state.widget_key(page, f"{z}.faces"),
                )  # fmt: skip
                new_share = c2.number_input(
                    f"Window share of those facades [%] ({z})", 0.0, 100.0, float(share),
                    step=5.0, key=state.widget_key(page, f"{z}.share"),
                )  # fmt: skip
                c2.caption(_where(prov, f"model.zones.{z}.facades", "the template's default"))
                new_neighbours = c3.multiselect(
                    f"Neighbours of {z}", [o for o in zones if o != z], default=neighbours,
                    format_func=zone_label, key=state.widget_key(page, f"{z}.nbrs"),
                    help="Zones it shares an inside wall with (the other side follows).",
                )  # fmt: skip
                new_capacity = c3.number_input(
                    f"Heater capacity of {z} [kW]", min_value=0.0,
                    value=None if capacity is None else capacity / 1000.0, step=0.5,
                    placeholder="the template's guess", key=state.widget_key(page, f"{z}.cap"),
                )  # fmt: skip
                c3.caption(
                    _where(prov, f"model.zones.{z}.heater_capacity",
                           "the template's guess from the floor area")
                )  # fmt: skip
            picked[z] = {
                "area": new_area, "kind": kind, "faces": faces, "share": new_share,
                "neighbours": new_neighbours, "capacity": new_capacity,
                "was": (area, _facade_kind(facades), [f.orientation for f in facades or []],
                        share, neighbours, capacity),
            }  # fmt: skip
        if st.form_submit_button("Apply the zone properties", type="primary"):
            with ui.guard("setting the zone properties"):
                _apply(picked)
                st.rerun()


def _apply(picked: dict[str, dict]) -> None:
    """Send only what the user changed to core (an untouched value keeps its provenance)."""
    areas = {}
    for z, p in picked.items():
        area, kind, faces, share, neighbours, capacity = p["was"]
        if p["area"] and p["area"] != area:
            areas[z] = float(p["area"])
        changes: dict = {}
        if (p["kind"], p["faces"], p["share"]) != (kind, faces, share):
            if p["kind"] == NOT_DESCRIBED:
                changes["facades"] = None
            elif p["kind"] == INTERIOR:
                changes["facades"] = []
            else:
                if not p["faces"]:
                    raise_missing_facades(z)
                changes["facades"] = [(f, p["share"] / 100.0) for f in p["faces"]]
        if p["neighbours"] != neighbours:
            changes["neighbours"] = p["neighbours"]
        new_cap = None if not p["capacity"] else p["capacity"] * 1000.0
        old_cap = capacity
        if new_cap != old_cap:
            changes["heater_capacity_w"] = new_cap
        if changes:
            studies.set_zone(z, **changes)
    if areas:
        studies.set_floor_area(areas=areas)


def raise_missing_facades(zone: str) -> None:
    from core.errors import ScenarioError

    raise ScenarioError(
        f"Model > Zones and model properties > {zone}: pick at least one facade (north, east, "
        "south or west), or say the zone is interior or not described."
    )


def zones_ui(page: str) -> None:
    """The whole section: zone names, the building's floor area, each zone's properties."""
    st.subheader("Zones and model properties")
    if not studies.zones():
        st.info(
            "The study has no zones yet: keep measured data on **Building data** (the zones "
            "come from its mapped columns), pick an FMU on **Emulator**, or type them here.",
            icon=":material/info:",
        )
        zone_list_ui(page)
        return
    st.caption(
        "What the model builder knows of each zone. Each value says where it came from; "
        "change what you know better and press **Apply the zone properties**."
    )
    zone_list_ui(page)
    floor_area_ui(page)
    zone_properties_ui(page)
