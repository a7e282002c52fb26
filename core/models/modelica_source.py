"""Read a flat Modelica model (explicit ODE with output equations) into what rumoca compiles.

rumoca's casadi target takes explicit ODEs only: ``der(x) = expr`` for every state, no algebraic
(residual) equations, no events. Building models also need outputs (``PHea_<z> = ...``) and
helper variables (``Real Q = ...;``), which it refuses. This module scans the source, says which
line holds a construct outside the subset, and rewrites every explicit algebraic equation
``y = expr;`` (and declaration binding ``Real y = expr;``) as ``der(y) = expr;``: rumoca then
compiles ``expr`` to casadi like any right-hand side, and :mod:`core.models.modelica_model`
substitutes ``y`` by ``expr`` (an alias, never integrated). Line numbers are kept (edits happen
in place), so rumoca's own messages still point at the user's lines.

Supported (one ``model`` ... ``end`` class, flat):

- declarations ``[parameter|constant] [input|output] Real|Integer|Boolean name[(modifiers)]
  [= expr] ["description"];`` (parameters: a literal value or an expression of literals;
  modifiers ``start``, ``min``, ``max``, ``unit``, ``nominal``, ``fixed`` are read or ignored);
- equations ``der(x) = expr;`` and ``y = expr;`` with ``y`` a declared output or helper
  variable (algebraic chains are allowed, loops are refused);
- expressions with ``+ - * / ^``, parentheses and the functions rumoca maps to casadi
  (``exp log sqrt sin cos tanh abs min max smooth``...).

Refused, with the line: ``when``, ``if`` (equations and expressions: events), ``for``,
``algorithm``, ``initial equation``, ``pre``, ``reinit``, ``sample``, ``delay``, ``connect``
and component instances (``extends``, ``import``, declarations of other types), implicit
equations (``a + b = c``), arrays.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from core.errors import ModelError

_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_TYPES = ("Real", "Integer", "Boolean")
_PREFIXES = ("parameter", "constant", "input", "output", "discrete", "flow", "stream", "final")
_EVENT_WORDS = {
    "when": "a 'when' clause (events)",
    "if": "an 'if' (it makes events; write a smooth expression instead, e.g. with max/min)",
    "for": "a 'for' loop",
    "algorithm": "an 'algorithm' section",
    "pre": "'pre()' (discrete state)",
    "reinit": "'reinit()' (events)",
    "sample": "'sample()' (events)",
    "delay": "'delay()' (a delay is no ODE)",
    "connect": "'connect()' (component models: write the flat equations)",
    "edge": "'edge()' (events)",
    "change": "'change()' (events)",
    "initial": "'initial' (an initial equation section or initial())",
    "terminal": "'terminal()'",
    "extends": "'extends' (inheritance: write the model flat)",
    "import": "'import'",
}


@dataclass(frozen=True)
class Declaration:
    """One declared variable: name, prefixes (``parameter``/``input``/``output``...), type,
    modifiers ``{name: text}``, binding text (or None), description, 1-based line."""

    name: str
    prefixes: tuple[str, ...]
    type: str
    modifiers: dict[str, str]
    binding: str | None
    description: str
    line: int

    @property
    def is_parameter(self) -> bool:
        return "parameter" in self.prefixes or "constant" in self.prefixes

    @property
    def is_input(self) -> bool:
        return "input" in self.prefixes

    @property
    def is_output(self) -> bool:
        return "output" in self.prefixes


@dataclass(frozen=True)
class ModelicaSource:
    """A scanned model: its name, declarations, which variables are states (``der(x)``) and
    which are aliases (``y = expr``), and the rewritten text for rumoca."""

    name: str
    file: str
    text: str
    rewritten: str
    declarations: dict[str, Declaration]
    states: tuple[str, ...]
    aliases: tuple[str, ...]
    equation_lines: dict[str, int] = field(default_factory=dict)

    def line_of(self, name: str) -> int | None:
        if name in self.equation_lines:
            return self.equation_lines[name]
        decl = self.declarations.get(name)
        return decl.line if decl else None

    def where(self, line: int | None) -> str:
        return f"{self.file}, line {line}" if line else self.file


def _mask(text: str) -> str:
    """``text`` with comments and string contents replaced by spaces (newlines kept), so that
    positions in the mask are positions in the text."""
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            for k in range(i, j):
                out[k] = " "
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            for k in range(i, j):
                if out[k] != "\n":
                    out[k] = " "
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            for k in range(i + 1, min(j, n)):
                if out[k] != "\n":
                    out[k] = " "
            i = j + 1
        else:
            i += 1
    return "".join(out)


def _closing(mask: str, start: int, stop: int) -> int:
    """Where the parenthesis opened at ``mask[start]`` closes (``stop`` if not before it)."""
    depth, j = 0, start
    while j < stop:
        if mask[j] == "(":
            depth += 1
        elif mask[j] == ")":
            depth -= 1
            if depth == 0:
                break
        j += 1
    return j


def _strip_annotations(text: str) -> str:
    """``text`` with every ``annotation(...)`` blanked (newlines kept): tools write them after
    declarations, equations and classes; they hold no equations."""
    mask = _mask(text)
    out = list(text)
    for m in re.finditer(r"\bannotation\s*\(", mask):
        end = _closing(mask, m.end() - 1, len(mask)) + 1
        before = mask[: m.start()].rstrip()
        after = re.match(r"\s*;", mask[end:])
        if after and (not before or before.endswith(";") or before.endswith("equation")):
            end += after.end()  # a statement of its own (a class annotation): its ';' too
        for k in range(m.start(), min(end, len(out))):
            if out[k] != "\n":
                out[k] = " "
    return "".join(out)


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _error(file: str, line: int | None, sentence: str) -> ModelError:
    where = f"{file}, line {line}" if line else file
    return ModelError(f"{where}: {sentence}")


def _statements(mask: str, start: int, end: int):
    """``(begin, end)`` spans of the ``;``-terminated statements in ``mask[start:end]``."""
    spans = []
    i = start
    while i < end:
        j = mask.find(";", i, end)
        if j < 0:
            if mask[i:end].strip():
                spans.append((i, end))
            break
        spans.append((i, j))
        i = j + 1
    return [(a, b) for a, b in spans if mask[a:b].strip()]


def _first_word(mask: str, a: int, b: int) -> tuple[str, int]:
    m = re.search(r"\S+", mask[a:b])
    return (m.group(0), a + m.start()) if m else ("", a)


def _check_words(mask: str, a: int, b: int, file: str) -> None:
    for m in re.finditer(rf"\b({'|'.join(_EVENT_WORDS)})\b", mask[a:b]):
        word = m.group(1)
        pos = a + m.start()
        raise _error(file, _line(mask, pos), f"{_EVENT_WORDS[word]} is not supported")


def _split_modifiers(text: str) -> dict[str, str]:
    out: dict[str, str] = {}
    depth, cur = 0, ""
    parts = []
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    for part in parts:
        if "=" in part:
            k, v = part.split("=", 1)
            out[k.strip().removeprefix("final ").strip()] = v.strip()
    return out


def _declaration(text: str, mask: str, a: int, b: int, file: str) -> Declaration:
    """Parse one declaration statement ``mask[a:b]``."""
    body = mask[a:b]
    line = _line(mask, a + len(body) - len(body.lstrip()))
    words = body.split()
    prefixes = []
    k = 0
    while k < len(words) and words[k] in _PREFIXES:
        prefixes.append(words[k])
        k += 1
    if k >= len(words):
        raise _error(file, line, f"a declaration without a type: '{' '.join(body.split())}'")
    typ = words[k]
    if typ not in _TYPES:
        hint = (
            f" (write Real with a unit modifier, e.g. Real x(unit=\"K\"), instead of {typ})"
            if ".SI" in typ or "SIunits" in typ else ""
        )  # fmt: skip
        raise _error(
            file,
            line,
            f"the declaration of type '{typ}' is not supported: only Real, Integer and Boolean "
            f"variables and parameters (component models, records and arrays are not){hint}",
        )
    rest_start = a + body.index(typ) + len(typ)
    rest = mask[rest_start:b]
    m = re.match(rf"\s*({_IDENT})\s*", rest)
    if not m:
        raise _error(file, line, f"a {typ} declaration without a name")
    name = m.group(1)
    pos = rest_start + m.end()
    if mask[pos : pos + 1] == "[":
        raise _error(file, line, f"'{name}' is an array; arrays are not supported")
    modifiers: dict[str, str] = {}
    if mask[pos : pos + 1] == "(":
        j = _closing(mask, pos, b)
        modifiers = _split_modifiers(text[pos + 1 : j])
        pos = j + 1
    tail_mask = mask[pos:b]
    tail = text[pos:b]
    description = ""
    q = tail_mask.find('"')
    if q >= 0:
        r = tail_mask.find('"', q + 1)
        description = tail[q + 1 : r if r > q else None]
        tail_mask, tail = tail_mask[:q], tail[:q]
    binding = None
    if tail_mask.strip().startswith("="):
        binding = tail[tail_mask.index("=") + 1 :].strip()
    elif tail_mask.strip():
        raise _error(file, line, f"cannot read the declaration of '{name}': '{tail.strip()}'")
    return Declaration(name, tuple(prefixes), typ, modifiers, binding, description, line)


def _find_class(mask: str, model: str | None, file: str) -> tuple[str, int, int]:
    """``(name, start of body, start of 'end name;')`` of the model class."""
    heads = list(re.finditer(rf"\b(model|class|block)\s+({_IDENT})", mask))
    if not heads:
        raise _error(file, None, "no 'model Name ... end Name;' class found")
    if model is None:
        names = [h.group(2) for h in heads]
        if len(names) > 1:
            raise _error(
                file,
                _line(mask, heads[1].start()),
                f"the file holds several classes ({', '.join(names)}); name the one to use",
            )
        head = heads[0]
    else:
        found = [h for h in heads if h.group(2) == model]
        if not found:
            names = ", ".join(h.group(2) for h in heads)
            raise _error(file, None, f"no class '{model}' in the file (it has {names})")
        head = found[0]
    name = head.group(2)
    end = re.search(rf"\bend\s+{name}\s*;", mask[head.end() :])
    if not end:
        raise _error(file, _line(mask, head.start()), f"'model {name}' has no 'end {name};'")
    start = head.end()
    # skip the class description string (masked to spaces between quotes)
    return name, start, head.end() + end.start()


def scan(text: str, file: str = "model.mo", model: str | None = None) -> ModelicaSource:
    """Scan ``text`` (the ``.mo`` source; ``file`` names it in errors), check the subset and
    rewrite the algebraic equations for rumoca. Raises :class:`ModelError` naming the line."""
    if "\t" in text:
        text = text.replace("\t", "    ")
    text = _strip_annotations(text)
    mask = _mask(text)
    name, body, end = _find_class(mask, model, file)
    _check_words(mask, body, end, file)
    eq = re.search(r"\bequation\b", mask[body:end])
    decl_end = body + eq.start() if eq else end
    eq_start = body + eq.end() if eq else end
    for kw in ("public", "protected"):
        mask = re.sub(rf"\b{kw}\b", " " * len(kw), mask)
    declarations: dict[str, Declaration] = {}
    for a, b in _statements(mask, body, decl_end):
        word, pos = _first_word(mask, a, b)
        if word.startswith('"'):  # the class description string
            a = mask.index('"', pos + 1) + 1
            word, pos = _first_word(mask, a, b)
        if not word:
            continue
        decl = _declaration(text, mask, a, b, file)
        if decl.name in declarations:
            raise _error(file, decl.line, f"'{decl.name}' is declared twice")
        declarations[decl.name] = decl
    for decl in declarations.values():
        if decl.is_parameter and decl.binding is not None:
            names = re.findall(rf"(?<![0-9.eE]){_IDENT}", _mask(decl.binding))
            names = [n for n in names if not re.fullmatch(r"[eE]\d*", n)]
            if names:
                raise _error(
                    file,
                    decl.line,
                    f"parameter '{decl.name}' = {decl.binding} depends on {names[0]}: rumoca's "
                    "casadi target cannot initialise a parameter from others; give it a number",
                )
    edits: list[tuple[int, int, str]] = []  # (start, end, replacement) in text positions
    states: list[str] = []
    aliases: list[str] = []
    lines: dict[str, int] = {}
    bound = [d for d in declarations.values() if not d.is_parameter and d.binding is not None]
    for a, b in _statements(mask, eq_start, end):
        stmt = mask[a:b]
        lead = len(stmt) - len(stmt.lstrip())
        line = _line(mask, a + lead)
        flat = " ".join(stmt.split())
        m = re.match(rf"der\s*\(\s*({_IDENT})\s*\)\s*=(?!=)", stmt.strip())
        if m:
            x = m.group(1)
            if x not in declarations:
                raise _error(file, line, f"der({x}): '{x}' is not declared")
            if x in states or x in aliases:
                raise _error(file, line, f"'{x}' has a second equation")
            states.append(x)
            lines[x] = line
            continue
        m = re.match(rf"({_IDENT})\s*=(?!=)", stmt.strip())
        if m and m.group(1) in declarations:
            y = m.group(1)
            decl = declarations[y]
            if decl.is_parameter or decl.is_input:
                kind = "a parameter" if decl.is_parameter else "an input"
                raise _error(file, line, f"'{y}' is {kind}; an equation cannot set it")
            if y in states or y in aliases:
                raise _error(file, line, f"'{y}' has a second equation")
            aliases.append(y)
            lines[y] = line
            pos = a + lead
            edits.append((pos, pos + len(y), f"der({y})"))
            continue
        if re.search(r"=\s*der\s*\(", stmt):
            raise _error(file, line, f"write 'der(x) = ...' with der on the left: '{flat}'")
        raise _error(
            file,
            line,
            f"the equation '{flat}' is implicit: only explicit equations 'der(x) = expr' and "
            "'y = expr' (y a declared output or variable) are supported",
        )
    for decl in bound:
        if decl.name in states or decl.name in aliases:
            raise _error(file, decl.line, f"'{decl.name}' has a binding and an equation")
        aliases.append(decl.name)
        lines[decl.name] = decl.line
    # outputs lose their prefix (rumoca sees plain variables); bindings become equations
    for decl in declarations.values():
        if decl.is_parameter:
            continue
        a = _decl_span(mask, decl, body, decl_end)
        if decl.is_output or decl.binding is not None:
            seg = mask[a[0] : a[1]]
            new = text[a[0] : a[1]]
            if decl.is_output:
                k = seg.index("output")
                new = new[:k] + " " * len("output") + new[k + len("output") :]
                seg = seg[:k] + " " * len("output") + seg[k + len("output") :]
            if decl.binding is not None:
                k = _binding_eq(seg)
                new = new[:k].rstrip() + " " * (len(new) - len(new[:k].rstrip()))
            edits.append((a[0], a[1], new))
    for decl in declarations.values():
        if decl.binding is not None and not decl.is_parameter:
            edits.append((eq_start, eq_start, f" der({decl.name}) = {decl.binding};"))
    if not eq:
        raise _error(file, None, f"'model {name}' has no equation section")
    undeclared_out = [d.name for d in declarations.values() if d.is_output and d.name not in aliases
                      and d.name not in states]  # fmt: skip
    if undeclared_out:
        y = undeclared_out[0]
        raise _error(file, declarations[y].line, f"output '{y}' has no equation 'y = expr'")
    free = [
        d.name
        for d in declarations.values()
        if not (d.is_parameter or d.is_input) and d.name not in states and d.name not in aliases
    ]
    if free:
        y = free[0]
        raise _error(
            file, declarations[y].line, f"variable '{y}' has no equation (der({y}) = ... or {y} = ...)"
        )
    rewritten = text
    for a, b, new in sorted(edits, key=lambda e: (e[0], e[1]), reverse=True):
        rewritten = rewritten[:a] + new + rewritten[b:]
    return ModelicaSource(
        name, file, text, rewritten, declarations, tuple(states), tuple(aliases), lines
    )


def _decl_span(mask: str, decl: Declaration, body: int, decl_end: int) -> tuple[int, int]:
    for a, b in _statements(mask, body, decl_end):
        if re.search(rf"\b{re.escape(decl.name)}\b", mask[a:b]) and _line(
            mask, a + len(mask[a:b]) - len(mask[a:b].lstrip())
        ) == decl.line:
            return a, b
    raise ModelError(f"internal: declaration of '{decl.name}' not found")  # pragma: no cover


def _binding_eq(seg: str) -> int:
    """Position of the ``=`` of a binding in a declaration (after the modifiers)."""
    depth = 0
    for i, ch in enumerate(seg):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == "=" and depth == 0:
            return i
    raise ModelError("internal: binding without '='")  # pragma: no cover


def locate(source: ModelicaSource, message: str) -> int | None:
    """The line of the first quoted name of a rumoca message (``'foo'``) in the source."""
    mask = _mask(source.text)
    for name in re.findall(r"'([A-Za-z_][A-Za-z0-9_.]*)'", message):
        m = re.search(rf"\b{re.escape(name.split('.')[-1])}\b", mask)
        if m:
            return _line(mask, m.start())
    return None
