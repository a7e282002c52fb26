"""Write an RC template as a flat Modelica model (and its parameter table as MPCPy CSV).

``to_modelica(model, name)`` gives the ``.mo`` text of an :class:`RCModel` built from a
network: one ``parameter Real`` per table row (value, unit, description), one ``input Real``
per control (with its bounds) and disturbance, one state per node with
``C der(T) = sum of the flows in + gains``, one ``output Real`` per power output. Reading it
back with :func:`core.models.modelica_model.modelica_model` gives the same model (the sample
building's ``sample_data/models/lbnl71t.mo`` is made so). ``PTot`` is left to the reader (it
sums the power outputs).
"""

from __future__ import annotations

import math

from core.errors import ModelError
from core.models.rcmodel import RCModel


def _number(value: float) -> str:
    if not math.isfinite(value):
        raise ModelError(f"cannot write the non-finite value {value} in Modelica")
    return repr(float(value))


def _product(factors: tuple[str, ...], signal: str, scale: float = 1.0) -> str:
    terms = ([] if scale == 1.0 else [_number(scale)]) + list(factors) + [signal]
    return "*".join(terms)


def to_modelica(model: RCModel, name: str = "Building", start: float = 293.15) -> str:
    """The ``.mo`` text of a network-built ``model`` (class ``name``; states start at
    ``start`` [K])."""
    net = model.network
    if not net.nodes:
        raise ModelError("only network-built RC models can be written as Modelica")
    lines = [f'model {name} "{net.name} RC network written by MPC Studio"']
    for pname, row in model.parameters.iterrows():
        desc = model.descriptions.get(pname, "").replace('"', "'")
        lines.append(
            f'  parameter Real {pname}(unit="{row["Unit"]}") = {_number(row["Value"])} "{desc}";'
        )
    for c, (lo, hi) in net.controls:
        mods = [f"min={_number(lo)}"] + ([f"max={_number(hi)}"] if math.isfinite(hi) else [])
        lines.append(f"  input Real {c}({', '.join(mods)});")
    for dname in model.disturbances:
        lines.append(f"  input Real {dname};")
    for node in net.nodes:
        lines.append(f"  Real {node.name}(start={_number(start)});")
    for pw in net.powers:
        lines.append(f"  output Real {pw.name};")
    lines.append("equation")
    for node in net.nodes:
        terms = []
        for link in net.links:
            if link.a == node.name:
                terms.append(f"({link.b} - {node.name})/{link.resistance}")
            elif link.b == node.name:
                terms.append(f"({link.a} - {node.name})/{link.resistance}")
        for g in net.gains:
            if g.node == node.name:
                terms.append(_product(g.factors, g.signal, g.scale))
        body = "\n      + ".join(terms) if terms else "0"
        lines.append(f"  der({node.name}) = (\n      {body}) / {node.capacitance};")
    for pw in net.powers:
        lines.append(f"  {pw.name} = {_product(pw.factors, pw.signal)};")
    lines.append(f"end {name};")
    return "\n".join(lines) + "\n"
