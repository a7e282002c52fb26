"""A cooled building of the user's own, from its BMS export to MPC (issue 16).

One zone cooled by a heat pump (its COP from a table of the outdoor temperature) and heated by
its electric heater. The BMS export records the zone temperature, the outdoor temperature and
the electric powers (not the signals): the cooling signal is derived through the COP, the model
fitted and validated, and MPC and the heating-and-cooling thermostat run on the fitted model in
a Chicago July afternoon with a time-of-use price.
"""

from __future__ import annotations

import io

import pandas as pd
import pytest

from core.exodata import derive_weather, office_loads, read_epw
from core.models import simulate
from core.models.templates import ZoneProperties, from_zones
from core.scenario import edit, run
from core.scenario import inputs as ins
from core.scenario.schema import PlantSpec
from core.store import Store
from core.systems import excitation

TZ = "America/Chicago"
ZONE, AREA = "lab", 60.0
COP = [[20.0, 5.0], [35.0, 3.0]]  # degC, COP


def _export(chicago_epw, plant):
    truth = from_zones("2R2C", {ZONE: ZoneProperties(AREA, (("Sou", 0.3),), (), 6000.0,
                                                      None, plant)})  # fmt: skip
    weather, meta = read_epw(chicago_epw, year=2023)
    index = pd.date_range("2023-07-10 05:00", "2023-07-13 05:00", freq="10min", tz="UTC")
    wx = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    wx = wx.reindex(wx.index.union(index)).interpolate("time").reindex(index)
    exo = wx.join(office_loads(index, {ZONE: AREA}, tz=TZ))
    u = excitation(index, list(truth.controls), kind="prbs", seed=5, hold=3600)
    out = simulate(truth, exo, u, dict.fromkeys(truth.states, 297.15))
    frame = pd.DataFrame({"Time": index.tz_convert(TZ).strftime("%Y-%m-%d %H:%M")})
    frame["Lab Temp (degC)"] = out[f"TZon_{ZONE}"].to_numpy() - 273.15
    frame["OAT (degC)"] = exo["weaTDryBul"].to_numpy() - 273.15
    frame["Lab Htg kW"] = out[f"PHea_{ZONE}"].to_numpy() / 1000.0
    frame["Lab Clg kW"] = out[f"PCoo_{ZONE}"].to_numpy() / 1000.0
    return frame.to_csv(index=False, float_format="%.4f").encode(), out, truth


@pytest.mark.slow
def test_a_cooled_building_goes_from_its_export_to_mpc(tmp_path, chicago_epw):
    spec = {"kind": "heat_pump", "capacity": 5000.0, "cop": {"points": COP}}
    sc = edit.new_study("Lab in July")
    plant = ins.plant_of(sc, PlantSpec.model_validate(spec), f"model.zones.{ZONE}.cooling")
    data, truth, truth_model = _export(chicago_epw, plant)
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        epw_sha = store.put_file(chicago_epw, chicago_epw.name, kind="epw", project="L")
        bms_sha = store.put_file(io.BytesIO(data), "bms.csv", kind="csv", project="L")
        _, meta = read_epw(chicago_epw)
        sc = edit.set_weather_epw(sc, epw_sha, chicago_epw.name, meta)
        cmap = {"Lab Temp (degC)": (f"TZon_{ZONE}", "degC"), "OAT (degC)": ("weaTDryBul", "degC"),
                "Lab Htg kW": (f"PHea_{ZONE}", "kW"), "Lab Clg kW": (f"PCoo_{ZONE}", "kW")}  # fmt: skip
        source = edit.csv_source(bms_sha, "bms.csv", cmap, "Time", "%Y-%m-%d %H:%M", TZ)
        sc = edit.keep_measured(sc, source, (truth.index[0], truth.index[-1]))
        sc = edit.use_measured_system(sc)
        sc = edit.set_floor_area(sc, AREA)
        sc = edit.set_template(sc, "2R2C", ZONE)
        sc = edit.set_zone(sc, ZONE, facades=[("Sou", 0.3)], heater_capacity_w=6000.0)
        sc = edit.set_plant(sc, ZONE, "cooling", spec)
        c = sc.control.comfort  # hard bounds: both controllers keep the band, compared at cost
        sc = edit.set_comfort(sc, c.unit, c.occupied, c.unoccupied, c.schedule, None)
        sc = edit.set_summer_comfort(sc, [6, 7, 8], (23.0, 26.0), (18.0, 30.0))
        sc = edit.set_prices(sc, 0.10, "$/kWh", False, [(12.0, 18.0, 3.0)])
        sc = edit.set_control(sc, problem="cost", horizon_s=12 * 3600, step_s=1800)
        sc = edit.set_period(sc, "control", "2023-07-12T06:00", "2023-07-12T18:00")
        run_id = run(sc, store)
        assert store.run_info(run_id)["status"] == "succeeded"
        metrics = store.metrics(run_id)
        rmse = metrics[metrics["metric"] == "RMSE"].set_index("output")["value"]
        assert rmse[f"TZon_{ZONE}"] < 0.3, rmse  # the model class holds the truth
        fitted = store.parameters(run_id)["Value"]
        assert fitted[f"QCooMax_{ZONE}"] == truth_model.parameters.at[f"QCooMax_{ZONE}", "Value"]
        kpis = store.kpis(run_id).pivot(index="kpi", columns="controller", values="value")
        assert kpis.loc["cost_tot", "mpc"] <= kpis.loc["cost_tot", "baseline"]
        # the MPC rides the upper bound; it sees the weather linear between its 30-min nodes
        # and the plant (the fitted model) the 10-min record, so it overshoots by hundredths of
        # a kelvin (0.13 K.h over the afternoon here): far below a degree-hour
        assert kpis.loc["tdis_tot", "mpc"] < 0.3
        mpc = store.timeseries(run_id, "mpc")
        assert mpc[f"PCoo_{ZONE}"].max() > 0  # it cooled (a July afternoon)
        assert not ((mpc[f"conHea_{ZONE}"] > 1e-6) & (mpc[f"conCoo_{ZONE}"] > 1e-6)).any()
        base = store.timeseries(run_id, "baseline")
        assert base[f"PCoo_{ZONE}"].max() > 0  # the thermostat cools the cooled zone too
