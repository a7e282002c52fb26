"""What a solve returns, and the plain-words diagnosis of an infeasible problem."""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property

import pandas as pd

_ARRAYS = ("states", "outputs", "controls")


class Solution:
    """One solve of a :class:`core.optimization.Problem`.

    controls: (N intervals) control trajectory [base units], held over each interval;
    states: (N + 1 nodes) predicted states [K]; outputs: (N + 1 nodes) predicted outputs (the last
    node uses the last control); objective: value in base units (J for energy, $ for cost, W for
    peak) without penalties; terms: each objective term [base units] and ``penalty`` (soft-bound
    penalty, objective base units); slack: (N + 1 nodes) slack of each soft (or softened)
    constraint [unit of its variable], NaN where the constraint has no row;
    stats: ``status, success, solver, iterations, t_solver`` [s], ``t_wall`` [s];
    softened: True if the hard problem was infeasible and these are the softened optimum;
    warnings: plain sentences (what was softened, where).

    The four frames are built on first access (``frames`` is a function returning them as a
    dict, or the dict itself), so a re-solve whose caller reads one control costs no pandas.
    :meth:`values` gives the states, outputs and controls as plain arrays (``arrays``: a
    function returning ``{name: array}``, or the dict), for a closed loop that reads a few
    numbers per step.
    """

    def __init__(
        self,
        objective: float,
        terms: dict,
        stats: dict,
        frames: Callable[[], dict] | dict,
        softened: bool = False,
        warnings: tuple = (),
        arrays: Callable[[], dict] | dict | None = None,
    ) -> None:
        self.objective = float(objective)
        self.terms = terms
        self.stats = stats
        self.softened = bool(softened)
        self.warnings = tuple(warnings)
        self._make = frames
        self._make_arrays = arrays

    @cached_property
    def _frames(self) -> dict:
        return self._make() if callable(self._make) else dict(self._make)

    @cached_property
    def _arrays(self) -> dict:
        make = self._make_arrays
        if make is None:  # from the frames
            return {k: self._frames[k].to_numpy(dtype=float) for k in _ARRAYS}
        return make() if callable(make) else dict(make)

    def values(self, name: str):
        """``states`` (N + 1 x states) [K], ``outputs`` (N + 1 x outputs) or ``controls``
        (N x controls) [base units] as a float array, columns in the model's order (the
        frames' values, without pandas). Do not modify it."""
        if name not in _ARRAYS:
            raise KeyError(f"values() takes one of {_ARRAYS}, found {name!r}")
        return self._arrays[name]

    @property
    def controls(self) -> pd.DataFrame:
        return self._frames["controls"]

    @property
    def states(self) -> pd.DataFrame:
        return self._frames["states"]

    @property
    def outputs(self) -> pd.DataFrame:
        return self._frames["outputs"]

    @property
    def slack(self) -> pd.DataFrame:
        return self._frames["slack"]

    def __getstate__(self) -> dict:  # pickled (to a worker, a cache) with its frames built
        state = {k: v for k, v in self.__dict__.items() if k not in ("_frames", "_arrays")}
        state["_make"] = self._frames
        state["_make_arrays"] = self._arrays
        return state

    def replace(self, **changes) -> Solution:
        """A copy with some of ``objective terms stats softened warnings`` changed."""
        kw = dict(
            objective=self.objective,
            terms=self.terms,
            stats=self.stats,
            frames=self._make,
            softened=self.softened,
            warnings=self.warnings,
            arrays=self._make_arrays,
        )
        kw.update(changes)
        return Solution(**kw)

    def to_frame(self) -> pd.DataFrame:
        """States, outputs, controls (held, last repeated) and slacks on the node index."""
        ctrl = self.controls.reindex(self.states.index, method="ffill")
        out = [self.states, self.outputs.drop(columns=self.states.columns, errors="ignore"), ctrl]
        if not self.slack.empty:
            out.append(self.slack.add_prefix("slack:"))
        return pd.concat(out, axis=1)


def is_infeasible(status: str) -> bool:
    """True for a solver status that reports an infeasible problem (HiGHS, IPOPT wording)."""
    return "infeasib" in status.lower()


def explain_infeasible(diag: Solution, start, descriptions: dict, tol: float = 1e-6):
    """``(message, violations)`` from a relaxed solve ``diag`` of an infeasible problem.

    diag: the solve with every relaxable bound softened and no objective, so its slacks show the
    least violation needed; start: the first node [UTC]; descriptions: constraint label -> plain
    words. violations: one dict per constraint that needs slack above ``tol`` [its unit]:
    ``constraint, description, first, last`` (node times [UTC]), ``max_violation``, ``steps``.
    """
    if not diag.stats["success"]:
        return (
            f"the problem at {start} has no solution even with every bound softened: "
            "the control bounds or the model cannot reach any admissible state "
            f"(solver status '{diag.stats['status']}')",
            [],
        )
    where = []
    for label in diag.slack.columns:
        bad = diag.slack[label].dropna()
        bad = bad[bad > tol]
        if bad.empty:
            continue
        where.append(
            {
                "constraint": label,
                "description": descriptions.get(label, label),
                "first": bad.index[0],
                "last": bad.index[-1],
                "max_violation": float(bad.max()),
                "steps": int(bad.size),
            }
        )
    if not where:
        return (
            f"the solver reported the problem at {start} infeasible, but relaxing "
            "the bounds found no violation; it may be badly scaled",
            [],
        )
    parts = [
        f"'{v['constraint']}' ({v['description']}) cannot hold from {v['first']} to "
        f"{v['last']} ({v['steps']} steps, short by up to {v['max_violation']:.3g})"
        for v in where
    ]
    hint = "; soften it (kind sGTE/sLTE with a weight) or pass on_infeasible='soften'"
    return "the problem is infeasible: " + "; ".join(parts) + hint, where
