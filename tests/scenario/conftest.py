"""A small study (one training day, short closed loop) for the run and sweep tests."""

from __future__ import annotations

import json

import pytest

from core.scenario import SAMPLE_DATA, Scenario


def tiny_study(weather_path) -> dict:
    """The sample study cut down to run in seconds: 1 day of training, 6 h of validation and a
    6 h closed loop at 30 min steps with a 6 h horizon, on the given EPW file."""
    data = json.loads((SAMPLE_DATA / "sample_study.json").read_text())
    data["name"] = "tiny study"
    data["sources"]["weather"] = {"kind": "epw", "path": str(weather_path)}
    data["estimation"]["period"] = {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"}
    data["validation"]["period"] = {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"}
    data["control"].update(
        horizon="6h",
        step="30min",
        period={"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"},
    )
    return data


@pytest.fixture
def tiny_scenario(chicago_epw) -> Scenario:
    return Scenario.from_json(tiny_study(chicago_epw))
