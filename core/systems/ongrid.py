"""Data on the communication grid: FMU inputs sampled from data frames and outputs returned as
frames, with everything that does not change during a run (column positions, unit factors,
value references) computed once per wiring.

Exogenous columns are interpolated linearly onto the grid (discrete inputs are held), control
columns are held (the last value at or before each grid point); a gap (> 2x the median
spacing) or short coverage is a :class:`DataError` naming the column and the time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from core import units
from core.errors import DataError


def known_base_unit(name: str) -> str | None:
    from core.variables import base_unit_of, is_known

    return base_unit_of(name) if is_known(name) else None


def affine(from_unit: str, to_unit: str) -> tuple[float, float]:
    """``(a, b)`` with ``convert(x, from_unit, to_unit) == a * x + b`` (pint units are affine)."""
    if not from_unit or not to_unit or from_unit == to_unit:
        return 1.0, 0.0
    b = float(units.convert(0.0, from_unit, to_unit))
    return float(units.convert(1.0, from_unit, to_unit)) - b, b


def check_index(frame: pd.DataFrame, what: str) -> np.ndarray:
    """The frame's index as int64 UTC nanoseconds (the data contract: tz-aware)."""
    idx = frame.index
    if not isinstance(idx, pd.DatetimeIndex) or idx.tz is None:
        raise DataError(
            f"{what} must have a time-zone aware DatetimeIndex (the data contract)",
            expected="a UTC DatetimeIndex",
            found=type(idx).__name__,
        )
    factor = _NS_PER[idx.unit]
    return idx.asi8 * factor if factor != 1 else idx.asi8


_NS_PER = {"s": 10**9, "ms": 10**6, "us": 10**3, "ns": 1}


def stamp(ns: int) -> str:
    return str(pd.Timestamp(int(ns), tz="UTC"))


class Lazy:
    """A message part formatted only when an error needs it (not on every step)."""

    def __init__(self, fn) -> None:
        self.fn = fn

    def __str__(self) -> str:
        return self.fn()

    def __format__(self, spec: str) -> str:
        return format(self.fn(), spec)


class FrameArrays:
    """A data frame read once for a run that samples it at every step (a closed loop's
    exogenous data): its stamps sorted, and per sampler the wired columns grouped by the rows
    they have values in, with the median spacing of each group. Sampling it gives what sampling
    the frame, or a window of it around the grid, gives, bit for bit; only the spacing against
    which a gap is judged is the whole frame's rather than the window's. A snapshot: later
    changes to the frame are not seen."""

    def __init__(self, frame: pd.DataFrame) -> None:
        self.frame = frame
        self.columns = frame.columns
        self.names = tuple(frame.columns.tolist())
        self._prepared: dict = {}

    def prepared(self, sampler: Sampler) -> list:
        key = (sampler.positions.tobytes(), sampler.hold.tobytes(), tuple(sampler.columns))
        groups = self._prepared.get(key)
        if groups is None:
            groups = []
            for cols, t, V, hold, _, _ in sampler._prepare(self.frame):
                spacing = float(np.median(np.diff(t))) if len(t) > 2 else None
                groups.append((cols, t, V, hold, spacing, t.astype(float)))
            self._prepared[key] = groups
        return groups


