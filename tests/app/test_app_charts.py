"""Display units of recorded series (the UI boundary): predictions and peaks keep their units."""

from __future__ import annotations

import pandas as pd
import pytest

from app.charts import to_display


def test_prediction_and_peak_series_are_shown_in_display_units():
    idx = pd.date_range("2026-01-12 06:00", periods=2, freq="30min", tz="UTC")
    frame = pd.DataFrame(
        {
            "TZon_wes": [295.15, 296.15],
            "pred:TZon_wes": [295.65, 296.65],
            "peak:demand": [1500.0, 2000.0],
            "err:TZon_wes": [0.5, -0.25],
        },
        index=idx,
    )
    out, units = to_display(frame, "America/Chicago", temp_unit="degC", power_unit="kW")
    assert units["pred:TZon_wes"] == units["TZon_wes"] == "degC"
    assert out["pred:TZon_wes"].tolist() == pytest.approx([22.5, 23.5], abs=1e-9)
    assert units["peak:demand"] == "kW"
    assert out["peak:demand"].tolist() == pytest.approx([1.5, 2.0], abs=1e-12)
    # an error is a difference: no offset may be applied to it
    assert out["err:TZon_wes"].tolist() == [0.5, -0.25]
    assert str(out.index.tz) == "America/Chicago"
