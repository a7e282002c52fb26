"""A user's Modelica model as a model like any template (:class:`ModelicaModel`).

``modelica_model(source, parameters=None, mapping=None)`` scans the ``.mo``
(:mod:`core.models.modelica_source`: the supported subset, errors naming the line), compiles it
with rumoca to casadi, substitutes the algebraic equations (outputs and helper variables) and
wires its names to the glossary: a Modelica name that is a glossary name (``TZon_z1``,
``conHea_z1``, ``weaTDryBul``) is used as is, any other goes through ``mapping`` ({Modelica
name: glossary name}). Inputs whose glossary kind is ``control`` (``conHea_<z>``, ``QHea_<z>``,
...) are the controls (bounds: the input's ``min``/``max`` modifiers, else the glossary's), the
other inputs are disturbances. Outputs: the zone air temperature states ``TZon_<z>``, then the
declared ``output`` variables in declaration order, then ``PTot`` (the sum of the power
outputs) when the model has power outputs but no ``PTot``.

The class is an :class:`~core.models.rcmodel.RCModel` (same ``f``, ``h``, names, parameter
table, ``with_parameters``, ``linear``, ``discretize_foh``, ``step_function``...), so a linear
Modelica model goes wherever a template goes: estimation, validation, the Kalman filter, the LP
of :class:`core.optimization.Problem`, the closed loop. :attr:`ModelicaModel.is_linear` checks
symbolically that the Jacobians of ``f`` and ``h`` wrt ``x, u, d`` do not depend on ``x, u, d``
and that there is no constant term; a nonlinear model refuses ``linear`` (there is no exact
discretisation) and goes through :mod:`core.optimization.nlp` (IPOPT) and
:func:`core.models.modelica_fit.estimate_nonlinear` instead.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from core.errors import DataError, ModelError
from core.models.modelica_source import ModelicaSource, locate, scan
from core.models.network import Network
from core.models.rcmodel import RCModel, _check_table, parameter_table
from core.variables import lookup

CONTROL_KIND = "control"


@dataclass(frozen=True, eq=False)
class CompiledModelica:
    """The casadi form of a scanned model, in Modelica names.

    ``x`` (states), ``u`` (inputs), ``p`` (parameters) SX symbols in rumoca's orders;
    ``xdot`` [per s] and ``algebraic`` ({alias: expression}) in those symbols, aliases
    substituted."""

    source: ModelicaSource
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    parameter_names: tuple[str, ...]
    defaults: tuple[float | None, ...]
    x: ca.SX
    u: ca.SX
    p: ca.SX
    xdot: ca.SX
    algebraic: dict[str, ca.SX]


def _compile(source: ModelicaSource, roots: tuple[str, ...] = ()) -> CompiledModelica:
    try:
        import rumoca
    except ImportError:  # pragma: no cover - rumoca is a core dependency
        raise ModelError("Modelica models need the package 'rumoca' (pip install rumoca)") from None
    session = rumoca.Session(roots=list(roots)) if roots else rumoca.Session()
    try:
        export = session.loads(source.rewritten, model=source.name).to_casadi()
    except Exception as err:  # rumoca raises its own error types and RuntimeError
        text = " ".join(str(err).split())
        line = locate(source, text)
        raise ModelError(
            f"{source.where(line)}: rumoca could not compile the model: {text[:400]}"
        ) from None
    names = tuple(export.state_names)
    aliases = [n for n in names if n in source.aliases]
    states = tuple(n for n in names if n not in source.aliases)
    x = ca.SX.sym("x", len(states))
    a = ca.SX.sym("a", len(aliases))
    u = ca.SX.sym("u", export.n_inputs)
    p = ca.SX.sym("p", export.n_parameters)
    by_name = {**{n: x[i] for i, n in enumerate(states)}, **{n: a[i] for i, n in enumerate(aliases)}}
    rhs = export.rhs(0.0, ca.vertcat(*[by_name[n] for n in names]), u, p)
    rhs = ca.vertcat(*[rhs[i] for i in range(rhs.shape[0])]) if names else ca.SX(0, 1)
    exprs = {n: rhs[i] for i, n in enumerate(names)}
    alg = ca.vertcat(*[exprs[n] for n in aliases]) if aliases else ca.SX(0, 1)
    for _ in range(len(aliases) + 1):
        if not aliases or not ca.depends_on(alg, a):
            break
        alg = ca.substitute(alg, a, alg)
    else:
        loop = [n for i, n in enumerate(aliases) if ca.depends_on(alg[i], a)]
        raise ModelError(
            f"{source.where(source.line_of(loop[0]))}: the equations of {', '.join(loop)} form an "
            "algebraic loop; only explicit chains of equations are supported"
        )
    xdot = ca.vertcat(*[exprs[n] for n in states]) if states else ca.SX(0, 1)
    if aliases:
        xdot = ca.substitute(xdot, a, alg)
    algebraic = {n: alg[i] for i, n in enumerate(aliases)}
    if not states:
        raise ModelError(f"{source.file}: model '{source.name}' has no state (no der(x) = ...)")
    return CompiledModelica(
        source,
        states,
        tuple(export.input_names),
        tuple(export.parameter_names),
        tuple(export.default_parameters),
        x,
        u,
        p,
        xdot,
        algebraic,
    )


def _bounds(source: ModelicaSource, name: str, glossary: str) -> tuple[float, float]:
    """``(lo, hi)`` of a control input: its ``min``/``max`` modifiers, else the glossary's."""
    decl = source.declarations[name]
    entry = lookup(glossary)
    bounds = {
        "min": entry.minimum if entry.minimum is not None else -np.inf,
        "max": entry.maximum if entry.maximum is not None else np.inf,
    }
    for key in ("min", "max"):
        text = decl.modifiers.get(key)
        if text is None:
            continue
        try:
            bounds[key] = float(text)
        except ValueError:
            raise ModelError(
                f"{source.where(decl.line)}: the {key} of input '{name}' must be a number, "
                f"found '{text}'"
            ) from None
    lo, hi = float(bounds["min"]), float(bounds["max"])
    if not lo <= hi:
        raise ModelError(
            f"{source.where(decl.line)}: input '{name}' has min {lo:g} above max {hi:g}"
        )
    return lo, hi


