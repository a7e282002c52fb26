"""The sample study in Chromium with a user's FMU and prices: simulate, train, two MPC runs,
compare; sessions and the dark theme. One screenshot per page goes to test-output/browser/."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.slow]

SHOTS = Path(__file__).resolve().parents[2] / "test-output" / "browser"
DATA = Path(__file__).resolve().parents[1] / "data" / "app"
RUN_TIMEOUT_MS = 150_000


def _idle(page, timeout_ms: int = 60_000) -> None:
    """Wait until Streamlit has finished the current script run."""
    page.wait_for_timeout(300)
    page.wait_for_function(
        "() => !document.querySelector('[data-testid=\"stStatusWidget\"]')"
        " || !document.querySelector('[data-testid=\"stStatusWidget\"]').innerText"
        ".includes('Running')",
        timeout=timeout_ms,
    )
    page.wait_for_timeout(200)


def _goto(page, title: str, attempts: int = 3) -> None:
    """Open the page ``title`` from the sidebar. A click that lands while Streamlit redraws the
    page can be lost (seen once in CI, two browsers and two servers on 2 cores): the link is
    clicked again if the page's heading has not come after a third of the default timeout."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    heading = page.get_by_role("heading", name=title).first
    link = page.locator('[data-testid="stSidebarNav"] a').filter(has_text=title).first
    for attempt in range(attempts):
        link.click()
        try:
            heading.wait_for(timeout=None if attempt == attempts - 1 else 30_000)
            break
        except PlaywrightTimeout:
            if attempt == attempts - 1:
                raise
    _idle(page)


def _upload(page, label: str, path: Path) -> None:
    box = page.locator('[data-testid="stFileUploader"]').filter(has_text=label).first
    box.locator('input[type="file"]').set_input_files(str(path))
    page.wait_for_timeout(500)
    _idle(page)


def _select(page, label: str, option: str) -> None:
    """Pick ``option`` in the selectbox whose (possibly hidden) label is ``label``."""
    box = page.get_by_role("combobox", name=label, exact=True).first
    box.click()
    box.fill(option)
    page.get_by_role("option", name=option, exact=True).first.click()
    _idle(page)


def _number(page, label: str, value: str) -> None:
    field = page.get_by_label(label, exact=True)
    field.fill(value)
    field.press("Enter")
    _idle(page)


def _wait_text(page, pattern, timeout_ms: int = RUN_TIMEOUT_MS) -> None:
    """Wait for ``pattern`` on the page; fail at once with the text of an error box instead."""
    target = page.get_by_text(pattern).first
    error = page.locator('[data-testid="stAlertContentError"]').first
    target.or_(error).wait_for(timeout=timeout_ms)
    if not target.is_visible():
        raise AssertionError(f"error box instead of {pattern!r}: {error.inner_text()}")
    _idle(page)


SAVINGS = re.compile(r"Over the period, MPC (saves|costs) \$")


def _one_text(page, pattern=SAVINGS, timeout_ms: int = 60_000) -> str:
    """The one element matching ``pattern`` (the savings sentence of the run on show). While
    Streamlit redraws, the last run's sentence can still be on the page beside the new one
    (seen once in CI): wait until one is left, then return its text."""
    found = page.get_by_text(pattern)
    found.first.wait_for(timeout=timeout_ms)
    deadline = time.monotonic() + timeout_ms / 1000
    while (n := found.count()) != 1:
        if time.monotonic() > deadline:
            raise AssertionError(f"{n} elements match {pattern.pattern!r}; expected one")
        page.wait_for_timeout(250)
    return found.inner_text()


def _start_page(page, app_url: str) -> None:
    """Open the app's start page and wait until it is drawn."""
    page.goto(app_url)
    page.get_by_role("heading", name="MPC Studio").wait_for()
    _idle(page)


def _open_sample(page, app_url: str) -> None:
    """From the start page, open the (winter) sample study."""
    _start_page(page, app_url)
    page.get_by_role("button", name="Open the sample study").click()
    page.get_by_text("The sample study is open").wait_for()


