"""AppTest: a workbook upload with several sheets offers a sheet picker; the picked sheet's
columns fill the mapping table, and the study keeps the sheet with its source, so runs read
the same sheet (issue 18: Excel exports go through the same mapping pipeline as CSV)."""

from __future__ import annotations

import io
from pathlib import Path

import pandas as pd

BMS = Path(__file__).resolve().parents[1] / "data" / "scenario" / "bms_tiny.csv"


def _workbook(tmp_path: Path) -> Path:
    """A workbook whose first sheet is a note and whose second holds the BMS rows."""
    data = pd.read_csv(BMS, dtype=str, keep_default_na=False)
    path = tmp_path / "bms export.xlsx"
    with pd.ExcelWriter(path, engine="openpyxl") as xl:
        pd.DataFrame({"About": ["Trend log export", "Site: test"]}).to_excel(
            xl, sheet_name="Read me", index=False
        )
        data.to_excel(xl, sheet_name="Trend data", index=False)
    return path


def test_sheet_picker_and_kept_sheet(app, h, tmp_path):
    from app import state
    from core.scenario import inputs

    at = app
    at.button(key="start.sample").click().run()
    at.switch_page("views/building.py").run()
    book = _workbook(tmp_path)
    h.upload(at, "building.measured_csv", book, "application/vnd.ms-excel")
    assert not h.errors(at), h.errors(at)
    sha = h.sha12(book)
    picker = at.selectbox(key=f"building.measured.sheet.{sha}")
    assert picker.options == ["Read me", "Trend data"] and picker.value == "Read me"
    # the first sheet's one column is what the table shows until another sheet is picked
    assert "`About`" in h.texts(at)
    picker.select("Trend data").run()
    assert "`Timestamp (local)`" in h.texts(at) and "`About`" not in h.texts(at)

    key = f"building.measured.map.{sha}"
    for i, (var, unit) in {1: ("TZon_wes", "degF"), 4: ("PHea_wes", "kW")}.items():
        at.selectbox(key=f"{key}.{i}.var").select(var)
        at.selectbox(key=f"{key}.{i}.unit").select(unit)
    for i in (2, 3, 5, 6, 7, 8):
        at.selectbox(key=f"{key}.{i}.var").select("(ignore)")
    at.selectbox(key=f"building.measured.timefmt.{sha}").select("%m/%d/%Y %H:%M")
    at.selectbox(key=f"building.measured.tz.{sha}").select("America/Chicago")
    at.run()
    assert not h.errors(at), h.errors(at)
    at.button(key="building.use_measured").click().run()
    assert not h.errors(at), h.errors(at)

    sc = at.session_state[state.SCENARIO]
    source = sc.sources["measured"]
    assert source.sheet == "Trend data" and source.original_name == "bms export.xlsx"
    # a run reads the kept sheet: the same frame as the CSV those rows came from
    frame, meta = inputs.read_csv_source(sc, {"measured": book.read_bytes()}, "measured")
    assert meta["sheet"] == "Trend data"
    from core.exodata import read_csv

    want, _ = read_csv(
        io.BytesIO(BMS.read_bytes()), {"Zone West Temp [°F]": ("TZon_wes", "degF"),
                                       "West heater kW": ("PHea_wes", "kW")},
        time_format="%m/%d/%Y %H:%M", tz="America/Chicago",
    )  # fmt: skip
    pd.testing.assert_frame_equal(frame, want)
