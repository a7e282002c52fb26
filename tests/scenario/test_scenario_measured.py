"""Studies on measured data: a BMS export (made on the sample emulator) fitted, validated and
controlled on the fitted model as the plant, through the same runner as the emulator studies."""

from __future__ import annotations

import importlib.util
import io

import numpy as np
import pandas as pd
import pytest

from core.errors import DataError, ScenarioError
from core.scenario import SAMPLE_DATA, Scenario, execute, resolve_inputs, run
from core.scenario import inputs as ins
from core.scenario.measured import PLANT_NOTE, plant_state, read_measured, with_measured_exogenous
from core.store import Store

# The emulator study's bar for a model fitted to the sample emulator (MPCPy's LBNL71T fit is
# ~0.5 K); the RC model is fitted to data of the same emulator, so the same bar holds here.
RMSE_MAX_K = 0.5
UTC = "UTC"


def _kpi_table(store: Store, run_id: int) -> dict:
    kpis = store.kpis(run_id)
    return {c: dict(zip(g["kpi"], g["value"], strict=True)) for c, g in kpis.groupby("controller")}


def _rmse(store: Store, run_id: int) -> pd.Series:
    metrics = store.metrics(run_id)
    return metrics[metrics["metric"] == "RMSE"].set_index("output")["value"]