def _new_study(page, app_url: str, name: str) -> None:
    """From the start page, start a blank study called ``name``."""
    _start_page(page, app_url)
    page.get_by_label("Name").fill(name)
    page.get_by_role("button", name="Start a new study").click()
    page.get_by_text(f"Study '{name}' started").wait_for()


def _run_closed_loop(page, name: str) -> None:
    """Name the next run ``name``, run the closed loop for the period and wait until it ends."""
    field = page.get_by_label("Run name", exact=True)
    field.fill(name)
    field.press("Enter")
    _idle(page)
    page.get_by_role("button", name="Run closed loop for the period").click()
    _wait_text(page, re.compile(rf"Closed loop: {re.escape(name)}: finished"))


def _train_one_day(page) -> None:
    """On the Model page: train on one day, validate on the next (the 6th), wait for the fit."""
    _number(page, "Training: days", "1")
    _number(page, "Validation: days", "1")
    day = page.get_by_role("spinbutton", name="day, Validation: first day (local)")
    day.click()
    day.press_sequentially("06")
    day.press("Tab")
    _idle(page)
    page.get_by_role("button", name="Train the model").click()
    _wait_text(page, re.compile("ready for MPC|not good enough for control"))
    page.get_by_text("Fitted parameters").wait_for()


def _no_errors(page, where: str) -> None:
    errors = page.locator('[data-testid="stAlertContentError"]')
    texts = [errors.nth(i).inner_text() for i in range(errors.count())]
    assert not texts, f"error boxes on {where}: {texts}"
    assert page.locator('[data-testid="stException"]').count() == 0, where


def _shot(page, name: str) -> None:
    """Screenshot of the whole page (Streamlit scrolls inside its main block, so the viewport
    is made as tall as that block for the shot)."""
    height = page.evaluate(
        "() => { const m = document.querySelector('[data-testid=\"stMain\"]');"
        " return m ? m.scrollHeight : document.body.scrollHeight; }"
    )
    size = page.viewport_size
    page.set_viewport_size({"width": size["width"], "height": min(max(height, 800), 6000)})
    page.wait_for_timeout(400)
    page.screenshot(path=str(SHOTS / f"{name}.png"))
    page.set_viewport_size(size)


