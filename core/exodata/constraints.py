"""Constraints on variables and the comfort-band builder."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from core.errors import DataError
from core.exodata._time import check_utc_index, in_window, local_clock
from core.kinds import CONSTRAINT_KINDS
from core.variables import lookup

#: ``GTE``/``LTE`` hard bounds, ``sGTE``/``sLTE`` soft bounds (penalised with ``weight``),
#: ``dGTE``/``dLTE`` bounds on the time derivative [unit/s], ``initial``/``final`` values, and
#: ``cyclic`` (final value equals initial value; ``value`` is ignored).
KINDS = CONSTRAINT_KINDS  # defined once, in core.kinds


@dataclass(frozen=True, eq=False)
class Constraint:
    """One constraint on a glossary variable, in base units."""

    variable: str
    """Glossary name, e.g. ``TZon_z1``."""
    kind: str
    """One of :data:`KINDS`."""
    value: float | pd.Series | None = None
    """Bound: a float or a Series on the UTC index (base units; rate bounds [unit/s])."""
    weight: float | None = None
    """Penalty weight of a soft bound per unit of violation (objective units per unit.s)."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise DataError(
                f"unknown constraint kind for '{self.variable}'",
                expected=", ".join(KINDS),
                found=repr(self.kind),
            )
        if self.weight is not None or self.kind.startswith("s"):
            _check_weight(self)
        if self.kind != "cyclic":
            if self.value is None:
                raise DataError(
                    f"constraint {self.kind} on '{self.variable}' needs a value",
                    expected="a float or a Series",
                    found="None",
                )
            if isinstance(self.value, pd.Series):
                check_utc_index(self.value.index, f"bound of '{self.variable}'")
            elif isinstance(self.value, bool) or not isinstance(
                self.value, int | float | np.floating | np.integer
            ):
                raise DataError(
                    f"constraint {self.kind} on '{self.variable}' has a bad value",
                    expected="a float or a Series",
                    found=type(self.value).__name__,
                )
            _check_bound_values(self)

    @property
    def soft(self) -> bool:
        return self.kind in ("sGTE", "sLTE")

    def values_on(self, index: pd.DatetimeIndex) -> np.ndarray:
        """The bound at each instant of ``index`` (a Series is aligned; gaps are an error)."""
        if isinstance(self.value, pd.Series):
            aligned = self.value.reindex(check_utc_index(index))
            if aligned.isna().any():
                first = aligned.index[aligned.isna().to_numpy()][0]
                raise DataError(
                    f"the bound of '{self.variable}' does not cover the horizon",
                    expected="a value at every step",
                    found=f"no value at {first}",
                )
            return aligned.to_numpy(float)
        return np.full(len(index), float(self.value))


def _check_weight(c: Constraint) -> None:
    """A soft bound's weight is a positive finite number (a string such as ``"10"`` is refused:
    the Scenario's JSON parses numbers, code passes them)."""
    w = c.weight
    number = isinstance(w, int | float | np.floating | np.integer) and not isinstance(w, bool)
    if not number or not np.isfinite(w) or not w > 0:
        raise DataError(
            f"the weight of constraint {c.kind} on '{c.variable}' is not a positive number",
            column="weight",
            expected="a finite number > 0" + (" (soft bounds need one)" if c.soft else ""),
            found=f"{w!r} ({type(w).__name__})",
        )


def _check_bound_values(c: Constraint) -> None:
    """Bounds are finite (NaN in a Series: no bound there) and temperatures not below 0 K."""
    values = c.value.to_numpy(dtype=float) if isinstance(c.value, pd.Series) else None
    if values is None:
        values = np.array([float(c.value)])
        if np.isnan(values[0]):
            raise DataError(
                f"constraint {c.kind} on '{c.variable}' has no value",
                expected="a finite number",
                found="nan",
            )
    if np.isinf(values).any():
        raise DataError(
            f"constraint {c.kind} on '{c.variable}' has an infinite bound",
            expected="finite numbers (leave a cell empty for no bound)",
            found=str(values[np.isinf(values)][0]),
        )
    if c.kind in ("dGTE", "dLTE"):
        return
    try:
        var = lookup(c.variable)
    except DataError:
        return  # a name outside the glossary: no physical range known
    if var.unit == "K" and (values < 0).any():
        low = float(np.nanmin(values))
        raise DataError(
            f"constraint {c.kind} on '{c.variable}' is below absolute zero",
            expected="a temperature >= 0 K (-273.15 degC)",
            found=f"{low:g} K ({low - 273.15:g} degC)",
        )


