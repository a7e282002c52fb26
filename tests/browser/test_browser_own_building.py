"""A user's own building in Chromium, from upload to MPC on measured data, no FMU.

Each test writes its own BMS export (tests/browser/bms.py: a building that is not the sample,
simulated on the real Chicago TMY3 weather) and walks: new study, EPW, upload, mapping (the
suggestions checked), zones and model properties, train and validate, MPC against the baseline
on the measured building, saved, compared. The time of each step is printed (``-s``).
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from bms import one_zone_export, two_zone_export
from test_browser_study import (
    _goto,
    _idle,
    _new_study,
    _no_errors,
    _number,
    _run_closed_loop,
    _select,
    _shot,
    _upload,
    _wait_text,
)

pytestmark = [pytest.mark.browser, pytest.mark.slow]


class Steps:
    """Wall time of each step of a walk [s], printed at the end."""

    def __init__(self, name: str) -> None:
        self.name, self.times, self._t = name, {}, time.monotonic()

    def done(self, step: str) -> None:
        now = time.monotonic()
        self.times[step] = now - self._t
        self._t = now

    def report(self) -> float:
        total = sum(self.times.values())
        lines = [f"{step:<34s}{seconds:6.1f} s" for step, seconds in self.times.items()]
        print(f"\n[{self.name}] time per step\n" + "\n".join(lines) + f"\n{'total':<34s}"
              f"{total:6.1f} s")  # fmt: skip
        return total


def _selected(page, label: str) -> str:
    """The text shown by the selectbox whose (possibly hidden) label is ``label``."""
    return page.get_by_role("combobox", name=label, exact=True).first.input_value()


def _multi(page, label: str, option: str) -> None:
    """Add ``option`` to the multiselect labelled ``label`` (inside a form: no rerun)."""
    box = page.locator('[data-testid="stMultiSelect"]').filter(has_text=label).first
    field = box.locator("input").first
    field.click()
    field.fill(option)
    page.get_by_role("option", name=option, exact=True).first.wait_for()
    field.press("Enter")
    field.press("Escape")
    box.get_by_text(option, exact=True).first.wait_for()  # the chip of the picked option


def _walk(page, app_url, epw: Path, csv: Path, study: str, expect: dict, rows: int, steps,
          facades: dict[str, str], step_min: int):  # fmt: skip
    _new_study(page, app_url, study)
    _no_errors(page, "Start")
    steps.done("new study")

    _goto(page, "Site and weather")
    _upload(page, "Upload an EPW weather file", epw)
    page.get_by_text("America/Chicago").first.wait_for()
    _no_errors(page, "Site and weather")
    steps.done("EPW")

    _goto(page, "Building data")
    page.get_by_role("tab", name="Measured data").click()
    _upload(page, "Upload measured data (CSV)", csv)
    page.get_by_text("Rows read").wait_for()
    steps.done("upload")
    # the suggestions: each header's variable, in plain words beside the code, and its unit
    for column, (variable, plain, unit) in expect.items():
        shown = _selected(page, f"variable of {column}")
        assert plain in shown and variable in shown, (column, shown)
        if unit is not None:
            assert _selected(page, f"unit of {column}") == unit, column
    metric = page.locator('[data-testid="stMetric"]').filter(has_text="Rows read")
    assert metric.locator('[data-testid="stMetricValue"]').inner_text() == f"{rows:,}"
    page.get_by_role("button", name="Keep as the study's measured data").click()
    _idle(page)
    page.get_by_text("Kept with the study:").first.wait_for()
    _no_errors(page, "Building data / measured")
    _shot(page, f"{study}_1_building")
    steps.done("mapping (suggestions checked)")
    # the floor area, asked once (the loads tab asks for it once the zones are known)
    page.get_by_role("tab", name="Internal loads").click()
    _number(page, "Floor area of the building [m2]", "400")
    page.get_by_role("button", name="Split over the zones").click()
    _idle(page)
    page.get_by_text("Internal gains, first week").first.wait_for()
    _no_errors(page, "Building data / loads")
    steps.done("floor area")
    page.get_by_role("tab", name="Prices").click()
    page.get_by_text("No energy price yet").first.wait_for()
    _number(page, "Base price", "0.15")
    page.get_by_role("button", name="Apply the tariff").click()
    _idle(page)
    page.get_by_text("Energy price the runs use (tariff), first week").first.wait_for()
    _no_errors(page, "Building data / prices")
    steps.done("tariff")
    page.get_by_role("tab", name="Comfort").click()
    _number(page, "Price of discomfort [$/(K.h)]", "3.6")
    page.get_by_role("button", name="Apply the comfort band").click()
    _idle(page)
    _no_errors(page, "Building data / comfort")
    steps.done("comfort: price of discomfort")

    _goto(page, "Emulator")
    page.get_by_text("Use measured data instead of an FMU").first.click()
    _idle(page)
    page.get_by_text("The measured data are now the study's system").first.wait_for()
    _wait_text(page, "Rows on the study grid")
    _no_errors(page, "Emulator (measured)")
    steps.done("measured data as the system")

    _goto(page, "Model")
    page.get_by_role("heading", name="Zones and model properties").wait_for()
    zones = sorted({v.split("_", 1)[1] for v, _p, _u in expect.values() if "_" in v})
    for zone in zones:  # the zones came from the mapped columns, each with its properties
        page.get_by_label(f"Heater capacity of {zone} [kW]").wait_for()
    # the heater capacities default from the highest measured power, and say so
    assert page.get_by_text("highest measured heater power in").count() == len(zones)
    page.get_by_text("building floor area 400 m2 split evenly over the zones").first.wait_for()
    for zone, facade in facades.items():  # where the windows are (the sun comes in there)
        _select(page, f"Outside walls of {zone}", "the facades picked here")
        _multi(page, f"Facades of {zone}", facade)
    page.get_by_role("button", name="Apply the zone properties").click()
    _idle(page)
    page.get_by_text("typed by the user").nth(len(facades) - 1).wait_for()
    _no_errors(page, "Model / zones")
    steps.done("zones and model properties")
    _number(page, "Training: days", "3")
    page.get_by_role("button", name="Train the model").click()
    _wait_text(page, re.compile("ready for MPC|not good enough for control"))
    page.get_by_text("Fitted parameters").wait_for()
    _no_errors(page, "Model / training")
    _shot(page, f"{study}_2_model")
    steps.done("train and validate")

    _goto(page, "Control")
    # one day at a 60-min step, 12 h ahead; each setting applied on its own (the
    # form's widgets are rebuilt when the study changes)
    for label, value in (("Step [min]", str(step_min)), ("Horizon [h]", "12"),
                         ("Closed loop: days", "1")):  # fmt: skip
        if label.startswith("Step"):
            _select(page, label, value)
        else:
            field = page.get_by_label(label, exact=True)
            field.fill(value)
        page.get_by_role("button", name="Apply the settings").click()
        _idle(page)
    assert page.get_by_role("combobox", name="Step [min]").first.input_value() == str(step_min)
    assert page.get_by_label("Horizon [h]", exact=True).first.input_value().startswith("12")
    _run_closed_loop(page, f"{study} MPC 1 day")
    page.get_by_text("KPIs (BOPTEST definitions)").wait_for()
    page.get_by_text(re.compile(r"Over the period, MPC (saves|costs|uses)")).first.wait_for()
    _no_errors(page, "Control")
    _shot(page, f"{study}_3_control")
    steps.done("MPC against the baseline, saved")

    _goto(page, "Compare")
    page.get_by_text("KPIs side by side").wait_for()
    assert page.get_by_text(f"{study} MPC 1 day").count() >= 1
    _no_errors(page, "Compare")
    _shot(page, f"{study}_4_compare")
    steps.done("compare")


def test_two_zone_building(page, app_url, chicago_epw, tmp_path):
    steps = Steps("two zones, 30 min, ; and decimal comma, degF, kW, 12-hour clock, DST")
    csv = two_zone_export(tmp_path / "north_south_bms.csv", chicago_epw)
    steps.done("write the BMS export")
    expect = {
        "North Office Space Temp (°F)": (
            "TZon_north-office", "Zone air temperature (north office)", "degF"),
        "South Lab Space Temp (°F)": ("TZon_south-lab", "Zone air temperature (south lab)", "degF"),
        "North Office Htg kW": ("PHea_north-office", "Heating power (north office)", "kW"),
        "South Lab Htg kW": ("PHea_south-lab", "Heating power (south lab)", "kW"),
        "AHU-1 Fan Status": ("(ignore)", "(ignore)", None),
    }  # fmt: skip
    # 7 days (168 h of real time) of 30 min: the local clock skips 02:00-03:00 on 12 March,
    # so the stamps end an hour later on the clock, and none is lost
    facades = {"north-office": "North", "south-lab": "South"}
    _walk(page, app_url, chicago_epw, csv, "North-South", expect, 7 * 48, steps, facades, 60)
    steps.report()  # printed, not asserted: timings belong to bench/, not to tests


def test_one_zone_building_hourly(page, app_url, chicago_epw, tmp_path):
    steps = Steps("one zone, hourly, commas, degC, W")
    csv = one_zone_export(tmp_path / "workshop.csv", chicago_epw)
    steps.done("write the BMS export")
    expect = {
        "Space Temp (degC)": ("TZon_zone-1", "Zone air temperature (zone 1)", "degC"),
        "Heating Power (W)": ("PHea_zone-1", "Heating power (zone 1)", "W"),
    }
    facades = {"zone-1": "South"}
    _walk(page, app_url, chicago_epw, csv, "Workshop", expect, 8 * 24, steps, facades, 60)
    steps.report()  # printed, not asserted: timings belong to bench/, not to tests
