"""Write the sample building's three-zone RC model (the ``lbnl71t`` template) as Modelica.

Run from the repository root: ``python sample_data/models/make_lbnl71t_mo.py``. It writes
``lbnl71t.mo`` (the flat model: parameters with the template's defaults, inputs, states,
output equations) and ``lbnl71t_parameters.csv`` (the template's MPCPy parameter table: which
parameters are free, guesses and bounds). ``tests/models/test_modelica_lbnl71t.py`` checks
that reading them back gives the template's simulation, fit and MPC.
"""

from __future__ import annotations

from pathlib import Path

from core.exodata import write_parameters
from core.models import lbnl71t
from core.models.modelica_export import to_modelica

HERE = Path(__file__).resolve().parent


def main() -> None:
    model = lbnl71t()
    (HERE / "lbnl71t.mo").write_text(to_modelica(model, "LBNL71T"), encoding="utf-8")
    write_parameters(model.parameters, HERE / "lbnl71t_parameters.csv")


if __name__ == "__main__":
    main()
