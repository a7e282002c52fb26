"""Rows that bound one variable (a comfort band on a zone temperature, a cap on a control)
reach HiGHS as column bounds: its LP keeps only the other rows (for a banded problem, the
dynamics alone), a basis about half the size.

The folded LP is the same LP written another way, so its optimum must be the unfolded one's:
objectives within 1e-9 relative over receding-horizon re-solves (HiGHS's tolerances are 1e-7
on the scaled problem, whose costs are of order 1; the two runs may end on different vertices
of one optimal face). A band that cannot be met still ends as an InfeasibleError naming it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from core.errors import InfeasibleError
from core.exodata import Constraint
from core.models import lbnl71t
from core.optimization import Problem
from core.optimization import problem as problem_module
from core.optimization.highs import available

pytestmark = pytest.mark.skipif(not available(), reason="highspy is not installed")

N, DT = 32, 900.0
START = pd.Timestamp("2017-01-02 14:00", tz="UTC")  # the evening price peak ahead
LO, HI = 294.15, 297.15


def _band(model, lo=LO, hi=HI):
    return [c for z in model.zones for c in
            (Constraint(f"TZon_{z}", "GTE", lo), Constraint(f"TZon_{z}", "LTE", hi))]  # fmt: skip


def _unfolded(monkeypatch, *args, **kwargs) -> Problem:
    with monkeypatch.context() as m:
        m.setattr(problem_module, "_folded_rows", lambda h, A: None)
        return Problem(*args, **kwargs)


def test_a_band_becomes_column_bounds_and_keeps_the_optimum(january_exogenous, monkeypatch):
    model = lbnl71t()
    ex = january_exogenous(model, START, 2.0)
    # a time-varying lower bound too: the folded bounds follow it from solve to solve
    setback = pd.Series(np.where(ex.index.hour % 8 < 4, LO, LO - 2.0), index=ex.index)
    band = [*_band(model), Constraint("TZon_hal", "GTE", setback)]
    folded = Problem(model, "cost", N, DT, band)
    plain = _unfolded(monkeypatch, model, "cost", N, DT, band)
    nx, zones = len(model.states), len(model.zones)
    assert plain._hard.fold is None and folded._hard.fold is not None
    assert plain._hard.solver.m == nx * N + (2 * zones + 1) * N
    assert folded._hard.solver.m == nx * N  # the dynamics only
    x0 = dict.fromkeys(model.states, 295.0)
    for k in range(6):  # a first solve, then re-solves one step later (the shifted basis)
        start = START + pd.Timedelta(seconds=k * DT)
        a, b = folded.solve(x0, ex, start=start), plain.solve(x0, ex, start=start)
        assert a.objective == pytest.approx(b.objective, rel=1e-9)
        zones_t = a.values("states")[1:, [model.states.index(f"TZon_{z}") for z in model.zones]]
        assert zones_t.min() >= LO - 1e-6 and zones_t.max() <= HI + 1e-6
        x0 = dict(zip(model.states, a.values("states")[1].tolist(), strict=True))


def test_a_band_that_cannot_hold_is_still_named(january_exogenous):
    model = lbnl71t()
    ex = january_exogenous(model, START, 2.0)
    # lower above upper on one zone: the two folded rows leave its columns an empty interval
    cons = [*_band(model), Constraint("TZon_eas", "GTE", HI + 1.0)]
    problem = Problem(model, "cost", N, DT, cons)
    assert problem._hard.fold is not None
    with pytest.raises(InfeasibleError) as info:
        problem.solve(dict.fromkeys(model.states, 295.0), ex, start=START)
    assert "TZon_eas" in str(info.value)
