"""The optimal control problem: built once, re-solved at every control step.

The RC model is linear in (x, u, d) for fixed parameters, so the problem is a linear program:
exact dynamics with the controls held and the disturbances linear between nodes
(first-order hold, ``x_k+1 = Ad x_k + Bd u_k + E0 d_k + E1 d_k+1``, one equality row group),
bounds and rate limits as rows, objective terms from :mod:`core.optimization.terms`. It is
assembled once, numerically, as a scipy.sparse matrix over the states and controls of every
node (the sparse formulation: the exact multizone matrices have few entries above 1e-12 of
their row, so the LP grows linearly with zones and horizon, where a condensed one would be
dense); forecasts, prices, the initial state, time-varying bounds and running peaks only move
bounds and costs of each call. The LP goes to HiGHS, kept in one instance and hot-started from
the last basis with only the changed bounds and costs pushed (:mod:`core.optimization.highs`),
or to casadi's ``qpsol`` HiGHS plugin; IPOPT (``nlpsol``, the same LP) is a second method to
check against. HiGHS's own instance gets the rows that bound a single variable (a hard comfort
band, a cap on a control) as bounds of that variable's column: a banded LP keeps only its
dynamics rows. Inside the problem power is in kW, time in hours, states are deviations from
:data:`core.optimization.horizon.X_REF` and every row is divided by its largest coefficient;
results are in base units (:class:`core.optimization.solution.Solution`, frames built lazily).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pandas as pd
import scipy.sparse as sp

from core.errors import DataError, InfeasibleError, OptimizationError
from core.optimization import constraints as cons
from core.optimization.highs import HighsLP
from core.optimization.highs import available as highs_available
from core.optimization.horizon import (
    X_REF,
    Affine,
    Horizon,
    SolveContext,
    forecast_on_nodes,
    initial_state,
)
from core.optimization.series import (
    check_index,
    held_positions,
    interpolate,
    stamp_entry,
    utc_timestamp,
)
from core.optimization.solution import Solution, explain_infeasible, is_infeasible
from core.optimization.terms import W_PER_KW, ObjectiveTerm, objective_terms
from core.variables import base_unit_of

log = logging.getLogger(__name__)

SOLVERS = ("highs", "highs_qpsol", "ipopt")
_WHOLE = 100_000  # forecast frames up to this many values are converted whole (cheaper)
_RAISES = ("GTE", "sGTE", "dGTE", "final", "cyclic")  # rows whose slack adds to the expression
_LOWERS = ("LTE", "sLTE", "dLTE", "final", "cyclic")  # rows whose slack subtracts
TIE_BREAK = 1e-6
"""[$/kWh] added to the energy price of a cost problem whose model heats and cools a zone: a
zero-price hour would otherwise leave heating and cooling at once as good as neither."""
_HEAT = ("conHea_", "QHea_")
_COOL = ("conCoo_", "QCoo_")


@dataclass
class _Compiled:
    """One assembled LP: ``min c'w  s.t.  lo <= diag(r) (A w + K d + c0) <= hi`` and bounds."""

    solver: object
    groups: list
    variables: list  # (name, first column, n, lb, ub)
    slacks: list  # (group, up columns or None, down columns or None)
    ncol: int
    K: sp.csr_matrix  # row constants from the disturbances
    c0: np.ndarray
    r: np.ndarray  # row scale
    pieces: list  # per term: [(M^T, K, c, weights)]
    penalty: np.ndarray  # cost of each slack column [problem units]
    col_lo: np.ndarray
    col_hi: np.ndarray
    relaxed: bool
    shift: tuple  # (col_src, row_src): each column/row's counterpart one step later
    last_start: int | None = None  # first node of the last solve [int64 ns, UTC]
    # heat pumps: A[rows, cols] = base * (1 / COP) of curve `curve` in interval `k`
    varying: tuple | None = None  # (rows, cols, base, curve, k)
    pushed: np.ndarray | None = None  # the values the solver holds now
    # rows that bound one variable, handed to HiGHS as column bounds (see _folded_rows)
    fold: tuple | None = None  # (kept rows, folded rows, columns, starts, coefficients)


def _sparse(M: np.ndarray, rtol: float = 1e-12) -> sp.csr_matrix:
    """``M`` without entries below ``rtol`` times the largest of their row (sparse).

    The exact discretised matrices of a multizone network are dense, with entries that decay
    fast with the distance between nodes. Dropping those under 1e-12 of their row's largest
    changes a predicted temperature by less than 1e-12 * 400 K * (nodes) per step, far below
    the solver tolerance, and keeps the problem sparse.
    """
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.size == 0:
        return sp.csr_matrix(M)
    big = np.abs(M).max(axis=1, keepdims=True)
    keep = np.abs(M) > rtol * np.where(big > 0, big, 1.0)
    return sp.csr_matrix(np.where(keep, M, 0.0))


def _signals(model, lin) -> cons.Signals:
    Dm = lin[4]
    feed = frozenset(name for i, name in enumerate(model.outputs) if np.any(Dm[i] != 0.0))
    return cons.Signals(tuple(model.states), tuple(model.controls), tuple(model.outputs), feed)


def _control_scale(model) -> np.ndarray:
    """Decision variables of W-valued controls are in kW; others (signals 0..1) as they are."""
    scale = []
    for c in model.controls:
        try:
            unit = base_unit_of(c)
        except DataError:  # a name outside the glossary: keep it unscaled
            unit = ""
        scale.append(W_PER_KW if unit == "W" else 1.0)
    return np.array(scale, dtype=float)


