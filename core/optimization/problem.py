"""The optimal control problem: built once, re-solved at every control step.

The RC model is linear in (x, u, d) for fixed parameters, so the problem is a linear program:
exact zero-order-hold dynamics ``x_k+1 = Ad x_k + Bd u_k + Ed d_k`` (one equality row group),
bounds and rate limits as rows, objective terms from :mod:`core.optimization.terms`. It is built
once in casadi SX with the disturbance forecasts and prices as parameters; the initial state,
time-varying bounds and running peaks are bounds of each call. The LP goes to HiGHS, kept in one
instance and hot-started from the last basis (:mod:`core.optimization.highs`), or to casadi's
``qpsol`` HiGHS plugin; IPOPT (``nlpsol``, the same problem) is the fallback for nonlinear
variants and a second method to check against. Power is scaled in kW and time in hours inside
the problem; results are in base units (:class:`core.optimization.solution.Solution`).
"""

from __future__ import annotations

import dataclasses
import logging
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
from core.optimization.series import horizon_nodes, interpolate
from core.optimization.solution import Solution, explain_infeasible, is_infeasible
from core.optimization.terms import W_PER_KW, Horizon, SolveContext, objective_terms
from core.variables import base_unit_of

log = logging.getLogger(__name__)

SOLVERS = ("highs", "highs_qpsol", "ipopt")
_RAISES = ("GTE", "sGTE", "dGTE", "final", "cyclic")  # rows whose slack adds to the expression
_LOWERS = ("LTE", "sLTE", "dLTE", "final", "cyclic")  # rows whose slack subtracts


@dataclass
class _Compiled:
    solver: ca.Function
    groups: list
    variables: list
    parameters: list
    slacks: list
    nw: int
    ng: int
    term_functions: ca.Function
    penalty_function: ca.Function
    relaxed: bool


