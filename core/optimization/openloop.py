"""Open-loop optimisation over a period, like MPCPy's ``optimize(start, end)``."""

from __future__ import annotations

import pandas as pd

from core.errors import OptimizationError
from core.optimization.problem import Problem, Solution
from core.optimization.series import utc_timestamp


def solve(
    model,
    start,
    end,
    step: float,
    exogenous: pd.DataFrame,
    constraints=(),
    kind: str = "energy",
    x0=None,
    prices=None,
    demand_charges=(),
    solver: str = "highs",
    on_infeasible: str = "raise",
    soften_weight: float | None = None,
) -> Solution:
    """Optimise the controls of ``model`` from ``start`` to ``end`` at ``step`` [s].

    exogenous: disturbances (glossary names, base units, UTC) covering the period, optionally
    with ``price`` [$/J]; constraints: :class:`core.exodata.Constraint` list; kind: ``energy``,
    ``cost``, ``cost_demand`` or ``peak``; x0: initial state ``{state: K}`` (states left out
    must be fixed by an ``initial`` or a ``cyclic`` constraint); prices: ``{'price': Series}``
    or a DataFrame [$/J] (default: the ``price`` column of ``exogenous``).
    Returns the :class:`Solution` (controls, predicted states and outputs, objective, slacks,
    solver statistics); raises :class:`core.errors.InfeasibleError` naming the constraint that
    cannot hold and when (unless ``on_infeasible='soften'``).
    """
    t0, t1 = utc_timestamp(start, "start"), utc_timestamp(end, "end")
    n = (t1 - t0).total_seconds() / float(step)
    if n < 1 or abs(n - round(n)) > 1e-9:
        raise OptimizationError(
            f"the period {t0} to {t1} is not a whole number (>= 1) of {step} s steps"
        )
    problem = Problem(
        model,
        kind,
        round(n),
        float(step),
        constraints,
        demand_charges,
        solver,
        on_infeasible,
        soften_weight,
    )
    return problem.solve(x0, exogenous, prices=prices, start=t0)
