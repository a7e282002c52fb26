"""Scenario values are checked when the Scenario is built (issue 13), each a ScenarioError that
names the field: never an OverflowError, ZeroDivisionError or silent rounding at a later stage."""

from __future__ import annotations

import json

import pytest

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario


@pytest.fixture
def sample() -> dict:
    return json.loads((SAMPLE_DATA / "sample_study.json").read_text())


def _set(data: dict, dotted: str, value) -> dict:
    node = data
    *parents, last = dotted.split(".")
    for part in parents:
        node = node[part]
    node[last] = value
    return data


# (case, dotted field, value, field named in the error, fragment)
BAD_VALUES = [
    ("horizon Infinity", "control.horizon", float("inf"), "control.horizon", "finite"),
    ("horizon 1e300", "control.horizon", 1e300, "control.horizon", "366 days"),
    ("horizon 1e8 days", "control.horizon", "100000000days", "control.horizon", "a duration"),
    ("step Infinity", "control.step", float("inf"), "control.step", "finite"),
    ("step NaN", "control.step", float("nan"), "control.step", "finite"),
    ("step 0.3 s", "control.step", 0.3, "control.step", "whole number of seconds"),
    ("step '300ms'", "control.step", "300ms", "control.step", "whole number of seconds"),
    ("system step 0.5 s", "system.step", 0.5, "system.step", "whole number of seconds"),
    ("horizon 25 min at 10 min", "control.horizon", "25min", "control", "whole number of steps"),
    ("tz of 300 characters", "site.tz", "A" * 300, "site.tz", "unknown IANA time zone"),
    ("unknown tz", "site.tz", "Mars/Olympus", "site.tz", "unknown IANA time zone"),
    ("tz with a path", "site.tz", "../../etc/passwd", "site.tz", "unknown IANA time zone"),
    ("csv tz of 300 characters", "sources.weather.tz", "U" * 300, "sources.weather.tz", "64"),
    ("latitude NaN", "site.latitude", float("nan"), "site.latitude", "finite"),
    ("elevation Infinity", "site.elevation", float("inf"), "site.elevation", "finite"),
    ("price Infinity", "control.prices.base", float("inf"), "control.prices.base", "finite"),
    ("period in year 3000", "control.period.start", "3000-01-01T00:00", "control.period.start",
     "1900 to 2100"),
    ("period in year 1", "estimation.period.start", "0001-01-01", "estimation.period.start",
     "1900"),
    ("unknown zone in outputs", "estimation.outputs", ["TZon_wes", "TZon_xyz"], "", "'xyz'"),
    ("unknown zone in areas", "loads.zone_areas", {"wes": 10.0, "nowhere": 5.0}, "", "nowhere"),
    ("unknown zone in constraints", "control.constraints",
     [{"variable": "TZon_attic", "kind": "GTE", "value": 15, "unit": "degC"}], "", "'attic'"),
]  # fmt: skip


@pytest.mark.parametrize(
    "dotted, value, field, fragment", [c[1:] for c in BAD_VALUES], ids=[c[0] for c in BAD_VALUES]
)
def test_bad_value_is_refused_when_built(sample, dotted, value, field, fragment):
    if dotted == "control.horizon" and value == "25min":
        sample["control"]["step"] = "10min"
    data = _set(sample, dotted, value)
    for build in (lambda: Scenario.from_json(data), lambda: Scenario.from_json(_dumps(data))):
        with pytest.raises(ScenarioError) as err:
            build()
        text = str(err.value)
        assert fragment in text, text
        assert field in text
        assert len(text) < 600  # a sentence, never a dump of the input


def _dumps(data: dict) -> str:
    return json.dumps(data)  # writes Infinity / NaN as Python's json does


def test_25_minutes_at_10_minute_steps_is_not_20_minutes(sample):
    sample["control"].update(step="10min", horizon="25min")
    with pytest.raises(ScenarioError, match=r"2\.5 steps"):
        Scenario.from_json(sample)
    sample["control"].update(horizon="30min")
    assert Scenario.from_json(sample).control.horizon == 1800.0


def test_deeply_nested_json_is_a_sentence(sample):
    deep = "[" * 100_000 + "]" * 100_000
    sample["model"]["options"] = {"x": "DEEP"}
    text = json.dumps(sample).replace('"DEEP"', deep, 1)
    with pytest.raises(ScenarioError, match="nested too deeply"):
        Scenario.from_json(text)
    with pytest.raises(ScenarioError, match="nested too deeply"):
        Scenario.from_json(deep)
    # a dict nested deeper than the validator can walk (built in Python, not parsed)
    nested: dict = {}
    node = nested
    for _ in range(50_000):
        node["x"] = {}
        node = node["x"]
    sample["model"]["options"] = nested
    with pytest.raises(ScenarioError):
        Scenario.from_json(sample)


def test_latin1_bytes_are_refused_with_the_byte(sample, tmp_path):
    sample["description"] = "Température"
    raw = json.dumps(sample, ensure_ascii=False).encode("latin-1")
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte \d+ is 0xe9\)"):
        Scenario.from_json(raw)
    path = tmp_path / "latin1.json"
    path.write_bytes(raw)
    with pytest.raises(ScenarioError, match=r"latin1\.json: not UTF-8"):
        Scenario.load(path)
    # the same text in UTF-8 (with or without a byte-order mark) is fine
    utf8 = json.dumps(sample, ensure_ascii=False).encode("utf-8")
    assert Scenario.from_json(utf8).description == "Température"
    assert Scenario.from_json(b"\xef\xbb\xbf" + utf8).description == "Température"


def test_the_sample_and_its_neighbours_still_build(sample):
    assert Scenario.from_json(sample).control.horizon == 86400.0
    for tz in ("America/Chicago", "UTC", "Etc/GMT+6"):
        assert Scenario.from_json(_set(sample, "site.tz", tz)).site.tz == tz
    sample["control"].update(step=900, horizon="24h")
    assert Scenario.from_json(sample).control.step == 900.0
