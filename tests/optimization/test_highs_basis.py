"""The basis a re-solve one step later starts from: read from HiGHS fast, moved one step along.

``HighsLP._statuses`` rebuilds HiGHS's basis statuses from ``getBasicVariables`` and the
solution values (``getBasis()`` would build one Python enum per entry, about 1 ms per 2,000);
it must give exactly HiGHS's own statuses. The shifted basis must not change the optimum
(the same LP from another start basis: objectives within 1e-9 relative, HiGHS's tolerances
are 1e-7 on the scaled problem, whose costs are of order 1) and must take fewer iterations
than the basis left where it was (the unmoved one meets every price and forecast one step off).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from core.exodata import Constraint
from core.models import lbnl71t
from core.optimization import Problem
from core.optimization.highs import available

pytestmark = pytest.mark.skipif(not available(), reason="highspy is not installed")

N, DT = 32, 900.0
START = pd.Timestamp("2017-01-02 18:00", tz="UTC")  # the evening price peak ahead


@pytest.fixture()
def case(january_exogenous):
    model = lbnl71t()
    band = [c for z in model.zones for c in
            (Constraint(f"TZon_{z}", "GTE", 294.15), Constraint(f"TZon_{z}", "LTE", 297.15))]  # fmt: skip
    return model, january_exogenous(model, START, 2.0), band


def _receding(problem, model, ex, steps: int, warm: bool):
    sol = problem.solve(dict.fromkeys(model.states, 295.0), ex, start=START)
    out = []
    for k in range(1, steps + 1):
        x0 = dict(zip(model.states, sol.values("states")[1].tolist(), strict=True))
        sol = problem.solve(x0, ex, start=START + pd.Timedelta(seconds=k * DT), warm=warm)
        out.append(sol)
    return out


def _assert_highs_statuses(lp) -> None:
    """``lp._statuses()`` is HiGHS's basis; lower and upper are one for a fixed variable (HiGHS
    marks its fixed nonbasic columns either way, and holds them at the one value)."""
    cols, rows = lp._statuses()
    basis = lp._h.getBasis()
    for ours, theirs, lo, hi in ((cols, basis.col_status, lp._cl, lp._cu),
                                 (rows, basis.row_status, lp._rl, lp._ru)):  # fmt: skip
        theirs = np.array([s.value for s in theirs])
        fixed = (lo == hi) & (theirs != 1)
        assert (ours[~fixed] == theirs[~fixed]).all()
        assert np.isin(ours[fixed], (0, 2)).all()
    assert int((cols == 1).sum() + (rows == 1).sum()) == lp.m  # a complete basis


def test_statuses_read_fast_are_highs_own(case):
    model, ex, band = case
    problem = Problem(model, "cost", N, DT, band)
    for sol in _receding(problem, model, ex, 4, warm=True):
        assert sol.stats["success"]
        lp = problem._hard.solver
        _assert_highs_statuses(lp)


def test_shifted_basis_keeps_the_optimum_in_fewer_iterations(case):
    model, ex, band = case
    shifted = _receding(Problem(model, "cost", N, DT, band), model, ex, 12, warm=True)
    unmoved = _receding(Problem(model, "cost", N, DT, band), model, ex, 12, warm=False)
    for a, b in zip(shifted, unmoved, strict=True):
        assert a.objective == pytest.approx(b.objective, rel=1e-9)
    its = [sum(s.stats["iterations"] for s in run) for run in (shifted, unmoved)]
    assert its[0] < its[1] / 2, its


def test_heat_pump_coefficients_keep_the_copy_and_the_shift_exact():
    """A heat pump's COP entries change with every forecast; the matrix copy the basis shift
    reads row activities from must follow HiGHS's, and the optimum must be a fresh solve's."""
    import scipy.sparse as sp

    from core.models import one_r_one_c
    from core.models.plants import COPCurve, Plant

    curve = COPCurve((293.15, 313.15), (5.0, 2.0))
    model = one_r_one_c("zon", heater="heat", cooling=Plant("heat_pump", curve=curve))
    n, steps = 16, 6
    idx = pd.date_range(START, periods=n + steps + 1, freq="15min")
    t = np.arange(idx.size)
    exo = pd.DataFrame({"weaTDryBul": 303.15 + 4 * np.sin(t / 5.0)}, index=idx)
    price = pd.Series(np.where(t % 12 < 6, 0.1, 0.3) / 3.6e6, index=idx)
    band = [Constraint("TZon_zon", "GTE", 295.15), Constraint("TZon_zon", "LTE", 299.15)]
    kept = Problem(model, "cost", n, DT, band)
    x0 = {"TZon_zon": 298.0}
    for k in range(steps):
        start = START + pd.Timedelta(seconds=k * DT)
        sol = kept.solve(x0, exo, {"price": price}, start=start)
        fresh = Problem(model, "cost", n, DT, band).solve(x0, exo, {"price": price}, start=start)
        assert sol.objective == pytest.approx(fresh.objective, rel=1e-9)
        lp = kept._hard.solver
        a = lp._h.getLp().a_matrix_
        held = sp.csc_matrix((np.array(a.value_), np.array(a.index_), np.array(a.start_)),
                             shape=(lp.m, lp.n))  # fmt: skip
        assert abs(held - lp._csr).max() == 0.0
        _assert_highs_statuses(lp)
        x0 = {"TZon_zon": float(sol.values("states")[1][0])}


def test_only_a_cold_solve_runs_the_interior_point_method(monkeypatch, case):
    """A cold LP of IPM_MIN_ROWS rows or more goes to the IPM with crossover; the re-solves
    from its (shifted) basis stay with the simplex, though HiGHS reports the basis it was
    just given as not yet valid."""
    from core.optimization import highs

    monkeypatch.setattr(highs, "IPM_MIN_ROWS", 1)
    model, ex, band = case
    problem = Problem(model, "cost", N, DT, band)
    problem.solve(dict.fromkeys(model.states, 295.0), ex, start=START)
    info = problem._hard.solver._h.getInfo()
    assert info.ipm_iteration_count > 0
    for sol in _receding(problem, model, ex, 3, warm=True)[1:]:
        assert sol.stats["success"]
        assert problem._hard.solver._h.getInfo().ipm_iteration_count <= 0


def test_a_scheduler_made_first_with_more_threads_is_followed(tmp_path):
    """HiGHS keeps one task scheduler per process, made by the first run(); ours asks for one
    thread. When another highspy user ran first with two, HiGHS refuses our run: the LP must
    follow the scheduler's threads and solve (in a fresh process: the scheduler is global)."""
    script = tmp_path / "first.py"
    script.write_text(
        "import highspy, numpy as np\n"
        "h = highspy.Highs(); h.setOptionValue('output_flag', False)\n"
        "h.setOptionValue('threads', 2)\n"
        "h.addVar(0, 1); h.addVar(0, 1)\n"
        "h.addRow(0.5, 1.5, 2, np.array([0, 1], np.int32), np.array([1., 1.]))\n"
        "assert h.run() == highspy.HighsStatus.kOk\n"
        "import core.optimization.highs as hl\n"
        "import scipy.sparse as sp\n"
        "lp = hl.HighsLP(sp.csr_matrix(np.array([[1.0, 1.0]])))\n"
        "res = lp(np.array([1.0, 2.0]), np.zeros(2), np.ones(2), np.array([0.5]), np.array([1.5]))\n"
        "assert res['success'], res['status']\n"
        "assert abs(res['f'] - 0.5) < 1e-9, res['f']\n"
        "assert hl._threads == 0\n"
        "print('ok')\n"
    )
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, str(script)], cwd=root, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(root)}, timeout=120)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().endswith("ok")


def test_statuses_of_ranged_rows_read_their_activity():
    """A row with two distinct finite bounds is the one whose side needs the row activity."""
    import scipy.sparse as sp

    from core.optimization.highs import HighsLP

    A = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, -1.0], [1.0, 0.0]]))
    lp = HighsLP(A)
    sides = []
    for c in ([-1.0, -2.0], [1.0, 2.0]):  # push the sum up, then down
        res = lp(np.array(c), np.zeros(2), np.ones(2), np.array([0.5, -0.25, -np.inf]),
                 np.array([1.5, 0.25, np.inf]))  # fmt: skip
        assert res["success"]
        _assert_highs_statuses(lp)
        sides.append(int(lp._statuses()[1][0]))  # the ranged sum row
    assert sides == [2, 0]  # nonbasic on its upper bound, then on its lower one
