"""What the Modelica reader accepts, and the sentences naming the line of what it refuses."""

from __future__ import annotations

import pytest

from core.errors import ModelError
from core.models.modelica_model import modelica_model

BASE = """model Room "one zone"
  parameter Real C_z1(unit="J/K") = 1e6 "air";
  parameter Real R_z1(unit="K/W") = 0.01;
  parameter Real QMax(unit="W") = 2000;
  input Real conHea_z1(min=0, max=1);
  input Real weaTDryBul;
  Real TZon_z1(start=293.15);
  output Real PHea_z1 = QMax*conHea_z1 "electric power";
equation
  // the air node
  der(TZon_z1) = ((weaTDryBul - TZon_z1)/R_z1 + PHea_z1)/C_z1; /* heater into the air */
  EXTRA
end Room;
"""


def _mo(extra: str = "", **swap) -> str:
    text = BASE.replace("EXTRA", extra)
    for old, new in swap.items():
        text = text.replace(old.replace("_", " "), new)
    return text


def test_a_flat_model_with_an_output_binding_and_comments_reads():
    m = modelica_model(_mo())
    assert m.outputs == ("TZon_z1", "PHea_z1", "PTot") and m.is_linear
    table = m.wiring_table().set_index("Modelica")
    assert table.at["PHea_z1", "Role"] == "output" and table.at["PHea_z1", "Line"] == 8
    assert table.at["conHea_z1", "Role"] == "control"
    assert m.parameters.at["C_z1", "Unit"] == "J/K"
    assert m.descriptions["C_z1"] == "air"


@pytest.mark.parametrize(
    ("extra", "line", "words"),
    [
        ("when TZon_z1 > 300 then\n  reinit(TZon_z1, 290);\n  end when;", 12, "'when'"),
        ("Q = if TZon_z1 > 300 then 1 else 0;", 12, "'if'"),
        ("0 = TZon_z1 - weaTDryBul - R_z1;", 12, "implicit"),
        ("der(TZon_z1) = 0;", 12, "second equation"),
        ("connect(a, b);", 12, "connect"),
        ("R_z1 = 2;", 12, "is a parameter"),
    ],
)
def test_unsupported_constructs_name_their_line(extra, line, words):
    with pytest.raises(ModelError, match=rf"model\.mo, line {line}: .*{words}"):
        modelica_model(_mo(extra))


def test_other_refusals_name_their_line():
    with pytest.raises(ModelError, match=r"line 8: .*'Modelica.Thermal.Capacitor'.*not supported"):
        modelica_model(BASE.replace("Real TZon_z1(start=293.15);",
                                    "Real TZon_z1(start=293.15);\n  Modelica.Thermal.Capacitor cap;")
                       .replace("EXTRA", ""))  # fmt: skip
    with pytest.raises(ModelError, match=r"line 5: the input 'conHea_z1' is not wired"):
        modelica_model(_mo(), mapping={"conHea_z1": "heaterSignal"})
    with pytest.raises(ModelError, match=r"line 2: parameter 'C_z1' = R_z1\*1e8 depends on R_z1"):
        modelica_model(BASE.replace("= 1e6", "= R_z1*1e8").replace("EXTRA", ""))
    # rumoca's own message, placed on the line of the name it quotes
    text = _mo("Q2 = foo;").replace("  output Real", "  Real Q2;\n  output Real")
    with pytest.raises(ModelError, match=r"model\.mo, line 13: rumoca could not compile.*'foo'"):
        modelica_model(text)


def test_a_mapping_wires_other_names_and_a_parameter_csv_sets_free_values(tmp_path):
    text = BASE.replace("conHea_z1", "y_hp").replace("weaTDryBul", "Tout").replace("EXTRA", "")
    csv = tmp_path / "p.csv"
    csv.write_text("Name,Free,Value,Minimum,Maximum,Covariance,Unit\nC_z1,True,2,0.5,10,,MJ/K\n")
    m = modelica_model(text, csv, {"y_hp": "conHea_z1", "Tout": "weaTDryBul"})
    assert m.controls == ("conHea_z1",) and m.disturbances == ("weaTDryBul",)
    assert m.parameters.at["C_z1", "Value"] == pytest.approx(2e6)  # MJ/K read to J/K
    assert m.free_parameters == ("C_z1",)
    bad = tmp_path / "bad.csv"
    bad.write_text("Name,Free,Value,Minimum,Maximum,Covariance,Unit\nC_z1,True,2,1,3,,MJ/K\n"
                   "Cx,True,1,0.5,2,,1\n")  # fmt: skip
    with pytest.raises(ModelError, match=r"bad\.csv, line 3: 'Cx' is not a parameter"):
        modelica_model(text, bad, {"y_hp": "conHea_z1", "Tout": "weaTDryBul"})


def test_annotations_are_ignored_and_si_types_get_a_hint():
    text = (
        BASE.replace('"air";', '"air" annotation (Dialog(group="Room (air)"));')
        .replace("EXTRA", "")
        .replace("end Room;", "  annotation (experiment(StopTime=86400));\nend Room;")
    )
    m = modelica_model(text)
    assert m.parameters.at["C_z1", "Value"] == 1e6 and m.descriptions["C_z1"] == "air"
    si = BASE.replace("Real TZon_z1(start=293.15);", "Modelica.Units.SI.Temperature TZon_z1;")
    with pytest.raises(ModelError, match=r"line 7: .*write Real with a unit modifier"):
        modelica_model(si.replace("EXTRA", ""))