def _power_row(model, lin) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows of (C, D, F) giving the total electric power [W] (``PTot`` or the sum of powers)."""
    _, _, _, C, Dm, F = lin
    outputs = list(model.outputs)
    curves = model.power_curves  # heat pumps: added by the plant rows (time-varying COP)
    if "PTot" in outputs and not curves:
        idx = [outputs.index("PTot")]
    else:
        idx = [
            outputs.index(p)
            for p in model.power_outputs
            if p in outputs and p != "PTot" and p not in curves
        ]
    if not idx and not curves:
        raise OptimizationError(
            f"the model has no electric power output to minimise; outputs are {outputs}"
        )
    if not idx:
        return np.zeros(C.shape[1]), np.zeros(Dm.shape[1]), np.zeros(F.shape[1])
    return C[idx].sum(axis=0), Dm[idx].sum(axis=0), F[idx].sum(axis=0)


def zone_pairs(model) -> list[tuple[str, int, int]]:
    """``(zone, heating control, cooling control)`` positions of the zones that heat and cool."""
    controls = list(model.controls)
    out = []
    for z in model.zones:
        heat = [controls.index(p + z) for p in _HEAT if p + z in controls]
        cool = [controls.index(p + z) for p in _COOL if p + z in controls]
        if heat and cool:
            out.append((z, heat[0], cool[0]))
    return out


def _dynamics(h: Horizon, foh) -> Affine:
    """Rows ``x_k+1 - Ad x_k - Bd u_k - E0 d_k - E1 d_k+1`` (zero), ``k = 0..N-1``."""
    N, nx = h.N, h.nx
    Ad, Bd, E0, E1 = (_sparse(M) for M in foh)
    now, nxt = sp.eye(N, N + 1, format="csr"), sp.eye(N, N + 1, k=1, format="csr")
    MX = sp.kron(nxt, sp.eye(nx)) - sp.kron(now, Ad)
    MU = -sp.kron(sp.eye(N), Bd @ sp.diags(h.scale)) if h.nu else sp.csr_matrix((nx * N, 0))
    M = sp.hstack([MX, MU], format="csr")
    K = -(sp.kron(now, E0) + sp.kron(nxt, E1))
    # states are deviations from X_REF: x = X_REF + w, so the rows gain (I - Ad) X_REF
    c = np.tile(X_REF * (1.0 - np.asarray(Ad.sum(axis=1)).ravel()), N)
    return Affine(M, sp.csr_matrix(K), c)


def _whole_array(frame: pd.DataFrame) -> np.ndarray | None:
    """A small frame's values as one float array (None for a large or non-numeric frame)."""
    if len(frame.index) * len(frame.columns) > _WHOLE:
        return None
    try:  # one conversion (all columns numeric: the usual case)
        return frame.to_numpy(dtype=float)
    except (TypeError, ValueError):
        return None


_LAST_POSITIONS: tuple = (None, None, None)  # (stamps, times, positions) of the last window


def _window_interp(
    frame: pd.DataFrame, cols: np.ndarray, times: np.ndarray, what: str, whole=None
):
    """Columns at positions ``cols`` of ``frame`` linearly interpolated at ``times`` [ns].

    The rows around the horizon are read once as one array and every column is interpolated
    with the same weights (``np.interp``'s rule, once per solve). None when the frame does not
    span the times or holds a NaN there: :func:`series.interpolate` then raises the error.
    whole: the frame's values as one float array (:func:`_whole_array`), if already read.
    The positions of the times in the frame are kept for :func:`_held_column`.
    """
    global _LAST_POSITIONS
    index = frame.index
    entry = stamp_entry(index) if isinstance(index, pd.DatetimeIndex) else None
    if entry is None or not entry[3]:  # not a sorted, unique, UTC-aware index (or empty)
        check_index(frame, what)
        if len(index) == 0:
            return None
        entry = stamp_entry(index)
    src = entry[1]
    if times[0] < src[0] or times[-1] > src[-1]:
        return None
    at = np.maximum(src.searchsorted(times, side="right") - 1, 0)  # the last row at or before
    _LAST_POSITIONS = (src, times, at)
    i0 = int(at[0])
    i1 = min(int(src.searchsorted(times[-1], side="left")) + 1, src.size)
    if whole is None:
        whole = _whole_array(frame)
    if whole is not None:
        sub = whole[i0:i1, cols]
    else:
        try:  # a large frame: only the rows around the horizon
            sub = frame.iloc[i0:i1].to_numpy(dtype=float)[:, cols]
        except (TypeError, ValueError):
            sub = frame.iloc[i0:i1, cols].to_numpy(dtype=float)
    if not np.isfinite(sub).all():
        return None
    t = src[i0:i1]
    if t.size == 1:
        return np.repeat(sub, times.size, axis=0)
    pos = at - i0
    if (t[pos] == times).all():  # every time on a row of the frame (a forecast on the grid)
        return sub[pos]
    pos = np.minimum(pos, t.size - 2)
    frac = ((times - t[pos]) / (t[pos + 1] - t[pos]))[:, None]
    return sub[pos] * (1.0 - frac) + sub[pos + 1] * frac


def _held_column(frame: pd.DataFrame, whole: np.ndarray, col: int, nodes: np.ndarray):
    """Column ``col`` of ``frame`` (its values ``whole[:, col]``) held over the intervals that
    start at ``nodes[:-1]`` [ns]: the values :func:`series.hold_fast` gives for
    ``frame.iloc[:, col]``, or None where it would take its slow path (which then raises the
    precise error). The positions :func:`_window_interp` found for ``nodes`` are reused."""
    index = frame.index
    if not isinstance(index, pd.DatetimeIndex):
        return None
    _, src, late, ok = stamp_entry(index)
    times = nodes[:-1]
    if not ok or (times.size and (times[0] < src[0] or times[-1] > src[-1] + late)):
        return None
    last = _LAST_POSITIONS
    if last[0] is src and last[1] is nodes:
        out = whole[last[2][:-1], col]
    else:
        out = whole[held_positions(src, times, False), col]
    if not np.isfinite(out).all():
        return None
    return out