def _sparse(M: np.ndarray, rtol: float = 1e-12) -> ca.DM:
    """``M`` as a sparse DM without entries below ``rtol`` times the largest of their row.

    The exact ZOH matrices of a multizone network are dense, with entries that decay fast with
    the distance between nodes. Dropping those under 1e-12 of their row's largest changes a
    predicted temperature by less than 1e-12 * 400 K * (nodes) per step, far below the solver
    tolerance, and keeps the problem sparse.
    """
    if M.size == 0:
        return ca.DM(M)
    big = np.abs(M).max(axis=1, keepdims=True)
    keep = np.abs(M) > rtol * np.where(big > 0, big, 1.0)
    return ca.DM(sp.csc_matrix(np.where(keep, M, 0.0)))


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
    if "PTot" in outputs:
        idx = [outputs.index("PTot")]
    else:
        idx = [outputs.index(p) for p in model.power_outputs if p in outputs]
    if not idx:
        raise OptimizationError(
            f"the model has no electric power output to minimise; outputs are {outputs}"
        )
    return C[idx].sum(axis=0), Dm[idx].sum(axis=0), F[idx].sum(axis=0)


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
    [objective base unit / (unit . s)], flagged ``softened``).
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
        self.labels = cons.labels(self.constraints)
        self._to_base = self.terms[0].to_base
        self.soften_weight = soften_weight
        self._initial = self._initial_values()
        self._lin = model.linear()
        self._scale = _control_scale(model)
        self._u_lo = np.array([model.control_bounds[c][0] for c in model.controls], dtype=float)
        self._u_hi = np.array([model.control_bounds[c][1] for c in model.controls], dtype=float)
        t0 = time.perf_counter()
        self._hard = self._compile(relaxed=False)
        self.build_time = time.perf_counter() - t0
        self._relaxed: _Compiled | None = None
        self._last_w: np.ndarray | None = None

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
        _, _, _, C, Dm, F = self._lin
        Ad, Bd, Ed = model.discretize(dt)
        nx, nu, nd = len(model.states), len(model.controls), len(model.disturbances)
        scale = self._scale
        X = ca.SX.sym("X", nx, N + 1)
        V = ca.SX.sym("V", nu, N)
        U = ca.diag(ca.DM(scale)) @ V if nu else V
        D = ca.SX.sym("D", nd, N + 1)
        cP, dP, fP = _power_row(model, self._lin)
        power = ca.vertcat(
            *[
                (ca.dot(cP, X[:, k]) + ca.dot(dP, U[:, k]) + ca.dot(fP, D[:, k])) / W_PER_KW
                for k in range(N)
            ]
        )
        Cd, Dd, Fd = _sparse(C), _sparse(Dm), _sparse(F)
        Ad_, Bd_, Ed_ = _sparse(Ad), _sparse(Bd), _sparse(Ed)

        def node_output(k: int) -> ca.SX:
            return Cd @ X[:, k] + Dd @ U[:, min(k, N - 1)] + Fd @ D[:, k]

        h = Horizon(N=N, dt=dt, X=X, U=U, D=D, power=power, node_output=node_output)
        dyn = ca.vertcat(
            *[X[:, k + 1] - (Ad_ @ X[:, k] + Bd_ @ U[:, k] + Ed_ @ D[:, k]) for k in range(N)]
        )
        zeros = np.zeros(nx * N)
        h.row(
            cons.RowGroup(
                "dynamics",
                "",
                "dynamics",
                dyn,
                list(range(N)),
                lambda ctx: zeros,
                lambda ctx: zeros,
                relaxable=False,
            )
        )
        for c, label in zip(self.constraints, self.labels, strict=True):
            group = cons.rows_for(h, sig, c, label)
            if group is not None:
                h.row(group)
        term_exprs = [t.build(h) for t in self.terms]
        # slacks: soft bounds always; every relaxable hard row in the relaxed problem
        penalty = ca.SX(0.0)
        slacks = []
        soften = float(self.soften_weight) if self.soften_weight is not None else None
        for g in h.rows:
            soft = g.weight is not None
            if not soft and not (relaxed and g.relaxable):
                continue
            weight = g.weight if soft else (soften if soften is not None else 1.0)
            unit_w = weight * (dt if g.per_hour else 1.0) / self._to_base  # -> problem units
            up = down = None
            if g.kind in _RAISES:  # expr + s >= lb
                up = self._slack(h, f"s+{g.label}", g.expr.numel())
            if g.kind in _LOWERS:  # expr - s <= ub
                down = self._slack(h, f"s-{g.label}", g.expr.numel())
            for s in (up, down):
                if s is not None:
                    penalty = penalty + unit_w * ca.sum1(s)
            g.expr = g.expr + (up if up is not None else 0) - (down if down is not None else 0)
            slacks.append((g, up, down))
        obj_scale = ca.SX.sym("obj_scale") if relaxed else ca.SX(1.0)
        f = obj_scale * sum(term_exprs) + penalty
        w = ca.vertcat(ca.vec(X), ca.vec(V), *[v[1] for v in h.variables])
        g_all = ca.vertcat(*[g.expr for g in h.rows])
        pars = [ca.vec(D)] + [p[1] for p in h.parameters]
        if relaxed:
            pars.append(obj_scale)
        p_all = ca.vertcat(*pars)
        problem = {"x": w, "p": p_all, "f": f, "g": g_all}
        solver = self._make_solver(problem)
        terms_fn = ca.Function("terms", [w, p_all], [ca.vertcat(*term_exprs)])
        penalty_fn = ca.Function("penalty", [w, p_all], [penalty])
        return _Compiled(
            solver,
            h.rows,
            h.variables,
            h.parameters,
            slacks,
            w.numel(),
            g_all.numel(),
            terms_fn,
            penalty_fn,
            relaxed,
        )

    @staticmethod
    def _slack(h: Horizon, name: str, n: int) -> ca.SX:
        zero, inf = np.zeros(n), np.full(n, np.inf)
        return h.variable(name, n, lambda ctx: zero, lambda ctx: inf)

    def _make_solver(self, problem: dict):
        if self.solver_name == "highs" and highs_available():
            return HighsLP(problem)  # hot-started re-solves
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
    def context(self, start, x0, forecasts: pd.DataFrame, prices=None, peaks=None, bounds=None):
        """The :class:`SolveContext` of a solve from ``start`` (disturbances interpolated)."""
        nodes = horizon_nodes(start, self.dt, self.N)
        D = interpolate(forecasts, nodes, self.model.disturbances, "forecast")
        x = self._x0_array(x0)
        if isinstance(prices, pd.DataFrame):
            prices = {c: prices[c] for c in prices.columns}
        elif isinstance(prices, pd.Series):
            prices = {"price": prices}
        if prices is None and "price" in forecasts.columns:
            prices = {"price": forecasts["price"]}
        return SolveContext(nodes, x, D, dict(prices or {}), dict(peaks or {}), dict(bounds or {}))

    def _x0_array(self, x0) -> np.ndarray:
        states = self.model.states
        x = np.full(len(states), np.nan)
        if x0 is None:
            pass
        elif isinstance(x0, dict | pd.Series):
            unknown = [k for k in x0.keys() if k not in states]  # noqa: SIM118 (a Series iterates values)
            if unknown:
                raise OptimizationError(f"initial state names {unknown} are not states {states}")
            for i, s in enumerate(states):
                if s in x0 and x0[s] is not None:
                    x[i] = float(x0[s])
        else:
            arr = np.asarray(x0, dtype=float).ravel()
            if arr.size != len(states):
                raise OptimizationError(
                    f"initial state has {arr.size} values; expected {len(states)} ({states})"
                )
            x = arr.copy()
        for i, s in enumerate(states):
            if np.isnan(x[i]) and s in self._initial:
                x[i] = self._initial[s]
        cyclic = {c.variable for c in self.constraints if c.kind == "cyclic"}
        free = [s for i, s in enumerate(states) if np.isnan(x[i]) and s not in cyclic]
        if free:
            raise OptimizationError(
                f"the initial state of {free} is not determined: give x0, an 'initial' "
                "constraint or a 'cyclic' constraint for it"
            )
        return x

    def solve(
        self,
        x0,
        forecasts: pd.DataFrame,
        prices=None,
        start=None,
        peaks=None,
        bounds=None,
        warm: bool = True,
    ) -> Solution:
        """Solve from initial state ``x0`` over the horizon starting at ``start``.

        x0: ``{state: K}``, an array in state order (NaN = free, allowed for cyclic states) or
        None; forecasts: disturbances on a UTC index covering the horizon (interpolated at the
        nodes; a ``price`` column is used if ``prices`` is None); prices: ``{'price': Series
        [$/J]}`` or a DataFrame; start: first node (default: the forecast's first time);
        peaks: ``{charge name: peak so far [W]}``; bounds: ``{constraint label: value}``
        overrides for this solve. Raises :class:`InfeasibleError` (or softens, see
        ``on_infeasible``).
        """
        start = forecasts.index[0] if start is None else start
        ctx = self.context(start, x0, forecasts, prices, peaks, bounds)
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
        return dataclasses.replace(soft, softened=True, warnings=(message,))

    def _relaxed_problem(self) -> _Compiled:
        if self._relaxed is None:
            self._relaxed = self._compile(relaxed=True)
        return self._relaxed

    def _run(
        self, comp: _Compiled, ctx: SolveContext, obj_scale: float = 1.0, warm: bool = True
    ) -> Solution:
        model, N = self.model, self.N
        nx = len(model.states)
        scale, lo_u, hi_u = self._scale, self._u_lo, self._u_hi
        lbx = [np.full(nx * (N + 1), -np.inf)]
        ubx = [np.full(nx * (N + 1), np.inf)]
        fixed = ~np.isnan(ctx.x0)
        lbx[0][:nx][fixed] = ctx.x0[fixed]
        ubx[0][:nx][fixed] = ctx.x0[fixed]
        lbx.append(np.tile(lo_u / scale, N))
        ubx.append(np.tile(hi_u / scale, N))
        for _, _, lb, ub in comp.variables:
            lbx.append(np.asarray(lb(ctx), dtype=float))
            ubx.append(np.asarray(ub(ctx), dtype=float))
        lbg = np.concatenate([np.asarray(g.lb(ctx), dtype=float) for g in comp.groups])
        ubg = np.concatenate([np.asarray(g.ub(ctx), dtype=float) for g in comp.groups])
        pars = [ctx.disturbances.ravel()]  # = vec(D) of the (nd, N+1) symbol, column-major
        pars += [np.asarray(v(ctx), dtype=float) for _, _, v in comp.parameters]
        if comp.relaxed:
            pars.append(np.array([obj_scale]))
        p = np.concatenate(pars) if pars else np.zeros(0)
        args = {
            "lbx": np.concatenate(lbx),
            "ubx": np.concatenate(ubx),
            "lbg": lbg,
            "ubg": ubg,
            "p": p,
        }
        t0 = time.perf_counter()
        if isinstance(comp.solver, HighsLP):
            res = comp.solver(**args)
            t_wall = time.perf_counter() - t0
            status, success = res["status"], res["success"]
            iters, t_solver = res["iterations"], res["t_solver"]
            if res["restarted"]:
                log.info("HiGHS hot start stalled at %s; solved again from scratch", ctx.nodes[0])
        else:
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
        w = np.asarray(res["x"]).ravel()
        if success and not comp.relaxed:
            self._last_w = w
        return self._solution(comp, ctx, w, p, stats)

    def _shifted(self, w: np.ndarray) -> np.ndarray:
        """Previous primal solution moved one step ahead (last step repeated): the warm start."""
        nx, nu, N = len(self.model.states), len(self.model.controls), self.N
        out = w.copy()
        X = w[: nx * (N + 1)].reshape(N + 1, nx)
        V = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu)
        out[: nx * (N + 1)] = np.vstack([X[1:], X[-1:]]).ravel()
        out[nx * (N + 1) : nx * (N + 1) + nu * N] = np.vstack([V[1:], V[-1:]]).ravel()
        return out

    def _solution(self, comp, ctx, w, p, stats) -> Solution:
        model, N = self.model, self.N
        nx, nu = len(model.states), len(model.controls)
        X = w[: nx * (N + 1)].reshape(N + 1, nx)
        U = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu) * self._scale
        _, _, _, C, Dm, F = self._lin
        Dn = ctx.disturbances
        Uh = np.vstack([U, U[-1:]]) if N else U
        Y = X @ C.T + Uh @ Dm.T + Dn @ F.T
        states = pd.DataFrame(X, index=ctx.nodes, columns=list(model.states))
        outputs = pd.DataFrame(Y, index=ctx.nodes, columns=list(model.outputs))
        controls = pd.DataFrame(U, index=ctx.intervals, columns=list(model.controls))
        term_vals = np.asarray(comp.term_functions(w, p)).ravel()
        terms = {t.name: float(v * t.to_base) for t, v in zip(self.terms, term_vals, strict=True)}
        if self.kind == "peak":
            terms["peak"] = float(w[self._offset(comp, "peak")] * W_PER_KW)
        penalty = float(comp.penalty_function(w, p)) * self._to_base
        terms["penalty"] = penalty
        objective = sum(v for k, v in terms.items() if k != "penalty")
        slack_cols = {}
        for g, up, down in comp.slacks:
            values = np.zeros(len(g.nodes))
            if up is not None:
                values += w[self._offset(comp, f"s+{g.label}", len(g.nodes))]
            if down is not None:
                values += w[self._offset(comp, f"s-{g.label}", len(g.nodes))]
            col = np.full(N + 1, np.nan)
            col[g.nodes] = values
            slack_cols[g.label] = col
        slack = pd.DataFrame(slack_cols, index=ctx.nodes)
        return Solution(controls, states, outputs, float(objective), terms, slack, stats)

    def _offset(self, comp: _Compiled, name: str, n: int = 1):
        nx, nu, N = len(self.model.states), len(self.model.controls), self.N
        pos = nx * (N + 1) + nu * N
        for vname, sym, _, _ in comp.variables:
            if vname == name:
                return slice(pos, pos + n) if n > 1 else pos
            pos += sym.numel()
        raise OptimizationError(f"internal: no variable '{name}'")
