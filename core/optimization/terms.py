"""Objective terms of the optimal control problem, and the symbolic horizon they read.

Each factory (:func:`energy`, :func:`energy_cost`, :func:`demand_charge`, :func:`peak_power`)
returns an :class:`ObjectiveTerm`; the problem builder only adds them up. Inside the problem,
power is in kW and time in hours, so the energy terms are in kWh, the cost terms in $ and the
peak term in kW; :attr:`ObjectiveTerm.to_base` converts a term back to base units (J, $, W).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pandas as pd

from core.errors import OptimizationError
from core.kinds import PROBLEM_KINDS
from core.optimization.series import hold

J_PER_KWH = 3.6e6
W_PER_KW = 1000.0

BoundFn = Callable[["SolveContext"], np.ndarray]


@dataclass
class SolveContext:
    """What one solve knows: horizon nodes, initial state, forecasts, prices, running peaks.

    nodes: the ``N + 1`` node times [UTC]; x0: initial state [K] (NaN where free);
    disturbances: (N + 1, nd) forecast [base units]; prices: name -> Series/float ($/J for
    ``price``); peaks: demand-charge name -> peak already reached this billing period [W];
    bounds: constraint label -> value overriding the constraint's own value for this solve.
    """

    nodes: pd.DatetimeIndex
    x0: np.ndarray
    disturbances: np.ndarray
    prices: dict = field(default_factory=dict)
    peaks: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)

    @property
    def intervals(self) -> pd.DatetimeIndex:
        """Start times of the ``N`` intervals [UTC]."""
        return self.nodes[:-1]


@dataclass
class Horizon:
    """Symbolic trajectories over the horizon, and a registry of extra variables and parameters.

    X: states (nx, N + 1) [K]; U: controls (nu, N) [base units]; D: disturbance parameters
    (nd, N + 1); power: total electric power of each interval (N, 1) [kW]; dt: step [s].
    Terms and constraints add variables with :meth:`variable` and parameters with
    :meth:`parameter`; their bounds/values are functions of the :class:`SolveContext`.
    """

    N: int
    dt: float
    X: ca.SX
    U: ca.SX
    D: ca.SX
    power: ca.SX
    node_output: Callable[[int], ca.SX]
    variables: list = field(default_factory=list)
    parameters: list = field(default_factory=list)
    rows: list = field(default_factory=list)

    @property
    def dt_h(self) -> float:
        """Step [h]."""
        return self.dt / 3600.0

    def variable(self, name: str, n: int, lb: BoundFn, ub: BoundFn) -> ca.SX:
        """Add ``n`` decision variables with per-solve bounds ``lb(ctx)``, ``ub(ctx)``."""
        sym = ca.SX.sym(name, n)
        self.variables.append((name, sym, lb, ub))
        return sym

    def parameter(self, name: str, n: int, value: BoundFn) -> ca.SX:
        """Add ``n`` parameters whose values are ``value(ctx)`` at each solve."""
        sym = ca.SX.sym(name, n)
        self.parameters.append((name, sym, value))
        return sym

    def row(self, group) -> None:
        """Add a group of constraint rows (see :class:`core.optimization.constraints.RowGroup`)."""
        self.rows.append(group)


@dataclass(frozen=True)
class ObjectiveTerm:
    """One term of the objective.

    name: label in the results (``energy``, ``cost``, ``demand:<name>``, ``peak``);
    build: ``Horizon -> SX`` scalar in problem units (kWh, $ or kW);
    to_base: factor from problem units to base units (J, $ or W).
    """

    name: str
    build: Callable[[Horizon], ca.SX]
    to_base: float
    unit: str


def energy() -> ObjectiveTerm:
    """Electric energy over the horizon: ``sum_k P_k dt`` [kWh in the problem, J reported]."""
    return ObjectiveTerm("energy", lambda h: ca.sum1(h.power) * h.dt_h, J_PER_KWH, "J")


def _price_kwh(ctx: SolveContext) -> np.ndarray:
    if "price" not in ctx.prices:
        raise OptimizationError(
            "a cost objective needs an energy price: pass prices={'price': Series [$/J]} "
            "or a 'price' column in the exogenous data"
        )
    return hold(ctx.prices["price"], ctx.intervals, "energy price 'price' [$/J]") * J_PER_KWH


def energy_cost() -> ObjectiveTerm:
    """Energy cost ``sum_k price_k P_k dt`` [$]; ``price`` [$/J] is a parameter of each solve."""

    def build(h: Horizon) -> ca.SX:
        price = h.parameter("price", h.N, _price_kwh)  # [$/kWh]
        return ca.dot(price, h.power) * h.dt_h

    return ObjectiveTerm("cost", build, 1.0, "$")


def demand_charge(charge) -> ObjectiveTerm:
    """Demand charge ``price * max_{k in window} P_k`` [$] (MPCPy's EnergyPlusDemandCostMin).

    charge: a :class:`core.exodata.DemandCharge` (``price`` [$/W], ``name``, ``active(index)``):
    a peak variable [kW] bounds the power of every interval whose start is active; its lower
    bound is the peak already reached this billing period
    (``SolveContext.peaks[name]`` [W]), so the optimiser pays only for raising it.
    """
    name = str(getattr(charge, "name", "") or "demand")
    price = float(charge.price) * W_PER_KW  # [$/kW]

    def build(h: Horizon) -> ca.SX:
        from core.optimization.constraints import RowGroup

        def lb_peak(ctx: SolveContext) -> np.ndarray:
            return np.array([float(ctx.peaks.get(name, 0.0)) / W_PER_KW])

        peak = h.variable(f"peak_{name}", 1, lb_peak, lambda ctx: np.array([np.inf]))

        def lb_rows(ctx: SolveContext) -> np.ndarray:
            mask = np.asarray(charge.active(ctx.intervals), dtype=bool)
            return np.where(mask, 0.0, -np.inf)

        h.row(
            RowGroup(
                label=f"demand window '{name}'",
                variable="PTot",
                kind="demand",
                expr=peak - h.power,
                nodes=list(range(h.N)),
                lb=lb_rows,
                ub=lambda ctx: np.full(h.N, np.inf),
                relaxable=False,
            )
        )
        return price * peak

    return ObjectiveTerm(f"demand:{name}", build, 1.0, "$")


def peak_power(tie_break: float = 1e-3) -> ObjectiveTerm:
    """Peak electric power over the horizon ``max_k P_k`` [kW in the problem, W reported].

    Many control sequences share the same peak; ``tie_break`` times the mean power [kW] is
    added so that among them the one using the least energy is chosen (at most ``tie_break``
    relative change of the objective).
    """

    def build(h: Horizon) -> ca.SX:
        from core.optimization.constraints import RowGroup

        peak = h.variable("peak", 1, lambda ctx: np.zeros(1), lambda ctx: np.full(1, np.inf))
        h.row(
            RowGroup(
                label="peak power",
                variable="PTot",
                kind="peak",
                expr=peak - h.power,
                nodes=list(range(h.N)),
                lb=lambda ctx: np.zeros(h.N),
                ub=lambda ctx: np.full(h.N, np.inf),
                relaxable=False,
            )
        )
        return peak + tie_break * ca.sum1(h.power) / h.N

    return ObjectiveTerm("peak", build, W_PER_KW, "W")


KINDS = PROBLEM_KINDS  # defined once, in core.kinds


def objective_terms(kind: str, demand_charges=()) -> list[ObjectiveTerm]:
    """The terms of a problem kind: ``energy``, ``cost``, ``cost_demand`` or ``peak``."""
    if kind == "energy":
        return [energy()]
    if kind == "cost":
        return [energy_cost()]
    if kind == "cost_demand":
        if not demand_charges:
            raise OptimizationError(
                "problem kind 'cost_demand' needs at least one DemandCharge (demand_charges=...)"
            )
        return [energy_cost(), *[demand_charge(c) for c in demand_charges]]
    if kind == "peak":
        return [peak_power()]
    raise OptimizationError(f"unknown problem kind '{kind}'; expected one of {list(KINDS)}")