class Problem:
    """An MPC problem over ``horizon_steps`` steps of ``dt`` [s], built once and re-solved.

    model: the :class:`core.models.RCModel` (parameters fixed at build time; rebuild with
    :meth:`with_model` after re-estimation); kind: ``energy``, ``cost``, ``cost_demand`` or
    ``peak``; constraints: :class:`core.exodata.Constraint` list; demand_charges:
    :class:`core.exodata.DemandCharge` list (for ``cost_demand``); solver: ``highs`` (LP, kept in
    one HiGHS instance and hot-started from the last basis; casadi's cold ``qpsol`` plugin if
    ``highspy`` is missing), ``highs_qpsol`` (always casadi's plugin) or ``ipopt``;
    on_infeasible: ``raise`` (an :class:`InfeasibleError` naming the constraint and when) or
    ``soften`` (return the optimum with every hard bound softened by ``soften_weight``
    [objective base unit / (unit . s)], flagged ``softened``); allow_simultaneous: zones that
    may heat and cool in the same interval (elsewhere a plan that does both, which only a
    negative price makes pay, carries a warning).

    Heat pumps (:attr:`core.models.RCModel.power_curves`): their electric power is a variable
    ``P`` of each interval with the row ``P - Q / COP = 0``, ``COP`` from the forecast outdoor
    temperature at the interval's middle; only those coefficients change between solves.
    """

    def __init__(
        self,
        model,
        kind: str = "energy",
        horizon_steps: int = 96,
        dt: float = 900.0,
        constraints=(),
        demand_charges=(),
        solver: str = "highs",
        on_infeasible: str = "raise",
        soften_weight: float | None = None,
        allow_simultaneous=(),
    ) -> None:
        if int(horizon_steps) < 1 or not float(dt) > 0:
            raise OptimizationError(
                f"a horizon needs >= 1 step of dt > 0 s, found {horizon_steps} steps of {dt} s"
            )
        if solver not in SOLVERS:
            raise OptimizationError(f"unknown solver '{solver}'; expected one of {SOLVERS}")
        if on_infeasible not in ("raise", "soften"):
            raise OptimizationError(
                f"on_infeasible must be 'raise' or 'soften', found '{on_infeasible}'"
            )
        self.model = model
        self.kind = kind
        self.N = int(horizon_steps)
        self.dt = float(dt)
        self.constraints = list(constraints)
        self.demand_charges = list(demand_charges)
        self.solver_name = solver
        self.on_infeasible = on_infeasible
        self.terms = objective_terms(kind, self.demand_charges)
        self.allow_simultaneous = tuple(allow_simultaneous)
        self._pairs = zone_pairs(model)
        if self._pairs and kind in ("cost", "cost_demand"):
            self.terms.append(_tie_break())
        self.labels = cons.labels(self.constraints)
        self._to_base = self.terms[0].to_base
        self.soften_weight = soften_weight
        self._initial = self._initial_values()
        t0 = time.perf_counter()
        self._lin = model.linear()
        self._foh = model.discretize_foh(self.dt)
        self._scale = _control_scale(model)
        self._u_lo = np.array([model.control_bounds[c][0] for c in model.controls], dtype=float)
        self._u_hi = np.array([model.control_bounds[c][1] for c in model.controls], dtype=float)
        self._step_ns = pd.Timedelta(seconds=self.dt).value
        self._offsets = pd.to_timedelta(np.arange(self.N + 1) * self.dt, unit="s").as_unit("ns")
        self._offsets_ns = self._offsets.asi8
        self._hard = self._compile(relaxed=False)
        self.build_time = time.perf_counter() - t0
        self._relaxed: _Compiled | None = None
        self._last_w: np.ndarray | None = None
        self._columns = None  # (forecast columns, positions of the disturbances)

    # building ----------------------------------------------------------------------------------
    def with_model(self, model) -> Problem:
        """The same problem for another parameterisation of the model (rebuilt)."""
        return Problem(
            model,
            self.kind,
            self.N,
            self.dt,
            self.constraints,
            self.demand_charges,
            self.solver_name,
            self.on_infeasible,
            self.soften_weight,
            self.allow_simultaneous,
        )

    def _initial_values(self) -> dict:
        out = {}
        for c in self.constraints:
            if c.kind == "initial":
                if c.variable not in self.model.states:
                    raise OptimizationError(
                        f"an initial value can only fix a state; '{c.variable}' is not one of "
                        f"{list(self.model.states)}"
                    )
                out[c.variable] = float(c.value)
        return out

    def _compile(self, relaxed: bool) -> _Compiled:
        model, N, dt = self.model, self.N, self.dt
        sig = _signals(model, self._lin)
        h = Horizon(N, dt, self._lin, self._scale, _power_row(model, self._lin))
        zeros = np.zeros(h.nx * N)
        h.row(
            cons.RowGroup(
                "dynamics",
                "",
                "dynamics",
                _dynamics(h, self._foh),
                list(range(N)),
                lambda ctx: zeros,
                lambda ctx: zeros,
                relaxable=False,
            )
        )
        plants = self._plant_rows(h)
        for c, label in zip(self.constraints, self.labels, strict=True):
            group = cons.rows_for(h, sig, c, label)
            if group is not None:
                h.row(group)
        term_pieces = [t.build(h) for t in self.terms]
        # slacks: soft bounds always; every relaxable hard row in the relaxed problem
        penalties, slacks = [], []
        soften = float(self.soften_weight) if self.soften_weight is not None else None
        for g in h.rows:
            soft = g.weight is not None
            if not soft and not (relaxed and g.relaxable):
                continue
            weight = g.weight if soft else (soften if soften is not None else 1.0)
            unit_w = weight * (dt if g.per_hour else 1.0) / self._to_base  # -> problem units
            n = g.expr.n
            up = down = None
            if g.kind in _RAISES:  # expr + s >= lb
                g.expr = g.expr + h.variable(f"s+{g.label}", n, _zero(n), _inf(n))
                up = slice(h.ncol - n, h.ncol)
            if g.kind in _LOWERS:  # expr - s <= ub
                g.expr = g.expr - h.variable(f"s-{g.label}", n, _zero(n), _inf(n))
                down = slice(h.ncol - n, h.ncol)
            penalties += [(s, unit_w) for s in (up, down) if s is not None]
            slacks.append((g, up, down))
        ncol = h.ncol
        rows = Affine.stack([g.expr for g in h.rows], ncol)
        big = abs(rows.M).max(axis=1).toarray().ravel()
        r = 1.0 / np.where(big > 0, big, 1.0)
        A = sp.diags(r) @ rows.M
        penalty = np.zeros(ncol)
        for s, unit_w in penalties:
            penalty[s] = unit_w
        pieces = [
            [(e.widened(ncol).M.T.tocsr(), e.K, e.c, wts) for e, wts in tp] for tp in term_pieces
        ]
        col_lo = np.full(ncol, -np.inf)
        col_hi = np.full(ncol, np.inf)
        if h.nu:
            uc = slice(h.n_states, h.n_states + h.nu * N)
            col_lo[uc] = np.tile(self._u_lo / self._scale, N)
            col_hi[uc] = np.tile(self._u_hi / self._scale, N)
        varying = _varying_entries(h, plants, r)
        col_src, row_src = _shift_maps(h, ncol)
        fold = None
        if self.solver_name == "highs" and highs_available():
            fold = _folded_rows(h, A)
        if fold is not None:  # the solver sees the kept rows only, numbered anew
            keep = fold[0]
            renumber = np.full(A.shape[0], -1)
            renumber[keep] = np.arange(keep.size)
            A, row_src = A[keep], renumber[row_src[keep]]
            if varying is not None:
                varying = (renumber[varying[0]], *varying[1:])
        return _Compiled(
            self._make_solver(A, varying),
            h.rows,
            h.variables,
            slacks,
            ncol,
            rows.K,
            rows.c,
            r,
            pieces,
            penalty,
            col_lo,
            col_hi,
            relaxed,
            (col_src, row_src),
            varying=varying,
            fold=fold,
        )

    def _plant_rows(self, h: Horizon) -> list:
        """Rows ``P_k - Q_k / COP_k = 0`` [kW] of each heat-pump power, with a variable ``P``.

        The COP comes from the forecast outdoor temperature, so the coefficient of the control
        changes with each solve (set in :meth:`_run`); the power, the peaks and the costs then
        read ``P`` with constant coefficients. Returns ``[(group, curve, coefficients)]``.
        """
        curves = self.model.power_curves
        if not curves:
            return []
        outputs = list(self.model.outputs)
        _, _, _, C, Dm, F = self._lin
        zeros = np.zeros(h.N)
        out = []
        for name in curves:
            j = outputs.index(name)
            if np.any(C[j]) or np.any(F[j]):
                raise OptimizationError(
                    f"the heat-pump power {name} must depend on the controls alone"
                )
            nominal = h._combination(C[j], Dm[j], F[j], h.N, True) * 1e-3  # [kW] at COP 1
            power = h.variable(
                f"P_{name}", h.N, lambda ctx: np.full(h.N, -np.inf), lambda ctx: np.full(h.N, np.inf)
            )
            group = cons.RowGroup(
                f"plant power {name}", name, "plant", power - nominal, list(range(h.N)),
                lambda ctx: zeros, lambda ctx: zeros, relaxable=False,
            )  # fmt: skip
            h.row(group)
            h.overrides[j] = power * W_PER_KW
            h.power = h.power + power
            out.append((group, curves[name][0], -Dm[j] * h.scale * 1e-3))
        if "PTot" in outputs:
            h.overrides[outputs.index("PTot")] = h.power * W_PER_KW
        return out

    def _factors(self, ctx: SolveContext) -> np.ndarray:
        """(curves, N) ``1 / COP`` of each heat pump in each interval, at the outdoor
        temperature of the interval's middle (the forecast is linear in between)."""
        curves = self.model.power_curves
        if "weaTDryBul" not in self.model.disturbances:
            raise OptimizationError(
                "a heat pump's COP needs the outdoor temperature weaTDryBul, which the model "
                f"does not read (its disturbances are {list(self.model.disturbances)})"
            )
        i = list(self.model.disturbances).index("weaTDryBul")
        t = ctx.disturbances[:, i]
        mid = 0.5 * (t[:-1] + t[1:])
        return np.array([c.factor(mid) for c, _ in curves.values()]).reshape(len(curves), -1)

    def _coefficients(self, comp: _Compiled, ctx: SolveContext) -> np.ndarray | None:
        if comp.varying is None:
            return None
        _, _, base, curve, k = comp.varying
        return base * self._factors(ctx)[curve, k]

    def _make_solver(self, A: sp.spmatrix, varying=None):
        if self.solver_name == "highs" and highs_available():
            return HighsLP(A)  # hot-started re-solves
        n = A.shape[1]
        w, c = ca.SX.sym("w", n), ca.SX.sym("c", n)
        g = ca.mtimes(ca.DM(sp.csc_matrix(A)), w)
        p = c
        if varying is not None:  # heat pumps: the COP entries are parameters too
            rows, cols, *_ = varying
            fixed = A.tolil(copy=True)
            fixed[rows, cols] = 0.0
            fixed = sp.csc_matrix(fixed)
            fixed.eliminate_zeros()
            v = ca.SX.sym("v", len(rows))
            S = ca.SX.triplet(rows.tolist(), cols.tolist(), v, A.shape[0], n)
            g = ca.mtimes(ca.DM(fixed), w) + ca.mtimes(S, w)
            p = ca.vertcat(c, v)
        problem = {"x": w, "p": p, "f": ca.dot(c, w), "g": g}
        if self.solver_name in ("highs", "highs_qpsol"):  # casadi's plugin, cold starts
            opts = {"highs": {"output_flag": False}, "error_on_fail": False}
            return ca.qpsol("ocp", "highs", problem, opts)
        opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            "error_on_fail": False,
            "ipopt.tol": 1e-9,
        }
        return ca.nlpsol("ocp", "ipopt", problem, opts)

    # solving -----------------------------------------------------------------------------------
    def context(
        self, start, x0, forecasts: pd.DataFrame, prices=None, peaks=None, bounds=None,
        previous=None,
    ) -> SolveContext:  # fmt: skip
        """The :class:`SolveContext` of a solve from ``start`` (disturbances interpolated)."""
        ns = self._node_ns(start)
        frame = isinstance(forecasts, pd.DataFrame)
        whole = _whole_array(forecasts) if frame else None
        D = self._forecast(forecasts, ns, whole)
        x = self._x0_array(x0)
        held = {}
        if isinstance(prices, pd.DataFrame):
            prices = {c: prices[c] for c in prices.columns}
        elif isinstance(prices, pd.Series):
            prices = {"price": prices}
        if prices is None and frame and self._frame_columns(forecasts)[2]:  # a price column
            at = self._frame_columns(forecasts)[1]
            price = None if at < 0 or whole is None else _held_column(forecasts, whole, at, ns)
            if price is None:
                prices = {"price": forecasts["price"]}
            else:  # read from the frame's array; the Series only if something asks for it
                held["price"] = price
                return SolveContext(
                    None, x, D, lambda: {"price": forecasts["price"]}, dict(peaks or {}),
                    dict(bounds or {}), self._previous(previous), ns=ns, held=held,
                )  # fmt: skip
        return SolveContext(
            None,
            x,
            D,
            dict(prices or {}),
            dict(peaks or {}),
            dict(bounds or {}),
            self._previous(previous),
            ns=ns,
        )

    def _frame_columns(self, forecasts: pd.DataFrame) -> tuple:
        """``(positions of the disturbances, position of 'price' or -1, whether 'price' is a
        column)`` in the forecast frame's columns, cached per columns object (an Index is
        immutable)."""
        columns = forecasts.columns
        if self._columns is None or self._columns[0] is not columns:
            names = list(self.model.disturbances)
            unique = columns.is_unique and not isinstance(columns, pd.MultiIndex)
            price = int(columns.get_indexer(["price"])[0]) if unique else -1
            positions = columns.get_indexer(names) if names else None
            self._columns = (columns, positions, price, "price" in columns)
        return self._columns[1:]

    def _node_ns(self, start) -> np.ndarray:
        """The node times [int64 ns since the epoch, UTC] of a horizon from ``start``: the
        stamps of ``start + offsets`` without pandas arithmetic (the DatetimeIndex is built
        only when a message or a frame reads ``SolveContext.nodes``)."""
        if not (isinstance(start, pd.Timestamp) and start.tzinfo is not None):
            start = utc_timestamp(start, "start")  # raises for a naive time
        return start.value + self._offsets_ns

    def _previous(self, previous) -> dict:
        if previous is None:
            return {}
        unknown = [k for k in previous.keys() if k not in self.model.controls]  # noqa: SIM118
        if unknown:
            raise OptimizationError(
                f"previous control names {unknown} are not controls {list(self.model.controls)}"
            )
        out = {k: float(v) for k, v in previous.items() if v is not None}
        bad = {k: v for k, v in out.items() if not math.isfinite(v)}
        if bad:
            raise OptimizationError(f"previous controls must be finite numbers, found {bad}")
        return out

    def _forecast(self, forecasts: pd.DataFrame, ns: np.ndarray, whole=None) -> np.ndarray:
        names = list(self.model.disturbances)
        if not names:
            return np.zeros((self.N + 1, 0))
        what = "forecast"
        if isinstance(forecasts, np.ndarray):  # already on the nodes, in the model's order
            return forecast_on_nodes(forecasts, self.N + 1, names)
        if isinstance(forecasts, pd.DataFrame):
            cols = self._frame_columns(forecasts)[0]
            if (cols >= 0).all():
                D = _window_interp(forecasts, cols, ns, what, whole)
                if D is not None:
                    return D
        nodes = pd.DatetimeIndex(ns, tz="UTC")
        return interpolate(forecasts, nodes, names, what)  # raises the precise error

    def _x0_array(self, x0) -> np.ndarray:
        return initial_state(self.model.states, x0, self._initial, self.constraints)

    def solve(
        self,
        x0,
        forecasts: pd.DataFrame,
        prices=None,
        start=None,
        peaks=None,
        bounds=None,
        warm: bool = True,
        previous=None,
    ) -> Solution:
        """Solve from initial state ``x0`` over the horizon starting at ``start``.

        x0: ``{state: K}``, an array in state order (NaN = free, allowed for cyclic states) or
        None; forecasts: disturbances on a UTC index covering the horizon (interpolated at the
        nodes; a ``price`` column is used if ``prices`` is None), or an array (N + 1 nodes x
        the model's disturbances, in ``model.disturbances`` order) already on the nodes (then
        ``start`` is required); prices: ``{'price': Series
        [$/J]}`` or a DataFrame; start: first node (default: the forecast's first time);
        peaks: ``{charge name: peak so far [W]}``; bounds: ``{constraint label: value}``
        overrides for this solve; previous: ``{control: value}`` applied over the step before
        ``start`` [base units], against which rate limits on controls bind the first move
        (None: the first move is free). Raises :class:`InfeasibleError` (or softens, see
        ``on_infeasible``).
        """
        if start is None:
            if not isinstance(forecasts, pd.DataFrame):
                raise OptimizationError("a forecast given as an array needs start= (its first node)")
            start = forecasts.index[0]
        ctx = self.context(start, x0, forecasts, prices, peaks, bounds, previous)
        sol = self._run(self._hard, ctx, warm=warm)
        status = sol.stats["status"]
        if sol.stats["success"]:
            return sol
        if not is_infeasible(status):
            raise OptimizationError(
                f"the {self.solver_name} solve failed with status '{status}' at "
                f"{ctx.nodes[0]}; the controls would not be trustworthy"
            )
        relaxed = self._relaxed_problem()
        diag = self._run(relaxed, ctx, obj_scale=0.0, warm=False)
        words = {g.label: g.description for g, _, _ in relaxed.slacks}
        message, where = explain_infeasible(diag, ctx.nodes[0], words)
        soft = None
        if self.on_infeasible == "soften":
            soft = self._run(relaxed, ctx, obj_scale=1.0, warm=False)
        if soft is None or not soft.stats["success"]:
            err = InfeasibleError(message)
            err.violations = where
            raise err
        log.info("softened an infeasible problem: %s", message)
        return soft.replace(softened=True, warnings=(message,))

    def _relaxed_problem(self) -> _Compiled:
        if self._relaxed is None:
            self._relaxed = self._compile(relaxed=True)
        return self._relaxed

    def _hot(self, comp: _Compiled) -> dict:
        """What the re-solves of one compiled LP reuse: where each bound function's values go
        (column or row slice, buffer), the buffers (column bounds without the initial state,
        row bounds), the array each function returned last, and the cost products of constant
        weights. Built on the first solve of ``comp``."""
        per = self.__dict__.setdefault("_per_comp", {})
        hot = per.get(id(comp))
        parts = (comp, comp.K, comp.pieces, comp.groups, comp.variables, comp.col_lo, comp.col_hi)
        if hot is None or any(a is not b for a, b in zip(hot["parts"], parts, strict=True)):
            col_lo, col_hi = comp.col_lo.copy(), comp.col_hi.copy()
            cols = []
            for _, first, n, lb, ub in comp.variables:
                span = slice(first, first + n)
                cols += [(lb, col_lo, span, n, "variable"), (ub, col_hi, span, n, "variable")]
            rows, at = [], 0
            lo, hi = np.empty(comp.K.shape[0]), np.empty(comp.K.shape[0])
            for g in comp.groups:
                n = g.expr.n
                span = slice(at, at + n)
                rows += [(g.lb, lo, span, n, g.label), (g.ub, hi, span, n, g.label)]
                at += n
            # the rows' and every cost piece's disturbance terms in one product per solve
            # (a stacked CSR matrix: each row's entries in the same order, the same sums)
            pieces = [K for tp in comp.pieces for _, K, _, _ in tp]
            KK = sp.vstack([comp.K, *pieces], format="csr") if pieces else comp.K
            hot = {
                "parts": parts,  # rebuilt if any of these is replaced
                "KK": KK,
                "Kd": (None, None),  # (d, KK @ d) of the last solve
                "fills": cols + rows,
                "last": [None] * (len(cols) + len(rows)),
                "col_lo": col_lo,
                "col_hi": col_hi,
                "lo": lo,
                "hi": hi,
                "products": {},
            }
            per[id(comp)] = hot
        return hot

    def _forget_hot(self, comp: _Compiled | None = None) -> None:
        """Drop what :meth:`_hot` keeps for ``comp`` (all compiled LPs if None): needed only
        when code changes a compiled LP's arrays in place (a replaced array is noticed)."""
        per = self.__dict__.get("_per_comp", {})
        if comp is None:
            per.clear()
        else:
            per.pop(id(comp), None)

    def _costs(self, comp: _Compiled, ctx: SolveContext, d: np.ndarray, obj_scale: float):
        """Cost vector, and per term ``(c_t, constant)`` so that term = c_t . w + constant."""
        cost = comp.penalty.copy()
        per_term = []
        hot = self._hot(comp)
        products = hot["products"]
        Kd = self._disturbance_terms(hot, d)
        at = comp.K.shape[0]
        for i, pieces in enumerate(comp.pieces):
            ct, const = np.zeros(comp.ncol), 0.0
            for j, (MT, K, c, weights) in enumerate(pieces):
                if callable(weights):  # prices: new weights every solve
                    wts = weights(ctx)
                    ct += MT @ wts
                else:  # constant weights: the product once
                    wts = weights
                    prod = products.get((i, j))
                    if prod is None:
                        prod = products[(i, j)] = MT @ wts
                    ct += prod
                n = K.shape[0]
                const += float(wts @ (Kd[at : at + n] + c))  # K @ d + c
                at += n
            per_term.append((ct, const))
            if obj_scale == 1.0:
                cost += ct  # 1.0 * ct is ct
            elif obj_scale:
                cost += obj_scale * ct
        return cost, per_term

    def _bounds(self, comp: _Compiled, ctx: SolveContext, d: np.ndarray):
        nx = len(self.model.states)
        hot = self._hot(comp)
        # every bound function's values copied into the buffers; one that returned the same
        # (read-only) array as last time is already there
        last = hot["last"]
        for i, (fn, buf, span, n, label) in enumerate(hot["fills"]):
            v = fn(ctx)
            if v is last[i]:
                continue
            if type(v) is not np.ndarray or v.shape != (n,):
                v = np.asarray(v, dtype=float)
                if v.shape != (n,):
                    raise OptimizationError(
                        f"the bounds of '{label}' have shape {v.shape}; expected ({n},)"
                    )
            buf[span] = v
            last[i] = None if v.flags.writeable else v
        col_lo, col_hi = hot["col_lo"].copy(), hot["col_hi"].copy()
        x0 = ctx.x0
        fixed = ~np.isnan(x0)
        if fixed.all():
            col_lo[:nx] = col_hi[:nx] = x0 - X_REF
        else:
            col_lo[:nx][fixed] = x0[fixed] - X_REF
            col_hi[:nx][fixed] = x0[fixed] - X_REF
        g0 = self._disturbance_terms(hot, d)[: comp.K.shape[0]] + comp.c0  # K @ d + c0
        row_lo, row_hi = (hot["lo"] - g0) * comp.r, (hot["hi"] - g0) * comp.r
        if comp.fold is None:
            return col_lo, col_hi, row_lo, row_hi
        # a folded row lo <= a w_j <= hi narrows the bounds of column j (an empty interval
        # makes HiGHS report the LP infeasible, as the row did)
        keep, rows, columns, starts, a = comp.fold
        lo, hi = row_lo[rows], row_hi[rows]
        if a is not None:
            lo, hi = lo / a, hi / a
            lo, hi = np.where(a < 0, hi, lo), np.where(a < 0, lo, hi)
        # the tightest of each column's rows, and of its own bounds
        col_lo[columns] = np.maximum(col_lo[columns], np.maximum.reduceat(lo, starts))
        col_hi[columns] = np.minimum(col_hi[columns], np.minimum.reduceat(hi, starts))
        return col_lo, col_hi, row_lo[keep], row_hi[keep]

    @staticmethod
    def _disturbance_terms(hot: dict, d: np.ndarray) -> np.ndarray:
        """``KK @ d`` (rows, then cost pieces), computed once per forecast ``d``."""
        last, Kd = hot["Kd"]
        if last is not d:
            Kd = hot["KK"] @ d
            hot["Kd"] = (d, Kd)
        return Kd

    def _run(
        self, comp: _Compiled, ctx: SolveContext, obj_scale: float = 1.0, warm: bool = True
    ) -> Solution:
        d = ctx.disturbances.ravel()  # node-major, the columns of K
        cost, per_term = self._costs(comp, ctx, d, obj_scale)
        col_lo, col_hi, row_lo, row_hi = self._bounds(comp, ctx, d)
        coef = self._coefficients(comp, ctx)
        t0 = time.perf_counter()
        if isinstance(comp.solver, HighsLP):
            if coef is not None and (comp.pushed is None or np.any(coef != comp.pushed)):
                rows, cols, *_ = comp.varying
                comp.solver.set_coefficients(rows, cols, coef)
                comp.pushed = coef
            start = int(ctx.ns[0])  # (ns: ctx.nodes would build the index)
            moved = comp.last_start is not None and start - comp.last_start == self._step_ns
            comp.last_start = start
            # one step later: HiGHS starts from the last basis moved one step along (a few
            # iterations, where the unmoved basis meets every price and forecast one step off)
            shift = comp.shift if (warm and moved) else None
            res = comp.solver(cost, col_lo, col_hi, row_lo, row_hi, shift=shift)
            t_wall = time.perf_counter() - t0
            status, success = res["status"], res["success"]
            iters, t_solver = res["iterations"], res["t_solver"]
            if res["restarted"]:
                log.info("HiGHS hot start stalled at %s; solved again from scratch", ctx.nodes[0])
        else:
            p = cost if coef is None else np.concatenate([cost, coef])
            args = {"lbx": col_lo, "ubx": col_hi, "lbg": row_lo, "ubg": row_hi, "p": p}
            if warm and self._last_w is not None and not comp.relaxed:
                args["x0"] = self._shifted(self._last_w)
            res = comp.solver(**args)
            t_wall = time.perf_counter() - t0
            st = comp.solver.stats()
            status = str(st.get("return_status", ""))
            success = bool(st.get("success", False))
            if self.solver_name == "ipopt":
                iters = int(st.get("iter_count", -1))
            else:  # casadi's HiGHS plugin
                iters = int(st.get("simplex_iteration_count", 0))
                iters += int(st.get("ipm_iteration_count", 0))
            t_solver = float(st.get("t_wall_solver", st.get("t_wall_total", t_wall)))
        stats = {
            "status": status,
            "success": success,
            "solver": self.solver_name,
            "iterations": int(iters),
            "t_solver": float(t_solver),
            "t_wall": t_wall,
        }
        w = np.asarray(res["x"], dtype=float).ravel()
        if success and not comp.relaxed:
            self._last_w = w
        return self._solution(comp, ctx, w, per_term, stats)

    def _shifted(self, w: np.ndarray) -> np.ndarray:
        """Previous primal solution moved one step ahead (last step repeated): the warm start."""
        nx, nu, N = len(self.model.states), len(self.model.controls), self.N
        out = w.copy()
        X = w[: nx * (N + 1)].reshape(N + 1, nx)
        V = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu)
        out[: nx * (N + 1)] = np.vstack([X[1:], X[-1:]]).ravel()
        out[nx * (N + 1) : nx * (N + 1) + nu * N] = np.vstack([V[1:], V[-1:]]).ravel()
        return out

    def _solution(self, comp: _Compiled, ctx: SolveContext, w, per_term, stats) -> Solution:
        terms = {}
        for t, (ct, const) in zip(self.terms, per_term, strict=True):
            terms[t.name] = float((ct @ w + const) * t.to_base)
        if self.kind == "peak":
            first = next(f for name, f, _, _, _ in comp.variables if name == "peak")
            terms["peak"] = float(w[first] * W_PER_KW)
        terms["penalty"] = float(comp.penalty @ w) * self._to_base
        objective = sum(v for k, v in terms.items() if k != "penalty")
        warnings = self._simultaneous(ctx, w) if stats["success"] else ()
        cache: dict = {}

        def arrays() -> dict:
            if not cache:
                cache.update(self._arrays(ctx, w))
            return cache

        return Solution(
            objective, terms, stats, lambda: self._frames(comp, ctx, w, arrays()), arrays=arrays,
            warnings=warnings,
        )

    def _simultaneous(self, ctx: SolveContext, w: np.ndarray) -> tuple:
        """A sentence per zone that heats and cools in the same interval though not allowed
        (never at an LP optimum with positive prices; a negative price could make it pay)."""
        if not self._pairs:
            return ()
        nx, nu, N = len(self.model.states), len(self.model.controls), self.N
        U = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu) * self._scale
        out = []
        for zone, ih, ic in self._pairs:
            if zone in self.allow_simultaneous:
                continue
            tol = [1e-6 * (hi if np.isfinite(hi) else W_PER_KW) for hi in self._u_hi[[ih, ic]]]
            both = (U[:, ih] > tol[0]) & (U[:, ic] > tol[1])
            if both.any():
                k = int(np.flatnonzero(both)[0])
                out.append(
                    f"zone {zone} heats and cools at once in {int(both.sum())} interval(s) of "
                    f"the plan, first at {ctx.intervals[k]} (check for negative prices)"
                )
        return tuple(out)

    def _arrays(self, ctx: SolveContext, w: np.ndarray) -> dict:
        """States [K], outputs and controls [base units] of the solution ``w`` as arrays."""
        model, N = self.model, self.N
        nx, nu = len(model.states), len(model.controls)
        X = w[: nx * (N + 1)].reshape(N + 1, nx) + X_REF
        U = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu) * self._scale
        _, _, _, C, Dm, F = self._lin
        Uh = np.vstack([U, U[-1:]]) if N else U
        Y = X @ C.T + Uh @ Dm.T + ctx.disturbances @ F.T
        curves = model.power_curves
        if curves:  # heat pumps: the electric power of each interval (1 / COP at its middle)
            f = self._factors(ctx)
            outputs = list(model.outputs)
            for i, name in enumerate(curves):
                Y[:, outputs.index(name)] *= np.append(f[i], f[i][-1])
            if "PTot" in outputs:
                powers = [outputs.index(p) for p in model.power_outputs if p != "PTot"]
                Y[:, outputs.index("PTot")] = Y[:, powers].sum(axis=1)
        return {"states": X, "outputs": Y, "controls": U}

    def _frames(self, comp: _Compiled, ctx: SolveContext, w: np.ndarray, arrays: dict) -> dict:
        model, N = self.model, self.N
        X, Y, U = (arrays[k].copy() for k in ("states", "outputs", "controls"))
        slack_cols = {}
        for g, up, down in comp.slacks:
            values = np.zeros(len(g.nodes))
            if up is not None:
                values += w[up]
            if down is not None:
                values += w[down]
            col = np.full(N + 1, np.nan)
            col[g.nodes] = values
            slack_cols[g.label] = col
        return {
            "states": pd.DataFrame(X, index=ctx.nodes, columns=list(model.states)),
            "outputs": pd.DataFrame(Y, index=ctx.nodes, columns=list(model.outputs)),
            "controls": pd.DataFrame(U, index=ctx.intervals, columns=list(model.controls)),
            "slack": pd.DataFrame(slack_cols, index=ctx.nodes),
        }


