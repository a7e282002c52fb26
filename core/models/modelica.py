"""Modelica (explicit ODE subset) to the casadi form the RC models use, with ``rumoca``.

``rumoca`` (optional dependency) compiles a Modelica model whose equations are explicit
``der(x) = ...`` to a casadi ``SXFunction rhs(t, x, u, p) -> xdot``. :func:`modelica_ode`
re-wraps it as ``f(x, u, d, p) -> xdot`` with the Modelica inputs split into controls ``u`` and
disturbances ``d`` by name, the same signature as :attr:`RCModel.f`, so a hand-written ``.mo``
can be checked against (or used beside) a template. Algebraic output equations are not
supported by rumoca's casadi target (it reports ``residual_equations``): keep outputs out of
the ``.mo`` and compute them from the states.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import pandas as pd

from core.errors import ModelError
from core.models.rcmodel import parameter_table


@dataclass(frozen=True, eq=False)
class ModelicaODE:
    """f: ``casadi.Function(x, u, d, p) -> xdot``; names of states, controls, disturbances;
    parameters: a parameter table with the Modelica defaults (bounds 1/20 .. 20x, unit ``1``
    unless given)."""

    f: ca.Function
    states: tuple[str, ...]
    controls: tuple[str, ...]
    disturbances: tuple[str, ...]
    parameters: pd.DataFrame


def modelica_ode(
    source: str | Path,
    model: str | None = None,
    controls: Sequence[str] = (),
    units: dict[str, str] | None = None,
) -> ModelicaODE:
    """Compile Modelica ``source`` (text, or a path to a ``.mo`` file) with rumoca.

    model: the class to compile (default: the only one); controls: Modelica inputs that are
    controls (the others are disturbances); units: parameter name -> unit for the table.
    Raises :class:`ModelError` when rumoca is missing or the model is outside the explicit-ODE
    subset.
    """
    try:
        import rumoca
    except ImportError:
        raise ModelError(
            "Modelica import needs the optional package 'rumoca' (pip install rumoca)"
        ) from None
    session = rumoca.Session()
    try:
        if isinstance(source, Path) or (isinstance(source, str) and source.endswith(".mo")):
            compiled = session.load(Path(source), model=model)
        else:
            compiled = session.loads(source, model=model)
        export = compiled.to_casadi()
    except Exception as err:  # rumoca raises its own error types and RuntimeError
        raise ModelError(f"rumoca could not compile the Modelica model: {err}") from None
    inputs = list(export.input_names)
    unknown = [c for c in controls if c not in inputs]
    if unknown:
        raise ModelError(f"controls {unknown} are not inputs of the Modelica model ({inputs})")
    ctrl = [c for c in inputs if c in controls]
    dist = [c for c in inputs if c not in controls]
    x = ca.SX.sym("x", export.n_states)
    u = ca.SX.sym("u", len(ctrl))
    d = ca.SX.sym("d", len(dist))
    p = ca.SX.sym("p", export.n_parameters)
    by_name = {**{c: u[i] for i, c in enumerate(ctrl)}, **{c: d[i] for i, c in enumerate(dist)}}
    u_all = ca.vertcat(*[by_name[n] for n in inputs]) if inputs else ca.SX(0, 1)
    xdot = export.rhs(0.0, x, u_all, p)
    f = ca.Function("f", [x, u, d, p], [xdot], ["x", "u", "d", "p"], ["xdot"])
    units = units or {}
    rows = []
    for name, value in zip(export.parameter_names, export.default_parameters, strict=True):
        if value is None:
            raise ModelError(f"Modelica parameter '{name}' has no default value")
        v = float(value)
        lo, hi = (v / 20, v * 20) if v > 0 else (v * 20, v / 20) if v < 0 else (0.0, 0.0)
        rows.append((name, v > 0, v, lo, hi, units.get(name, "1")))
    return ModelicaODE(
        f, tuple(export.state_names), tuple(ctrl), tuple(dist), parameter_table(rows)
    )
