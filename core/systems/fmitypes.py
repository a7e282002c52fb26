"""FMI variable types: which ones can be wired to data, their value ranges, array elements.

Every series inside MPC Studio is float64 in base units, so a variable can be wired (as an input
fed from a column, or an output recorded in a column) when its values convert to and from
float64 without loss: FMI 2.0 Real, Integer, Enumeration and Boolean; FMI 3.0 Float32/64,
Int8 to UInt64 (within +-2**53 for the 64-bit ones), Enumeration and Boolean. Strings,
binaries and clocks are listed by ``inspect_fmu`` but never wired.

FMI 3.0 arrays are wired element by element: ``name[1]``, ``name[2]``... (1-based, row-major,
``name[1,2]`` for a matrix), each element its own column.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

#: Types whose values are real numbers (fed by interpolation when continuous).
REAL_TYPES = frozenset({"Real", "Float64", "Float32"})
#: Integer-valued types and their inclusive ranges.
INTEGER_RANGES = {
    "Integer": (-(2**31), 2**31 - 1),
    "Int8": (-(2**7), 2**7 - 1),
    "UInt8": (0, 2**8 - 1),
    "Int16": (-(2**15), 2**15 - 1),
    "UInt16": (0, 2**16 - 1),
    "Int32": (-(2**31), 2**31 - 1),
    "UInt32": (0, 2**32 - 1),
    # float64 holds integers exactly up to 2**53 only
    "Int64": (-(2**53), 2**53),
    "UInt64": (0, 2**53),
}
#: Types that are never wired (listed, never set from data nor recorded).
UNWIRED_TYPES = frozenset({"String", "Binary", "Clock"})
FLOAT32_MAX = float(np.finfo(np.float32).max)


def wireable_type(kind: str) -> bool:
    """True if values of FMI type ``kind`` convert to and from float64 without loss."""
    return kind in REAL_TYPES or kind in INTEGER_RANGES or kind in ("Boolean", "Enumeration")


def value_range(kind: str, fmi: int) -> tuple[float, float] | None:
    """Inclusive range of an integer-valued type (``None`` for reals and booleans)."""
    if kind == "Enumeration":
        return INTEGER_RANGES["Int64" if fmi == 3 else "Integer"]
    return INTEGER_RANGES.get(kind)


def element_names(name: str, shape: tuple[int, ...]) -> list[str]:
    """``name`` for a scalar, else ``name[i]`` / ``name[i,j]`` (1-based, row-major)."""
    if not shape:
        return [name]
    ranges = [range(1, n + 1) for n in shape]
    return [f"{name}[{','.join(map(str, ix))}]" for ix in itertools.product(*ranges)]


def check_values(values: np.ndarray, kind: str, fmi: int) -> tuple[int, str] | None:
    """First index whose value cannot be given to a variable of ``kind``, and why."""
    values = np.asarray(values, dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        return int(np.argmax(bad)), "a finite number"
    if kind == "Float32":
        bad = np.abs(values) > FLOAT32_MAX
        return (int(np.argmax(bad)), f"a value within +-{FLOAT32_MAX:.4g}") if bad.any() else None
    if kind == "Boolean":
        bad = (values != 0.0) & (values != 1.0)
        return (int(np.argmax(bad)), "0 or 1 (a Boolean)") if bad.any() else None
    rng = value_range(kind, fmi)
    if rng is None:
        return None
    lo, hi = rng
    bad = (values != np.round(values)) | (values < lo) | (values > hi)
    if bad.any():
        return int(np.argmax(bad)), f"a whole number from {lo} to {hi} ({kind})"
    return None


def describe_value(x: float) -> str:
    """A number as a user reads it (no trailing zeros, ``nan``/``inf`` as such)."""
    return f"{x:.10g}" if math.isfinite(x) else str(x)
