"""Constraint rows of the optimal control problem, from the exodata constraint table.

A :class:`core.exodata.Constraint` ``(variable, kind, value, weight)`` becomes a
:class:`RowGroup`: one row per node (or interval) of the horizon with per-solve bounds.

- ``GTE`` / ``LTE``: hard bounds ``v >= value`` / ``v <= value``;
- ``sGTE`` / ``sLTE``: soft bounds with a slack ``s >= 0`` [unit of v] and the penalty
  ``weight * sum_k s_k * dt`` (weight [objective unit / (unit of v . s)], objective units in
  base units: J for energy, $ for cost problems, W for peak);
- ``dGTE`` / ``dLTE``: bounds on the rate of change ``(v_k+1 - v_k) / dt >= value`` [unit/s];
- ``final``: ``v_N = value``; ``cyclic``: ``v_N = v_0``; ``initial`` fixes the initial state
  (handled by the problem, not here).

States and outputs that depend only on the state are bounded on nodes ``1..N`` (the initial
state is measured, not chosen); controls and outputs with direct feedthrough (electric powers)
on intervals ``0..N-1``. ``value`` is a float or a Series on a UTC index (held at the node
times; a node bound also honours the value held just before the node, so a band that steps
down at a node still binds the end of the interval before it); ``SolveContext.bounds[label]``
overrides it for one solve.

A rate limit on a control also binds the first move of a plan against the control applied
before it (``SolveContext.previous``), so limits hold across re-solves of a receding horizon.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from core.errors import OptimizationError
from core.kinds import CONSTRAINT_KINDS
from core.optimization.horizon import Affine, BoundFn, Horizon, SolveContext
from core.optimization.series import hold_fast as hold
from core.optimization.series import hold_tighter

KINDS = CONSTRAINT_KINDS  # defined once, in core.kinds
# bound values of these types are immutable: their rows are computed once and reused
_NUMBERS = (float, int, np.floating, np.integer)
_SYMBOL = {"GTE": ">=", "LTE": "<=", "sGTE": ">=", "sLTE": "<=", "dGTE": ">=", "dLTE": "<="}


@dataclass
class RowGroup:
    """Rows ``lb(ctx) <= expr <= ub(ctx)``, one per entry of ``nodes``.

    label: unique name used in reports and errors; variable, kind: what the rows bound;
    nodes: node index (or interval index for controls/feedthrough outputs) of each row;
    relaxable: may be softened to diagnose infeasibility; per_hour: the slack penalty is
    integrated over time (``* dt``) rather than counted once; weight: soft-bound weight.

    ``lb`` and ``ub`` return one value per row; a function may return the same array object
    again only while its values are unchanged (a re-solve then does not copy it again), so
    such arrays are read-only.
    """

    label: str
    variable: str
    kind: str
    expr: Affine
    nodes: list
    lb: BoundFn
    ub: BoundFn
    relaxable: bool = True
    per_hour: bool = True
    weight: float | None = None
    on_intervals: bool = False

    @property
    def description(self) -> str:
        """Plain words for messages, e.g. ``TZon_z1 >= lower bound``."""
        if self.kind in ("GTE", "sGTE"):
            return f"{self.variable} >= its lower bound"
        if self.kind in ("LTE", "sLTE"):
            return f"{self.variable} <= its upper bound"
        if self.kind == "dGTE":
            return f"rate of change of {self.variable} >= its bound"
        if self.kind == "dLTE":
            return f"rate of change of {self.variable} <= its bound"
        if self.kind == "final":
            return f"final value of {self.variable}"
        if self.kind == "cyclic":
            return f"{self.variable} at the end = at the start (cyclic)"
        if self.kind == "dynamics":
            return "the model dynamics"
        return self.label


@dataclass(frozen=True)
class Signals:
    """Where each name lives in the horizon: states, controls, outputs (with feedthrough)."""

    states: tuple
    controls: tuple
    outputs: tuple
    feedthrough: frozenset

    def known(self) -> list:
        return list(dict.fromkeys(self.states + self.controls + self.outputs))


def trajectory(h: Horizon, sig: Signals, variable: str) -> tuple[Affine, bool]:
    """``variable`` on nodes ``0..N`` (or intervals ``0..N-1``) as an :class:`Affine` map.

    Returns (rows, on_intervals): on_intervals is True for controls and outputs with direct
    feedthrough of the controls.
    """
    if variable in sig.states:
        return h.state(sig.states.index(variable)), False
    if variable in sig.controls:
        return h.control(sig.controls.index(variable)), True
    if variable in sig.outputs:
        feed = variable in sig.feedthrough
        return h.output(sig.outputs.index(variable), intervals=feed), feed
    raise OptimizationError(
        f"constraint on '{variable}', which the model does not have; expected one of {sig.known()}"
    )


def _value_fn(constraint, label: str, times_of, scale: float = 1.0, both_sides=None) -> BoundFn:
    """``ctx -> values`` of the constraint at the rows' times (override, float or Series).

    both_sides: ``np.maximum`` (lower bounds) or ``np.minimum`` (upper bounds) to take, at each
    node, the tighter of the value held there and the value held just before it. A node ends
    one interval and starts the next; a band that relaxes at 18:00 still binds the state at
    18:00, the end of the occupied interval 17:45-18:00 (else the zone may cool through it).
    """
    own = constraint.value
    last = [None, None]  # a number (immutable) and its read-only values, reused while unchanged

    def values(ctx: SolveContext) -> np.ndarray:
        value = ctx.bounds.get(label, own)
        if value is None:
            raise OptimizationError(f"constraint '{label}' has no value")
        number = isinstance(value, _NUMBERS)
        if number and last[0] is value:
            return last[1]
        times = times_of(ctx)
        out = None if both_sides is None else hold_tighter(value, times, both_sides)
        if out is None:
            what = f"bound of constraint '{label}'"
            out = hold(value, times, what)
            if both_sides is not None and isinstance(value, pd.Series | pd.DataFrame):
                out = both_sides(out, hold(value, times, what, just_before=True))
        if scale != 1.0:
            out = out * scale
        if number:
            out.flags.writeable = False
            last[:] = [value, out]
        return out

    return values


def _inf(n: int, sign: float) -> BoundFn:
    inf = np.full(n, sign * np.inf)
    inf.flags.writeable = False
    return lambda ctx: inf


def rows_for(h: Horizon, sig: Signals, constraint, label: str) -> RowGroup | None:
    """The row group of one constraint (None for ``initial``, which fixes the initial state)."""
    kind = str(constraint.kind)
    variable = str(constraint.variable)
    if kind not in KINDS:
        raise OptimizationError(
            f"constraint on '{variable}' has kind '{kind}'; expected one of {list(KINDS)}"
        )
    if kind == "initial":
        if variable not in sig.states:
            raise OptimizationError(
                f"an initial value can only fix a state; '{variable}' is not one of {sig.states}"
            )
        return None
    values, on_intervals = trajectory(h, sig, variable)
    if kind in ("GTE", "LTE", "sGTE", "sLTE"):
        idx = list(range(h.N)) if on_intervals else list(range(1, h.N + 1))
        expr = values.rows(idx)
        span = slice(idx[0], idx[-1] + 1)

        def times(ctx: SolveContext, span=span):
            return ctx.ns[span]

        lower = kind.endswith("GTE")
        tighter = None if on_intervals else (np.maximum if lower else np.minimum)
        val = _value_fn(constraint, label, times, both_sides=tighter)
        n = len(idx)
        lb, ub = (val, _inf(n, 1)) if lower else (_inf(n, -1), val)
        soft = kind.startswith("s")
        weight = None
        if soft:
            weight = float(constraint.weight) if constraint.weight is not None else None
            if weight is None or not weight >= 0:
                raise OptimizationError(
                    f"soft constraint '{label}' needs a weight >= 0, found {constraint.weight!r}"
                )
        return RowGroup(
            label, variable, kind, expr, idx, lb, ub, weight=weight, on_intervals=on_intervals
        )
    if kind in ("dGTE", "dLTE"):
        return _rate_rows(h, sig, constraint, label, values, on_intervals)
    last = values.n - 1
    if kind == "final":
        val = _value_fn(constraint, label, lambda ctx: ctx.ns[last : last + 1])
        return RowGroup(
            label,
            variable,
            kind,
            values.rows([last]),
            [last],
            val,
            val,
            per_hour=False,
            on_intervals=on_intervals,
        )
    # cyclic
    zero = lambda ctx: np.zeros(1)  # noqa: E731
    return RowGroup(
        label,
        variable,
        kind,
        values.rows([last]) - values.rows([0]),
        [last],
        zero,
        zero,
        per_hour=False,
        on_intervals=on_intervals,
    )


def _rate_rows(h: Horizon, sig: Signals, constraint, label: str, values: Affine, on_intervals):
    """Rows ``v_k+1 - v_k`` within the plan; for a control also ``u_0 - u_prev``, whose bound
    is pushed only when the previous control is known (``SolveContext.previous``)."""
    kind, variable = str(constraint.kind), str(constraint.variable)
    idx = list(range(values.n - 1))
    expr = values.diff()
    nodes = [k + 1 for k in idx]
    carried = variable in sig.controls
    if carried:  # row 0: u_0 minus the applied control, a constant of each solve
        expr = Affine.stack([values.rows([0]), expr], max(values.M.shape[1], expr.M.shape[1]))
        nodes = [0, *nodes]

    span = slice(0, len(idx))

    def times(ctx: SolveContext, span=span):
        return ctx.ns[span]

    inner = _value_fn(constraint, label, times, scale=h.dt)  # [unit/s] -> [unit/step]
    first = _value_fn(constraint, label, lambda ctx: ctx.ns[:1], scale=h.dt)
    lower = kind == "dGTE"
    sign = -1.0 if lower else 1.0

    def bound(ctx: SolveContext) -> np.ndarray:
        out = inner(ctx)
        if not carried:
            return out
        prev = ctx.previous.get(variable)
        head = np.array([sign * np.inf]) if prev is None else first(ctx) + float(prev)
        return np.concatenate([head, out])

    n = len(nodes)
    lb, ub = (bound, _inf(n, 1)) if lower else (_inf(n, -1), bound)
    return RowGroup(label, variable, kind, expr, nodes, lb, ub, on_intervals=on_intervals)


def labels(constraints) -> list[str]:
    """Unique labels ``<variable> <kind>`` (``#2`` ... appended to repeats)."""
    out, seen = [], {}
    for c in constraints:
        base = f"{c.variable} {c.kind}"
        seen[base] = seen.get(base, 0) + 1
        out.append(base if seen[base] == 1 else f"{base} #{seen[base]}")
    return out