def test_measured_study_runs_and_is_stored(measured_scenario, tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        messages = []
        run_id = run(measured_scenario, store, progress=lambda f, m: messages.append((f, m)))
        info = store.run_info(run_id)
        assert info["status"] == "succeeded", info["error"]
        fractions = [f for f, _ in messages]
        assert fractions == sorted(fractions) and fractions[-1] == 1.0
        assert "reading the measured data" in [m for _, m in messages]
        assert store.series_names(run_id) == [
            "baseline", "exogenous", "experiment", "mpc", "validation"
        ]  # fmt: skip
        system = info["solver_stats"]["system"]
        assert system["kind"] == "measured" and system["file"] == "bms_tiny.csv"
        assert system["notes"][0] == PLANT_NOTE and "fitted RC model" in system["plant"]
        assert "conHea_wes = PHea_wes / 1850 (the model's heater factor)" in system["notes"]
        assert any("interpolated" in issue for issue in system["issues"])  # the N/A cells

        rmse = _rmse(store, run_id)
        assert set(rmse.index) == {"TZon_wes", "TZon_hal", "TZon_eas"}
        assert (rmse <= RMSE_MAX_K).all(), rmse
        table = _kpi_table(store, run_id)
        # the thermostat holds the lower bound + 0.5 K until 18:00 and the x5 tariff starts at
        # 18:00; the cost-optimal MPC rides the 22 degC bound, so it pays less
        assert table["mpc"]["cost_tot"] < table["baseline"]["cost_tot"]
        assert table["baseline"]["ener_tot"] > 0  # both had to heat (start at 22.2 degC)

        area = sum(measured_scenario.loads.zone_areas.values())
        for controller in ("mpc", "baseline"):
            frame = store.timeseries(run_id, controller, variables=["PTot"]).dropna()
            # the energy KPI again from the stored power [W] -> kWh/m2, each sample held over
            # the interval ending at it (held power integrated as held; the record's first
            # sample is one record step after the start): float rounding only (1e-9)
            t = (frame.index - frame.index[0]).total_seconds().to_numpy()
            dts = np.diff(t, prepend=t[0] - (t[1] - t[0]))
            energy = np.sum(frame["PTot"].to_numpy() * dts) / 3.6e6 / area
            assert table[controller]["ener_tot"] == pytest.approx(energy, rel=1e-9)

        # the plant is the fitted model: simulating it (core.models.simulate, a second
        # implementation of the exact zero-order hold) under the stored MPC controls from the
        # stored start state gives the stored zone temperatures (1e-6 K: float rounding only)
        from core.models import simulate

        inputs = resolve_inputs(measured_scenario)
        fitted = ins.build_model(measured_scenario, inputs).with_table(store.parameters(run_id))
        mpc = store.timeseries(run_id, "mpc")
        exo = store.timeseries(run_id, "exogenous")
        c0, c1 = measured_scenario.control.period.bounds("America/Chicago")
        index = exo.index[(exo.index >= c0) & (exo.index <= c1)]
        controls = mpc[list(fitted.controls)].reindex(index, method="ffill")
        sim = simulate(fitted, exo.loc[index], controls, system["plant_x_init"])
        zones = [f"TZon_{z}" for z in measured_scenario.zones()]
        np.testing.assert_allclose(
            mpc.loc[index, zones].to_numpy(), sim[zones].to_numpy(), rtol=0, atol=1e-6
        )


def test_measured_csv_is_read_in_base_units_and_utc(measured_scenario):
    inputs = resolve_inputs(measured_scenario)
    model = ins.build_model(measured_scenario, inputs)
    data = read_measured(measured_scenario, inputs, model, "America/Chicago")
    frame = data.frame
    # first row: 01/05/2026 00:00 in Chicago (CST, UTC-6) is 06:00 UTC
    t0 = pd.Timestamp("2026-01-05 06:00", tz=UTC)
    assert frame.index[0] == t0 and frame.index[1] - t0 == pd.Timedelta("10min")
    f_to_k = lambda f: (f - 32.0) / 1.8 + 273.15  # noqa: E731  hand conversion, degF -> K
    row = frame.loc[t0]
    assert row["TZon_wes"] == pytest.approx(f_to_k(75.26), abs=1e-9)
    assert row["TZon_hal"] == pytest.approx(22.24 + 273.15, abs=1e-9)
    assert row["conHea_wes"] == pytest.approx(1387.0 / 1850.0, abs=1e-12)  # 1.387 kW / 1850 W
    assert row["conHea_hal"] == 0.0  # "0.0" %
    # the two N/A cells (06:10 and 06:20 local) lie on the line from 74.07 degF to 69.81 degF
    for k, minutes in ((1, 10), (2, 20)):
        t = pd.Timestamp("2026-01-05 12:00", tz=UTC) + pd.Timedelta(minutes=minutes)
        assert frame.at[t, "TZon_wes"] == pytest.approx(f_to_k(74.07 - k * 4.26 / 3), abs=1e-9)
    # the cell written "77.39 °F" is read as 77.39 degF
    assert frame.at[pd.Timestamp("2026-01-05 22:50", tz=UTC), "TZon_eas"] == pytest.approx(
        f_to_k(77.39), abs=1e-9
    )
    assert data.exogenous == ("weaTDryBul",)

    # the measured outdoor temperature is the sample weather the emulator saw, rounded to
    # 0.1 degF in the export: at most 0.05 degF = 0.0278 K apart from the EPW on the same UTC
    # instants. Read in the wrong zone, one hour off, it would be more than 0.1 K apart.
    weather, meta = ins.read_weather(measured_scenario, inputs)
    site = ins.site_of(measured_scenario, meta)
    grid = ins.study_grid(measured_scenario, site["tz"])
    exo = ins.exogenous(measured_scenario, weather, site, grid)
    oat = frame["weaTDryBul"]
    epw = exo["weaTDryBul"].reindex(oat.index)
    assert np.abs(oat - epw).max() <= 0.05 / 1.8 + 1e-9
    shifted = exo["weaTDryBul"].reindex(oat.index + pd.Timedelta("1h")).to_numpy()
    assert np.nanmax(np.abs(oat.to_numpy() - shifted)) > 0.1
    merged, notes = with_measured_exogenous(exo, data, site["tz"])
    np.testing.assert_allclose(merged.loc[oat.index, "weaTDryBul"], oat, rtol=0, atol=1e-9)
    later = exo.index > oat.index[-1]
    pd.testing.assert_series_equal(merged.loc[later, "weaTDryBul"], exo.loc[later, "weaTDryBul"])
    assert notes == [
        "weaTDryBul: measured values replace the weather file's / load profile's from "
        "2026-01-05 00:00 to 2026-01-07 06:00"
    ]


def test_a_csv_sampled_otherwise_is_resampled_to_the_system_step(measured_scenario):
    scenario = measured_scenario.with_changes({"system.step": "20min"})
    inputs = resolve_inputs(scenario)
    # the west heater off for the second 10 minutes of the first 20 (else the staircase holds
    # each level for 6 h and every 20-minute mean equals its first sample)
    inputs["bms"] = _edit_csv(inputs["bms"].decode(), [1], "West heater kW", "0.000").encode()
    model = ins.build_model(scenario, inputs)
    data = read_measured(scenario, inputs, model, "America/Chicago")
    assert data.frame["PHea_wes"].iloc[0] == pytest.approx(0.5 * 1387.0, abs=1e-9)
    assert data.notes[0] == (
        "the measured data (bms_tiny.csv): sampled every 600 s (median), resampled to the "
        "study's sample interval of 1200 s"
    )
    every10 = read_measured(measured_scenario, inputs, model, "America/Chicago").frame
    frame = data.frame
    assert (np.diff(frame.index.asi8) == 1200 * 10**9).all() and frame.index[0] == every10.index[0]
    # temperatures are instants: the 20-minute rows are the 10-minute rows at those instants;
    # a power (and the signal from it) holds over its 10 minutes: the 20-minute value is the
    # mean of the two 10-minute values in [t, t + 20 min) (1e-9: float rounding)
    t = frame.index[:-1]
    np.testing.assert_allclose(frame.loc[t, "TZon_hal"], every10.loc[t, "TZon_hal"], atol=1e-9)
    for col in ("PHea_wes", "conHea_wes", "conHea_hal"):
        pairs = 0.5 * (every10.loc[t, col].to_numpy() + every10[col].shift(-1).loc[t].to_numpy())
        np.testing.assert_allclose(frame.loc[t, col], pairs, rtol=0, atol=1e-9)


def test_a_csv_with_a_skipped_row_is_put_back_on_its_grid(measured_scenario):
    inputs = resolve_inputs(measured_scenario)
    lines = inputs["bms"].decode().splitlines(keepends=True)
    # the 05:50 row goes missing, just before the west heater steps from 1.387 kW to 0 at 06:00
    assert lines[36].startswith("01/05/2026 05:50,") and ",0.000," in lines[37]
    inputs["bms"] = "".join(lines[:36] + lines[37:]).encode()
    model = ins.build_model(measured_scenario, inputs)
    frame = read_measured(measured_scenario, inputs, model, "America/Chicago").frame
    assert (np.diff(frame.index.asi8) == 600 * 10**9).all()
    t = pd.Timestamp("2026-01-05 11:50", tz=UTC)  # 05:50 CST
    # a temperature is interpolated between its neighbours (an instant)...
    mid = 0.5 * (
        frame.at[t - pd.Timedelta("10min"), "TZon_hal"]
        + frame.at[t + pd.Timedelta("10min"), "TZon_hal"]
    )
    assert frame.at[t, "TZon_hal"] == pytest.approx(mid, abs=1e-9)
    # ...a heater power holds from 05:40 until the next logged value (the readers' rule), not
    # halfway to the next one
    assert frame.at[t, "PHea_wes"] == pytest.approx(1387.0, abs=1e-9)
    assert frame.at[t + pd.Timedelta("10min"), "PHea_wes"] == 0.0


def test_plant_start_state_is_the_steady_state():
    from core.models import lbnl71t

    model = lbnl71t()
    d = np.zeros(len(model.disturbances))
    temps = [i for i, n in enumerate(model.disturbances) if n.startswith("weaT")]
    assert temps  # the model sees the outdoor and sky temperatures
    # no source anywhere and every boundary at 290 K: the only steady state is 290 K everywhere
    d[temps] = 290.0
    x = plant_state(model, {f"TZon_{z}": 290.0 for z in model.zones}, d)
    assert set(x) == set(model.states)
    np.testing.assert_allclose(list(x.values()), 290.0, rtol=0, atol=1e-9)
    # air at 295 K, outdoors at 270 K: each other node links only to its zone's air and to
    # the outdoors, so it sits on the resistor divider T = sum(T_j / R_j) / sum(1 / R_j)
    d[temps] = 270.0
    x = plant_state(model, {f"TZon_{z}": 295.0 for z in model.zones}, d)
    ends = {"weaTDryBul": 270.0} | {f"TZon_{z}": 295.0 for z in model.zones}
    values = model.parameters["Value"]
    for node in ("TMas_wes", "TWal_wes", "TMas_hal", "TMas_eas", "TWal_eas"):
        links = [k for k in model.network.links if node in (k.a, k.b)]
        far = [(k.b if k.a == node else k.a, values[k.resistance]) for k in links]
        expected = sum(ends[e] / r for e, r in far) / sum(1 / r for _, r in far)
        assert x[node] == pytest.approx(expected, abs=1e-9), node
    assert x["TMas_wes"] == pytest.approx(295.0, abs=1e-9)  # linked to the air only
    assert 270.0 < x["TWal_wes"] < 295.0 and 270.0 < x["TMas_hal"] < 295.0


def _edit_csv(text: str, rows, column: str, value: str) -> str:
    """``text`` (the fixture) with data ``rows`` of ``column`` set to ``value``."""
    frame = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    frame.loc[list(rows), column] = value
    return frame.to_csv(index=False, lineterminator="\n")


def _bad(kind: str, base: dict):
    """(scenario changes, csv edit or None) for each bad measured input; ``base``: the column
    map of the fixture."""
    bms = "sources.bms.column_map"
    without = lambda col: {k: v for k, v in base.items() if k != col}  # noqa: E731
    return {
        "no output column": ({bms: without("Zone East Temp [°F]")}, None),
        "no heater column": ({bms: without("West heater kW")}, None),
        "no training data": (
            {"estimation.period": {"start": "2026-02-02T00:00", "end": "2026-02-04T00:00"}},
            None,
        ),
        "partly covered": (
            {"validation.period": {"start": "2026-01-07T00:00", "end": "2026-01-07T12:00"}},
            None,
        ),
        # 12:00 to 15:10 local on 5 January: longer than the 2 h the reader fills
        "heater gap": ({}, (range(72, 91), "West heater kW", "")),
        "unit in a cell": ({}, ([5], "Zone West Temp [°F]", "22.3 °C")),
    }[kind]


@pytest.mark.parametrize(
    ("kind", "error", "message"),
    [
        (
            "no output column",
            ScenarioError,
            r"^Building data > Measured data: no column of the measured "
            r"data \(bms_tiny\.csv\) is the '[^']+' \(TZon_eas\), which the model is fitted "
            r"to; pick that column's variable in the mapping table",
        ),
        (
            "no heater column",
            ScenarioError,
            r"^Building data > Measured data: no column of the measured data \(bms_tiny\.csv\) "
            r"gives the '[^']+' \(conHea_wes\), which the model needs; map the heater command "
            r"column \[% or 0\.\.1\] to it, or its '[^']+' \(PHea_wes\) column \[kW\]",
        ),
        (
            "no training data",
            ScenarioError,
            r"^Model > Periods > Training period \(estimation\.period\) \(2026-02-02 00:00 to "
            r"2026-02-04 00:00, local time\): the measured data \(bms_tiny\.csv\) have no "
            r"measurements of '[^']+' \(TZon_eas\), .* in it \(they "
            r"cover 2026-01-05 00:00 to 2026-01-07 06:00\); move the period inside that span",
        ),
        (
            "partly covered",
            ScenarioError,
            r"^Model > Periods > Validation period \(validation\.period\) \(2026-01-07 00:00 to "
            r"2026-01-07 12:00, local time\): the measured data \(bms_tiny\.csv\) cover only "
            r"part of it",
        ),
        (
            "heater gap",
            ScenarioError,
            r"^Model > Periods > Training period .*: the measured data \(bms_tiny\.csv\) miss "
            r"the '[^']+' \(conHea_wes\) from 2026-01-05 12:00",
        ),
        (
            "unit in a cell",
            DataError,
            r"bms_tiny\.csv, line 7, column 'Zone West Temp \[°F\]': a cell carries another unit",
        ),
    ],
)
def test_bad_measured_inputs_say_what_is_wrong(
    measured_dict, measured_scenario, kind, error, message
):
    changes, edit = _bad(kind, measured_dict["sources"]["bms"]["column_map"])
    scenario = measured_scenario.with_changes(changes) if changes else measured_scenario
    inputs = resolve_inputs(scenario)
    if edit is not None:
        inputs["bms"] = _edit_csv(inputs["bms"].decode(), *edit).encode()
    with pytest.raises(error, match=message) as caught:
        execute(scenario, inputs)
    # the route speaks the user's language: no internal field names, the page named instead
    if error is ScenarioError:
        assert "column_map" not in str(caught.value)
        assert "sources.bms" not in str(caught.value)


def test_measured_system_needs_a_csv_source(measured_dict):
    data = measured_dict
    data["system"]["source"] = "weather"
    with pytest.raises(ScenarioError, match=r"system source 'weather' must be of kind csv"):
        Scenario.from_json(data)


def test_demo_study_runs_as_is(tmp_path):
    scenario = Scenario.load(SAMPLE_DATA / "measured" / "measured_study.json")
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        run_id = run(scenario, store)
        assert store.run_info(run_id)["status"] == "succeeded"
        rmse = _rmse(store, run_id)
        assert len(rmse) == 3 and (rmse <= RMSE_MAX_K).all(), rmse
        table = _kpi_table(store, run_id)
        # three January days under the x5 evening tariff: the MPC pre-heats before 18:00
        assert table["mpc"]["cost_tot"] < table["baseline"]["cost_tot"]


def test_fixture_is_what_the_generator_makes(measured_dict, tmp_path):
    """The frozen fixture is the generator's output on the sample emulator (regenerated here,
    equal to within one unit of each column's last printed digit)."""
    path = SAMPLE_DATA / "measured" / "make_measured_data.py"
    spec = importlib.util.spec_from_file_location("make_measured_data", path)
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    made = generator.main(["--tiny", "--out", str(tmp_path / "bms.csv")])
    frozen = pd.read_csv(measured_dict["sources"]["bms"]["path"], dtype=str, keep_default_na=False)
    again = pd.read_csv(made, dtype=str, keep_default_na=False)
    assert list(again.columns) == list(frozen.columns) and len(again) == len(frozen)
    text = ["Timestamp (local)", "Notes"]
    pd.testing.assert_frame_equal(again[text], frozen[text])
    for col in frozen.columns.drop(text):
        a, b = (
            pd.to_numeric(f[col].str.replace(" °F", ""), errors="coerce") for f in (again, frozen)
        )
        assert (a.isna() == b.isna()).all(), col
        digits = max(len(v.split(".")[1]) for v in frozen[col] if "." in v)
        assert np.nanmax(np.abs(a - b)) <= 10.0**-digits + 1e-12, col
