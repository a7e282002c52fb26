"""Make the measured-data demo: a BMS export recorded on the sample emulator.

A real building's trend log cannot ship with MPC Studio, so this script records one on the
sample three-zone emulator (``core.systems.sample_fmu_path``) and writes it the way a building
management system exports it: local wall-clock stamps, odd headers, display units, a notes
column and a few cleaning issues. Run it from anywhere::

    python sample_data/measured/make_measured_data.py            # bms_export.csv (the demo)
    python sample_data/measured/make_measured_data.py --tiny     # the frozen test fixture

The demo covers the training and validation periods of ``measured_study.json`` next to this
script; ``--tiny`` writes ``tests/data/scenario/bms_tiny.csv`` (2 days of training and 6 h of
validation). The experiment is a commissioning test: stepped heater signals (a staircase over
0, 25, 50, 75 and 100 %, 6 h per level, :func:`core.systems.excitation` with seed 0 before the
validation period and seed 1 from it on) after a 3-day warm-up, office internal gains and the
sample weather.

Columns (10-minute rows, America/Chicago clock)::

    Timestamp (local)      01/05/2026 00:00  (%m/%d/%Y %H:%M)
    Zone West Temp [°F]    TZon_wes, 0.01 degF; two cells "N/A" (a sensor dropout)
    Hall Air Temp (C)      TZon_hal, 0.01 degC
    Zone East Temp [°F]    TZon_eas, 0.01 degF; one cell with its unit written in ("70.12 °F")
    West heater kW         PHea_wes, 0.001 kW
    Hall heater cmd %      conHea_hal, 0.1 %
    East heater kW         PHea_eas, 0.001 kW
    OA Temp [°F]           weaTDryBul, 0.1 degF (the weather the emulator saw)
    Notes                  free text (not mapped)

Heater power and commands follow the readers' convention for rates: the value stamped ``t``
holds over ``[t, t + 10 min)`` (the emulator reports the power of the step that ends at its
stamp, so its power output is moved back by one step; the script checks that it then equals
command x capacity).
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
STUDY = HERE / "measured_study.json"
DEMO_CSV = HERE / "bms_export.csv"
TINY_CSV = HERE.parents[1] / "tests" / "data" / "scenario" / "bms_tiny.csv"
TINY_PERIODS = ("2026-01-05T00:00", "2026-01-07T00:00", "2026-01-07T06:00")
WARMUP_DAYS = 3
CAPACITY_W = {"wes": 1850.0, "hal": 1070.0, "eas": 1850.0}  # the emulator's QHeaMax_<z> [W]


def record(start: str, split: str, end: str) -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """Emulate the experiment: ``(outputs, exogenous, tz)`` on a UTC 10-minute grid from
    ``start`` to ``end`` (local times of the study; the excitation changes seed at ``split``)."""
    from core.scenario import Scenario
    from core.scenario import inputs as study_inputs
    from core.systems import FMUSystem, excitation, sample_fmu_path

    scenario = Scenario.load(STUDY)
    source = scenario.sources["weather"]
    weather, meta = study_inputs.read_weather(
        scenario, {"weather": (scenario.base_dir / source.path).read_bytes()}
    )
    site = study_inputs.site_of(scenario, meta)
    tz = site["tz"]
    step = scenario.system.step
    t0 = pd.Timestamp(start, tz=tz).tz_convert("UTC")
    t_split = pd.Timestamp(split, tz=tz).tz_convert("UTC")
    t1 = pd.Timestamp(end, tz=tz).tz_convert("UTC")
    warm = t0 - pd.Timedelta(days=WARMUP_DAYS)
    # one step past the end: the power stamped at the last row is reported one step later
    grid = pd.date_range(warm, t1 + pd.Timedelta(hours=1), freq=f"{step:g}s", unit="us")
    exo = study_inputs.exogenous(scenario, weather, site, grid)
    controls = [f"conHea_{z}" for z in scenario.zones()]
    before, after = grid[grid < t_split], grid[grid >= t_split]
    u = pd.concat(
        [
            excitation(before, controls, kind="steps", seed=0),
            excitation(after, controls, kind="steps", seed=1),
        ]
    )
    with FMUSystem(sample_fmu_path(), step=step, tz_offset_hours=site["tz_offset_hours"]) as system:
        out = system.simulate(warm, t1 + pd.Timedelta(seconds=step), exo, u, step=step)
    out = out.join(u.reindex(out.index, method="ffill"))
    return out.loc[t0 : t1 + pd.Timedelta(seconds=step)], exo, tz


def bms_table(out: pd.DataFrame, exo: pd.DataFrame, tz: str) -> pd.DataFrame:
    """The BMS export as text cells (display units, local stamps, the cleaning issues)."""
    step = out.index[1] - out.index[0]
    rows = out.index[:-1]
    # power over [t, t + step) is what the emulator reports at t + step
    power = out.filter(like="PHea_").shift(-1).loc[rows]
    for z, cap in CAPACITY_W.items():
        np.testing.assert_allclose(
            power[f"PHea_{z}"].to_numpy(), cap * out.loc[rows, f"conHea_{z}"].to_numpy(),
            rtol=1e-9, atol=1e-6,
        )  # fmt: skip
    f = lambda kelvin: (kelvin - 273.15) * 1.8 + 32.0  # noqa: E731  [degF]
    table = pd.DataFrame(
        {
            "Timestamp (local)": rows.tz_convert(tz).strftime("%m/%d/%Y %H:%M"),
            "Zone West Temp [°F]": [f"{v:.2f}" for v in f(out.loc[rows, "TZon_wes"])],
            "Hall Air Temp (C)": [f"{v - 273.15:.2f}" for v in out.loc[rows, "TZon_hal"]],
            "Zone East Temp [°F]": [f"{v:.2f}" for v in f(out.loc[rows, "TZon_eas"])],
            "West heater kW": [f"{v / 1000:.3f}" for v in power["PHea_wes"]],
            "Hall heater cmd %": [f"{100 * v:.1f}" for v in out.loc[rows, "conHea_hal"]],
            "East heater kW": [f"{v / 1000:.3f}" for v in power["PHea_eas"]],
            "OA Temp [°F]": [f"{v:.1f}" for v in f(exo["weaTDryBul"].reindex(rows))],
            "Notes": "",
        }
    )
    assert (rows[1:] - rows[:-1] == step).all()
    west, east = table.columns[1], table.columns[3]
    table.loc[[37, 38], west] = "N/A"  # a 20-minute sensor dropout (the reader interpolates)
    table.loc[[37, 38], "Notes"] = "sensor offline"
    table.loc[101, east] = table.loc[101, east] + " °F"  # a unit typed into a cell
    table.loc[0, "Notes"] = "trend log start"
    return table


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tiny", action="store_true", help="write the test fixture instead")
    parser.add_argument("--out", type=Path, help="output CSV (default: see --tiny)")
    args = parser.parse_args(argv)
    if args.tiny:
        periods, path = TINY_PERIODS, args.out or TINY_CSV
    else:
        study = json.loads(STUDY.read_text())
        est, val = study["estimation"]["period"], study["validation"]["period"]
        periods, path = (est["start"], val["start"], val["end"]), args.out or DEMO_CSV
    out, exo, tz = record(*periods)
    text = io.StringIO()
    bms_table(out, exo, tz).to_csv(text, index=False, lineterminator="\n")
    path.write_text(text.getvalue(), encoding="utf-8")
    print(f"wrote {path} ({len(out) - 1} rows)", file=sys.stderr)
    return path


if __name__ == "__main__":
    main()
