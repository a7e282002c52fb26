"""A user's own two-zone building, set up with the editing functions alone, runs to MPC.

The building is not the sample: zones ``north-wing`` and ``south-wing``, their own areas,
facades and heaters. Its BMS export (degF, kW, local time across no DST change) is simulated
here from a known RC model of the same structure on the real Chicago TMY3 weather, so the fit
can be checked against the truth; then the study is built as the wizard builds it (new study,
EPW, keep the measured data -> zones and periods, floor area once, facades, tariff) and run.
"""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest

from core.exodata import derive_weather, office_loads, read_epw
from core.models import simulate
from core.models.templates import ZoneProperties, from_zones
from core.scenario import edit, run
from core.scenario.stages import check_runnable
from core.store import CLOSED_LOOP, Store
from core.systems import excitation

TZ = "America/Chicago"
ZONES = {"north-wing": (120.0, "Nor", 0.25, 9000.0), "south-wing": (80.0, "Sou", 0.4, 6000.0)}


def _export(chicago_epw) -> tuple[bytes, pd.DataFrame]:
    """Three days of 10-minute BMS rows, simulated from the true model: (CSV bytes, frame)."""
    props = {z: ZoneProperties(a, ((o, w),), tuple(n for n in ZONES if n != z), q)
             for z, (a, o, w, q) in ZONES.items()}  # fmt: skip
    truth = from_zones("multizone", props)
    weather, meta = read_epw(chicago_epw, year=2023)
    index = pd.date_range("2023-02-06 06:00", "2023-02-09 06:00", freq="10min", tz="UTC")
    wx = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    wx = wx.reindex(wx.index.union(index)).interpolate("time").reindex(index)
    gains = office_loads(index, {z: v[0] for z, v in ZONES.items()}, tz=TZ)
    exo = wx.join(gains)
    u = excitation(index, list(truth.controls), kind="prbs", seed=3, hold=3600)
    x0 = dict.fromkeys(truth.states, 293.15)
    out = simulate(truth, exo, u, x0)
    local = index.tz_convert(TZ).strftime("%m/%d/%Y %I:%M %p")
    frame = pd.DataFrame({"Timestamp": local})
    for z in ZONES:
        word = z.split("-")[0].title()
        frame[f"{word} Wing Space Temp (°F)"] = (out[f"TZon_{z}"].to_numpy() - 273.15) * 1.8 + 32
        frame[f"{word} Wing Htg kW"] = out[f"PHea_{z}"].to_numpy() / 1000.0
    text = frame.to_csv(index=False, float_format="%.3f", lineterminator="\n")
    return text.encode(), out


@pytest.mark.slow
def test_a_two_zone_building_of_its_own_goes_from_export_to_mpc(tmp_path, chicago_epw):
    data, truth = _export(chicago_epw)
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        epw_sha = store.put_file(chicago_epw, chicago_epw.name, kind="epw", project="B")
        bms_sha = store.put_file(io.BytesIO(data), "rtu_export.csv", kind="csv", project="B")
        _, meta = read_epw(chicago_epw)
        sc = edit.new_study("Office B")
        sc = edit.set_weather_epw(sc, epw_sha, chicago_epw.name, meta)
        cmap = {}
        for z in ZONES:
            word = z.split("-")[0].title()
            cmap[f"{word} Wing Space Temp (°F)"] = (f"TZon_{z}", "degF")
            cmap[f"{word} Wing Htg kW"] = (f"PHea_{z}", "kW")
        source = edit.csv_source(bms_sha, "rtu_export.csv", cmap, "Timestamp",
                                 "%m/%d/%Y %I:%M %p", TZ)  # fmt: skip
        sc = edit.keep_measured(sc, source, (truth.index[0], truth.index[-1]))
        assert sc.zones() == list(ZONES)
        # periods from the data: 2 whole local days of 3 for training, 1 for validation
        assert (sc.estimation.period.start, sc.validation.period.end) == (
            "2023-02-06T00:00", "2023-02-09T00:00"
        )  # fmt: skip
        sc = edit.use_measured_system(sc)
        sc = edit.set_floor_area(sc, 200.0)
        sc = edit.set_floor_area(sc, areas={z: v[0] for z, v in ZONES.items()})
        for z, (_, orientation, share, _) in ZONES.items():
            sc = edit.set_zone(sc, z, facades=[(orientation, share)],
                               neighbours=[n for n in ZONES if n != z])  # fmt: skip
        sc = edit.defaults_from_measured(sc, truth, "rtu_export.csv")
        sc = edit.set_prices(sc, 0.12, "$/kWh", False, [(16.0, 20.0, 4.0)])
        sc = edit.set_control(sc, problem="cost", horizon_s=6 * 3600, step_s=1800)
        sc = edit.set_period(sc, "control", "2023-02-08T12:00", "2023-02-08T18:00")
        check_runnable(sc)
        run_id = run(sc, store)
        info = store.run_info(run_id)
        assert info["status"] == "succeeded" and info["kind"] == CLOSED_LOOP
        kpis = store.kpis(run_id)
        assert set(kpis["controller"]) == {"mpc", "baseline"}
        cost = kpis[kpis["kpi"] == "cost_tot"].set_index("controller")["value"]
        assert cost["mpc"] > 0 and cost["baseline"] > 0
        # the model class holds the truth, so the validation day is predicted within a few
        # tenths of a kelvin (the CSV keeps 3 decimals of degF; the fit starts from guesses)
        metrics = store.metrics(run_id)
        rmse = metrics[metrics["metric"] == "RMSE"].set_index("output")["value"]
        assert set(rmse.index) == {f"TZon_{z}" for z in ZONES}
        assert (rmse < 0.3).all(), rmse
        # the heater capacities came from the data (highest measured power, rounded up)
        fitted = store.parameters(run_id)
        for z, (*_, q_true) in ZONES.items():
            peak = float(truth[f"PHea_{z}"].max())
            assert fitted.at[f"QHeaMax_{z}", "Value"] == np.ceil(peak / 100.0) * 100.0
            assert peak == pytest.approx(q_true, rel=1e-9)  # PRBS reaches full power
