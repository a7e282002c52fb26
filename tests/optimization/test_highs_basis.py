"""The basis a re-solve one step later starts from: read from HiGHS fast, moved one step along.

``HighsLP._statuses`` rebuilds HiGHS's basis statuses from ``getBasicVariables`` and the
solution values (``getBasis()`` would build one Python enum per entry, about 1 ms per 2,000);
it must give exactly HiGHS's own statuses. The shifted basis must not change the optimum
(the same LP from another start basis: objectives within 1e-9 relative, HiGHS's tolerances
are 1e-7 on the scaled problem, whose costs are of order 1) and must take fewer iterations
than the basis left where it was (the unmoved one meets every price and forecast one step off).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.exodata import Constraint, time_of_use
from core.models import lbnl71t
from core.optimization import Problem
from core.optimization.highs import available

pytestmark = pytest.mark.skipif(not available(), reason="highspy is not installed")

TZ = "America/Chicago"
N, DT = 32, 900.0
START = pd.Timestamp("2017-01-02 18:00", tz="UTC")  # the evening price peak ahead


def _case():
    model = lbnl71t()
    idx = pd.date_range(START, START + pd.Timedelta(days=2), freq="15min")
    t = (idx - idx[0]).total_seconds().to_numpy()
    cols = {}
    for d in model.disturbances:
        if d == "weaTDryBul":
            cols[d] = 268.15 + 5 * np.sin(2 * np.pi * (t / 86400 - 0.4))
        elif d.startswith("weaHGlo"):
            cols[d] = np.clip(400 * np.sin(2 * np.pi * (t / 86400 - 0.3)), 0, None)
        else:
            cols[d] = 100.0 * ((idx.hour >= 14) & (idx.hour < 23))
    ex = pd.DataFrame(cols, index=idx).join(time_of_use(idx, 0.12 / 3.6e6, [(18, 21, 5.0)], TZ))
    band = [c for z in model.zones for c in
            (Constraint(f"TZon_{z}", "GTE", 294.15), Constraint(f"TZon_{z}", "LTE", 297.15))]  # fmt: skip
    return model, ex, band


def _receding(problem, model, ex, steps: int, warm: bool):
    sol = problem.solve(dict.fromkeys(model.states, 295.0), ex, start=START)
    out = []
    for k in range(1, steps + 1):
        x0 = dict(zip(model.states, sol.values("states")[1].tolist(), strict=True))
        sol = problem.solve(x0, ex, start=START + pd.Timedelta(seconds=k * DT), warm=warm)
        out.append(sol)
    return out


def test_statuses_read_fast_are_highs_own():
    model, ex, band = _case()
    problem = Problem(model, "cost", N, DT, band)
    for sol in _receding(problem, model, ex, 4, warm=True):
        assert sol.stats["success"]
        lp = problem._hard.solver
        cols, rows = lp._statuses()
        basis = lp._h.getBasis()
        assert cols.tolist() == [s.value for s in basis.col_status]
        assert rows.tolist() == [s.value for s in basis.row_status]
        assert int((cols == 1).sum() + (rows == 1).sum()) == lp.m  # a complete basis


def test_shifted_basis_keeps_the_optimum_in_fewer_iterations():
    model, ex, band = _case()
    shifted = _receding(Problem(model, "cost", N, DT, band), model, ex, 12, warm=True)
    unmoved = _receding(Problem(model, "cost", N, DT, band), model, ex, 12, warm=False)
    for a, b in zip(shifted, unmoved, strict=True):
        assert a.objective == pytest.approx(b.objective, rel=1e-9)
    its = [sum(s.stats["iterations"] for s in run) for run in (shifted, unmoved)]
    assert its[0] < its[1] / 2, its
