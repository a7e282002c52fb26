"""The kinds a study names, defined once: constraint kinds, problem kinds, objective units.

The Scenario schema, the constraint factories, the OCP builder, the app and the CLI import them
from here, so a new kind is added in one place.
"""

from __future__ import annotations

CONSTRAINT_KINDS = ("GTE", "LTE", "sGTE", "sLTE", "dGTE", "dLTE", "initial", "final", "cyclic")
"""Constraint kinds (MPCPy's): hard ``GTE``/``LTE`` bounds, soft ``sGTE``/``sLTE`` (with a
weight), rate bounds ``dGTE``/``dLTE`` [unit/s], and ``initial``/``final``/``cyclic`` states."""

PROBLEM_KINDS = ("energy", "cost", "cost_demand", "peak")
"""What the MPC minimises: energy [J], cost [$], cost with demand charges [$], peak power [W]."""

OBJECTIVE_UNITS = {"energy": "kWh", "cost": "$", "cost_demand": "$", "peak": "kW"}
"""The display unit of each problem kind's objective (a comfort weight is per K.h of it)."""
