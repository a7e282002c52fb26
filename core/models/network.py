"""Declarative RC networks and their casadi ODE ``xdot = f(x, u, d, p)``.

Conventions
-----------
- A :class:`Node` is a thermal capacitance [J/K]; its temperature [K] is a state named from the
  glossary (``TZon_<z>`` zone air, ``TMas_<z>`` interior mass, ``TWal_<z>`` wall layer).
- A :class:`Link` is a resistance [K/W] between two ends. An end is a node or a disturbance
  (e.g. outdoor air ``weaTDryBul``; a ground temperature comes as a disturbance column too), so
  the model stays linear in (x, u, d) with no constant term.
- A :class:`Gain` is a heat input [W] into a node: ``scale * prod(p[factors]) * signal``, where the
  signal is a control (``conHea_<z>`` 0..1 or ``QHea_<z>`` [W]) or a disturbance (``intConGai_<z>``
  [W], ``weaHGloWes`` [W/m2] times an aperture ``aSol_<z>`` [m2]...).
- A :class:`PowerOutput` is an electric power output [W]: ``prod(p[factors]) * signal``, e.g.
  ``PHea_<z> = QHeaMax_<z> * conHea_<z>``. ``PTot`` is the sum of all power outputs. A power
  with a COP ``curve`` (a heat pump, :mod:`core.models.plants`) is that expression (the thermal
  power) divided by ``COP(weaTDryBul(t))``: the linear rows of the model give it at COP 1 and
  :func:`core.models.plants.electric_outputs` applies the known time-varying factor.
- Outputs are the zone air temperatures (nodes named ``TZon_*``), then the powers, then ``PTot``.
- Every parameter name that the network mentions must be a row of the parameter table.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from core.errors import ModelError


@dataclass(frozen=True)
class Node:
    """A thermal capacitance.

    name: state name, the node temperature [K]; capacitance: parameter name [J/K].
    """

    name: str
    capacitance: str


@dataclass(frozen=True)
class Link:
    """A thermal resistance ``resistance`` [K/W] (parameter name) between ends ``a`` and ``b``."""

    a: str
    b: str
    resistance: str


@dataclass(frozen=True)
class Gain:
    """Heat into ``node`` [W] = ``scale * prod(p[f] for f in factors) * signal``."""

    node: str
    signal: str
    factors: tuple[str, ...] = ()
    scale: float = 1.0


@dataclass(frozen=True)
class PowerOutput:
    """Electric power output ``name`` [W] = ``prod(p[f] for f in factors) * signal``."""

    name: str
    signal: str
    factors: tuple[str, ...] = ()
    curve: object | None = None
    """A :class:`core.models.plants.COPCurve`: the power is ``prod * signal / COP(t)``."""
    zone: str | None = None
    """The zone whose air temperature a COP's zone term reads."""


@dataclass(frozen=True)
class Network:
    """An RC network: nodes, links, heat gains, controls and electric power outputs.

    controls: names of the signals the controller sets, with their bounds ``(lo, hi)``
    (e.g. ``{"conHea_z1": (0.0, 1.0)}``). Every other signal or link end that is neither a node
    nor a parameter is a disturbance.
    """

    nodes: tuple[Node, ...]
    links: tuple[Link, ...]
    gains: tuple[Gain, ...] = ()
    controls: tuple[tuple[str, tuple[float, float]], ...] = ()
    powers: tuple[PowerOutput, ...] = ()
    name: str = "rc"
    total_power: bool = field(default=True)

    @property
    def states(self) -> tuple[str, ...]:
        return tuple(n.name for n in self.nodes)

    @property
    def control_names(self) -> tuple[str, ...]:
        return tuple(c for c, _ in self.controls)

    @property
    def power_curves(self) -> dict:
        """``{power output: (COPCurve, zone)}`` of the powers drawn by heat pumps."""
        return {pw.name: (pw.curve, pw.zone) for pw in self.powers if pw.curve is not None}


def network_parameters(net: Network) -> tuple[str, ...]:
    """Every parameter name the network mentions, in first-mention order."""
    names: list[str] = []
    for n in net.nodes:
        names.append(n.capacitance)
    for link in net.links:
        names.append(link.resistance)
    for g in net.gains:
        names.extend(g.factors)
    for pw in net.powers:
        names.extend(pw.factors)
    return tuple(dict.fromkeys(names))


def network_disturbances(net: Network, parameter_names: tuple[str, ...]) -> tuple[str, ...]:
    """Disturbance names: link ends and gain signals that are neither nodes, params nor controls."""
    known = set(net.states) | set(parameter_names) | set(net.control_names)
    found: list[str] = []
    for link in net.links:
        found.extend(e for e in (link.a, link.b) if e not in known)
    for g in net.gains:
        if g.signal not in known:
            found.append(g.signal)
    for pw in net.powers:
        if pw.signal not in known:
            found.append(pw.signal)
    return tuple(dict.fromkeys(found))


