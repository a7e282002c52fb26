"""The study-editing functions (core.scenario.edit): each returns a new, validated Scenario and
leaves its argument unchanged; the rules a change carries are checked one by one."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pydantic
import pytest

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario, edit
from core.scenario import inputs as ins
from core.scenario.stages import check_runnable

SHA = "a" * 64
SHA2 = "b" * 64


@pytest.fixture
def sample() -> Scenario:
    return Scenario.load(SAMPLE_DATA / "sample_study.json")


def _bms_source(zones=("north", "south")):
    cmap = {f"{z} temp": (f"TZon_{z}", "degF") for z in zones}
    cmap.update({f"{z} kW": (f"PHea_{z}", "kW") for z in zones})
    return edit.csv_source(SHA, "bms.csv", cmap, "time", None, "America/Chicago")


def _two_zone_study():
    sc = edit.new_study("Office B")
    sc = edit.set_site(sc, latitude=41.9, longitude=-87.6, tz="America/Chicago")
    sc = edit.keep_measured(sc, _bms_source())
    return edit.set_floor_area(sc, 300.0)


def test_a_new_study_is_blank_and_says_what_it_lacks():
    sc = edit.new_study("  Office B ")
    assert sc.name == "Office B"
    assert sc.sources == {} and sc.zones() == [] and sc.control.prices is None
    assert sc.estimation.period is None and sc.control.period is None
    # soft comfort bounds by default: a band the heaters cannot hold costs, never fails
    assert sc.control.comfort.soft_weight == edit.DEFAULT_SOFT_WEIGHT
    assert "control.comfort.soft_weight" in edit.provenance(sc)
    with pytest.raises(ScenarioError, match=r"^Site and weather > Weather file"):
        check_runnable(sc)
    with pytest.raises(ScenarioError, match="give the study a name"):
        edit.new_study(" ")


def test_scenarios_are_frozen_and_edits_return_new_ones(sample):
    with pytest.raises(pydantic.ValidationError):
        sample.name = "other"
    with pytest.raises(pydantic.ValidationError):
        sample.control.step = 60.0
    renamed = edit.rename(sample, "B", "about B")
    assert (renamed.name, renamed.description) == ("B", "about B")
    assert sample.name == "Sample study"
    assert renamed.base_dir == sample.base_dir


def test_weather_epw_sets_the_site_and_a_csv_takes_the_zone_of_its_coordinates():
    sc = edit.new_study("x")
    meta = {"latitude": 41.98, "longitude": -87.92, "elevation": 201.0, "tz": "America/Chicago"}
    epw = edit.set_weather_epw(sc, SHA, "chicago.epw", meta)
    assert epw.weather.source == edit.WEATHER
    assert epw.sources[edit.WEATHER].kind == "epw"
    assert (epw.site.latitude, epw.site.tz) == (41.98, "America/Chicago")
    wx = edit.csv_source(SHA2, "wx.csv", {"OAT (F)": ("weaTDryBul", "degF")}, tz="UTC")
    csv = edit.set_weather_csv(epw, wx, 40.71, -74.01)
    assert csv.sources[edit.WEATHER].kind == "csv"
    assert csv.site.tz == "America/New_York" and csv.site.elevation is None
    # the time zone of the CSV's stamps is its own, and can be changed on its own
    assert csv.sources[edit.WEATHER].tz == "UTC"
    moved = edit.set_source_tz(csv, edit.WEATHER, "Europe/Paris")
    assert moved.sources[edit.WEATHER].tz == "Europe/Paris" and moved.site.tz == csv.site.tz
    assert edit.set_source_tz(csv, edit.WEATHER, "from_geography").sources[
        edit.WEATHER
    ].tz == "America/New_York"


def test_csv_source_fills_base_units_and_resolves_from_geography():
    src = edit.csv_source(SHA, "a.csv", [("T", "TZon_z1", None), ("skip", None, None)],
                          tz="from_geography", latitude=48.85, longitude=2.35)  # fmt: skip
    assert list(src.column_map) == ["T"] and src.column_map["T"].unit == "K"
    assert src.tz == "Europe/Paris"
    with pytest.raises(ScenarioError, match="no column is mapped"):
        edit.csv_source(SHA, "a.csv", [("skip", None, None)])


def test_attach_and_detach_sources_fall_back_to_what_needs_no_file(sample):
    prices = edit.csv_source(SHA, "p.csv", {"c/kWh": ("price", "cent/kWh")})
    sc = edit.attach_source(sample, edit.PRICES, prices)
    sc = edit.use_source(sc, "prices", edit.PRICES)
    loads = edit.csv_source(SHA2, "l.csv", {"g": ("intConGai_wes", "W")})
    sc = edit.set_source_loads(sc, loads)
    assert sc.loads.kind == "source" and sc.control.prices.source == edit.PRICES
    sc = edit.detach_source(edit.detach_source(sc, edit.PRICES), edit.LOADS)
    assert sc.control.prices.source is None and sc.loads.kind == "office"
    assert edit.PRICES not in sc.sources and edit.LOADS not in sc.sources
    with pytest.raises(ScenarioError, match=r"^Emulator > System .*'emulator' is the study's"):
        edit.detach_source(sample, "emulator")
    assert edit.detach_source(sample, "no such") is sample


def test_zones_come_from_mapped_columns_and_fmu_names():
    assert edit.zones_in({"a": ("TZon_zone-1", "degF"), "b": ("PHea_zone-2", "kW"),
                          "c": ("weaTDryBul", "degF"), "d": ("TZon_zone-1", "K")}) == [
        "zone-1", "zone-2"
    ]  # fmt: skip
    assert edit.zones_from_fmu(["weaTDryBul", "TZon_a", "conHea_b", "PTot", "TZon_b"]) == ["a", "b"]
    sc = _two_zone_study()
    assert sc.zones() == ["north", "south"]
    assert sc.estimation.outputs == []  # every zone of the model
    assert edit.keep_measured(sc, _bms_source(("east",))).zones() == ["north", "south"]
    # the first data kept also give the sample interval; the model's zones need no areas
    half_hourly = edit.keep_measured(edit.new_study("y"), _bms_source(), step_s=1800.0)
    assert half_hourly.system.step == 1800.0
    assert edit.provenance(half_hourly)["system.step"] == "the sample interval of bms.csv: 1800 s"
    assert ins.model_zones(half_hourly) == ["north", "south"]
    assert edit.keep_measured(sc, _bms_source(), step_s=1800.0).system.step == sc.system.step


def test_set_zones_checks_names_and_drops_what_removed_zones_had(sample):
    sc = edit.set_zone(sample, "wes", facades=[("W", 0.3)], neighbours=["hal"])
    sc = edit.set_comfort(sc, "degC", (21, 24), (16, 30), (7, 19), None,
                          {"eas": {"occupied": (20, 23), "unoccupied": None}})  # fmt: skip
    sc = edit.set_control(sc, heater_limit=0.8)
    out = edit.set_zones(sc, ["wes", "hal"])
    assert out.zones() == ["wes", "hal"]
    assert set(out.loads.zone_areas) == {"wes", "hal"}
    assert out.control.comfort.zones == {}
    assert {c.variable for c in out.control.constraints} == {"conHea_wes", "conHea_hal"}
    assert out.model.zones["wes"].neighbours == ["hal"]
    # the sample's own template fixes its three zones: another set of zones takes the builder
    assert out.model.template == "multizone" and out.model.parameters == []
    assert edit.set_zones(sample, sample.zones()).model.template == "lbnl71t"
    for bad, why in (([], "give 1 to 50 zones"), (["a"] * 2, "named twice"),
                     (["a b"], "not valid"), ([f"z{i}" for i in range(51)], "give 1 to 50")):
        with pytest.raises(ScenarioError, match=rf"^Building data > Zones .*{why}"):
            edit.set_zones(sample, bad)
    fifty = edit.set_zones(sample, [f"z{i}" for i in range(50)])
    assert len(fifty.zones()) == 50


def test_floor_area_is_asked_once_and_split_or_given_per_zone():
    sc = _two_zone_study()
    assert sc.loads.zone_areas == {"north": 150.0, "south": 150.0}
    assert "split evenly" in edit.provenance(sc)["loads.zone_areas.north"]
    sc = edit.set_floor_area(sc, areas={"south": 120.0})
    assert sc.loads.zone_areas == {"north": 150.0, "south": 120.0}
    assert edit.provenance(sc)["loads.zone_areas.south"] == "typed by the user"
    assert ins.floor_areas(sc) == {"north": 150.0, "south": 120.0}
    with pytest.raises(ScenarioError, match=r"^Building data > Zones > Floor area .*positive"):
        edit.set_floor_area(sc, -3.0)
    with pytest.raises(ScenarioError, match="not a zone of the study"):
        edit.set_floor_area(sc, areas={"west": 10.0})
    with pytest.raises(ScenarioError, match=r"Floor area .*no floor area for zone\(s\) north"):
        ins.floor_areas(edit.keep_measured(edit.new_study("y"), _bms_source()))


def test_zone_properties_build_the_model_the_user_described():
    sc = _two_zone_study()
    sc = edit.set_zone(sc, "north", facades=[("north", 0.0)], neighbours=["south"],
                       heater_capacity_w=4500.0)  # fmt: skip
    sc = edit.set_zone(sc, "south", facades=[("S", 0.4), ("Wes", 0.2)])
    assert sc.model.zones["south"].neighbours == ["north"]  # the other side follows
    model = ins.build_model(sc, {})
    table = model.parameters
    assert set(model.states) == {"TZon_north", "TMas_north", "TZon_south", "TMas_south"}
    assert table.at["QHeaMax_north", "Value"] == 4500.0
    assert table.at["QHeaMax_south", "Value"] == pytest.approx(100.0 * 150.0)  # 100 W/m2 guess
    assert "RPar_north_south" in table.index
    # solar apertures: windows only where glazed; 0.5 * share * (3 m * sqrt(150 m2))
    assert "aSol_north" not in table.index
    side = 3.0 * np.sqrt(150.0)
    assert table.at["aSolSou_south", "Value"] == pytest.approx(0.5 * 0.4 * side, rel=1e-12)
    assert table.at["aSolWes_south", "Value"] == pytest.approx(0.5 * 0.2 * side, rel=1e-12)
    assert {"weaHGloSou", "weaHGloWes"} <= set(model.disturbances)
    # an interior zone without neighbours exchanges no heat: refused on the Model page
    lonely = edit.set_zone(edit.set_zone(sc, "north", neighbours=[]), "north", facades=[])
    with pytest.raises(ScenarioError, match=r"^Model > Zones .*zone 'north' has no exterior"):
        ins.build_model(lonely, {})
    with pytest.raises(ScenarioError, match="heater capacity of north must be positive"):
        edit.set_zone(sc, "north", heater_capacity_w=0.0)
    with pytest.raises(ScenarioError, match="neighbours of north must be other zones"):
        edit.set_zone(sc, "north", neighbours=["north"])


def test_a_multizone_written_out_in_options_builds_as_written(sample):
    from core.models.templates import multizone

    options = {"zones": ["wes", "eas"], "exterior": {"wes": "Wes", "eas": "Eas"},
               "adjacency": [["wes", "eas"]], "area": 30.0, "heater": "signal"}  # fmt: skip
    sc = sample.with_changes({"model": {"template": "multizone", "options": options}})
    built = ins.build_model(sc, {})
    pd.testing.assert_frame_equal(built.parameters, multizone(**options).parameters)
    assert "aSol_wes" in built.parameters.index  # windows from the exterior orientations


def test_heater_capacity_defaults_from_the_highest_measured_power():
    sc = _two_zone_study()
    index = pd.date_range("2023-03-01", periods=4, freq="h", tz="UTC")
    frame = pd.DataFrame({"PHea_north": [0.0, 2345.0, 1000.0, np.nan],
                          "PHea_south": [0.0, 0.0, 0.0, 0.0]}, index=index)  # fmt: skip
    out = edit.defaults_from_measured(sc, frame, "bms.csv")
    assert out.model.zones["north"].heater_capacity == 2400.0
    assert "south" not in out.model.zones  # never heated: no default from it
    note = edit.provenance(out)["model.zones.north.heater_capacity"]
    assert note == "highest measured heater power in bms.csv: 2.35 kW, rounded up"
    typed = edit.set_zone(sc, "north", heater_capacity_w=5000.0)
    assert edit.defaults_from_measured(typed, frame).model.zones["north"].heater_capacity == 5000


def test_templates_follow_the_zones(sample):
    sc = _two_zone_study()
    one = edit.set_template(sc, "2R2C", "south")
    assert one.model.options == {"heater": "signal", "zone": "south"}
    assert one.estimation.outputs == ["TZon_south"]
    assert ins.model_zones(one) == ["south"]
    assert ins.model_zones(edit.set_template(one, "multizone")) == ["north", "south"]
    assert ins.model_zones(sample) == sample.zones()  # the sample's own template
    with pytest.raises(ScenarioError, match=r"^Model > Template .*unknown template 'x'"):
        edit.set_template(sc, "x")
    kept = edit.set_parameters(sample, [{"name": "CAir_wes", "value": 1e6}])
    kept = edit.set_parameters(kept, [{"name": "CAir_wes", "free": False}])
    assert [(p.value, p.free) for p in kept.model.parameters] == [(1e6, False)]
    assert edit.set_template(kept, "lbnl71t") is kept  # the same template keeps the overrides
    table = pd.DataFrame({"Value": [1.0, 2.0], "Minimum": [0.0, 0.0], "Maximum": [9.0, 9.0],
                          "Free": [True, True]}, index=["a", "b"])  # fmt: skip
    changed = table.copy()
    changed.loc["b", "Value"] = 3.0
    assert edit.parameter_changes(changed, table) == [
        {"name": "b", "value": 3.0, "minimum": 0.0, "maximum": 9.0, "free": True}
    ]


def test_periods_default_from_the_measured_data_in_local_time():
    sc = edit.set_site(edit.new_study("x"), tz="America/Chicago")
    # local days around the March DST change, the data in UTC; the last stamp (23:50 on the
    # 15th) cannot cover that day's end, so 9 whole days: 6 (70 %, rounded) train, 3 validate
    first = pd.Timestamp("2023-03-06 06:00", tz="UTC")  # 00:00 CST
    last = pd.Timestamp("2023-03-16 04:50", tz="UTC")  # 23:50 CDT on the 15th
    out = edit.keep_measured(sc, _bms_source(), (first, last))
    assert (out.estimation.period.start, out.estimation.period.end) == (
        "2023-03-06T00:00", "2023-03-12T00:00"
    )  # fmt: skip
    assert (out.validation.period.start, out.validation.period.end) == (
        "2023-03-12T00:00", "2023-03-15T00:00"
    )  # fmt: skip
    assert (out.control.period.start, out.control.period.end) == (
        "2023-03-06T00:00", "2023-03-15T00:00"
    )  # fmt: skip
    # periods already set are the user's: keeping data again does not move them
    moved = edit.set_period(out, "control", "2023-03-14T00:00", "2023-03-15T00:00")
    again = edit.keep_measured(moved, _bms_source(), (first, last))
    assert again.control.period == moved.control.period
    # one day of data: split by the hour
    short = edit.default_periods(sc, "2023-03-06T00:00", "2023-03-06T20:00")
    assert (short.estimation.period.end, short.validation.period.end) == (
        "2023-03-06T14:00", "2023-03-06T20:00"
    )  # fmt: skip
    with pytest.raises(ScenarioError, match="too short"):
        edit.default_periods(sc, "2023-03-06T00:00", "2023-03-06T01:00")


def test_period_errors_name_the_page_and_field(sample):
    sc = edit.set_site(edit.new_study("x"), tz="UTC")
    with pytest.raises(ScenarioError, match=r"^Model > Periods > Training period \(estimation"):
        ins.periods_of(sc)
    with pytest.raises(ScenarioError, match=r"^Control > Problem > Control period .*end"):
        edit.set_period(sample, "control", "2026-01-12T00:00", "2026-01-11T00:00")
    with pytest.raises(ScenarioError, match=r"Training period .*pick a first day"):
        edit.set_period_days(sample, "training", None, 3)
    days = edit.set_period_days(sample, "validation", pd.Timestamp("2026-01-09"), 2)
    assert (days.validation.period.start, days.validation.period.end) == (
        "2026-01-09T00:00", "2026-01-11T00:00"
    )  # fmt: skip
    no_tariff = sample.with_changes({"control.prices": None})
    with pytest.raises(ScenarioError, match=r"^Building data > Prices .*a cost problem needs"):
        check_runnable(no_tariff)
    check_runnable(edit.set_control(no_tariff, problem="energy"))
    no_control = sample.with_changes({"control.period": None})
    with pytest.raises(ScenarioError, match=r"^Control > Problem > Control period .*not set"):
        check_runnable(no_control)
    check_runnable(no_control, closed_loop=False)  # training needs no control period


def test_control_settings_and_the_heater_limit(sample):
    sc = edit.set_control(sample, problem="energy", horizon_s=43200, step_s=900,
                          heater_limit=0.6, baseline="none", estimator="none")  # fmt: skip
    c = sc.control
    assert (c.problem, c.horizon, c.step, c.baseline.kind, c.estimator) == (
        "energy", 43200.0, 900.0, "none", "none"
    )  # fmt: skip
    assert edit.heater_limit(sc) == 0.6
    assert sorted(x.variable for x in c.constraints) == [f"conHea_{z}" for z in sorted(sc.zones())]
    assert edit.heater_limit(edit.set_control(sc, heater_limit=1.0)) == 1.0
    assert edit.set_control(sc, heater_limit=1.0).control.constraints == []
    assert edit.set_control(sample) is sample
    with pytest.raises(ScenarioError, match=r"^Control > Problem \(control.problem\)"):
        edit.set_control(sample, problem="comfort")
    with pytest.raises(ScenarioError, match="Heater limit"):
        edit.set_control(sample, heater_limit=1.5)
    extra = edit.add_constraint(sample, "TZon_wes", "dLTE", 2.0, "K/h")
    assert extra.control.constraints[-1].kind == "dLTE"
    with pytest.raises(ScenarioError, match="unknown kind 'between'"):
        edit.add_constraint(sample, "TZon_wes", "between", 1.0)


def test_comfort_and_prices_keep_their_uploads(sample):
    bounds = edit.csv_source(SHA, "b.csv", {"lo": ("TZonMin_wes", "degC")})
    sc = edit.use_source(edit.attach_source(sample, edit.COMFORT, bounds), "comfort",
                         edit.COMFORT)  # fmt: skip
    sc = edit.set_comfort(sc, "degF", (70, 76), (60, 86), (6, 20), 2.0,
                          {"hal": {"occupied": (68, 74), "unoccupied": None},
                           "eas": {"occupied": None, "unoccupied": None}})  # fmt: skip
    comfort = sc.control.comfort
    assert comfort.unit == "degF" and comfort.source == edit.COMFORT
    assert set(comfort.zones) == {"hal"} and comfort.zones["hal"].occupied == (68.0, 74.0)
    sc = edit.set_prices(sc, 0.2, "$/kWh", True, [(16, 20, 3.0)], [(12.5, 8, 18)])
    prices = sc.control.prices
    assert prices.windows == [(16.0, 20.0, 3.0)] and prices.weekdays_only
    assert prices.demand_charges[0].price == 12.5 and prices.demand_charges[0].end_hour == 18
    # the preview is the runs' own function: the tariff at 17:00 local on a weekday is x3
    index = pd.date_range("2026-01-12 06:00", periods=24, freq="h", tz="UTC")
    price = ins.tariff(sc, index, "America/Chicago")["price"]
    five_pm = price[index.tz_convert("America/Chicago").hour == 17].iloc[0]
    assert five_pm == pytest.approx(3 * 0.2 / 3.6e6, rel=1e-12)
    with pytest.raises(ScenarioError, match=r"^Building data > Prices .*set the tariff first"):
        edit.use_source(sc.with_changes({"control.prices": None}), "prices", None)


def test_a_new_fmu_resets_the_wiring(sample):
    wired = edit.set_wiring(sample, {"u_west": "conHea_wes", "weaTDryBul": "weaTDryBul"},
                            ["TZon_wes"], 300)  # fmt: skip
    assert wired.system.inputs_map == {"u_west": "conHea_wes"}  # same names need no entry
    assert wired.system.outputs == ["TZon_wes"] and wired.system.step == 300.0
    wired = wired.with_changes({"system.parameters": {"k": 1.0}})
    fmu = edit.set_fmu(wired, SHA, "mine.fmu")
    assert fmu.system.source == edit.EMULATOR and fmu.sources[edit.EMULATOR].sha256 == SHA
    assert (fmu.system.inputs_map, fmu.system.outputs, fmu.system.parameters) == (None, None, {})
    back = edit.set_sample_fmu(fmu)
    assert back.sources[edit.EMULATOR].path == "builtin:sample_fmu"
    with pytest.raises(ScenarioError, match="at least one measured output"):
        edit.set_wiring(sample, {}, [])
    # a study without zones takes them from the FMU's variables (or the sample building's)
    blank = edit.new_study("x")
    names = ["weaTDryBul", "conHea_a-1", "TZon_a-1", "TZon_b", "PTot"]
    assert edit.set_fmu(blank, SHA, "mine.fmu", names).zones() == ["a-1", "b"]
    assert edit.set_fmu(fmu, SHA2, "other.fmu", names).zones() == sample.zones()
    from core.models.sample import SAMPLE_ZONES

    assert edit.set_sample_fmu(blank).zones() == list(SAMPLE_ZONES)


def test_measured_system_needs_kept_measured_data(sample):
    with pytest.raises(ScenarioError, match=r"^Building data > Measured data: no measured"):
        edit.use_measured_system(sample)
    src = edit.csv_source(SHA, "bms.csv", {"T": ("TZon_wes", "degF"), "P": ("PHea_wes", "kW")})
    sc = edit.use_measured_system(edit.keep_measured(sample, src))
    assert (sc.system.kind, sc.system.source) == ("measured", edit.MEASURED)
    assert sc.zones() == sample.zones()  # the study had zones: they stay


def test_office_loads_preview_is_the_runs_profile():
    sc = edit.set_office_loads(_two_zone_study(), 15.0, (0.5, 0.3, 0.2))
    index = pd.date_range("2023-03-06 06:00", periods=48, freq="h", tz="UTC")
    gains = ins.office_gains(sc, index, "America/Chicago")
    from core.exodata import office_schedule

    total = gains.filter(like="_north").sum(axis=1)
    # the peak gain [W/m2] times the zone's floor area, shaped by the office schedule
    want = 15.0 * 150.0 * office_schedule(index, "America/Chicago")
    np.testing.assert_allclose(total.to_numpy(), np.asarray(want, dtype=float), rtol=1e-12)
    assert list(gains.filter(like="_north").columns) == [
        "intConGai_north", "intRadGai_north", "intLatGai_north"
    ]  # fmt: skip


def test_edits_round_trip_through_json():
    sc = _two_zone_study()
    sc = edit.set_zone(sc, "north", facades=[("Nor", 0.25)], heater_capacity_w=3000.0)
    again = Scenario.from_json(json.loads(sc.to_json()))
    assert again == sc
