"""``MeasuredSystem``: the system interface over recorded data of a real building.

``advance`` returns the *recorded* outputs; controls passed in are **not applied** (the
building's history already happened). They are kept in ``ignored_controls`` so a study can
compare what the controller asked for with what was recorded.
"""

from __future__ import annotations

import logging

import pandas as pd

from core.errors import DataError
from core.exodata._time import utc_timestamp

log = logging.getLogger(__name__)


class MeasuredSystem:
    """Replay of measurements (a DataFrame from the CSV readers: UTC index, base units).

    Parameters
    ----------
    measurements: recorded outputs (and possibly recorded controls), UTC ``DatetimeIndex``.
    outputs: columns to return (default: all).
    """

    applies_controls = False
    """Controls are recorded, not applied: ``advance`` ignores the controls it is given."""

    def __init__(self, measurements: pd.DataFrame, outputs: list[str] | None = None) -> None:
        if not isinstance(measurements.index, pd.DatetimeIndex) or measurements.index.tz is None:
            raise DataError(
                "measurements must have a time-zone aware DatetimeIndex (the data contract)",
                expected="a UTC DatetimeIndex",
                found=type(measurements.index).__name__,
            )
        data = measurements.sort_index()
        data.index = data.index.tz_convert("UTC")
        if data.index.has_duplicates:
            dup = data.index[data.index.duplicated()][0]
            raise DataError(
                "measurements have duplicate times", expected="unique times", found=str(dup)
            )
        cols = list(outputs) if outputs is not None else list(data.columns)
        missing = [c for c in cols if c not in data.columns]
        if missing:
            raise DataError(
                "measurements lack requested outputs",
                column=missing[0],
                expected=f"columns {cols}",
                found=f"columns {list(data.columns)}",
            )
        self.data = data[cols]
        self.outputs = cols
        self.ignored_controls: list[pd.DataFrame] = []
        self._t: pd.Timestamp | None = None
        self._first = True

    @property
    def time(self) -> pd.Timestamp | None:
        """The instant up to which the recording has been replayed (UTC)."""
        return self._t

    def reset(self, start, x_init=None, step=None) -> None:
        """Start replay at ``start``; ``x_init`` and ``step`` are accepted for the common
        interface and have no effect (the recorded states are what they are)."""
        start = utc_timestamp(start, "start")
        self._check_cover(start)
        self._t = start
        self._first = True
        self.ignored_controls = []

    def _check_cover(self, t: pd.Timestamp) -> None:
        idx = self.data.index
        if len(idx) == 0 or t < idx[0] or t > idx[-1]:
            span = f"{idx[0]} .. {idx[-1]}" if len(idx) else "no rows"
            raise DataError(
                "the requested time is outside the recorded data",
                expected=f"a time within {span}",
                found=str(t),
            )

    def advance(self, until, exogenous=None, controls: pd.DataFrame | None = None) -> pd.DataFrame:
        """Return the recorded outputs in ``(time, until]`` (the first call also includes the
        start). ``controls`` are not applied; they are appended to ``ignored_controls``."""
        if self._t is None:
            raise DataError("call reset(start) before advance(until)")
        until = utc_timestamp(until, "until")
        if until <= self._t:
            raise DataError(
                "advance must move forward", expected=f"a time after {self._t}", found=str(until)
            )
        self._check_cover(until)
        if controls is not None and len(controls):
            self.ignored_controls.append(controls)
            log.info(
                "MeasuredSystem: controls are recorded, not applied (%d rows ignored)",
                len(controls),
            )
        idx = self.data.index
        mask = (idx <= until) & ((idx >= self._t) if self._first else (idx > self._t))
        self._first = False
        self._t = until
        return self.data.loc[mask].copy()

    def simulate(
        self, start, end, exogenous=None, controls=None, step=None, x_init=None
    ) -> pd.DataFrame:
        """The recorded outputs from ``start`` to ``end`` (inclusive)."""
        self.reset(start)
        return self.advance(end, exogenous, controls)

    def close(self) -> None:
        """Nothing to release (same interface as :class:`FMUSystem`)."""

    def __enter__(self) -> MeasuredSystem:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
