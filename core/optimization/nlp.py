"""The optimal control problem of a nonlinear model, solved by IPOPT: :class:`NLPProblem`.

The same problem as :class:`core.optimization.Problem` (kinds ``energy``, ``cost``,
``cost_demand``, ``peak``; constraint kinds ``GTE LTE sGTE sLTE dGTE dLTE initial final
cyclic`` with the same nodes, values, weights and slacks; the same ``solve`` arguments and
:class:`Solution`), for a model whose equations are not linear in (x, u, d): multiple shooting
on the same grid, each interval one RK4 step with sub-steps (:func:`core.models.nonlinear.
foh_step`: controls held, disturbances linear between nodes), built once as a casadi
``nlpsol`` (SX, so every derivative is exact) and re-solved with new bounds and parameters,
warm-started from the last solution shifted one step. Inside: states as deviations from
:data:`X_REF`, W-valued controls in kW, power in kW and time in hours, as in the LP.

Nodes and conventions (as :mod:`core.optimization.constraints`): states and outputs without
feedthrough are bounded on nodes ``1..N``; controls and outputs that depend on the controls
(electric powers) on intervals ``0..N-1``; soft bounds cost ``weight * sum_k s_k * dt``;
the objective's power is the total electric power (``PTot``, else the sum of the power
outputs) of each interval. ``solver_stats["path"] = "nlp"``.
"""

from __future__ import annotations

import logging
import time

import casadi as ca
import numpy as np
import pandas as pd

from core.errors import DataError, InfeasibleError, OptimizationError
from core.optimization import constraints as cons
from core.optimization.horizon import X_REF, forecast_on_nodes, initial_state
from core.optimization.series import hold_fast as hold
from core.optimization.series import interpolate, utc_timestamp
from core.optimization.solution import Solution, explain_infeasible, is_infeasible
from core.optimization.terms import J_PER_KWH, W_PER_KW, objective_terms
from core.variables import base_unit_of

log = logging.getLogger(__name__)
TIE_BREAK = 1e-3  # peak problems: the least energy among equal peaks (as the LP)
_IPOPT = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "error_on_fail": False,
    "ipopt.tol": 1e-9,
    "ipopt.max_iter": 3000,
}


class _Rows:
    """One group of constraint rows: ``lb(ctx) <= g <= ub(ctx)``."""

    def __init__(self, label, variable, kind, g, nodes, lb, ub, description, weight=None,
                 relaxable=True, raises=False, lowers=False):  # fmt: skip
        self.label, self.variable, self.kind = label, variable, kind
        self.g, self.nodes, self.lb, self.ub = g, list(nodes), lb, ub
        self.description, self.weight, self.relaxable = description, weight, relaxable
        self.raises, self.lowers = raises, lowers


class _Built:
    def __init__(self, solver, cols, groups, slacks, n_g, relaxed):
        self.solver, self.cols, self.groups = solver, cols, groups
        self.slacks, self.n_g, self.relaxed = slacks, n_g, relaxed


def _scale(model) -> np.ndarray:
    out = []
    for c in model.controls:
        try:
            unit = base_unit_of(c)
        except DataError:
            unit = ""
        out.append(W_PER_KW if unit == "W" else 1.0)
    return np.array(out, dtype=float)


