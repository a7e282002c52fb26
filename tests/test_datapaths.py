"""core.datapaths: allowed data roots and safe names; Scenario sources that try to leave them."""

from __future__ import annotations

import json
import os

import pytest

from core.datapaths import ENV_ROOTS, SAMPLE_DATA, allowed_roots, check_name, resolve_under
from core.errors import PathError, ScenarioError
from core.scenario import Scenario, resolve_inputs


@pytest.mark.parametrize("name", ["mpc", "baseline", "validation", "run-2.v1", "A_b"])
def test_safe_names_pass(name):
    assert check_name(name) == name


@pytest.mark.parametrize(
    "name", ["", ".", "..", "../x", "a/b", "a\\b", "/etc", ".env", "a..b", "x" * 65, "é", "a b",
             "nul\x00", "-rf", 7, None]
)  # fmt: skip
def test_unsafe_names_are_refused(name):
    with pytest.raises(PathError) as err:
        check_name(name, "series name", file="run.json")
    assert err.value.file == "run.json" and err.value.column == "series name"


def test_resolve_under(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "w.epw").write_text("x")
    assert resolve_under("w.epw", [tmp_path], base=tmp_path / "data") == tmp_path / "data" / "w.epw"
    for bad in ("../../etc/passwd", "/etc/passwd", "data/../../x"):
        with pytest.raises(PathError, match="outside the folders"):
            resolve_under(bad, [tmp_path / "data"], base=tmp_path / "data", what="field")
    os.symlink("/etc/passwd", tmp_path / "data" / "link.epw")
    with pytest.raises(PathError, match="outside"):
        resolve_under("link.epw", [tmp_path / "data"], base=tmp_path / "data")
    with pytest.raises(PathError, match="not a usable path"):
        resolve_under("a\x00b", [tmp_path])


def test_configured_roots(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_ROOTS, os.pathsep.join([str(tmp_path / "a"), "", str(tmp_path / "b")]))
    roots = allowed_roots(None, tmp_path / "study")
    assert roots == [SAMPLE_DATA, tmp_path / "study", tmp_path / "a", tmp_path / "b"]


# ---- Scenario sources ------------------------------------------------------------------------


@pytest.fixture
def study(tmp_path, monkeypatch) -> dict:
    """The sample study with its weather in a study folder; only sample_data and the study
    folder are allowed (no administrator roots)."""
    monkeypatch.setenv(ENV_ROOTS, "")
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "w.epw").write_bytes((SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw")
                                   .read_bytes())  # fmt: skip
    data = json.loads((SAMPLE_DATA / "sample_study.json").read_text())
    data["sources"]["weather"] = {"kind": "epw", "path": "w.epw"}
    data["sources"]["fmu"] = {"kind": "fmu", "path": "none.fmu"}
    return data


def _load(data: dict, folder) -> Scenario:
    path = folder / "study.json"
    path.write_text(json.dumps(data))
    return Scenario.load(path)


SECRET = "TOP-SECRET-CONTENT"


@pytest.mark.parametrize(
    "weather_path", ["/etc/passwd", "/proc/self/environ", "../secret.txt", "../../../etc/passwd",
                     "sub/../../secret.txt", "link.epw"]
)  # fmt: skip
def test_a_weather_source_outside_the_roots_is_not_read(study, tmp_path, weather_path):
    (tmp_path / "secret.txt").write_text(SECRET)
    os.symlink(tmp_path / "secret.txt", tmp_path / "study" / "link.epw")
    study["sources"]["weather"]["path"] = weather_path
    scenario = _load(study, tmp_path / "study")
    with pytest.raises(ScenarioError) as err:
        resolve_inputs(scenario)
    text = str(err.value)
    assert "sources.weather.path" in text and "outside the folders MPC Studio may read" in text
    assert SECRET not in text and "root:" not in text


def test_sources_in_the_study_folder_and_configured_roots_are_read(study, tmp_path, monkeypatch):
    study["sources"]["fmu"] = {"kind": "fmu", "path": "builtin:sample_fmu"}
    scenario = _load(study, tmp_path / "study")
    weather = scenario.sources["weather"]
    assert weather.path == "w.epw"
    other = tmp_path / "shared"
    other.mkdir()
    (other / "w2.epw").write_bytes((tmp_path / "study" / "w.epw").read_bytes())
    study["sources"]["weather"]["path"] = str(other / "w2.epw")
    scenario = _load(study, tmp_path / "study")
    from core.datapaths import source_file

    with pytest.raises(ScenarioError, match="outside"):
        source_file(scenario, str(other / "w2.epw"), "sources.weather.path")
    monkeypatch.setenv(ENV_ROOTS, str(other))
    assert source_file(scenario, str(other / "w2.epw"), "sources.weather.path") == other / "w2.epw"


def test_a_stored_or_imported_scenario_reads_only_allowed_roots(study, monkeypatch):
    """Without a file its folder is sample_data/: ``../core/errors.py`` climbs out of it."""
    study["sources"]["weather"]["path"] = "../core/errors.py"
    scenario = Scenario.from_json(study)
    with pytest.raises(ScenarioError, match="outside the folders"):
        resolve_inputs(scenario)
