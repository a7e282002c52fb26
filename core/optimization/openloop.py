"""Open-loop optimisation over a period, like MPCPy's ``optimize(start, end)``."""

from __future__ import annotations

import pandas as pd

from core.optimization.problem import Problem, Solution
from core.optimization.series import step_times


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
    steps = step_times(start, end, step)
    build = Problem
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model: IPOPT
        from core.optimization.nlp import NLPProblem

        build = NLPProblem
    problem = build(
        model,
        kind,
        len(steps),
        float(step),
        constraints,
        demand_charges,
        solver,
        on_infeasible,
        soften_weight,
    )
    return problem.solve(x0, exogenous, prices=prices, start=steps[0])
