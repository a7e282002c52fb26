"""Heating and cooling plants of a zone: what they deliver and what electric power they draw.

A plant turns a control signal into thermal power into (heating) or out of (cooling) the zone
air, and draws electric power for it:

- ``ideal``: electric power = thermal power (a COP of 1);
- ``resistance`` (heating only): electric power = thermal power / ``efficiency``;
- ``heat_pump`` (a chiller when it cools): electric power = thermal power / COP, the COP a
  :class:`COPCurve` of the outdoor temperature (linear between the points of a table, held
  beyond its ends), optionally plus a term in the zone air temperature.

The outdoor temperature ``weaTDryBul`` is forecast data: ``P_el(t) = Q(t) * f(t)`` with the
known factor ``f(t) = 1 / COP(T_out(t))``, so the MPC stays a linear program whose power rows
have time-varying coefficients (:mod:`core.optimization.problem`). A zone term in the COP
depends on the zone air temperature, a decision of the optimiser: the problem would be
nonlinear, so the MPC evaluates it at the curve's ``zone_reference`` (the approximation is
stated in :data:`ZONE_TERM_NOTE`), while the model as a plant (simulation, KPIs) uses the
actual zone temperature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import ModelError

KINDS = ("ideal", "resistance", "heat_pump")
MODES = ("heating", "cooling")
MIN_COP = 0.1
"""[1] the lowest COP a curve gives (a zone term may not drive it to zero or below)."""
OUTDOOR = "weaTDryBul"
"""The disturbance a COP curve reads [K]."""
ZONE_TERM_NOTE = (
    "the COP's zone-temperature term makes the MPC problem nonlinear; the optimiser evaluates "
    "it at the curve's zone reference temperature (a linear approximation), the plant model "
    "at the actual zone temperature"
)


@dataclass(frozen=True)
class COPCurve:
    """``COP(T_out, T_zone) = table(T_out) + zone_slope * (T_zone - zone_reference)``.

    temperatures: outdoor temperatures of the table [K], strictly increasing; cops: the COP at
    each [1]; zone_slope: [1/K]; zone_reference: [K] (where the zone term is zero). The table is
    linear between its points and held beyond its ends; the result is at least
    :data:`MIN_COP`.
    """

    temperatures: tuple[float, ...]
    cops: tuple[float, ...]
    zone_slope: float = 0.0
    zone_reference: float = 293.15

    def __post_init__(self) -> None:
        t = np.asarray(self.temperatures, dtype=float)
        c = np.asarray(self.cops, dtype=float)
        if t.size == 0 or t.size != c.size:
            raise ModelError(
                f"a COP curve needs as many temperatures as COP values, at least one; found "
                f"{t.size} temperatures and {c.size} COPs"
            )
        if np.any(np.diff(t) <= 0):
            raise ModelError(
                f"COP curve: the outdoor temperatures must be strictly increasing, found "
                f"{list(t)} K"
            )
        if not np.all(np.isfinite(c)) or np.any(c <= 0):
            raise ModelError(f"COP curve: every COP must be a positive number, found {list(c)}")

    @property
    def linear(self) -> bool:
        """True when the COP depends on forecast data only (no zone term): the MPC is exact."""
        return self.zone_slope == 0.0

    def cop(self, t_out, t_zone=None) -> np.ndarray:
        """COP [1] at outdoor temperatures ``t_out`` [K] (and zone temperatures ``t_zone`` [K];
        None: the zone term at the reference, i.e. zero)."""
        out = np.interp(np.asarray(t_out, dtype=float), self.temperatures, self.cops)
        if t_zone is not None and self.zone_slope:
            out = out + self.zone_slope * (np.asarray(t_zone, dtype=float) - self.zone_reference)
        return np.maximum(out, MIN_COP)

    def factor(self, t_out, t_zone=None) -> np.ndarray:
        """Electric power per thermal power ``1 / COP`` [1]."""
        return 1.0 / self.cop(t_out, t_zone)


@dataclass(frozen=True)
class Plant:
    """One heating or cooling plant of a zone.

    kind: ``ideal``, ``resistance`` or ``heat_pump``; capacity: thermal power at full signal
    [W] (None: the template's guess from the floor area); efficiency: share of the electric
    power that becomes heat [1] (``resistance``); curve: the :class:`COPCurve`
    (``heat_pump``).
    """

    kind: str = "ideal"
    capacity: float | None = None
    efficiency: float = 1.0
    curve: COPCurve | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ModelError(f"a plant's kind must be one of {KINDS}, found '{self.kind}'")
        if self.kind == "heat_pump" and self.curve is None:
            raise ModelError("a heat_pump plant needs a COP curve")
        if self.kind != "heat_pump" and self.curve is not None:
            raise ModelError(f"a COP curve is for a heat_pump plant, not '{self.kind}'")
        if not 0 < self.efficiency <= 1:
            raise ModelError(f"a plant's efficiency must be in (0, 1], found {self.efficiency}")
        if self.capacity is not None and not self.capacity > 0:
            raise ModelError(f"a plant's capacity must be positive [W], found {self.capacity}")

    @property
    def constant_factor(self) -> float | None:
        """Electric per thermal power when it is a constant (ideal, resistance) [1]; None for
        a heat pump (it depends on the outdoor temperature)."""
        if self.kind == "heat_pump":
            return None
        return 1.0 / self.efficiency


def cop_curve(points, unit: str = "degC", zone_slope=None, zone_reference=None,
              default_reference: float = 293.15) -> COPCurve:  # fmt: skip
    """A :class:`COPCurve` from a table of ``(outdoor temperature in unit, COP)`` pairs
    (the Scenario's ``COPSpec``); ``zone_reference`` in ``unit`` (None: ``default_reference``
    [K])."""
    from core.units import convert

    temps = tuple(float(convert(float(t), unit, "K")) for t, _ in points)
    ref = default_reference if zone_reference is None else float(convert(zone_reference, unit, "K"))
    return COPCurve(temps, tuple(float(c) for _, c in points), float(zone_slope or 0.0), ref)


def plant_factors(model, D: np.ndarray, X: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """``{power output: 1 / COP per row}`` of the model's heat-pump powers.

    D: disturbances (n, nd) in the model's order [base units]; X: states (n, nx) for the zone
    term (None: at the curve's reference).
    """
    out = {}
    curves = model.network.power_curves
    if not curves:
        return out
    dist = list(model.disturbances)
    if OUTDOOR not in dist:
        raise ModelError(
            f"a COP curve needs the outdoor temperature {OUTDOOR}, which the model does not read"
        )
    t_out = np.asarray(D, dtype=float)[:, dist.index(OUTDOOR)]
    for name, (curve, zone) in curves.items():
        t_zone = None
        if X is not None and not curve.linear:
            t_zone = np.asarray(X, dtype=float)[:, list(model.states).index(f"TZon_{zone}")]
        out[name] = curve.factor(t_out, t_zone)
    return out


def electric_outputs(model, Y: np.ndarray, D: np.ndarray, X: np.ndarray | None = None):
    """The outputs ``Y`` (n, ny) of :meth:`RCModel.linear` with the heat-pump powers made
    electric (times ``1 / COP``) and ``PTot`` their new sum; ``Y`` itself when there are none."""
    factors = plant_factors(model, D, X)
    if not factors:
        return Y
    Y = np.array(Y, dtype=float, copy=True)
    outputs = list(model.outputs)
    for name, f in factors.items():
        Y[:, outputs.index(name)] *= f
    if "PTot" in outputs:
        powers = [outputs.index(p) for p in model.power_outputs if p != "PTot"]
        Y[:, outputs.index("PTot")] = Y[:, powers].sum(axis=1)
    return Y


__all__ = [
    "KINDS",
    "MIN_COP",
    "MODES",
    "OUTDOOR",
    "ZONE_TERM_NOTE",
    "COPCurve",
    "Plant",
    "cop_curve",
    "electric_outputs",
    "plant_factors",
]