def check_network(net: Network, parameter_names: tuple[str, ...]) -> None:
    """Raise :class:`ModelError` if the network is ill-defined for the given parameter names."""
    states = net.states
    if not states:
        raise ModelError(f"network '{net.name}' has no nodes")
    if len(set(states)) != len(states):
        raise ModelError(f"network '{net.name}' has duplicate node names: {list(states)}")
    missing = [n for n in network_parameters(net) if n not in parameter_names]
    if missing:
        raise ModelError(
            f"network '{net.name}' mentions parameters missing from the parameter table: {missing}"
        )
    for g in net.gains:
        if g.node not in states:
            raise ModelError(f"gain of '{g.signal}' goes into unknown node '{g.node}'")
    for link in net.links:
        if link.a == link.b:
            raise ModelError(f"link '{link.resistance}' connects '{link.a}' to itself")
        if link.a not in states and link.b not in states:
            raise ModelError(
                f"link '{link.resistance}' joins '{link.a}' and '{link.b}'; neither is a node"
            )
        for end in (link.a, link.b):
            if end in parameter_names:
                raise ModelError(
                    f"link '{link.resistance}' ends at parameter '{end}'; a boundary temperature "
                    "must be a node or a disturbance (give it as an exogenous column)"
                )
    for pw in net.powers:
        if pw.curve is not None and pw.signal not in net.control_names:
            raise ModelError(
                f"power '{pw.name}' has a COP curve, so its signal must be a control; "
                f"'{pw.signal}' is not"
            )
        if pw.curve is not None and not pw.curve.linear and f"TZon_{pw.zone}" not in states:
            raise ModelError(
                f"power '{pw.name}': the COP's zone term reads TZon_{pw.zone}, not a node"
            )
    for c, (lo, hi) in net.controls:
        if not lo <= hi:
            raise ModelError(f"control '{c}' has bounds ({lo}, {hi}); expected lo <= hi")


def build_symbolic(net: Network, parameter_names: tuple[str, ...]) -> dict:
    """Build the SX expressions of the network.

    Returns a dict with SX symbols ``x, u, d, p``, expressions ``xdot`` [K/s] and ``y``, and the
    name tuples ``states, controls, disturbances, outputs, power_outputs``.
    """
    check_network(net, parameter_names)
    states = net.states
    controls = net.control_names
    disturbances = network_disturbances(net, parameter_names)
    x = ca.SX.sym("x", len(states))
    u = ca.SX.sym("u", len(controls))
    d = ca.SX.sym("d", len(disturbances))
    p = ca.SX.sym("p", len(parameter_names))
    sym: dict[str, ca.SX] = {}
    sym.update({n: x[i] for i, n in enumerate(states)})
    sym.update({n: u[i] for i, n in enumerate(controls)})
    sym.update({n: d[i] for i, n in enumerate(disturbances)})
    sym.update({n: p[i] for i, n in enumerate(parameter_names)})

    def prod(factors: tuple[str, ...]) -> ca.SX:
        out = ca.SX(1.0)
        for f in factors:
            out = out * sym[f]
        return out

    heat = {n: ca.SX(0.0) for n in states}
    for link in net.links:
        flow = (sym[link.b] - sym[link.a]) / sym[link.resistance]  # [W] from b into a
        if link.a in heat:
            heat[link.a] = heat[link.a] + flow
        if link.b in heat:
            heat[link.b] = heat[link.b] - flow
    for g in net.gains:
        heat[g.node] = heat[g.node] + g.scale * prod(g.factors) * sym[g.signal]
    xdot = ca.vertcat(*[heat[n.name] / sym[n.capacitance] for n in net.nodes])

    zone_temps = [n for n in states if n.startswith("TZon_")]
    y_names = list(zone_temps)
    y_exprs = [sym[n] for n in zone_temps]
    power_names = []
    total = ca.SX(0.0)
    for pw in net.powers:
        e = prod(pw.factors) * sym[pw.signal]
        power_names.append(pw.name)
        y_names.append(pw.name)
        y_exprs.append(e)
        total = total + e
    if net.powers and net.total_power:
        power_names.append("PTot")
        y_names.append("PTot")
        y_exprs.append(total)
    return {
        "x": x,
        "u": u,
        "d": d,
        "p": p,
        "xdot": xdot,
        "y": ca.vertcat(*y_exprs) if y_exprs else ca.SX(0, 1),
        "states": states,
        "controls": controls,
        "disturbances": disturbances,
        "outputs": tuple(y_names),
        "power_outputs": tuple(power_names),
    }