def _glossary_name(source: ModelicaSource, name: str, mapping: Mapping[str, str], what: str) -> str:
    target = mapping.get(name, name)
    try:
        lookup(target)
    except DataError:
        line = source.line_of(name)
        how = f"mapped to '{target}', which" if name in mapping else "which"
        raise ModelError(
            f"{source.where(line)}: the {what} '{name}' is not wired to the glossary ({how} is "
            "no glossary name such as TZon_<zone>, conHea_<zone>, weaTDryBul, PHea_<zone>); "
            "rename it in the .mo or map it"
        ) from None
    return target


@dataclass(frozen=True, eq=False)
class ModelicaModel(RCModel):
    """A compiled Modelica model with the :class:`RCModel` interface.

    compiled: the casadi form (:func:`_compile`); wiring: {Modelica name: glossary name} for
    every name that is renamed. ``network`` holds only the control bounds (no nodes: the
    equations come from the ``.mo``)."""

    compiled: CompiledModelica | None = None
    wiring: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        comp = self.compiled
        if comp is None:
            raise ModelError("a ModelicaModel needs its compiled model (use modelica_model)")
        table = _check_table(self.parameters)
        if set(table.index) != set(comp.parameter_names):
            extra = sorted(set(table.index) - set(comp.parameter_names))
            missing = sorted(set(comp.parameter_names) - set(table.index))
            raise ModelError(
                f"the parameter table does not match the parameters of {comp.source.file}: "
                f"unknown {extra}, missing {missing}"
            )
        object.__setattr__(self, "parameters", table)
        src = comp.source
        wiring = dict(self.wiring)
        states = tuple(wiring.get(s, s) for s in comp.states)
        controls_idx, dist_idx = [], []
        for i, name in enumerate(comp.inputs):
            target = wiring.get(name, name)
            (controls_idx if lookup(target).kind == CONTROL_KIND else dist_idx).append(i)
        controls = tuple(wiring.get(comp.inputs[i], comp.inputs[i]) for i in controls_idx)
        disturbances = tuple(wiring.get(comp.inputs[i], comp.inputs[i]) for i in dist_idx)
        x = ca.SX.sym("x", len(states))
        u = ca.SX.sym("u", len(controls))
        d = ca.SX.sym("d", len(disturbances))
        p = ca.SX.sym("p", len(table))
        u_all = [None] * len(comp.inputs)
        for k, i in enumerate(controls_idx):
            u_all[i] = u[k]
        for k, i in enumerate(dist_idx):
            u_all[i] = d[k]
        names = list(table.index)
        p_all = ca.vertcat(*[p[names.index(n)] for n in comp.parameter_names]) if names else p
        old = [comp.x, comp.u, comp.p]
        new = [x, ca.vertcat(*u_all) if u_all else ca.SX(0, 1), p_all]
        xdot = ca.substitute([comp.xdot], old, new)[0]
        y_names = [s for s in states if s.startswith("TZon_")]
        y_exprs = [x[states.index(s)] for s in y_names]
        declared = [n for n, dcl in src.declarations.items() if dcl.is_output]
        for n in declared:
            target = wiring.get(n, n)
            if target in y_names:
                raise ModelError(f"{src.where(src.line_of(n))}: output '{target}' is given twice")
            y_names.append(target)
            y_exprs.append(ca.substitute([comp.algebraic[n]], old, new)[0])
        powers = [n for n in y_names if lookup(n).quantity == "power" and n.startswith("P")]
        if powers and "PTot" not in y_names:
            y_names.append("PTot")
            y_exprs.append(sum((y_exprs[y_names.index(n)] for n in powers), ca.SX(0.0)))
            powers.append("PTot")
        y = ca.vertcat(*y_exprs) if y_exprs else ca.SX(0, 1)
        sym = {
            "x": x,
            "u": u,
            "d": d,
            "p": p,
            "xdot": xdot,
            "y": y,
            "states": states,
            "controls": controls,
            "disturbances": disturbances,
            "outputs": tuple(y_names),
            "power_outputs": tuple(powers),
        }
        object.__setattr__(self, "_sym", sym)
        args, argn = [x, u, d, p], ["x", "u", "d", "p"]
        object.__setattr__(self, "f", ca.Function("f", args, [xdot], argn, ["xdot"]))
        object.__setattr__(self, "h", ca.Function("h", args, [y], argn, ["y"]))
        object.__setattr__(self, "_linear", _is_linear(sym, self.p))

    @property
    def is_linear(self) -> bool:
        """True when ``f`` and ``h`` are linear in ``(x, u, d)`` with no constant term (checked
        on the casadi expressions: Jacobians free of x, u, d; f and h zero at x = u = d = 0)."""
        return self._linear

    @property
    def path(self) -> str:
        """``"lp"`` (exact discretisation, HiGHS) or ``"nlp"`` (IPOPT)."""
        return "lp" if self._linear else "nlp"

    @property
    def start_values(self) -> dict[str, float]:
        """``{state: start [K]}`` from the ``start`` modifiers that are numbers."""
        out = {}
        src = self.compiled.source
        for s in self.compiled.states:
            text = src.declarations[s].modifiers.get("start")
            try:
                out[self.wiring.get(s, s)] = float(text)
            except (TypeError, ValueError):
                continue
        return out

    def linear(self, p=None):
        if not self._linear:
            raise ModelError(
                f"the Modelica model {self.compiled.source.name} is nonlinear in its states or "
                "inputs: it has no (A, B, E, C, D, F); it runs through the NLP path (IPOPT)"
            )
        return super().linear(p)

    def wiring_table(self) -> pd.DataFrame:
        """One row per Modelica name: ``Modelica``, ``Role`` (state, control, disturbance,
        output, parameter), ``Glossary`` name, ``Line``, ``Description`` (for the wizard)."""
        src = self.compiled.source
        rows = []
        controls = set(self.controls)
        for n, decl in src.declarations.items():
            target = self.wiring.get(n, n)
            if decl.is_parameter:
                role = "parameter"
            elif decl.is_input:
                role = "control" if target in controls else "disturbance"
            elif n in self.compiled.states:
                role = "state"
            elif decl.is_output:
                role = "output"
            else:
                role = "variable"
            rows.append(
                {
                    "Modelica": n,
                    "Role": role,
                    "Glossary": "" if role in ("parameter", "variable") else target,
                    "Line": decl.line,
                    "Description": decl.description,
                }
            )
        return pd.DataFrame(rows)


