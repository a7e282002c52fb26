"""The sample building's three-zone RC model written in Modelica (``sample_data/models``) is the
``lbnl71t`` template: same simulation, same fit, same MPC.

Both read the same parameter table (``lbnl71t_parameters.csv``), so any difference comes from
the two routes to the equations (rumoca's casadi export of the ``.mo`` vs the network builder).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.exodata import comfort_band, comfort_constraints, read_parameters
from core.models import estimate, lbnl71t, simulate
from core.models.modelica_model import modelica_model
from core.optimization import solve

FOLDER = Path(__file__).resolve().parents[2] / "sample_data" / "models"
MO, CSV = FOLDER / "lbnl71t.mo", FOLDER / "lbnl71t_parameters.csv"


@pytest.fixture(scope="module")
def pair():
    ours = modelica_model(MO, CSV)
    template = lbnl71t().with_table(read_parameters(CSV))
    return ours, template


def test_the_modelica_model_has_the_templates_names(pair):
    ours, template = pair
    assert ours.is_linear and ours.path == "lp"
    assert set(ours.states) == set(template.states)
    assert ours.controls == template.controls
    assert set(ours.disturbances) == set(template.disturbances)
    assert ours.outputs == template.outputs  # zone temperatures, PHea_<z>, then PTot
    assert ours.power_outputs == template.power_outputs
    assert ours.zones == template.zones
    assert ours.control_bounds == template.control_bounds
    assert ours.free_parameters == template.free_parameters


def test_a_week_simulates_within_1e_9_k(pair, synth):
    ours, template = pair
    exo, ctl = synth(template, days=7, seed=3)
    a = simulate(template, exo, ctl, 293.15)
    b = simulate(ours, exo, ctl, 293.15)
    # the same continuous matrices give the same exact discretisation: rounding only
    assert np.abs(a.to_numpy() - b[a.columns].to_numpy()).max() < 1e-9


def test_the_same_fit_from_the_same_start(pair, synth):
    free = ["CAir_wes", "CAir_hal", "RInf_hal", "aSol_eas", "RPar_wes_hal"]
    table = pair[1].parameters.copy()
    table["Free"] = table.index.isin(free)
    ours, template = pair[0].with_table(table), pair[1].with_table(table)
    truth = template.with_parameters({"CAir_wes": 7e5, "RInf_hal": 0.03, "aSol_eas": 2.5})
    exo, ctl = synth(template, days=2, seed=5)
    meas = simulate(truth, exo, ctl, 293.15)
    outputs = [f"TZon_{z}" for z in template.zones]
    rng = np.random.default_rng(0)
    meas[outputs] = meas[outputs] + rng.normal(0, 0.02, (len(meas), len(outputs)))
    data = pd.concat([exo, ctl], axis=1)
    period = (exo.index[0], exo.index[-1])
    kw = {"max_iter": 100, "holdout": None}
    fa = estimate(template, meas, data, period, outputs, **kw)
    fb = estimate(ours, meas, data, period, outputs, **kw)
    assert fa.status == fb.status == "converged"
    va = fa.parameters["Value"]
    vb = fb.parameters["Value"].loc[va.index]
    # eigh (template) vs eig (Modelica: no node capacitances) of the same A: rounding-level
    # differences, amplified by the optimiser's stopping test at most to 1e-6 relative
    np.testing.assert_allclose(vb.to_numpy(), va.to_numpy(), rtol=1e-6)
    assert vb["CAir_wes"] == pytest.approx(7e5, rel=0.1)  # it did move to the truth (from 5e5)
    for o in outputs:
        assert fb.rmse[o] == pytest.approx(fa.rmse[o], rel=1e-6, abs=1e-9)


def test_the_same_mpc_objective(pair, synth):
    ours, template = pair
    exo, _ = synth(template, days=2, seed=7)
    start, end = exo.index[0], exo.index[0] + pd.Timedelta("1D")
    band = comfort_band(exo.index, template.zones)
    cons = comfort_constraints(band)
    x0 = dict.fromkeys(template.states, 294.0)
    sa = solve(template, start, end, 3600.0, exo, cons, kind="energy", x0=x0)
    sb = solve(ours, start, end, 3600.0, exo, cons, kind="energy", x0=x0)
    assert sa.objective > 0
    assert sb.objective == pytest.approx(sa.objective, rel=1e-9)