def _one_step_later(times: np.ndarray) -> np.ndarray:
    """Positions ``q -> q + 1`` where entry ``q + 1`` is one step later; the rest map to self."""
    times = np.asarray(times)
    src = np.arange(times.size)
    later = np.zeros(times.size, dtype=bool)
    later[:-1] = np.diff(times) == 1
    src[later] += 1
    return src


def _shift_maps(h: Horizon, ncol: int) -> tuple[np.ndarray, np.ndarray]:
    """Where each column and row of the LP finds its status one step later (basis shift)."""
    N, nx, nu = h.N, h.nx, h.nu
    node = np.minimum(np.arange(N + 1) + 1, N)
    node[0] = 0  # the initial state is fixed at every solve: it keeps its own (nonbasic) status
    cols = [node[:, None] * nx + np.arange(nx)]
    cols.append(h.n_states + np.minimum(np.arange(N)[:, None] + 1, N - 1) * nu + np.arange(nu))
    col_src = np.concatenate([c.ravel() for c in cols] + [np.arange(h.n_states + nu * N, ncol)])
    for name, first, n, _, _ in h.variables:
        group = next((g for g in h.rows if name[2:] == g.label and name[:2] in ("s+", "s-")), None)
        if group is not None and len(group.nodes) == n:
            col_src[first : first + n] = first + _one_step_later(group.nodes)
    rows, at = [], 0
    for g in h.rows:
        n = g.expr.n
        if g.kind == "dynamics":
            k = np.minimum(np.arange(N)[:, None] + 1, N - 1)
            rows.append(at + (k * nx + np.arange(nx)).ravel())
        else:
            rows.append(at + _one_step_later(g.nodes))
        at += n
    return col_src, np.concatenate(rows)