def test_sample_study_with_an_uploaded_fmu(page, app_url, chicago_epw):
    """The sample study (its zones, periods and tariff) with the FMU uploaded by the user and an
    uploaded price series: simulate, train, two MPC runs, compare. (A new user's own building,
    from a blank study, is walked in test_browser_own_building.py.)"""
    from core.systems import sample_fmu_path

    fmu = Path(sample_fmu_path())  # the user downloads the sample FMU and uploads it
    t0 = time.time()
    _open_sample(page, app_url)
    _no_errors(page, "Start")
    _shot(page, "1_start")

    # Site and weather: the real Chicago TMY3 file.
    _goto(page, "Site and weather")
    _upload(page, "Upload an EPW weather file", chicago_epw)
    page.get_by_text("America/Chicago").first.wait_for()
    metrics = page.locator('[data-testid="stMetricValue"]')
    assert metrics.nth(0).inner_text() == "41.980"  # O'Hare latitude in the EPW header
    page.get_by_text("missing values of").first.wait_for()  # issues in plain words
    _no_errors(page, "Site and weather")
    _shot(page, "2_site")

    # Building data: uploaded prices.
    _goto(page, "Building data")
    page.get_by_role("tab", name="Prices").click()
    page.get_by_text("Upload a price series (CSV)").click()
    _upload(page, "Upload energy prices (CSV)", DATA / "prices_cents.csv")
    page.get_by_text("Uploaded prices").first.wait_for()
    page.get_by_role("button", name="Keep these prices with the study").click()
    _idle(page)
    page.get_by_text("Kept with the study: prices_cents.csv").wait_for()
    # the runs now price energy with the upload, and the page says so
    page.get_by_text(
        "Energy price the runs use (uploaded series prices_cents.csv)"
    ).first.wait_for()
    page.get_by_text(
        "The runs use the energy price: sources.prices (prices_cents.csv) used from"
    ).first.wait_for()
    _no_errors(page, "Building data / prices")
    _shot(page, "3_building_prices")

    # Emulator: upload the sample FMU, simulate two days.
    _goto(page, "Emulator")
    page.get_by_text("Upload an FMU", exact=True).click()
    _idle(page)
    _upload(page, "Upload an FMU (FMI 2.0", fmu)
    page.get_by_text("ThreeZoneEmulator").first.wait_for()
    page.get_by_role("button", name="Simulate").click()
    _wait_text(page, re.compile(r"Simulating 2 day\(s\): finished"))
    page.get_by_text("Emulator outputs").first.wait_for()
    _no_errors(page, "Emulator")
    _shot(page, "4_emulator")

    # Model: one day of training, one of validation.
    _goto(page, "Model")
    _train_one_day(page)
    _no_errors(page, "Model")
    _shot(page, "5_model")

    # Control: a one-day closed loop, cost then energy, each saved under a name.
    _goto(page, "Control")
    _number(page, "Closed loop: days", "1")
    page.get_by_role("button", name="Apply the settings").click()
    _idle(page)
    for problem, label in (("cost", "Least cost"), ("energy", "Least energy")):
        page.get_by_text(label, exact=False).first.click()
        page.get_by_role("button", name="Apply the settings").click()
        _idle(page)
        _run_closed_loop(page, f"browser {problem} 1 day")
        page.get_by_text("KPIs (BOPTEST definitions)").wait_for()
        _one_text(page)
        # the run's notes: energy was priced with the uploaded series
        page.get_by_text("energy price: sources.prices (prices_cents.csv) used from").wait_for()
        _no_errors(page, f"Control ({problem})")
    _shot(page, "6_control")

    # Compare: the two runs side by side.
    _goto(page, "Compare")
    page.get_by_text("KPIs side by side").wait_for()
    assert page.get_by_text("browser cost 1 day").count() >= 1
    assert page.get_by_text("browser energy 1 day").count() >= 1
    page.get_by_text(re.compile(r"Settings that differ: .*control\.problem")).wait_for()
    _no_errors(page, "Compare")
    _shot(page, "7_compare")
    print(f"\nsample study with an uploaded FMU: {time.time() - t0:.0f} s")  # not a timed test


def test_dark_theme_reopens_the_study_and_is_readable(browser, app_url, chicago_epw):
    """A study started in one browser is continued by a reload of its page (the address names
    it), while a new browser session starts on Start with the list of studies; the charts keep
    their units in the dark theme. Independent of the other tests: it starts its own study."""

    def dark_page():
        context = browser.new_context(viewport={"width": 1400, "height": 1000}, color_scheme="dark")
        page = context.new_page()
        page.set_default_timeout(90_000)  # as conftest's pages: two workers share 2 cores
        return context, page

    context, page = dark_page()
    try:
        _new_study(page, app_url, "Dark study")
        _goto(page, "Site and weather")
        _upload(page, "Upload an EPW weather file", chicago_epw)
        page.get_by_text("America/Chicago").first.wait_for()
        address = page.url
        assert "study=Dark" in address, address
        page.reload()  # the same browser, the same address: the study goes on
        page.get_by_role("heading", name="Site and weather").wait_for()
        _idle(page)
        page.get_by_text("Study: Dark study").wait_for()
        page.locator(".js-plotly-plot").first.wait_for()
        background = page.evaluate(
            "() => getComputedStyle(document.querySelector('[data-testid=\"stApp\"]'))"
            ".backgroundColor"
        )
        r, g, b = (int(v) for v in re.findall(r"\d+", background)[:3])
        assert r + g + b < 150, background  # a dark background
        assert page.get_by_text("[degC]").count() >= 1  # axis units drawn in the chart
        _no_errors(page, "Site and weather (dark)")
        _shot(page, "8_site_dark")
    finally:
        context.close()
    context, page = dark_page()  # another browser: Start, no study open, the list of studies
    try:
        page.goto(app_url)
        page.get_by_role("heading", name="Reopen a saved study").wait_for()
        _idle(page)
        page.get_by_text("No study open").wait_for()
        assert page.get_by_text("Study: Dark study").count() == 0
        _no_errors(page, "Start (another browser)")
    finally:
        context.close()