def _is_linear(sym: dict, p_values: np.ndarray) -> bool:
    xud = ca.vertcat(sym["x"], sym["u"], sym["d"])
    for expr in (sym["xdot"], sym["y"]):
        if expr.numel() == 0:
            continue
        if ca.depends_on(ca.jacobian(expr, xud), xud):
            return False
    zero = ca.Function(
        "zero",
        [sym["p"]],
        [ca.substitute([ca.vertcat(sym["xdot"], sym["y"])], [xud], [ca.DM.zeros(xud.shape)])[0]],
    )
    rng = np.random.default_rng(0)
    for pv in (p_values, p_values * rng.uniform(0.5, 2.0, p_values.size)):
        if np.max(np.abs(zero(pv).full()), initial=0.0) > 0.0:
            return False
    return True


def _read_text(source) -> tuple[str, str]:
    """``(text, file name)`` of a path, bytes, a file-like object or the text itself."""
    if isinstance(source, Path) or (isinstance(source, str) and source.endswith(".mo")):
        path = Path(source)
        try:
            return path.read_text(encoding="utf-8"), path.name
        except (OSError, UnicodeDecodeError) as err:
            raise ModelError(f"{path.name}: cannot read the Modelica file: {err}") from None
    if isinstance(source, bytes):
        data, name = source, "model.mo"
    elif hasattr(source, "read"):
        data, name = source.read(), Path(getattr(source, "name", "model.mo")).name
    else:
        return str(source), "model.mo"
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError as err:
            raise ModelError(f"{name}: the Modelica file is not UTF-8 text ({err})") from None
    return data, name


