"""Objective terms of the optimal control problem.

Each factory (:func:`energy`, :func:`energy_cost`, :func:`demand_charge`, :func:`peak_power`)
returns an :class:`ObjectiveTerm`; the problem builder only adds them up. A term is linear:
``build(horizon)`` returns pieces ``(rows, weights)``, an :class:`Affine` map of the horizon
and the weight of each of its rows (an array, or a function of the :class:`SolveContext` for
prices), and the term is ``sum weights . rows``. Inside the problem, power is in kW and time in
hours, so the energy terms are in kWh, the cost terms in $ and the peak term in kW;
:attr:`ObjectiveTerm.to_base` converts a term back to base units (J, $, W).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from core.errors import OptimizationError
from core.kinds import PROBLEM_KINDS
from core.optimization.constraints import RowGroup
from core.optimization.horizon import Horizon, SolveContext
from core.optimization.series import hold_fast as hold

J_PER_KWH = 3.6e6
W_PER_KW = 1000.0

Piece = tuple  # (Affine rows, weights: ndarray or Callable[[SolveContext], ndarray])


@dataclass(frozen=True)
class ObjectiveTerm:
    """One term of the objective.

    name: label in the results (``energy``, ``cost``, ``demand:<name>``, ``peak``);
    build: ``Horizon -> [(Affine, weights)]``, the term ``sum weights . rows`` in problem units
    (kWh, $ or kW); to_base: factor from problem units to base units (J, $ or W).
    """

    name: str
    build: Callable[[Horizon], list]
    to_base: float
    unit: str


def energy() -> ObjectiveTerm:
    """Electric energy over the horizon: ``sum_k P_k dt`` [kWh in the problem, J reported]."""
    return ObjectiveTerm(
        "energy", lambda h: [(h.power, np.full(h.N, h.dt_h))], J_PER_KWH, "J"
    )


def _price_kwh(ctx: SolveContext) -> np.ndarray:
    held = ctx.held.get("price")
    if held is not None:  # read from the forecast frame's array at the intervals
        return held * J_PER_KWH
    if "price" not in ctx.prices:
        raise OptimizationError(
            "a cost objective needs an energy price: pass prices={'price': Series [$/J]} "
            "or a 'price' column in the exogenous data"
        )
    return hold(ctx.prices["price"], ctx.interval_ns, "energy price 'price' [$/J]") * J_PER_KWH


def energy_cost() -> ObjectiveTerm:
    """Energy cost ``sum_k price_k P_k dt`` [$]; ``price`` [$/J] is a parameter of each solve."""

    def build(h: Horizon) -> list:
        dt_h = h.dt_h
        return [(h.power, lambda ctx: _price_kwh(ctx) * dt_h)]  # [$/kWh] * [h]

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

    def build(h: Horizon) -> list:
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
                expr=peak.rows([0] * h.N) - h.power,
                nodes=list(range(h.N)),
                lb=lb_rows,
                ub=lambda ctx: np.full(h.N, np.inf),
                relaxable=False,
            )
        )
        return [(peak, np.array([price]))]

    return ObjectiveTerm(f"demand:{name}", build, 1.0, "$")


def peak_power(tie_break: float = 1e-3) -> ObjectiveTerm:
    """Peak electric power over the horizon ``max_k P_k`` [kW in the problem, W reported].

    Many control sequences share the same peak; ``tie_break`` times the mean power [kW] is
    added so that among them the one using the least energy is chosen (at most ``tie_break``
    relative change of the objective).
    """

    def build(h: Horizon) -> list:
        peak = h.variable("peak", 1, lambda ctx: np.zeros(1), lambda ctx: np.full(1, np.inf))
        h.row(
            RowGroup(
                label="peak power",
                variable="PTot",
                kind="peak",
                expr=peak.rows([0] * h.N) - h.power,
                nodes=list(range(h.N)),
                lb=lambda ctx: np.zeros(h.N),
                ub=lambda ctx: np.full(h.N, np.inf),
                relaxable=False,
            )
        )
        return [(peak, np.ones(1)), (h.power, np.full(h.N, tie_break / h.N))]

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