class NLPProblem:
    """An MPC problem on a nonlinear model: the arguments and methods of
    :class:`core.optimization.Problem` (``solver`` must be ``"ipopt"``), plus ``n_sub`` (RK4
    sub-steps per interval; default :func:`core.models.nonlinear.substeps`)."""

    def __init__(
        self,
        model,
        kind: str = "energy",
        horizon_steps: int = 96,
        dt: float = 900.0,
        constraints=(),
        demand_charges=(),
        solver: str = "ipopt",
        on_infeasible: str = "raise",
        soften_weight: float | None = None,
        n_sub: int | None = None,
    ) -> None:
        from core.models.nonlinear import foh_step, substeps

        if int(horizon_steps) < 1 or not float(dt) > 0:
            raise OptimizationError(
                f"a horizon needs >= 1 step of dt > 0 s, found {horizon_steps} steps of {dt} s"
            )
        if solver not in ("ipopt", "highs"):
            raise OptimizationError(f"a nonlinear model is solved by IPOPT, not '{solver}'")
        if on_infeasible not in ("raise", "soften"):
            raise OptimizationError(
                f"on_infeasible must be 'raise' or 'soften', found '{on_infeasible}'"
            )
        t0 = time.perf_counter()
        self.model, self.kind = model, kind
        self.N, self.dt = int(horizon_steps), float(dt)
        self.constraints = list(constraints)
        self.demand_charges = list(demand_charges)
        self.solver_name = "ipopt"
        self.on_infeasible, self.soften_weight = on_infeasible, soften_weight
        self.terms = objective_terms(kind, self.demand_charges)
        self._to_base = self.terms[0].to_base
        self.labels = cons.labels(self.constraints)
        self.n_sub = int(n_sub or substeps(model, self.dt))
        self._F = foh_step(model, self.dt, self.n_sub)
        self._scale = _scale(model)
        self._u_lo = np.array([model.control_bounds[c][0] for c in model.controls], dtype=float)
        self._u_hi = np.array([model.control_bounds[c][1] for c in model.controls], dtype=float)
        self._initial = {c.variable: float(c.value) for c in self.constraints
                         if c.kind == "initial"}  # fmt: skip
        bad = [v for v in self._initial if v not in model.states]
        if bad:
            raise OptimizationError(
                f"an initial value can only fix a state; '{bad[0]}' is not one of "
                f"{list(model.states)}"
            )
        self._offsets = pd.to_timedelta(np.arange(self.N + 1) * self.dt, unit="s").as_unit("ns")
        self._hard = self._build(relaxed=False)
        self._relaxed: _Built | None = None
        self._last_w: np.ndarray | None = None
        self.build_time = time.perf_counter() - t0

    def with_model(self, model) -> NLPProblem:
        return NLPProblem(model, self.kind, self.N, self.dt, self.constraints,
                          self.demand_charges, "ipopt", self.on_infeasible, self.soften_weight,
                          self.n_sub)  # fmt: skip

    # building ----------------------------------------------------------------------------------
    def _build(self, relaxed: bool) -> _Built:
        m, N, dt = self.model, self.N, self.dt
        nx, nu, nd = len(m.states), len(m.controls), len(m.disturbances)
        p = ca.DM(m.p)
        W = ca.SX.sym("X", nx, N + 1)  # deviations from X_REF
        V = ca.SX.sym("V", nu, N)  # scaled controls
        D = ca.SX.sym("D", nd, N + 1)
        price = ca.SX.sym("price", N)  # [$/kWh]
        obj_scale = ca.SX.sym("obj_scale")
        X = W + X_REF
        U = V * ca.DM(self._scale) if nu else V
        cols: dict[str, tuple[int, int]] = {}
        extra: list[ca.SX] = []
        extra_lb: dict[str, object] = {}
        n_fixed = nx * (N + 1) + nu * N

        def variable(name, n, lb=None):
            start = n_fixed + sum(int(e.numel()) for e in extra)
            v = ca.SX.sym(name, n)
            extra.append(v)
            cols[name] = (start, n)
            extra_lb[name] = lb
            return v

        g_dyn = []
        for k in range(N):
            g_dyn.append(W[:, k + 1] + X_REF - self._F(X[:, k], U[:, k], D[:, k], D[:, k + 1], p))
        Ulast = ca.horzcat(U, U[:, -1]) if nu else U
        Y = m.h.map(N + 1)(X, Ulast, D, ca.repmat(p, 1, N + 1))
        s = m._sym
        feed = [bool(nu) and ca.depends_on(s["y"][i], s["u"]) for i in range(len(m.outputs))]
        outputs = list(m.outputs)
        idx = [outputs.index("PTot")] if "PTot" in outputs else [
            outputs.index(o) for o in m.power_outputs if o in outputs]  # fmt: skip
        if not idx:
            raise OptimizationError(
                f"the model has no electric power output to minimise; outputs are {outputs}"
            )
        power = ca.sum1(Y[idx, :N]) / W_PER_KW if len(idx) > 1 else Y[idx[0], :N] / W_PER_KW
        power = ca.reshape(power, N, 1)

        def trajectory(var):
            if var in m.states:
                return W[m.states.index(var), :].T + X_REF, False
            if var in m.controls:
                return U[m.controls.index(var), :].T, True
            if var in outputs:
                i = outputs.index(var)
                return (Y[i, :N].T, True) if feed[i] else (Y[i, :].T, False)
            raise OptimizationError(
                f"constraint on '{var}', which the model does not have; expected one of "
                f"{list(dict.fromkeys(m.states + m.controls + m.outputs))}"
            )

        groups: list[_Rows] = []
        for c, label in zip(self.constraints, self.labels, strict=True):
            kind, var = str(c.kind), str(c.variable)
            if kind == "initial":
                continue
            if kind not in cons.KINDS:
                raise OptimizationError(f"constraint on '{var}' has kind '{kind}'")
            values, on_int = trajectory(var)
            n_all = values.shape[0]
            if kind in ("GTE", "LTE", "sGTE", "sLTE"):
                nodes = list(range(N)) if on_int else list(range(1, N + 1))
                lower = kind.endswith("GTE")
                weight = None
                if kind.startswith("s"):
                    weight = float(c.weight) if c.weight is not None else None
                    if weight is None or not weight >= 0:
                        raise OptimizationError(
                            f"soft constraint '{label}' needs a weight >= 0, found {c.weight!r}"
                        )
                fn = _values(c, label, nodes, None if on_int else (np.maximum if lower
                                                                     else np.minimum))  # fmt: skip
                inf = _const(len(nodes), np.inf)
                ninf = _const(len(nodes), -np.inf)
                lb, ub = (fn, inf) if lower else (ninf, fn)
                groups.append(_Rows(label, var, kind, values[nodes[0] : nodes[-1] + 1], nodes, lb, ub,
                                    f"{var} {'>=' if lower else '<='} its bound", weight,
                                    raises=lower, lowers=not lower))  # fmt: skip
            elif kind in ("dGTE", "dLTE"):
                lower = kind == "dGTE"
                diff = values[1:] - values[:-1]
                nodes = list(range(1, n_all))
                rate = _values(c, label, nodes, None, scale=dt)
                inf, ninf = _const(len(nodes), np.inf), _const(len(nodes), -np.inf)
                lb, ub = (rate, inf) if lower else (ninf, rate)
                groups.append(_Rows(label, var, kind, diff, nodes, lb, ub,
                                    f"rate of change of {var} {'>=' if lower else '<='} its bound",
                                    raises=lower, lowers=not lower))  # fmt: skip
                if var in m.controls:
                    first = _first_move(c, label, var, dt, lower)
                    groups.append(_Rows(label + " (first move)", var, kind, values[0:1], [0],
                                        *first, f"first move of {var}", relaxable=True,
                                        raises=lower, lowers=not lower))  # fmt: skip
            elif kind == "final":
                fn = _values(c, label, [n_all - 1], None)
                groups.append(_Rows(label, var, kind, values[n_all - 1], [n_all - 1], fn, fn,
                                    f"final value of {var}", raises=True, lowers=True))  # fmt: skip
            else:  # cyclic
                zero = _const(1, 0.0)
                groups.append(_Rows(label, var, kind, values[n_all - 1] - values[0], [n_all - 1],
                                    zero, zero, f"{var} at the end = at the start (cyclic)",
                                    raises=True, lowers=True))  # fmt: skip
        terms: dict[str, ca.SX] = {}
        dt_h = dt / 3600.0
        if self.kind == "energy":
            terms["energy"] = ca.sum1(power) * dt_h
        elif self.kind in ("cost", "cost_demand"):
            terms["cost"] = ca.dot(price, power) * dt_h
        if self.kind == "cost_demand":
            for ch in self.demand_charges:
                name = str(getattr(ch, "name", "") or "demand")
                peak = variable(f"peak_{name}", 1, lambda ctx, n=name: ctx["peaks"].get(n, 0.0)
                                / W_PER_KW)  # fmt: skip
                groups.append(_Rows(f"demand window '{name}'", "PTot", "demand", peak - power,
                                    list(range(N)), _demand_lb(ch, N), _const(N, np.inf),
                                    f"demand window '{name}'", relaxable=False))  # fmt: skip
                terms[f"demand:{name}"] = float(ch.price) * W_PER_KW * peak
        if self.kind == "peak":
            peak = variable("peak", 1, lambda ctx: 0.0)
            groups.append(_Rows("peak power", "PTot", "peak", peak - power, list(range(N)),
                                _const(N, 0.0), _const(N, np.inf), "peak power",
                                relaxable=False))  # fmt: skip
            terms["peak"] = peak + TIE_BREAK * ca.sum1(power) / N
        # slacks
        penalty = ca.SX(0.0)
        slacks = []
        soften = float(self.soften_weight) if self.soften_weight is not None else 1.0
        for grp in groups:
            soft = grp.weight is not None
            if not soft and not (relaxed and grp.relaxable):
                continue
            weight = grp.weight if soft else soften
            per = dt if grp.kind in ("GTE", "LTE", "sGTE", "sLTE", "dGTE", "dLTE") else 1.0
            unit_w = weight * per / self._to_base
            n = len(grp.nodes)
            up = down = None
            if grp.raises:
                sv = variable(f"s+{grp.label}", n, lambda ctx: 0.0)
                grp.g = grp.g + sv
                up = cols[f"s+{grp.label}"]
                penalty = penalty + unit_w * ca.sum1(sv)
            if grp.lowers:
                sv = variable(f"s-{grp.label}", n, lambda ctx: 0.0)
                grp.g = grp.g - sv
                down = cols[f"s-{grp.label}"]
                penalty = penalty + unit_w * ca.sum1(sv)
            slacks.append((grp, up, down))
        objective = sum(terms.values(), ca.SX(0.0))
        w = ca.vertcat(ca.vec(W), ca.vec(V), *extra)
        g = ca.vertcat(*[ca.vec(e) for e in g_dyn], *[ca.vec(grp.g) for grp in groups])
        params = ca.vertcat(ca.vec(D), price, obj_scale)
        nlp = {"x": w, "p": params, "f": obj_scale * objective + penalty, "g": g}
        solver = ca.nlpsol("nlp", "ipopt", nlp, _IPOPT)
        term_fn = ca.Function("terms", [w, params], [ca.vertcat(*terms.values()), penalty])
        out_fn = ca.Function("out", [w, params], [Y])
        built = _Built(solver, cols, groups, slacks, int(g.numel()), relaxed)
        built.term_names = list(terms)
        built.term_fn, built.out_fn = term_fn, out_fn
        built.extra_lb = extra_lb
        built.n_w = int(w.numel())
        built.n_dyn = nx * N
        return built

    # solving -----------------------------------------------------------------------------------
    def _x0_array(self, x0) -> np.ndarray:
        return initial_state(self.model.states, x0, self._initial, self.constraints)

    def _context(self, x0, forecasts, prices, start, peaks, bounds, previous) -> dict:
        on_nodes = isinstance(forecasts, np.ndarray)  # the closed loop's forecast on the nodes
        if on_nodes and start is None:
            raise OptimizationError("a forecast array on the horizon nodes needs start=")
        t0 = utc_timestamp(forecasts.index[0] if start is None else start, "start")
        nodes = t0 + self._offsets
        names = list(self.model.disturbances)
        if on_nodes:
            D = forecast_on_nodes(forecasts, self.N + 1, names)
        elif names:
            D = interpolate(forecasts, nodes, names, "forecast")
        else:
            D = np.zeros((self.N + 1, 0))
        if isinstance(prices, pd.DataFrame):
            prices = {c: prices[c] for c in prices.columns}
        elif isinstance(prices, pd.Series):
            prices = {"price": prices}
        if prices is None and not on_nodes and "price" in forecasts.columns:
            prices = {"price": forecasts["price"]}
        prev = {k: float(v) for k, v in (previous or {}).items() if v is not None}
        unknown = [k for k in prev if k not in self.model.controls]
        if unknown:
            raise OptimizationError(
                f"previous control names {unknown} are not controls {list(self.model.controls)}"
            )
        return {"nodes": nodes, "intervals": nodes[:-1], "x0": self._x0_array(x0), "D": D,
                "prices": dict(prices or {}), "peaks": dict(peaks or {}),
                "bounds": dict(bounds or {}), "previous": prev}  # fmt: skip

    def _price(self, ctx) -> np.ndarray:
        if self.kind not in ("cost", "cost_demand"):
            return np.zeros(self.N)
        if "price" not in ctx["prices"]:
            raise OptimizationError(
                "a cost objective needs an energy price: pass prices={'price': Series [$/J]} "
                "or a 'price' column in the exogenous data"
            )
        return hold(ctx["prices"]["price"], ctx["intervals"], "energy price 'price' [$/J]") * J_PER_KWH

    def solve(self, x0, forecasts: pd.DataFrame, prices=None, start=None, peaks=None,
              bounds=None, warm: bool = True, previous=None) -> Solution:  # fmt: skip
        """As :meth:`core.optimization.Problem.solve`."""
        ctx = self._context(x0, forecasts, prices, start, peaks, bounds, previous)
        sol = self._run(self._hard, ctx, 1.0, warm)
        if sol.stats["success"]:
            return sol
        status = sol.stats["status"]
        if not is_infeasible(status):
            raise OptimizationError(
                f"the ipopt solve failed with status '{status}' at {ctx['nodes'][0]}; the "
                "controls would not be trustworthy"
            )
        if self._relaxed is None:
            self._relaxed = self._build(relaxed=True)
        diag = self._run(self._relaxed, ctx, 0.0, False)
        words = {grp.label: grp.description for grp, _, _ in self._relaxed.slacks}
        message, where = explain_infeasible(diag, ctx["nodes"][0], words)
        soft = self._run(self._relaxed, ctx, 1.0, False) if self.on_infeasible == "soften" else None
        if soft is None or not soft.stats["success"]:
            err = InfeasibleError(message)
            err.violations = where
            raise err
        return soft.replace(softened=True, warnings=(message,))

    def _run(self, b: _Built, ctx: dict, obj_scale: float, warm: bool) -> Solution:
        m, N = self.model, self.N
        nx, nu = len(m.states), len(m.controls)
        params = np.concatenate([ctx["D"].ravel(), self._price(ctx), [obj_scale]])
        lbx = np.full(b.n_w, -np.inf)
        ubx = np.full(b.n_w, np.inf)
        fixed = ~np.isnan(ctx["x0"])
        lbx[:nx][fixed] = ctx["x0"][fixed] - X_REF
        ubx[:nx][fixed] = ctx["x0"][fixed] - X_REF
        uc = slice(nx * (N + 1), nx * (N + 1) + nu * N)
        if nu:
            lbx[uc] = np.tile(self._u_lo / self._scale, N)
            ubx[uc] = np.tile(self._u_hi / self._scale, N)
        for name, (first, n) in b.cols.items():
            lb = b.extra_lb.get(name)
            lbx[first : first + n] = lb(ctx) if lb is not None else -np.inf
        lbg = [np.zeros(b.n_dyn)]
        ubg = [np.zeros(b.n_dyn)]
        for grp in b.groups:
            lbg.append(np.asarray(grp.lb(ctx), dtype=float).ravel())
            ubg.append(np.asarray(grp.ub(ctx), dtype=float).ravel())
        lbg, ubg = np.concatenate(lbg), np.concatenate(ubg)
        guess = self._guess(b, ctx, warm)
        t0 = time.perf_counter()
        res = b.solver(x0=guess, p=params, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        t_wall = time.perf_counter() - t0
        st = b.solver.stats()
        status = str(st.get("return_status", ""))
        success = bool(st.get("success", False))
        w = np.array(res["x"].full(), dtype=float).ravel()
        if success and not b.relaxed:
            self._last_w = w
        stats = {"status": status, "success": success, "solver": "ipopt", "path": "nlp",
                 "iterations": int(st.get("iter_count", -1)),
                 "t_solver": float(st.get("t_wall_total", t_wall)), "t_wall": t_wall,
                 "rk4_substeps": self.n_sub}  # fmt: skip
        tv, pen = b.term_fn(w, params)
        tv = np.array(tv.full(), dtype=float).ravel()
        to_base = {t.name: t.to_base for t in self.terms}
        terms = {}
        for name, v in zip(b.term_names, tv, strict=True):
            terms[name] = float(v) * (to_base.get(name, self._to_base))
        if self.kind == "peak":
            first = b.cols["peak"][0]
            terms["peak"] = float(w[first] * W_PER_KW)
        terms["penalty"] = float(pen) * self._to_base
        objective = sum(v for k, v in terms.items() if k != "penalty")
        return Solution(objective, terms, stats, lambda: self._frames(b, ctx, w, params))

    def _guess(self, b: _Built, ctx: dict, warm: bool) -> np.ndarray:
        m, N = self.model, self.N
        nx, nu = len(m.states), len(m.controls)
        if warm and self._last_w is not None and not b.relaxed and self._last_w.size == b.n_w:
            w = self._last_w.copy()
            X = w[: nx * (N + 1)].reshape(N + 1, nx)
            V = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu)
            w[: nx * (N + 1)] = np.vstack([X[1:], X[-1:]]).ravel()
            w[nx * (N + 1) : nx * (N + 1) + nu * N] = np.vstack([V[1:], V[-1:]]).ravel()
            x0 = ctx["x0"]
            w[:nx] = np.where(np.isnan(x0), w[:nx], x0 - X_REF)
            return w
        w = np.zeros(b.n_w)
        x0 = np.where(np.isnan(ctx["x0"]), X_REF, ctx["x0"]) - X_REF
        w[: nx * (N + 1)] = np.tile(x0, N + 1)
        lo = np.where(np.isfinite(self._u_lo), self._u_lo, 0.0)
        hi = np.where(np.isfinite(self._u_hi), self._u_hi, lo)
        w[nx * (N + 1) : nx * (N + 1) + nu * N] = np.tile(0.5 * (lo + hi) / self._scale, N)
        return w

    def _frames(self, b: _Built, ctx: dict, w: np.ndarray, params) -> dict:
        m, N = self.model, self.N
        nx, nu = len(m.states), len(m.controls)
        X = w[: nx * (N + 1)].reshape(N + 1, nx) + X_REF
        U = w[nx * (N + 1) : nx * (N + 1) + nu * N].reshape(N, nu) * self._scale
        Y = np.array(b.out_fn(w, params).full(), dtype=float).T
        slack_cols = {}
        for grp, up, down in b.slacks:
            values = np.zeros(len(grp.nodes))
            for part in (up, down):
                if part is not None:
                    values += w[part[0] : part[0] + part[1]]
            col = np.full(N + 1, np.nan)
            col[grp.nodes] = values
            slack_cols[grp.label] = col
        nodes = ctx["nodes"]
        return {
            "states": pd.DataFrame(X, index=nodes, columns=list(m.states)),
            "outputs": pd.DataFrame(Y, index=nodes, columns=list(m.outputs)),
            "controls": pd.DataFrame(U, index=ctx["intervals"], columns=list(m.controls)),
            "slack": pd.DataFrame(slack_cols, index=nodes),
        }


