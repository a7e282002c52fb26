"""A small study (one training day, short closed loop) for the run and sweep tests."""

from __future__ import annotations

import json
from pathlib import Path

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


MEASURED_CSV = Path(__file__).resolve().parents[1] / "data" / "scenario" / "bms_tiny.csv"


def measured_study(csv_path=MEASURED_CSV) -> dict:
    """The measured-data demo cut down to the frozen fixture ``bms_tiny.csv`` (made by
    ``sample_data/measured/make_measured_data.py --tiny``): 2 days of training, 6 h of
    validation, and a 6 h closed loop (14:00-20:00, the x5 tariff from 18:00) at 30 min steps
    with a 6 h horizon, starting at 22.2 degC so that both controllers must heat."""
    data = json.loads((SAMPLE_DATA / "measured" / "measured_study.json").read_text())
    data["name"] = "tiny measured study"
    data["sources"]["weather"]["path"] = str(
        SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw"
    )
    data["sources"]["bms"]["path"] = str(csv_path)
    data["estimation"]["period"] = {"start": "2026-01-05T00:00", "end": "2026-01-07T00:00"}
    data["validation"]["period"] = {"start": "2026-01-07T00:00", "end": "2026-01-07T06:00"}
    data["control"].update(
        horizon="6h",
        step="30min",
        period={"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"},
        initial_temperature=22.2,
    )
    return data


@pytest.fixture
def measured_dict() -> dict:
    """:func:`measured_study` as a dict (to edit before validation)."""
    return measured_study()


@pytest.fixture
def measured_scenario(measured_dict) -> Scenario:
    return Scenario.from_json(measured_dict)
