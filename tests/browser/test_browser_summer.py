"""The summer sample study in Chromium: reopen it from the store's preload, run one day of the
closed loop (emulated training, fit, MPC and thermostat on the cooling emulator) and see cooling
in the plots and the KPIs. One screenshot goes to test-output/browser/."""

from __future__ import annotations

import time

import pytest
from test_browser_study import SHOTS, _goto, _idle, _no_errors, _one_text, _run_closed_loop

pytestmark = [pytest.mark.browser, pytest.mark.slow]


def test_summer_sample_study_runs_and_shows_cooling(page, app_url):
    t0 = time.time()
    page.goto(app_url)
    page.get_by_role("heading", name="Reopen a saved study").wait_for()
    _idle(page)
    box = page.get_by_role("combobox", name="Study", exact=True).first
    box.click()
    page.get_by_role("option", name="Summer sample study", exact=True).first.click()
    _idle(page)
    page.get_by_role("button", name="Reopen", exact=True).click()
    page.get_by_text("Study 'Summer sample study' reopened").wait_for()
    _no_errors(page, "Start")

    _goto(page, "Control")
    page.get_by_text("Least cost with demand charges", exact=False).first.wait_for()
    # one day (the study's hourly steps) with a 12 h horizon: the browser walk, not the
    # study's figures
    field = page.get_by_label("Closed loop: days", exact=True)
    field.fill("1")
    field.press("Enter")
    _idle(page)
    page.get_by_label("Horizon [h]", exact=True).fill("12")
    page.get_by_role("button", name="Apply the settings").click()
    _idle(page)
    t_run = time.time()
    _run_closed_loop(page, "browser summer 1 day")
    print(f"\nclosed loop in the browser: {time.time() - t_run:.0f} s")  # not a timed test
    page.get_by_text("KPIs (BOPTEST definitions)").wait_for()
    _one_text(page)
    # cooling in the plots: the coolers' power traces of the three zones, in the legend
    for zone in ("wes", "hal", "eas"):
        legend = page.locator("text.legendtext").filter(has_text=f"Cooling power ({zone})")
        legend.first.wait_for(state="attached")  # plotly draws the figures after the text
    # and in the KPIs (the grid's accessible cells, hidden behind its canvas): the on-peak
    # demand charge the summer tariff bills
    page.get_by_text("KPIs (BOPTEST definitions)").scroll_into_view_if_needed()
    cells = page.locator('[data-testid="stDataFrame"] [role="gridcell"]')
    cells.filter(has_text="Demand charges (in the cost)").first.wait_for(state="attached")
    assert cells.filter(has_text="cost_dem").count() >= 1
    _no_errors(page, "Control (summer)")
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / "summer_control.png"), full_page=True)
    print(f"\nsummer sample study, one day: {time.time() - t0:.0f} s")  # not a timed test
