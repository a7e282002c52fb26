"""The Scenario schema: JSON in and out, durations, periods, and errors that name the field."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, SCHEMA_VERSION, Scenario, resolve_inputs
from core.store import Store

SAMPLE = SAMPLE_DATA / "sample_study.json"


@pytest.fixture
def sample_dict() -> dict:
    return json.loads(SAMPLE.read_text())


def test_sample_study_validates_and_round_trips():
    scenario = Scenario.load(SAMPLE)
    assert scenario.schema_version == SCHEMA_VERSION
    assert scenario.control.horizon == 86400.0 and scenario.control.step == 1800.0
    assert scenario.system.step == 600.0
    assert scenario.zones() == ["wes", "hal", "eas"]
    again = Scenario.from_json(scenario.to_json())
    assert again.model_dump() == scenario.model_dump() and again.to_json() == scenario.to_json()


def test_periods_are_local_site_time():
    scenario = Scenario.load(SAMPLE)
    start, end = scenario.estimation.period.bounds(scenario.site.tz)
    # Chicago is UTC-6 in January (CST): local midnight is 06:00 UTC
    assert start == pd.Timestamp("2026-01-05T06:00", tz="UTC")
    assert end - start == pd.Timedelta(days=3)
    offset = Scenario.from_json(
        scenario.model_dump(mode="json")
        | {"validation": {"period": {"start": "2026-01-08T00:00Z", "end": "2026-01-09T00:00Z"}}}
    )
    assert offset.validation.period.bounds("America/Chicago")[0] == pd.Timestamp(
        "2026-01-08", tz="UTC"
    )


@pytest.mark.parametrize(
    ("path", "value", "field", "why"),
    [
        (("control", "horizon"), "-5min", "control.horizon", "must be positive"),
        (("control", "horizon"), "soon", "control.horizon", "expected a duration"),
        (("control", "horizn"), "24h", "control.horizn", "unknown field"),
        (("control", "step"), "2D", "control", "must be at least one step"),
        (("control", "problem"), "comfort", "control.problem", "'energy', 'cost'"),
        (("site", "tz"), "Mars/Olympus", "site.tz", "unknown IANA time zone"),
        (("site", "latitude"), 123, "site.latitude", "less than or equal to 90"),
        (("weather", "source"), "nope", "(top level)", "names source 'nope'"),
        (("estimation", "period", "end"), "2026-01-01", "estimation.period", "must be after"),
        (("control", "comfort", "occupied"), [25, 22], "control.comfort", "must be below"),
        (("sources", "weather", "sha256"), "abc", "sources.weather", "exactly one of"),
        (("schema_version",), 99, "schema_version", "newer MPC Studio"),
    ],
)
def test_errors_name_the_field_and_why(sample_dict, path, value, field, why):
    node = sample_dict
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ScenarioError) as err:
        Scenario.from_json(sample_dict, source="study.json")
    text = str(err.value)
    assert text.startswith("study.json: invalid Scenario: ")
    assert f"{field}: " in text and why in text, text
    assert field in err.value.fields


def test_missing_fields_and_bad_json(sample_dict):
    del sample_dict["name"]
    with pytest.raises(ScenarioError, match="name: Field required"):
        Scenario.from_json(sample_dict)
    with pytest.raises(ScenarioError, match=r"line 2, column 1: invalid JSON"):
        Scenario.from_json('{"name": "x",\n}', source="x.json")
    with pytest.raises(ScenarioError, match="expected a JSON object, found list"):
        Scenario.from_json("[1, 2]")
    with pytest.raises(ScenarioError, match="cannot read scenario file"):
        Scenario.load(SAMPLE.parent / "nope.json")


def test_with_changes_validates(sample_dict):
    scenario = Scenario.from_json(sample_dict)
    changed = scenario.with_changes({"control.horizon": "12h", "control.prices.base": 0.2})
    assert changed.control.horizon == 43200.0 and changed.control.prices.base == 0.2
    assert scenario.control.horizon == 86400.0  # the original is untouched
    with pytest.raises(ScenarioError, match=r"control\.horizon: a duration must be positive"):
        scenario.with_changes({"control.horizon": 0})
    with pytest.raises(ScenarioError, match=r"contro\.horizon: no such field"):
        scenario.with_changes({"contro.horizon": 1})


def test_sources_resolve_from_the_scenario_folder_and_the_store(tmp_path, sample_dict):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "w.epw").write_bytes(b"LOCATION,...")
    sample_dict["sources"] = {
        "weather": {"kind": "epw", "path": "data/w.epw"},
        "emulator": {"kind": "fmu", "sha256": "0" * 64},
    }
    path = tmp_path / "study.json"
    path.write_text(json.dumps(sample_dict))
    scenario = Scenario.load(path)
    with Store(tmp_path / "s.duckdb", preload_sample=False) as store:
        with pytest.raises(ScenarioError, match=r"sources.emulator.sha256: no file 000000000000"):
            resolve_inputs(scenario, store)
        digest = store.put_file(b"fmu bytes", "e.fmu", kind="fmu")
        scenario = scenario.with_changes({"sources.emulator.sha256": digest})
        inputs = resolve_inputs(scenario, store)
    assert inputs == {"weather": b"LOCATION,...", "emulator": b"fmu bytes"}
    (tmp_path / "data" / "w.epw").unlink()
    with pytest.raises(ScenarioError, match=r"sources.weather.path: file not found: .*w\.epw"):
        resolve_inputs(scenario, None)
