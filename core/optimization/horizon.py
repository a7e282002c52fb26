"""The horizon of the optimal control problem: what a solve knows, and affine trajectories.

The problem is a linear program over one decision vector ``w = [X_0 .. X_N, V_0 .. V_N-1,
extra]``: the states at the ``N + 1`` nodes (as deviations from :data:`X_REF` [K]), the scaled
controls of the ``N`` intervals, then variables added by terms and constraints (slacks, peaks).
Every signal of the horizon is an :class:`Affine` map ``M w + K d + c`` of that vector and of
the disturbance forecast ``d`` (the ``N + 1`` nodes, node-major). Constraints
(:mod:`core.optimization.constraints`) and objective terms (:mod:`core.optimization.terms`)
read these maps from one :class:`Horizon` and register rows and variables on it; the problem
(:mod:`core.optimization.problem`) assembles the sparse LP from them once, numerically.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pandas as pd
import scipy.sparse as sp

BoundFn = Callable[["SolveContext"], np.ndarray]

# States are decision variables as deviations from 20 degC: the state rows, bounds and the
# dynamics' right-hand sides are then a few kelvin, not ~300 K, which keeps the LP well scaled.
X_REF = 293.15  # [K]


class SolveContext:
    """What one solve knows: horizon nodes, initial state, forecasts, prices, running peaks.

    nodes: the ``N + 1`` node times [UTC] (a DatetimeIndex, or None when ``ns`` is given: it is
    then built on first read, as only messages and frames need it); x0: initial state [K] (NaN
    where free); disturbances: (N + 1, nd) forecast [base units]; prices: name -> Series/float
    ($/J for ``price``); peaks: demand-charge name -> peak already reached this billing period
    [W]; bounds: constraint label -> value overriding the constraint's own value for this solve;
    previous: control -> value applied over the step before ``nodes[0]`` [base units] (rate
    limits on controls bind the first move against it; empty: the first move is free);
    ns: the node times as int64 nanoseconds since the epoch (UTC), what the hot path reads;
    held: name -> values already held at the intervals (``price`` [$/J] read from the forecast
    frame's array, the same values :func:`core.optimization.series.hold` gives for
    ``prices[name]``). ``prices`` may be given as a function returning the dict, called on
    first read (a column taken from the forecast frame only when something reads it).
    """

    def __init__(
        self,
        nodes: pd.DatetimeIndex | None,
        x0: np.ndarray,
        disturbances: np.ndarray,
        prices: dict | None = None,
        peaks: dict | None = None,
        bounds: dict | None = None,
        previous: dict | None = None,
        ns: np.ndarray | None = None,
        held: dict | None = None,
    ) -> None:
        if nodes is None and ns is None:
            raise ValueError("a SolveContext needs its node times (nodes or ns)")
        self._nodes = nodes
        self._ns = None if ns is None else np.asarray(ns, dtype=np.int64)
        self._intervals = None
        self.x0 = x0
        self.disturbances = disturbances
        self._prices = {} if prices is None else prices
        self.held = {} if held is None else held
        self.peaks = {} if peaks is None else peaks
        self.bounds = {} if bounds is None else bounds
        self.previous = {} if previous is None else previous

    @property
    def prices(self) -> dict:
        """Price name -> Series or float ($/J for ``price``)."""
        if callable(self._prices):
            self._prices = self._prices()
        return self._prices

    @prices.setter
    def prices(self, value: dict) -> None:
        self._prices = value

    @property
    def nodes(self) -> pd.DatetimeIndex:
        """The ``N + 1`` node times [UTC]."""
        if self._nodes is None:
            self._nodes = pd.DatetimeIndex(self._ns, tz="UTC")
        return self._nodes

    @property
    def ns(self) -> np.ndarray:
        """The node times [int64 ns since the epoch, UTC]."""
        if self._ns is None:
            self._ns = self._nodes.as_unit("ns").asi8
        return self._ns

    @property
    def interval_ns(self) -> np.ndarray:
        """Start times of the ``N`` intervals [int64 ns since the epoch, UTC]."""
        return self.ns[:-1]

    @property
    def start(self) -> pd.Timestamp:
        """The first node [UTC]."""
        if self._nodes is not None:
            return self._nodes[0]
        return pd.Timestamp(int(self._ns[0]), tz="UTC")

    @property
    def intervals(self) -> pd.DatetimeIndex:
        """Start times of the ``N`` intervals [UTC]."""
        if self._intervals is None:
            self._intervals = self.nodes[:-1]
        return self._intervals


def initial_state(states, x0, initial: dict, constraints) -> np.ndarray:
    """The initial state [K] of a solve, in ``states``' order: from ``x0`` (a mapping by name,
    or an array in that order; None), then the ``initial`` constraint values for the states
    ``x0`` leaves out. Raises :class:`OptimizationError` when a state is still undetermined
    (and not ``cyclic``)."""
    from core.errors import OptimizationError

    if type(x0) is dict and len(x0) == len(states):  # a value for every state (a re-solve)
        try:
            x = np.array([x0[s] for s in states], dtype=float)
        except (KeyError, TypeError, ValueError):  # another name, or not a number
            x = None
        if x is not None and x.shape == (len(states),) and not np.isnan(x).any():
            return x
    states = list(states)
    x = np.full(len(states), np.nan)
    if isinstance(x0, dict | pd.Series):
        unknown = [k for k in x0.keys() if k not in states]  # noqa: SIM118 (a Series iterates values)
        if unknown:
            raise OptimizationError(f"initial state names {unknown} are not states {states}")
        for i, s in enumerate(states):
            if s in x0 and x0[s] is not None:
                x[i] = float(x0[s])
    elif x0 is not None:
        arr = np.asarray(x0, dtype=float).ravel()
        if arr.size != len(states):
            raise OptimizationError(
                f"initial state has {arr.size} values; expected {len(states)} ({states})"
            )
        x = arr.copy()
    if not np.isnan(x).any():  # every state given (a re-solve): nothing left to fill
        return x
    for i, s in enumerate(states):
        if np.isnan(x[i]) and s in initial:
            x[i] = initial[s]
    cyclic = {c.variable for c in constraints if c.kind == "cyclic"}
    free = [s for i, s in enumerate(states) if np.isnan(x[i]) and s not in cyclic]
    if free:
        raise OptimizationError(
            f"the initial state of {free} is not determined: give x0, an 'initial' "
            "constraint or a 'cyclic' constraint for it"
        )
    return x


def forecast_on_nodes(forecasts, n_nodes: int, names) -> np.ndarray:
    """A forecast array already on the horizon nodes (``n_nodes`` x disturbances, in
    ``names``' order), checked: :class:`DataError` for a wrong shape or a non-finite value."""
    from core.errors import DataError

    D = np.asarray(forecasts, dtype=float)
    if D.shape != (n_nodes, len(names)) or not np.isfinite(D).all():
        raise DataError(
            "a forecast array must hold the disturbances at the horizon nodes",
            expected=f"finite values, shape {(n_nodes, len(names))} ({list(names)})",
            found=f"shape {D.shape}"
            + ("" if not D.size or np.isfinite(D).all() else ", non-finite values"),
        )
    return D


def _widen(M: sp.csr_matrix, ncol: int) -> sp.csr_matrix:
    if M.shape[1] == ncol:
        return M
    out = M.copy()
    out.resize((M.shape[0], ncol))
    return out


class Affine:
    """Rows ``M @ w + K @ d + c``: ``M`` (n, columns so far), ``K`` (n, nd (N + 1)), ``c`` (n,).

    ``M`` may be narrower than the final decision vector (variables added later have zero
    coefficients); arithmetic pads it.
    """

    __slots__ = ("K", "M", "c")

    def __init__(self, M, K, c) -> None:
        self.M = sp.csr_matrix(M)
        self.K = sp.csr_matrix(K)
        self.c = np.asarray(c, dtype=float).ravel()

    @property
    def n(self) -> int:
        return self.M.shape[0]

    def widened(self, ncol: int) -> Affine:
        return Affine(_widen(self.M, ncol), self.K, self.c)

    def rows(self, idx) -> Affine:
        idx = np.asarray(idx, dtype=int)
        return Affine(self.M[idx], self.K[idx], self.c[idx])

    def __add__(self, other: Affine) -> Affine:
        ncol = max(self.M.shape[1], other.M.shape[1])
        return Affine(
            _widen(self.M, ncol) + _widen(other.M, ncol), self.K + other.K, self.c + other.c
        )

    def __neg__(self) -> Affine:
        return Affine(-self.M, -self.K, -self.c)

    def __sub__(self, other: Affine) -> Affine:
        return self + (-other)

    def __mul__(self, factor: float) -> Affine:
        return Affine(self.M * factor, self.K * factor, self.c * factor)

    __rmul__ = __mul__

    def diff(self) -> Affine:
        """Rows ``k + 1`` minus rows ``k`` (``n - 1`` rows)."""
        return self.rows(np.arange(1, self.n)) - self.rows(np.arange(self.n - 1))

    def sum(self) -> Affine:
        """One row: the sum of all rows."""
        ones = np.ones((1, self.n))
        return Affine(ones @ self.M, ones @ self.K, [self.c.sum()])

    def value(self, w: np.ndarray, d: np.ndarray) -> np.ndarray:
        """The rows at decision vector ``w`` and disturbances ``d`` (node-major, flat)."""
        return _widen(self.M, w.size) @ w + self.K @ d + self.c

    @staticmethod
    def stack(parts: list[Affine], ncol: int) -> Affine:
        """All rows of ``parts`` in order, padded to ``ncol`` columns."""
        return Affine(
            sp.vstack([_widen(p.M, ncol) for p in parts], format="csr"),
            sp.vstack([p.K for p in parts], format="csr"),
            np.concatenate([p.c for p in parts]),
        )


def _pick(n_rows: int, cols: np.ndarray, ncol: int, values=1.0) -> sp.csr_matrix:
    values = np.broadcast_to(np.asarray(values, dtype=float), (n_rows,))
    return sp.csr_matrix((values, (np.arange(n_rows), cols)), shape=(n_rows, ncol))


class Horizon:
    """The signals of one horizon as :class:`Affine` maps, and a registry of rows and variables.

    N: steps; dt: step [s]; lin: the model's ``(A, B, E, C, D, F)``; scale: decision variable
    -> control factor per control (1000 for W-valued controls, optimised in kW).
    Terms and constraints add variables with :meth:`variable` and rows with :meth:`row`;
    bounds are functions of the :class:`SolveContext`.
    """

    def __init__(self, N: int, dt: float, lin, scale: np.ndarray, power: tuple) -> None:
        _, B, E, C, Dm, F = lin
        self.N, self.dt = int(N), float(dt)
        self.nx, self.nu, self.nd = B.shape[0], B.shape[1], E.shape[1]
        self.C, self.Dm, self.F = C, Dm, F
        self.scale = np.asarray(scale, dtype=float)
        self.n_states = self.nx * (self.N + 1)
        self.ncol = self.n_states + self.nu * self.N
        self.nk = self.nd * (self.N + 1)
        self.variables: list = []  # (name, first column, n, lb, ub)
        self.rows: list = []
        cP, dP, fP = power
        self.power = self._combination(cP, dP, fP, self.N, intervals=True) * 1e-3  # [kW]
        # outputs whose interval rows are not the model's linear rows (heat-pump powers and the
        # total they enter: time-varying COP factors, see core.optimization.problem) [W]
        self.overrides: dict[int, Affine] = {}

    @property
    def dt_h(self) -> float:
        """Step [h]."""
        return self.dt / 3600.0

    def _empty_k(self, n: int) -> sp.csr_matrix:
        return sp.csr_matrix((n, self.nk))

    def state(self, i: int) -> Affine:
        """State ``i`` on nodes ``0..N`` [K]."""
        n = self.N + 1
        M = _pick(n, i + self.nx * np.arange(n), self.ncol)
        return Affine(M, self._empty_k(n), np.full(n, X_REF))

    def control(self, j: int) -> Affine:
        """Control ``j`` on intervals ``0..N-1`` [base units]."""
        cols = self.n_states + j + self.nu * np.arange(self.N)
        M = _pick(self.N, cols, self.ncol, self.scale[j])
        return Affine(M, self._empty_k(self.N), np.zeros(self.N))

    def output(self, j: int, intervals: bool) -> Affine:
        """Output ``j`` on nodes ``0..N`` (or intervals ``0..N-1``) [base units]; the last
        node uses the last interval's control."""
        n = self.N if intervals else self.N + 1
        if intervals and j in self.overrides:
            return self.overrides[j]
        return self._combination(self.C[j], self.Dm[j], self.F[j], n, intervals)

    def _combination(self, cx, du, fd, n: int, intervals: bool) -> Affine:
        """Rows ``cx . x_k + du . u_k + fd . d_k`` for ``k < n`` (``u`` of interval min(k, N-1))."""
        N = self.N
        cx, du, fd = (np.atleast_2d(np.asarray(v, dtype=float)) for v in (cx, du, fd))
        nodes = sp.eye(n, N + 1, format="csr")
        held = sp.csr_matrix(
            (np.ones(n), (np.arange(n), np.minimum(np.arange(n), N - 1))), shape=(n, N)
        )
        MX = sp.kron(nodes, sp.csr_matrix(cx))
        MU = sp.kron(held, sp.csr_matrix(du * self.scale))
        extra = sp.csr_matrix((n, self.ncol - self.n_states - self.nu * N))
        M = sp.hstack([MX, MU, extra], format="csr")
        K = sp.kron(nodes, sp.csr_matrix(fd), format="csr")
        return Affine(M, K, np.full(n, float(cx.sum()) * X_REF))

    def variable(self, name: str, n: int, lb: BoundFn, ub: BoundFn) -> Affine:
        """Add ``n`` decision variables with per-solve bounds ``lb(ctx)``, ``ub(ctx)``."""
        first = self.ncol
        self.ncol += n
        self.variables.append((name, first, n, lb, ub))
        M = _pick(n, first + np.arange(n), self.ncol)
        return Affine(M, self._empty_k(n), np.zeros(n))

    def row(self, group) -> None:
        """Add a group of constraint rows (see :class:`core.optimization.constraints.RowGroup`)."""
        self.rows.append(group)