Schedule = tuple[float, float] | pd.Series | Callable[[pd.DatetimeIndex], np.ndarray]


def occupied_mask(index: pd.DatetimeIndex, schedule: Schedule, tz: str | None) -> np.ndarray:
    """Boolean occupancy at each instant.

    ``schedule`` is ``(start_h, end_h)`` local hours on weekdays, a boolean Series on the index,
    or a callable taking the index and returning booleans.
    """
    index = check_utc_index(index)
    if isinstance(schedule, pd.Series):
        return schedule.reindex(index).fillna(False).to_numpy(bool)
    if callable(schedule):
        return np.asarray(schedule(index), bool)
    if len(schedule) != 2:
        raise DataError(
            "an occupancy schedule is malformed",
            expected="(start_hour, end_hour), a boolean Series or a function",
            found=str(schedule),
        )
    hours, days = local_clock(index, tz)
    return in_window(hours, schedule[0], schedule[1]) & (days < 5)


def comfort_band(
    index: pd.DatetimeIndex,
    zones: list[str] | tuple[str, ...],
    occupied: tuple[float, float] = (294.15, 297.15),
    unoccupied: tuple[float, float] = (288.15, 303.15),
    schedule: Schedule = (8.0, 18.0),
    tz: str | None = None,
) -> pd.DataFrame:
    """Comfort band per zone from occupied and unoccupied set points.

    Parameters
    ----------
    index : DatetimeIndex
        UTC instants.
    zones : list of str
        Zone names (``z1``...).
    occupied, unoccupied : (float, float)
        [K] lower and upper bound when occupied and when not (defaults 21-24 degC, 15-30 degC).
    schedule : (start_h, end_h), Series or callable
        Occupancy (see :func:`occupied_mask`); default 08:00-18:00 local time on weekdays.
    tz : str, optional
        IANA zone of the building clock (default UTC).

    Returns
    -------
    DataFrame
        ``TZonMin_<z> TZonMax_<z>`` [K].
    """
    index = check_utc_index(index)
    for label, (lo, hi) in (("occupied", occupied), ("unoccupied", unoccupied)):
        if not lo < hi or lo < 150:
            raise DataError(
                f"the {label} comfort band is invalid",
                expected="lower < upper, in kelvin",
                found=f"{lo} to {hi}",
            )
    occ = occupied_mask(index, schedule, tz)
    lo = np.where(occ, occupied[0], unoccupied[0])
    hi = np.where(occ, occupied[1], unoccupied[1])
    out = {}
    for z in zones:
        out[f"TZonMin_{z}"] = lo
        out[f"TZonMax_{z}"] = hi
    return pd.DataFrame(out, index=index)


def comfort_constraints(band: pd.DataFrame, soft_weight: float | None = None) -> list[Constraint]:
    """Constraints ``TZon_<z> >= TZonMin_<z>`` and ``<= TZonMax_<z>`` from a comfort band.

    Hard bounds (``GTE``/``LTE``) when ``soft_weight`` is None, else soft (``sGTE``/``sLTE``)
    with that weight.
    """
    out: list[Constraint] = []
    lower, upper = ("GTE", "LTE") if soft_weight is None else ("sGTE", "sLTE")
    for col in band.columns:
        stem, _, zone = col.partition("_")
        if stem not in ("TZonMin", "TZonMax") or not zone:
            raise DataError(
                "a comfort band column is not a band",
                column=col,
                expected="TZonMin_<zone> or TZonMax_<zone>",
                found=col,
            )
        kind = lower if stem == "TZonMin" else upper
        out.append(Constraint(f"TZon_{zone}", kind, band[col], soft_weight))
    return out
