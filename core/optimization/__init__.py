"""Optimal control problems: objective and constraint factories, build once, solve many."""

from core.optimization.constraints import KINDS as CONSTRAINT_KINDS
from core.optimization.constraints import RowGroup, Signals
from core.optimization.horizon import Affine, Horizon, SolveContext
from core.optimization.openloop import solve
from core.optimization.problem import Problem, Solution
from core.optimization.terms import (
    KINDS,
    ObjectiveTerm,
    demand_charge,
    energy,
    energy_cost,
    objective_terms,
    peak_power,
)

__all__ = [
    "CONSTRAINT_KINDS",
    "KINDS",
    "Affine",
    "Horizon",
    "ObjectiveTerm",
    "Problem",
    "RowGroup",
    "Signals",
    "Solution",
    "SolveContext",
    "demand_charge",
    "energy",
    "energy_cost",
    "objective_terms",
    "peak_power",
    "solve",
]
