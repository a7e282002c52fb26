"""A linear program held in one HiGHS instance and re-solved with a hot start.

The problem hands over its constraint matrix once (scipy.sparse, assembled numerically); it
does not depend on forecasts or prices, which only move bounds and costs. Each solve pushes
only the costs and bounds that changed since the last one and HiGHS's dual simplex restarts
from the previous optimal basis, moved one step along when the horizon moved one step: a
receding-horizon re-solve then takes a few iterations (on the 3-zone benchmark 2 to 4, where
the unmoved basis, one step off every price and forecast, takes about 50). casadi's own
``qpsol`` plugin for HiGHS starts cold every call, so it remains the fallback when ``highspy``
is missing.
"""

from __future__ import annotations

import contextlib
import logging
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

log = logging.getLogger(__name__)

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


_STATUS = (
    None
    if highspy is None
    else np.array(
        sorted(highspy.HighsBasisStatus.__members__.values(), key=lambda v: v.value), dtype=object
    )
)  # HighsBasisStatus by value


_VALID = None if highspy is None else int(highspy.BasisValidity.kBasisValidityValid.value)

# A cold solve (no basis yet) of an LP with at least this many rows runs HiGHS's interior
# point method with crossover, which ends on an optimal basis that later re-solves hot-start
# from: on the 30-zone LP (5,760 rows, the band as column bounds) it takes 19 IPM iterations
# where the dual simplex takes 7,400 (1.7 s against 3.4 s); on 10 zones (1,920 rows) 0.30 s
# against 0.44 s; on 5 zones (960 rows) the simplex is faster from cold (0.09 s against 0.13).
IPM_MIN_ROWS = 1500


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

