"""A linear program held in one HiGHS instance and re-solved with a hot start.

casadi builds the problem (SX, ``expand``-free); its constraint matrix and objective gradient
are extracted once. The matrix must not depend on the parameters (true for the MPC problems
here: forecasts and prices only move bounds and costs). Each solve then changes costs and
bounds in place and HiGHS's dual simplex restarts from the previous optimal basis: a receding
horizon re-solve takes tens of iterations instead of hundreds. casadi's own ``qpsol`` plugin
for HiGHS starts cold every call, so it remains the fallback when ``highspy`` is missing.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time

import casadi as ca
import numpy as np

from core.errors import OptimizationError

try:
    import highspy
except ImportError:  # pragma: no cover - exercised only without the optional wheel
    highspy = None

_BANNER_SHOWN = False
_DEFINITE = (
    ()
    if highspy is None
    else (
        highspy.HighsModelStatus.kOptimal,
        highspy.HighsModelStatus.kInfeasible,
        highspy.HighsModelStatus.kUnbounded,
        highspy.HighsModelStatus.kUnboundedOrInfeasible,
    )
)


def available() -> bool:
    """True when the ``highspy`` bindings are importable."""
    return highspy is not None


@contextlib.contextmanager
def _quiet_stdout():
    """Silence the C-level stdout (HiGHS prints a copyright banner on its first instance)."""
    try:
        sys.stdout.flush()
        fd = os.dup(1)
    except (OSError, ValueError):  # no real stdout (e.g. captured): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)
        os.close(devnull)


_BANNER_LOCK = threading.Lock()


def _new_highs():
    global _BANNER_SHOWN
    # fd 1 is process-wide: two threads silencing it at once could leave it on /dev/null
    with _BANNER_LOCK:
        if _BANNER_SHOWN:
            h = highspy.Highs()
        else:
            with _quiet_stdout():
                h = highspy.Highs()
            _BANNER_SHOWN = True
    h.setOptionValue("output_flag", False)
    return h


class HighsLP:
    """``min c(p)'w  s.t.  lbg <= A w + g0(p) <= ubg, lbx <= w <= ubx`` kept in HiGHS.

    problem: casadi dict ``x, p, f, g`` (SX), linear in ``x`` with a constant matrix.
    Calling it returns ``{"x", "f", "status", "success", "iterations", "t_solver"}``.
    """

    def __init__(self, problem: dict) -> None:
        if highspy is None:
            raise OptimizationError("the highspy package is not installed")
        w, p, f, g = problem["x"], problem["p"], problem["f"], problem["g"]
        A = ca.jacobian(g, w)
        c = ca.gradient(f, w)
        if ca.depends_on(A, ca.vertcat(w, p)) or ca.depends_on(c, w):
            raise OptimizationError("internal: the problem is not a linear program with a "
                                    "constant constraint matrix")  # fmt: skip
        zero = ca.DM.zeros(w.numel())
        self._data = ca.Function("lp_data", [p], [c, ca.substitute(g, w, zero),
                                                  ca.substitute(f, w, zero)])  # fmt: skip
        A_num = ca.Function("lp_A", [p], [A])(ca.DM.zeros(p.numel()))
        csc = A_num.sparse().tocsc()
        self.n, self.m = int(w.numel()), int(g.numel())
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = self.n, self.m
        lp.col_cost_ = np.zeros(self.n)
        lp.col_lower_ = np.full(self.n, -np.inf)
        lp.col_upper_ = np.full(self.n, np.inf)
        lp.row_lower_ = np.full(self.m, -np.inf)
        lp.row_upper_ = np.full(self.m, np.inf)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = csc.indptr.astype(np.int32)
        lp.a_matrix_.index_ = csc.indices.astype(np.int32)
        lp.a_matrix_.value_ = csc.data.astype(float)
        self._h = _new_highs()
        self._h.passModel(lp)
        self._cols = np.arange(self.n, dtype=np.int32)
        self._rows = np.arange(self.m, dtype=np.int32)

    def __call__(self, lbx, ubx, lbg, ubg, p, **_ignored) -> dict:
        c, g0, f0 = self._data(p)
        c = np.asarray(c, dtype=float).ravel()
        g0 = np.asarray(g0, dtype=float).ravel()
        h = self._h
        h.changeColsCost(self.n, self._cols, c)
        h.changeColsBounds(self.n, self._cols, np.asarray(lbx, float), np.asarray(ubx, float))
        h.changeRowsBounds(self.m, self._rows, np.asarray(lbg, float) - g0,
                           np.asarray(ubg, float) - g0)  # fmt: skip
        t0 = time.perf_counter()
        h.run()
        status = h.getModelStatus()
        iterations = _iterations(h.getInfo())
        cold = False
        if status not in _DEFINITE:  # a hot start can stall (status Unknown): solve afresh
            h.clearSolver()
            h.run()
            status = h.getModelStatus()
            iterations += _iterations(h.getInfo())
            cold = True
        t_solver = time.perf_counter() - t0
        x = np.array(h.getSolution().col_value, dtype=float)
        if x.size != self.n:
            x = np.zeros(self.n)
        return {
            "x": x,
            "f": float(c @ x + float(f0)),
            "status": h.modelStatusToString(status),
            "success": status == highspy.HighsModelStatus.kOptimal,
            "iterations": iterations,
            "t_solver": t_solver,
            "restarted": cold,
        }


def _iterations(info) -> int:
    return max(int(info.simplex_iteration_count), 0) + max(int(info.ipm_iteration_count), 0)
