"""A study whose model is the user's Modelica file: the edits the wizard applies and what its
Model page shows (pure functions; the app only calls them).

- :func:`set_modelica` / :func:`set_modelica_parameters` / :func:`set_modelica_sample`: the
  ``.mo`` (and its MPCPy parameter table) as the study's model, ``model.template =
  "modelica"``; a new file resets the wiring and the parameter overrides.
- :func:`set_mapping`: ``model.mapping`` ({Modelica name: glossary name}).
- :func:`declared_names`: the inputs, states and outputs the file declares, with their lines
  (read without compiling, so a file whose names are not wired yet can still be wired).
- :func:`summary`: the compiled model's states, controls, disturbances, outputs, parameter
  table, wiring and path (``lp``/``nlp``).
"""

from __future__ import annotations

import pandas as pd

from core.errors import ScenarioError
from core.scenario.fields import where
from core.scenario.inputs import MODELICA, build_model
from core.scenario.schema import Scenario

SOURCE = "modelica"
"""Name of the study's ``modelica`` source."""
PARAMETERS = "modelica_parameters"
"""Name of the study's parameter table of the Modelica model."""
SAMPLE_MO = "models/lbnl71t.mo"
SAMPLE_CSV = "models/lbnl71t_parameters.csv"


def _use(scenario: Scenario, source: dict, parameters: dict | None) -> Scenario:
    changes = {
        f"sources.{SOURCE}": source,
        "model.template": MODELICA,
        "model.source": SOURCE,
        "model.mapping": {},
        "model.parameters": [],
        "model.options": {},
        "model.parameters_source": PARAMETERS if parameters else None,
    }
    if parameters:
        changes[f"sources.{PARAMETERS}"] = parameters
    return scenario.with_changes(changes)


def set_modelica(scenario: Scenario, sha256: str, original_name: str) -> Scenario:
    """The stored ``.mo`` as the study's model (wiring and parameter overrides reset; a
    parameter table kept from an earlier file is dropped)."""
    source = {"kind": "modelica", "sha256": sha256, "original_name": original_name}
    return _use(scenario, source, None)


def set_modelica_parameters(scenario: Scenario, sha256: str, original_name: str) -> Scenario:
    """The stored MPCPy CSV as the parameter table of the study's Modelica model."""
    if scenario.model.template != MODELICA:
        raise ScenarioError(f"{where('model.source')}: upload the .mo file first")
    return scenario.with_changes({
        f"sources.{PARAMETERS}": {"kind": "parameters", "sha256": sha256,
                                   "original_name": original_name},
        "model.parameters_source": PARAMETERS,
        "model.parameters": [],
    })  # fmt: skip


def set_modelica_sample(scenario: Scenario) -> Scenario:
    """The sample building's three-zone model in Modelica and its parameter table
    (``sample_data/models``)."""
    return _use(
        scenario,
        {"kind": "modelica", "path": SAMPLE_MO, "original_name": "lbnl71t.mo"},
        {"kind": "parameters", "path": SAMPLE_CSV, "original_name": "lbnl71t_parameters.csv"},
    )


def set_mapping(scenario: Scenario, mapping: dict[str, str]) -> Scenario:
    """``model.mapping``: entries whose glossary name is empty or the Modelica name are
    dropped (a name that is already a glossary name needs none)."""
    clean = {k: v.strip() for k, v in mapping.items() if v and v.strip() and v.strip() != k}
    return scenario.with_changes({"model.mapping": clean})


def declared_names(text: str | bytes, file: str = "model.mo") -> pd.DataFrame:
    """``Modelica, Role (input/state/output), Line, Description`` of the file's inputs, states
    and outputs (scanned, not compiled). Raises ``ModelError`` naming the line of a construct
    outside the subset."""
    from core.models.modelica_source import scan

    if isinstance(text, bytes):
        text = text.decode("utf-8", errors="replace")
    src = scan(text, file)
    rows = []
    for name, decl in src.declarations.items():
        if decl.is_parameter:
            continue
        if decl.is_input:
            role = "input"
        elif name in src.states:
            role = "state"
        elif decl.is_output:
            role = "output"
        else:
            continue
        rows.append({"Modelica": name, "Role": role, "Line": decl.line,
                     "Description": decl.description})  # fmt: skip
    return pd.DataFrame(rows, columns=["Modelica", "Role", "Line", "Description"])


def summary(scenario: Scenario, inputs: dict[str, bytes]) -> dict:
    """What the Model page shows of the study's Modelica model: ``states controls
    disturbances outputs`` (glossary names), ``parameters`` (the table with descriptions),
    ``wiring`` (:meth:`ModelicaModel.wiring_table`), ``path`` (``lp`` or ``nlp``), a
    sentence ``path_note``, and ``zones_note`` when the model's zones are not the study's."""
    model = build_model(scenario, inputs)
    note = (
        "linear in its states and inputs: the exact discretisation and the LP (HiGHS), as "
        "the templates" if model.path == "lp" else
        "nonlinear: RK4 on the same grid, fitted by least squares and controlled by IPOPT "
        "(multiple shooting)"
    )  # fmt: skip
    study, own = list(scenario.zones()), list(model.zones)
    zones_note = None
    if study and set(own) != set(study):
        zones_note = (
            f"The model's zones ({', '.join(own) or 'none'}: its TZon_<zone> states) are not "
            f"the study's ({', '.join(study)}): map its states to TZon_<zone> names, or set the "
            "study's zones to the model's, before training."
        )
    return {
        "zones_note": zones_note,
        "states": list(model.states),
        "controls": list(model.controls),
        "disturbances": list(model.disturbances),
        "outputs": list(model.outputs),
        "parameters": model.describe(),
        "wiring": model.wiring_table(),
        "path": model.path,
        "path_note": f"The model is {note}.",
    }