# HiGHS's task scheduler is one per process, made by the first run() with that run's number of
# threads. One thread: our LPs are solved by the serial dual simplex and IPX either way, and a
# run() then costs about 90 us less (175 against 90 us on a two-variable LP; its idle workers
# no longer compete with the caller for the cores). If another user of highspy in the process
# made the scheduler first with more threads, a run() with threads=1 is refused: then this
# follows theirs (0, HiGHS's default) from that run on.
_threads = 1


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
    h.setOptionValue("threads", _threads)
    # Devex pricing: a shifted basis needs no fresh steepest-edge weights (one BTRAN per row,
    # most of a re-solve's time on a multizone LP); re-solves then take tens of iterations
    h.setOptionValue("simplex_dual_edge_weight_strategy", 1)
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
        # a copy of the matrix for the row activities of the last solution (the basis shift),
        # kept equal to HiGHS's by set_coefficients; reading HiGHS's row values costs more
        self._csr = csc.tocsr()
        self._csr.sort_indices()
        self._keys = None  # row * n + column of each entry of _csr, when entries are set
        self._x = np.zeros(self.n)  # the last solution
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

    def set_coefficients(self, rows, cols, values) -> None:
        """Set matrix entries ``A[rows[i], cols[i]] = values[i]`` (heat pumps' COP terms)."""
        values = np.asarray(values, dtype=float)
        for r, c, v in zip(rows.tolist(), cols.tolist(), values.tolist(), strict=True):
            self._h.changeCoeff(r, c, v)
        A = self._csr
        if self._keys is None:
            row_of = np.repeat(np.arange(self.m, dtype=np.int64), np.diff(A.indptr))
            self._keys = row_of * self.n + A.indices
        at = np.searchsorted(self._keys, np.asarray(rows, np.int64) * self.n + np.asarray(cols))
        if not np.array_equal(self._keys[np.minimum(at, self._keys.size - 1)],
                              np.asarray(rows, np.int64) * self.n + np.asarray(cols)):  # fmt: skip
            raise OptimizationError("a varying coefficient is not an entry of the LP's matrix")
        A.data[at] = values

    def _statuses(self) -> tuple[np.ndarray, np.ndarray]:
        """HighsBasisStatus values of the columns and rows in HiGHS's last basis.

        The basic ones come from ``getBasicVariables`` (one int array); a nonbasic one sits on
        a bound, the one its value (the last solution, or its row activity) is nearer (kZero
        when it has none). Reading ``getBasis()`` instead builds a Python enum per entry (about
        1 ms per 2,000).
        """
        _, basic = self._h.getBasicVariables()
        # columns: a fixed one is kUpper in HiGHS's own basis (ties go up); nearer the upper
        # bound kUpper (2), else kLower (0); an infinite bound is never the nearer (v - lo or
        # hi - v is then +inf); free ones kZero (3)
        x, lo, hi = self._x, self._cl, self._cu
        cols = (x - lo >= hi - x).view(np.int8) * np.int8(2)
        cols[(lo == -np.inf) & (hi == np.inf)] = 3
        # rows: a fixed row (the dynamics) is kLower, a row bounded on one side sits on that
        # side; only a row with two distinct finite bounds needs its activity (rare: the
        # product is skipped without one)
        lo, hi = self._rl, self._ru
        up_only = lo == -np.inf
        rows = up_only.view(np.int8) * np.int8(2)
        rows[up_only & (hi == np.inf)] = 3
        ranged = ~up_only & (hi != np.inf) & (lo != hi)
        if ranged.any():
            v = self._csr @ self._x
            rows[ranged] = np.where((v - lo > hi - v)[ranged], 2, 0)
        out = [cols, rows]
        basic = np.asarray(basic)
        out[0][basic[basic >= 0]] = 1  # kBasic
        out[1][-1 - basic[basic < 0]] = 1
        return out[0], out[1]

    def _shifted_basis(self, col_src: np.ndarray, row_src: np.ndarray):
        """The last optimal basis moved along ``col_src``/``row_src`` (None if there is none).

        col_src[j]: the column whose last status column ``j`` takes (the same signal one step
        later, for a horizon that moved one step); likewise rows. It is handed to HiGHS as an
        alien basis, which HiGHS completes or repairs.
        """
        h = self._h
        optimal = h.getModelStatus() == highspy.HighsModelStatus.kOptimal
        if not optimal or _info(h, "basis_validity") != _VALID:
            return None
        cols, rows = self._statuses()
        cols, rows = cols[col_src], rows[row_src]
        basis = highspy.HighsBasis()
        basis.col_status = _STATUS[cols].tolist()
        basis.row_status = _STATUS[rows].tolist()
        basic = np.count_nonzero(cols == 1) + np.count_nonzero(rows == 1)  # 1: kBasic
        basis.alien = int(basic) != self.m
        return basis

    def __call__(self, c, col_lo, col_hi, row_lo, row_hi, shift=None) -> dict:
        """Solve with new costs and bounds; ``shift=(col_src, row_src)`` moves the basis.

        Float arrays are kept as given, not copied (the next call compares against them): a
        caller must not change them afterwards."""
        c = np.asarray(c, dtype=float)
        basis = None if shift is None else self._shifted_basis(*shift)
        self._push(c, np.asarray(col_lo, float), np.asarray(col_hi, float),
                   np.asarray(row_lo, float), np.asarray(row_hi, float))  # fmt: skip
        h = self._h
        if basis is not None:
            h.setBasis(basis)
        t0 = time.perf_counter()
        # a cold solve: no basis set now and none kept from the last solve (the info's validity:
        # getBasis() would build a Python object per status; it reads 0 right after setBasis)
        ipm = basis is None and self.m >= IPM_MIN_ROWS and _info(h, "basis_validity") != _VALID
        if ipm:
            h.setOptionValue("solver", "ipm")
        try:
            _run(h)
        finally:
            if ipm:
                h.setOptionValue("solver", "choose")
        status = h.getModelStatus()
        iterations = _iterations(h)
        cold = False
        # a hot start can stall (status Unknown), and the interior point method may stop short
        # of a definite optimum: then the dual simplex solves afresh (and decides infeasibility)
        if status not in _DEFINITE or (ipm and status != highspy.HighsModelStatus.kOptimal):
            h.clearSolver()
            _run(h)
            status = h.getModelStatus()
            iterations += _iterations(h)
            cold = True
        t_solver = time.perf_counter() - t0
        x = np.fromiter(h.getSolution().col_value, dtype=float)  # a list: faster than asarray
        if x.size != self.n:
            x = np.zeros(self.n)
        self._x = x
        return {
            "x": x,
            "f": float(c @ x),
            "status": h.modelStatusToString(status),
            "success": status == highspy.HighsModelStatus.kOptimal,
            "iterations": iterations,
            "t_solver": t_solver,
            "restarted": cold,
        }


def _run(h) -> None:
    """``h.run()``; when HiGHS refuses it because the process's scheduler has more threads
    (made first by another user of highspy), this and later instances follow the scheduler."""
    global _threads
    refused = h.run() == highspy.HighsStatus.kError
    if refused and h.getModelStatus() == highspy.HighsModelStatus.kNotset and _threads == 1:
        h.setOptionValue("threads", 0)
        if h.run() == highspy.HighsStatus.kOk:
            _threads = 0
            log.info("HiGHS's scheduler has more threads than one: using its number")


def _info(h, name: str) -> int:
    """One value of HiGHS's info (``getInfo()`` copies the whole record: ten times slower)."""
    return int(h.getInfoValue(name)[1])


def _iterations(h) -> int:
    simplex, ipm = _info(h, "simplex_iteration_count"), _info(h, "ipm_iteration_count")
    return max(simplex, 0) + max(ipm, 0)
