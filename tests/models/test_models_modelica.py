"""Optional: a Modelica 2R2C compiled by rumoca gives the same casadi ODE as the template."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import ModelError
from core.models import two_r_two_c

rumoca = pytest.importorskip("rumoca")

from core.models.modelica import modelica_ode  # noqa: E402

SOURCE = """
model TwoRTwoC
  parameter Real CAir_zon = 8e5;
  parameter Real CMas_zon = 8e6;
  parameter Real RMas_zon = 0.004;
  parameter Real RExt_zon = 0.016;
  parameter Real QHeaMax_zon = 4000;
  parameter Real etaHea_zon = 1;
  input Real conHea_zon;
  input Real weaTDryBul;
  input Real intConGai_zon;
  input Real intRadGai_zon;
  Real TZon_zon(start = 293.15);
  Real TMas_zon(start = 293.15);
equation
  der(TZon_zon) = ((weaTDryBul - TZon_zon) / RExt_zon + (TMas_zon - TZon_zon) / RMas_zon
    + QHeaMax_zon * etaHea_zon * conHea_zon + intConGai_zon) / CAir_zon;
  der(TMas_zon) = ((TZon_zon - TMas_zon) / RMas_zon + intRadGai_zon) / CMas_zon;
end TwoRTwoC;
"""


def test_modelica_2r2c_matches_the_template():
    ode = modelica_ode(SOURCE, controls=["conHea_zon"])
    tmpl = two_r_two_c()
    assert set(ode.states) == set(tmpl.states)
    assert ode.controls == ("conHea_zon",)
    assert set(ode.disturbances) == set(tmpl.disturbances)
    values = {n: ode.parameters.at[n, "Value"] for n in ode.parameters.index}
    m = tmpl.with_parameters({k: v for k, v in values.items() if k in tmpl.parameters.index})
    rng = np.random.default_rng(0)
    xi = [m.states.index(s) for s in ode.states]
    di = [m.disturbances.index(s) for s in ode.disturbances]
    for _ in range(5):
        x, u, d = rng.normal(293, 3, 2), rng.uniform(0, 1, 1), rng.normal(100, 50, 3)
        ours = m.f(x, u, d, m.p).full().ravel()
        theirs = ode.f(x[xi], u, d[di], ode.parameters["Value"].to_numpy()).full().ravel()
        np.testing.assert_allclose(theirs, ours[xi], rtol=1e-12)


def test_modelica_outside_the_subset_is_a_model_error():
    bad = (
        SOURCE.replace(
            "Real TMas_zon(start = 293.15);", "Real TMas_zon(start = 293.15);\n  output Real y;"
        )
        .replace("end TwoRTwoC;", "end TwoRTwoC;")
        .replace("equation\n", "equation\n  y = 2 * TZon_zon;\n")
    )
    with pytest.raises(ModelError, match="rumoca could not compile"):
        modelica_ode(bad)