def _folded_rows(h: Horizon, A: sp.csr_matrix) -> tuple | None:
    """The rows that bound one variable each, to hand to HiGHS as column bounds, or None when
    no row folds: ``(kept rows, folded rows, their columns, starts, coefficients)``, the folded
    rows ordered by column; ``columns`` lists each column once and ``starts`` where its rows
    begin (a column may carry several: a band's lower and upper rows); coefficients is None
    when all are 1.

    A comfort band is two such rows per zone and node, about half the rows of a banded LP
    (192 of 384 for one zone, 576 of 1344 for three): as column bounds they leave HiGHS a
    basis half the size and fewer bounds to push. Whole groups only (a group's rows keep one
    shape, so the basis shift maps kept rows onto kept rows), and none on the initial state,
    which each solve fixes (a band it breaks stays a row). The dynamics never fold.
    """
    nnz = np.diff(A.indptr)
    keep = np.ones(A.shape[0], dtype=bool)
    at = 0
    for g in h.rows:
        n = g.expr.n
        if g.kind != "dynamics" and n and (nnz[at : at + n] == 1).all():
            first = A.indptr[at : at + n]
            if (A.indices[first] >= h.nx).all() and (A.data[first] != 0.0).all():
                keep[at : at + n] = False
        at += n
    if keep.all():
        return None
    rows = np.flatnonzero(~keep)
    cols, a = A.indices[A.indptr[rows]], A.data[A.indptr[rows]]
    order = np.argsort(cols, kind="stable")
    rows, cols, a = rows[order], cols[order], a[order]
    columns, starts = np.unique(cols, return_index=True)
    return np.flatnonzero(keep), rows, columns, starts, None if (a == 1.0).all() else a