class Sampler:
    """Columns of one frame on a time grid: interpolated, or held (the last value at or before
    each grid point). Column positions come from the plan (no pandas lookups per call)."""

    def __init__(self, columns: list[str], hold: np.ndarray, what: str) -> None:
        self.columns = columns
        self.hold = hold
        self.what = what
        self.positions = np.zeros(len(columns), dtype=int)  # set by the plan

    def values(self, frame: pd.DataFrame) -> np.ndarray:
        """The wired columns of ``frame`` as float64 [rows x columns]."""
        try:
            return frame.to_numpy(dtype=float, copy=False)[:, self.positions]
        except (TypeError, ValueError):  # a text column elsewhere in the frame
            return np.column_stack([frame[c].to_numpy(dtype=float) for c in self.columns])

    def __call__(self, frame, tg: np.ndarray) -> np.ndarray:
        """The columns at the grid times ``tg`` [int64 UTC ns]; ``frame``: a DataFrame, or a
        :class:`FrameArrays` of one (read once for a run)."""
        if not self.columns:
            return np.empty((len(tg), 0))
        prepared = isinstance(frame, FrameArrays)
        return self._sample(frame.prepared(self) if prepared else self._prepare(frame), tg)

    def _prepare(self, frame: pd.DataFrame) -> list:
        """The wired columns grouped by the rows they have values in: ``[(columns or None for
        all, stamps, values (rows x columns, each column contiguous), hold, median spacing,
        stamps as float)]`` (the last two None: computed when sampled)."""
        t = check_index(frame, self.what)
        V = self.values(frame)
        if len(t) > 1 and not (t[1:] > t[:-1]).all():
            order = np.argsort(t, kind="stable")
            t, V = t[order], V[order]
        nan = np.isnan(V)
        if not nan.any():  # one grid lookup for every column
            return [(None, t, V, self.hold, None, None)]
        # columns sampled at the same times (the same missing rows, e.g. hourly weather joined
        # to 10-minute loads) share one coverage check and one lookup, in the order of their
        # first column, so the first column that fails is the one named
        groups: dict = {}
        for j in range(len(self.columns)):
            groups.setdefault((nan[:, j].tobytes(), bool(self.hold[j])), []).append(j)
        out = []
        for cols in groups.values():
            ok = ~nan[:, cols[0]]
            out.append(
                (cols, t[ok], np.asfortranarray(V[ok][:, cols]), self.hold[cols[0]], None, None)
            )
        return out

    def _sample(self, groups: list, tg: np.ndarray) -> np.ndarray:
        out = np.empty((len(tg), len(self.columns)))
        tgf = None
        for cols, t, V, hold, spacing, tfs in groups:
            if cols is None:
                self._coverage(t, tg, None, spacing)
                if hold.all():
                    return V[np.searchsorted(t, tg, side="right") - 1]
                hi = (np.clip(np.searchsorted(t, tg, side="right"), 1, len(t) - 1)
                      if len(t) > 1 else None)  # fmt: skip
                if hi is None:
                    out[:] = V[0]
                else:
                    lo = hi - 1
                    w = np.clip((tg - t[lo]) / (t[hi] - t[lo]), 0.0, 1.0)[:, None]
                    out[:] = V[lo] * (1.0 - w) + V[hi] * w  # exact at the samples
                if hold.any():
                    out[:, hold] = V[np.searchsorted(t, tg, side="right") - 1][:, hold]
                return out
            self._coverage(t, tg, cols[0], spacing)
            if hold:
                out[:, cols] = V[np.searchsorted(t, tg, side="right") - 1]
            else:  # np.interp works in float64: the stamps converted once, not per column
                if tgf is None:
                    tgf = tg.astype(float)
                tf = t.astype(float) if tfs is None else tfs
                for i, c in enumerate(cols):
                    out[:, c] = np.interp(tgf, tf, V[:, i])
        return out

    def _coverage(self, ts: np.ndarray, tg: np.ndarray, j: int | None, spacing=None) -> bool:
        """Raise unless the samples ``ts`` cover the grid without a gap (> 2x the median
        spacing, ``spacing`` if given [ns]); ``j`` names the column (``None``: every column,
        none has a missing value)."""
        cols = self.columns if j is None else [self.columns[j]]
        hold = self.hold.all() if j is None else self.hold[j]
        if len(ts) == 0 or ts[0] > tg[0] or (not hold and ts[-1] < tg[-1]):
            have = f"{stamp(ts[0])} .. {stamp(ts[-1])}" if len(ts) else "no values"
            bad = cols[0]
            if j is None and len(ts):  # name a column that does not cover
                bad = next(
                    (c for c, hd in zip(cols, self.hold, strict=True) if ts[0] > tg[0] or not hd),
                    cols[0],
                )
            raise DataError(
                f"{self.what} does not cover the simulated period",
                column=bad,
                expected=f"values from {stamp(tg[0])} to {stamp(tg[-1])}",
                found=have,
            )
        if len(ts) > 2:
            lo = max(int(np.searchsorted(ts, tg[0], side="right")) - 1, 0)
            hi = int(np.searchsorted(ts, tg[-1], side="left")) + 1
            gaps = np.diff(ts[lo:hi])
            if len(gaps):
                worst = int(np.argmax(gaps))
                if spacing is None:
                    spacing = float(np.median(np.diff(ts)))
                if gaps[worst] > 2.0 * spacing + 1:
                    raise DataError(
                        f"{self.what} has a gap inside the simulated period",
                        column=cols[0],
                        expected=f"a value every {pd.Timedelta(int(spacing), unit='ns')}",
                        found=f"no value for {pd.Timedelta(int(gaps[worst]), unit='ns')} after "
                        f"{stamp(ts[lo + worst])}",
                    )
        return True


@dataclass
class InputPlan:
    """The wiring of one run, computed once: what the worker gets and how data become it."""

    groups: list  # worker input groups (kind, vrs, n, discrete, names)
    names: list  # FMU input (element) per column of U
    kinds: list  # FMI type per column of U
    exo: Sampler
    ctl: Sampler
    exo_cols: np.ndarray  # positions in U of the exogenous columns
    ctl_cols: np.ndarray
    scale: np.ndarray  # data (base unit) -> FMU unit: a * x + b
    offset: np.ndarray
    checked: list  # (column of U, kind) whose values need a type check
    io: int = 0  # the id under which the worker keeps these groups


@dataclass
class OutputPlan:
    """The recorded outputs, computed once per run."""

    groups: list  # worker output groups
    select: np.ndarray  # columns of the worker's row, in the order of ``columns``
    columns: list  # result column names
    scale: np.ndarray  # FMU unit -> base unit: a * y + b
    offset: np.ndarray
    periods: list  # sample period [s] or None per column
    labels: pd.Index = None  # ``columns`` as a pandas Index, built once
