"""A multi-megabyte BMS export in Chromium: its mapping preview and its plot appear within
seconds, and the plot draws a few thousand points per trace while the data read stay complete
(issue 18).

The export is 90 days of 1-minute rows for two zones (129,540 rows, about 6 MB), written the way
a BMS writes it: a 12-hour clock in America/Chicago local time across the March DST change, in
degF and kW. The time from the upload to the mapping table, and from there to the plot, is
printed (``-s``); the bounds asserted are loose guards against a return to per-row time parsing
(a year took 30 s that way), not a benchmark (``bench/bench_csv.py`` is).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_browser_study import _goto, _idle, _new_study, _no_errors, _upload

pytestmark = [pytest.mark.browser, pytest.mark.slow]

DAYS = 90
GUARD_S = 30.0  # per stage; measured 2-5 s on a quiet 2-core machine


def _export(path: Path) -> int:
    local = pd.date_range("2026-02-15", periods=DAYS * 1440, freq="1min")
    keep = ~local.tz_localize("America/Chicago", nonexistent="NaT", ambiguous=True).isna()
    local = local[keep]  # the skipped spring hour has no rows, as in a real export
    rng = np.random.default_rng(3)
    hours = np.asarray(local.hour + local.minute / 60.0)
    day = np.sin(2 * np.pi * (hours - 9.0) / 24.0)
    frame = pd.DataFrame(
        {
            "Date/Time": local.strftime("%m/%d/%Y %I:%M %p"),
            "Bay 1 Space Temp (°F)": 68.0 + 2.0 * day + rng.normal(0, 0.1, len(local)),
            "Bay 2 Space Temp (°F)": 67.0 + 1.5 * day + rng.normal(0, 0.1, len(local)),
            "Bay 1 Htg kW": np.clip(3.0 - 2.0 * day, 0, None).round(3),
            "Bay 2 Htg kW": np.clip(2.5 - 1.5 * day, 0, None).round(3),
            "OA Temp (°F)": 30.0 + 8.0 * day + rng.normal(0, 0.2, len(local)),
        }
    )
    frame.to_csv(path, index=False, float_format="%.2f")
    return len(frame)


def _trace_points(page) -> list[int]:
    """Number of x values of every trace of every plotly figure on the page."""
    return page.evaluate(
        "() => Array.from(document.querySelectorAll('.js-plotly-plot'))"
        ".flatMap(el => (el.data || []).map(t => (t.x || []).length))"
    )


def test_multi_megabyte_upload_maps_and_plots_in_seconds(page, app_url, chicago_epw, tmp_path):
    csv = tmp_path / "bays_90_days_1min.csv"
    rows = _export(csv)
    assert csv.stat().st_size > 5e6

    _new_study(page, app_url, "Big export")
    _goto(page, "Site and weather")
    _upload(page, "Upload an EPW weather file", chicago_epw)
    page.get_by_text("America/Chicago").first.wait_for()

    _goto(page, "Building data")
    page.get_by_role("tab", name="Measured data").click()
    t0 = time.monotonic()
    box = page.locator('[data-testid="stFileUploader"]').filter(
        has_text="Upload measured data (CSV)"
    ).first
    box.locator('input[type="file"]').set_input_files(str(csv))
    page.get_by_text("`Bay 1 Space Temp (°F)`").or_(
        page.get_by_text("Bay 1 Space Temp (°F)", exact=True)
    ).first.wait_for(timeout=GUARD_S * 1000)
    t_preview = time.monotonic() - t0
    page.get_by_text("Rows read").wait_for(timeout=GUARD_S * 1000)
    t_rows = time.monotonic() - t0
    page.locator(".js-plotly-plot").first.wait_for(timeout=GUARD_S * 1000)
    _idle(page)
    t_plot = time.monotonic() - t0
    _no_errors(page, "Building data / measured (big upload)")
    print(f"\n[big upload] {csv.stat().st_size / 1e6:.1f} MB, {rows:,} rows: mapping preview "
          f"after {t_preview:.1f} s, rows read after {t_rows:.1f} s, plot drawn after {t_plot:.1f} s")  # fmt: skip
    assert t_preview < GUARD_S and t_plot < 2 * GUARD_S

    metric = page.locator('[data-testid="stMetric"]').filter(has_text="Rows read")
    assert metric.locator('[data-testid="stMetricValue"]').inner_text() == f"{rows:,}"
    points = _trace_points(page)
    assert points, "no plotly trace on the page"
    # min-max downsampling: each trace its own MAX_POINTS points at most, not 129,540
    from core.display import MAX_POINTS

    assert max(points) <= MAX_POINTS + 2 and min(points) >= MAX_POINTS // 2, points