def _table(comp: CompiledModelica, parameters) -> pd.DataFrame:
    src = comp.source
    rows = []
    for name, value in zip(comp.parameter_names, comp.defaults, strict=True):
        decl = src.declarations.get(name)
        unit = decl.modifiers.get("unit", '"1"').strip('"') if decl else "1"
        v = np.nan if value is None else float(value)
        rows.append((name, False, v, -np.inf, np.inf, unit or "1"))
    table = parameter_table(rows) if rows else parameter_table([])
    if parameters is not None:
        from core.exodata import read_parameters

        given = parameters if isinstance(parameters, pd.DataFrame) else read_parameters(parameters)
        label = Path(str(getattr(parameters, "name", "") or "parameter table")).name
        if isinstance(parameters, str | Path):
            label = Path(parameters).name
        for i, name in enumerate(given.index):
            if name not in table.index:
                raise ModelError(
                    f"{label}, line {i + 2}: '{name}' is not a parameter of "
                    f"{src.file} (it has {', '.join(table.index) or 'none'})"
                )
            for col in ("Free", "Value", "Minimum", "Maximum", "Unit"):
                table.at[name, col] = given.at[name, col]
    missing = table.index[~np.isfinite(table["Value"].to_numpy(dtype=float))].tolist()
    if missing:
        name = missing[0]
        raise ModelError(
            f"{src.where(src.line_of(name))}: parameter '{name}' has no literal value; give it "
            "one in the .mo or in the parameter table"
        )
    return table


def modelica_model(
    source,
    parameters=None,
    mapping: Mapping[str, str] | None = None,
    *,
    model: str | None = None,
    file: str | None = None,
    roots: tuple[str, ...] = (),
) -> ModelicaModel:
    """A :class:`ModelicaModel` from a ``.mo`` (path, bytes, file-like or text).

    parameters: an MPCPy parameter table (path, buffer or DataFrame; ``Name, Free, Value,
    Minimum, Maximum, Covariance, Unit``) for the free parameters, guesses and bounds (the
    others keep the ``.mo`` values, fixed); mapping: {Modelica name: glossary name} for inputs,
    states and outputs whose names are not glossary names; model: the class (default the only
    one); file: the name in error sentences; roots: Modelica library folders for rumoca.
    Raises :class:`ModelError` naming the file and line of what is not supported.
    """
    text, name = _read_text(source)
    src = scan(text, file or name, model)
    comp = _compile(src, tuple(roots))
    mapping = dict(mapping or {})
    known = set(src.declarations)
    unknown = [k for k in mapping if k not in known]
    if unknown:
        raise ModelError(f"{src.file}: the mapping names {unknown}, which the model does not declare")
    for n in comp.inputs:
        _glossary_name(src, n, mapping, "input")
    for n in comp.states:
        if n in mapping:
            _glossary_name(src, n, mapping, "state")
    for n, decl in src.declarations.items():
        if decl.is_output:
            _glossary_name(src, n, mapping, "output")
    bounds = []
    for n in comp.inputs:
        target = mapping.get(n, n)
        if lookup(target).kind == CONTROL_KIND:
            bounds.append((target, _bounds(src, n, target)))
    network = Network(nodes=(), links=(), controls=tuple(bounds), name=src.name)
    descriptions = {
        n: src.declarations[n].description for n in comp.parameter_names if n in src.declarations
    }
    return ModelicaModel(
        network,
        _table(comp, parameters),
        descriptions,
        "modelica",
        compiled=comp,
        wiring=mapping,
    )


def read_modelica(source, parameters=None, mapping=None, **kw) -> ModelicaModel:
    """Alias of :func:`modelica_model` for readers of files (``read_*`` naming)."""
    if isinstance(parameters, bytes):
        parameters = io.BytesIO(parameters)
    return modelica_model(source, parameters, mapping, **kw)