def _const(n: int, value: float):
    arr = np.full(n, float(value))
    return lambda ctx: arr


def _values(constraint, label: str, nodes, both_sides, scale: float = 1.0):
    """``ctx -> values`` of a constraint at ``nodes`` (the LP's rule: an override in
    ``ctx['bounds']``, a float or a Series held at the node times; node bounds also honour the
    value held just before the node)."""
    own = constraint.value
    idx = np.asarray(nodes, dtype=int)

    def values(ctx):
        value = ctx["bounds"].get(label, own)
        if value is None:
            raise OptimizationError(f"constraint '{label}' has no value")
        times = ctx["nodes"][idx]
        what = f"bound of constraint '{label}'"
        out = hold(value, times, what)
        if both_sides is not None and isinstance(value, pd.Series | pd.DataFrame):
            out = both_sides(out, hold(value, times, what, just_before=True))
        return np.asarray(out, dtype=float) * scale

    return values


def _first_move(constraint, label, var, dt, lower):
    """Bounds of ``u_0`` from a rate limit and the control applied before (none: free)."""

    def bound(ctx):
        prev = ctx["previous"].get(var)
        if prev is None:
            return np.array([-np.inf if lower else np.inf])
        value = ctx["bounds"].get(label, constraint.value)
        rate = float(hold(value, ctx["nodes"][:1], f"bound of constraint '{label}'")[0])
        return np.array([prev + rate * dt])

    other = _const(1, np.inf if lower else -np.inf)
    return (bound, other) if lower else (other, bound)


def _demand_lb(charge, N):
    def lb(ctx):
        mask = np.asarray(charge.active(ctx["intervals"]), dtype=bool)
        return np.where(mask, 0.0, -np.inf)

    return lb


def problem_for(model, *args, **kwargs):
    """:class:`core.optimization.Problem` for a linear model, :class:`NLPProblem` for a
    nonlinear one (``model.path == "nlp"``)."""
    if getattr(model, "path", "lp") == "nlp":
        kwargs.pop("solver", None)
        # the heating/cooling pairs of the LP are the templates' plants; a user's nonlinear
        # model has none of them, so there is nothing to allow or forbid
        kwargs.pop("allow_simultaneous", None)
        return NLPProblem(model, *args, **kwargs)
    from core.optimization.problem import Problem

    return Problem(model, *args, **kwargs)
