"""A study whose model is a Modelica file runs like a template study: the sample building's
``lbnl71t.mo`` gives the template's fit and KPIs, the JSON round-trips, errors name the page."""

from __future__ import annotations

import pytest

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario, execute, resolve_inputs
from core.scenario import inputs as ins

MO = SAMPLE_DATA / "models" / "lbnl71t.mo"
CSV = SAMPLE_DATA / "models" / "lbnl71t_parameters.csv"


def _modelica(data: dict) -> dict:
    data = dict(data)
    data["sources"] = {**data["sources"], "mo": {"kind": "modelica", "path": str(MO)},
                       "mo_parameters": {"kind": "parameters", "path": str(CSV)}}  # fmt: skip
    data["model"] = {"template": "modelica", "source": "mo", "parameters_source": "mo_parameters"}
    return data


def test_the_modelica_study_trains_and_controls_as_the_template(measured_dict):
    template = Scenario.from_json(measured_dict)
    template = template.with_changes({"sources.p": {"kind": "parameters", "path": str(CSV)},
                                      "model.parameters_source": "p"})  # fmt: skip
    ours = Scenario.from_json(_modelica(measured_dict))
    a = execute(template, resolve_inputs(template))
    b = execute(ours, resolve_inputs(ours))
    assert b.solver_stats["path"] == "lp" and b.solver_stats["estimation"]["path"] == "lp"
    pa, pb = a.parameters["Value"], b.parameters["Value"].loc[a.parameters.index]
    # eig (no node capacitances) vs eigh of the same matrices: rounding through the optimiser
    assert ((pb - pa).abs() <= 1e-6 * pa.abs()).all(), (pb - pa).abs().max()
    ka = a.kpis.set_index(["controller", "kpi"])["value"]
    kb = b.kpis.set_index(["controller", "kpi"])["value"].loc[ka.index]
    energy = [k for k in ka.index if k[1] in ("tdis_tot", "ener_tot", "cost_tot", "pele_tot")]
    assert kb.loc[energy].to_numpy() == pytest.approx(ka.loc[energy].to_numpy(), rel=1e-6)


def test_the_scenario_round_trips_and_the_sample_loads():
    sample = Scenario.load(SAMPLE_DATA / "modelica_study.json")
    assert sample.model.template == "modelica" and sample.model.source == "model"
    again = Scenario.from_json(sample.to_json())
    assert again.to_json() == sample.to_json()
    changed = sample.with_changes({"model.mapping": {"TZon_wes": "TZon_wes"}})
    assert Scenario.from_json(changed.to_json()).model.mapping == {"TZon_wes": "TZon_wes"}
    model = ins.build_model(sample, resolve_inputs(sample))
    assert model.template == "modelica" and model.zones == ("wes", "hal", "eas")


def test_errors_name_the_page_and_the_line(measured_dict):
    data = _modelica(measured_dict)
    data["model"].pop("source")
    sc = Scenario.from_json(data)
    with pytest.raises(ScenarioError, match=r"Model > Modelica file .*needs a \.mo file"):
        ins.build_model(sc, resolve_inputs(sc))
    sc = Scenario.from_json(_modelica(measured_dict))
    inputs = resolve_inputs(sc)
    inputs["mo"] = inputs["mo"].replace(b"equation\n", b"equation\n  when time > 1 then\n  end when;\n")
    with pytest.raises(ScenarioError, match=r"Model > Modelica file.*lbnl71t\.mo, line 5\d: a 'when'"):
        ins.build_model(sc, inputs)
    bad = dict(data, model={"template": "modelica", "source": "weather"})
    with pytest.raises(ScenarioError, match="must be of kind modelica"):
        Scenario.from_json(bad)
