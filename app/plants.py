"""Heating and cooling plants per zone: kind, capacity and a COP table for a heat pump.

Every change goes through ``core.scenario.edit.set_plant`` (via :mod:`app.study`); the page only
turns widget values into the plant's settings (kW to W, the table's rows to points).
"""

from __future__ import annotations

import json

import pandas as pd
import streamlit as st

from app import state, ui
from app import study as studies
from core.variables import zone_label

HEATING = {
    "template": "the template's electric heater",
    "ideal": "ideal (electric power = heat)",
    "resistance": "electric resistance (with an efficiency)",
    "heat_pump": "heat pump (COP table)",
}
COOLING = {
    "none": "not cooled",
    "ideal": "ideal (electric power = heat removed)",
    "heat_pump": "chiller / heat pump (COP table)",
}
#: First COP tables offered (outdoor temperature in degC, COP): typical air-source units.
DEFAULT_COP = {
    "heating": [(-10.0, 2.0), (7.0, 3.5), (15.0, 4.5)],
    "cooling": [(20.0, 5.0), (35.0, 3.0)],
}
TEMP_COLUMN = "Outdoor temperature"


def _table(spec, which: str, unit: str) -> pd.DataFrame:
    """The COP rows of a plant (or the default table, in ``unit``)."""
    from core.units import convert

    if spec is not None and spec.cop is not None:
        rows = [(float(convert(t, spec.cop.unit, unit)), c) for t, c in spec.cop.points]
    else:
        rows = [(float(convert(t, "degC", unit)), c) for t, c in DEFAULT_COP[which]]
    return pd.DataFrame(rows, columns=[TEMP_COLUMN, "COP"])


def _points(table: pd.DataFrame) -> list[list[float]]:
    rows = table.dropna(how="all")
    return [[float(t), float(c)] for t, c in rows[[TEMP_COLUMN, "COP"]].itertuples(index=False)]


def _spec(kind: str, capacity_kw, efficiency_pct, table, unit: str) -> dict | None:
    if kind in ("template", "none"):
        return None
    out: dict = {"kind": kind, "capacity": None if not capacity_kw else capacity_kw * 1000.0}
    if kind == "resistance":
        out["efficiency"] = (efficiency_pct or 100.0) / 100.0
    if kind == "heat_pump":
        out["cop"] = {"points": _points(table), "unit": unit}
    return out


def _same(spec, wanted: dict | None) -> bool:
    if spec is None or wanted is None:
        return spec is None and wanted is None
    have = spec.model_dump(mode="json")
    return all(have.get(k) == v for k, v in json.loads(json.dumps(wanted)).items())


def _cop_editor(column, plant, mode: str, unit: str, key: str):
    """The editable COP table of a zone's ``mode`` (heating or cooling) plant, in ``column``."""
    return column.data_editor(
        _table(plant, mode, unit), num_rows="dynamic", width="stretch", key=key,
        column_config={TEMP_COLUMN: st.column_config.NumberColumn(f"{TEMP_COLUMN} [{unit}]")},
    )  # fmt: skip


def plants_ui(page: str) -> None:
    """One block per zone: the heating plant, the cooling plant and their COP tables."""
    sc = studies.scenario()
    zones = list(studies.zones())
    if not zones:
        return
    unit = sc.control.comfort.unit
    st.subheader("Heating and cooling plants")
    st.caption(
        "What heats and cools each zone. A heat pump draws the heat it delivers (or removes) "
        "divided by its COP at the forecast outdoor temperature (linear between the rows of "
        "its table, held beyond them), so the MPC stays a linear problem and prefers the hours "
        "when the COP is high. Capacities are thermal [kW]."
    )
    shown = json.dumps(sc.model.model_dump(mode="json")["zones"], sort_keys=True)
    parts = ("hkind", "hcap", "heff", "hcop", "ckind", "ccap", "ccop", "both")
    # its own "shown" mark (the zone properties above keep theirs under the page's)
    state.refresh_widgets(f"{page}.plant", [f"{z}.{p}" for z in zones for p in parts], shown)
    with st.form(key=state.widget_key(page, "plants"), border=False):
        picked = {}
        for z in zones:
            spec = sc.model.zones.get(z)
            heat = spec.heating if spec is not None else None
            cool = spec.cooling if spec is not None else None
            with st.container(border=True):
                st.markdown(f"**{zone_label(z)}** (`{z}`)")
                c1, c2 = st.columns(2)
                hkinds = list(HEATING)
                hkind = c1.selectbox(
                    f"Heating of {z}", hkinds, index=hkinds.index(heat.kind if heat else "template"),
                    format_func=HEATING.get, key=state.widget_key(page, f"plant.{z}.hkind"),
                )  # fmt: skip
                hcap = c1.number_input(
                    f"Heating capacity of {z} [kW thermal]", min_value=0.0,
                    value=heat.capacity / 1000.0 if heat and heat.capacity else None, step=0.5,
                    placeholder="the heater capacity above, or the template's guess",
                    key=state.widget_key(page, f"plant.{z}.hcap"),
                )  # fmt: skip
                heff = c1.number_input(
                    f"Resistance efficiency of {z} [%]", 10.0, 100.0,
                    100.0 * (heat.efficiency if heat else 1.0), step=1.0,
                    key=state.widget_key(page, f"plant.{z}.heff"),
                )  # fmt: skip
                htable = _cop_editor(c1, heat, "heating", unit, state.widget_key(page, f"plant.{z}.hcop"))
                c1.caption("The heating COP table is used for a heat pump only.")
                ckinds = list(COOLING)
                ckind = c2.selectbox(
                    f"Cooling of {z}", ckinds, index=ckinds.index(cool.kind if cool else "none"),
                    format_func=COOLING.get, key=state.widget_key(page, f"plant.{z}.ckind"),
                )  # fmt: skip
                ccap = c2.number_input(
                    f"Cooling capacity of {z} [kW thermal]", min_value=0.0,
                    value=cool.capacity / 1000.0 if cool and cool.capacity else None, step=0.5,
                    placeholder="the template's guess from the floor area",
                    key=state.widget_key(page, f"plant.{z}.ccap"),
                )  # fmt: skip
                ctable = _cop_editor(c2, cool, "cooling", unit, state.widget_key(page, f"plant.{z}.ccop"))
                both = c2.checkbox(
                    f"Allow heating and cooling at once in {z}",
                    value=bool(spec.simultaneous) if spec is not None else False,
                    key=state.widget_key(page, f"plant.{z}.both"),
                    help="Off: the MPC and the thermostat never heat and cool in the same step.",
                )  # fmt: skip
            picked[z] = (
                _spec(hkind, hcap, heff, htable, unit),
                _spec(ckind, ccap, None, ctable, unit),
                both,
                (heat, cool, bool(spec.simultaneous) if spec is not None else False),
            )
        if st.form_submit_button("Apply the plants", type="primary"):
            with ui.guard("setting the plants"):
                for z, (heating, cooling, both, (heat, cool, was)) in picked.items():
                    if not _same(heat, heating):
                        studies.set_plant(z, "heating", heating)
                    if not _same(cool, cooling) or both != was:
                        studies.set_plant(z, "cooling", cooling, simultaneous=both)
                st.rerun()
