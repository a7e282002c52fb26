"""inspect_fmu on the sample emulator and on an FMI 3.0 description; fmpy validation."""

from __future__ import annotations

import zipfile

import pytest
from fmpy.validation import validate_fmu

from core.systems import inspect_fmu
from core.variables import base_unit_of

CONTRACT_INPUTS = [
    "weaTDryBul", "weaTBlaSky", "weaHGloHor", "weaHDirNor", "weaHDifHor", "weaHHorIR",
    "weaWinSpe", "weaRelHum",
    *[f"{k}_{z}" for k in ("intConGai", "intRadGai", "intLatGai", "conHea")
      for z in ("wes", "hal", "eas")],
]  # fmt: skip
CONTRACT_OUTPUTS = [
    *[f"TZon_{z}" for z in ("wes", "hal", "eas")],
    *[f"PHea_{z}" for z in ("wes", "hal", "eas")],
    "PTot",
]


def test_sample_fmu_passes_fmpy_validation(emulator_fmu):
    assert validate_fmu(str(emulator_fmu)) == []


def test_inspect_sample_fmu(emulator_fmu):
    info = inspect_fmu(emulator_fmu)
    assert info.fmi_version == "2.0"
    assert info.model_exchange and info.co_simulation
    assert info.model_name == "ThreeZoneEmulator"
    assert "generate.py" in info.generation_tool
    assert info.default_experiment == {
        "start": 0.0,
        "stop": 604800.0,
        "step": 600.0,
        "tolerance": None,
    }
    assert info.number_of_states == 49
    assert "linux64" in info.platforms or "darwin64" in info.platforms
    v = info.variables
    assert list(v.columns[:7]) == [
        "name",
        "causality",
        "variability",
        "type",
        "unit",
        "start",
        "description",
    ]
    assert sorted(info.inputs) == sorted(CONTRACT_INPUTS)
    assert sorted(info.outputs) == sorted(CONTRACT_OUTPUTS)
    # every input and output carries the glossary's base unit ("" = dimensionless)
    for name in CONTRACT_INPUTS + CONTRACT_OUTPUTS:
        row = v.set_index("name").loc[name]
        assert (row["unit"] or "1") == base_unit_of(name), name
        assert row["description"]
    lat = v.set_index("name").loc["lat"]
    assert (lat["causality"], lat["variability"], lat["unit"], lat["start"]) == (
        "parameter", "fixed", "deg", 41.98,
    )  # fmt: skip
    assert v.set_index("name").loc["QHeaMax_wes", "start"] == 1850.0


FMI3_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Room3" instantiationToken="{abc}"
  generationTool="hand" description="FMI 3 test">
  <CoSimulation modelIdentifier="Room3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="K"><BaseUnit K="1"/></Unit></UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="3600" stepSize="60"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="TOut" valueReference="1" causality="input" variability="continuous"
      start="273.15" unit="K" description="outdoor"/>
    <Float64 name="TRoo" valueReference="2" causality="output" variability="continuous"
      unit="K" description="room"/>
    <Int32 name="n" valueReference="3" causality="parameter" variability="fixed" start="4"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="2"/></ModelStructure>
</fmiModelDescription>
"""


def test_inspect_fmi3_description(tmp_path):
    path = tmp_path / "room3.fmu"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("modelDescription.xml", FMI3_XML)
    info = inspect_fmu(path)
    assert info.fmi_version == "3.0"
    assert info.co_simulation and not info.model_exchange
    assert info.model_name == "Room3" and info.generation_tool == "hand"
    assert info.default_experiment["stop"] == 3600.0
    v = info.variables.set_index("name")
    assert v.loc["TOut", "causality"] == "input" and v.loc["TOut", "start"] == 273.15
    assert v.loc["TOut", "unit"] == "K" and v.loc["TOut", "type"] == "Float64"
    assert v.loc["n", "start"] == 4 and v.loc["n", "type"] == "Int32"
    assert info.outputs == ["TRoo"]
    assert info.platforms == ()


@pytest.mark.parametrize("attr", ["inputs", "outputs", "parameters"])
def test_info_name_lists_are_disjoint(emulator_fmu, attr):
    info = inspect_fmu(emulator_fmu)
    others = {"inputs", "outputs", "parameters"} - {attr}
    for other in others:
        assert not set(getattr(info, attr)) & set(getattr(info, other))
