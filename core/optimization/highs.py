"""A linear program held in one HiGHS instance and re-solved with a hot start.

The problem hands over its constraint matrix once (scipy.sparse, assembled numerically); it
does not depend on forecasts or prices, which only move bounds and costs. Each solve pushes
only the costs and bounds that changed since the last one and HiGHS's dual simplex restarts
from the previous optimal basis: a receding-horizon re-solve takes tens of iterations instead
of hundreds. casadi's own ``qpsol`` plugin for HiGHS starts cold every call, so it remains the
fallback when ``highspy`` is missing.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time

import numpy as np
import scipy.sparse as sp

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
    """``min c'w  s.t.  row_lo <= A w <= row_hi, col_lo <= w <= col_hi`` kept in HiGHS.

    A: the constraint matrix (scipy.sparse, any format). Calling it with ``c, col_lo, col_hi,
    row_lo, row_hi`` returns ``{"x", "f", "status", "success", "iterations", "t_solver",
    "restarted"}``; ``f`` is ``c'x`` (without constants).
    """

    def __init__(self, A) -> None:
        if highspy is None:
            raise OptimizationError("the highspy package is not installed")
        csc = sp.csc_matrix(A)
        self.m, self.n = csc.shape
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
        # what HiGHS holds now, to push only what changes
        self._c = np.zeros(self.n)
        self._cl, self._cu = np.full(self.n, -np.inf), np.full(self.n, np.inf)
        self._rl, self._ru = np.full(self.m, -np.inf), np.full(self.m, np.inf)

    def _push(self, c, cl, cu, rl, ru) -> None:
        h = self._h
        idx = np.flatnonzero(c != self._c)
        if idx.size:
            h.changeColsCost(idx.size, idx.astype(np.int32), c[idx])
        idx = np.flatnonzero((cl != self._cl) | (cu != self._cu))
        if idx.size:
            h.changeColsBounds(idx.size, idx.astype(np.int32), cl[idx], cu[idx])
        idx = np.flatnonzero((rl != self._rl) | (ru != self._ru))
        if idx.size:
            h.changeRowsBounds(idx.size, idx.astype(np.int32), rl[idx], ru[idx])
        self._c, self._cl, self._cu, self._rl, self._ru = c, cl, cu, rl, ru

    def __call__(self, c, col_lo, col_hi, row_lo, row_hi) -> dict:
        c = np.array(c, dtype=float)
        self._push(c, np.array(col_lo, float), np.array(col_hi, float),
                   np.array(row_lo, float), np.array(row_hi, float))  # fmt: skip
        h = self._h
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
        x = np.asarray(h.getSolution().col_value, dtype=float)
        if x.size != self.n:
            x = np.zeros(self.n)
        return {
            "x": x,
            "f": float(c @ x),
            "status": h.modelStatusToString(status),
            "success": status == highspy.HighsModelStatus.kOptimal,
            "iterations": iterations,
            "t_solver": t_solver,
            "restarted": cold,
        }


def _iterations(info) -> int:
    return max(int(info.simplex_iteration_count), 0) + max(int(info.ipm_iteration_count), 0)