def _tie_break() -> ObjectiveTerm:
    """A tiny energy price (:data:`TIE_BREAK`) so that heating and cooling at once never ties."""
    return ObjectiveTerm(
        "tie-break", lambda h: [(h.power, np.full(h.N, TIE_BREAK * h.dt_h))], 1.0, "$"
    )


def _varying_entries(h: Horizon, plants: list, r: np.ndarray) -> tuple | None:
    """``(rows, cols, base, curve, k)`` of the COP-dependent entries of the scaled matrix."""
    if not plants:
        return None
    start, at = {}, 0
    for g in h.rows:
        start[id(g)] = at
        at += g.expr.n
    rows, cols, base, curve, ks = [], [], [], [], []
    for c, (group, _, coef) in enumerate(plants):
        for i in np.flatnonzero(coef):
            for k in range(h.N):
                row = start[id(group)] + k
                rows.append(row)
                cols.append(h.n_states + i + h.nu * k)
                base.append(r[row] * coef[i])
                curve.append(c)
                ks.append(k)
    return (np.array(rows), np.array(cols), np.array(base), np.array(curve), np.array(ks))


def _zero(n: int):
    zero = np.zeros(n)
    return lambda ctx: zero


def _inf(n: int):
    inf = np.full(n, np.inf)
    return lambda ctx: inf
