"""Baseline controllers to compare MPC against: a thermostat and a fixed schedule.

A controller has ``reset()`` and ``decide(t, measurement, dt) -> {control: value}``: ``t`` is
the start of the control step [UTC], ``measurement`` the latest measured values (a Series of
glossary names, base units), ``dt`` the step [s]. They run in the same loop, on the same
system and period as the MPC (:func:`core.control.run_baseline`), so the KPIs compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from core.errors import DataError
from core.optimization.series import hold

THERMOSTAT_STEP = 300.0
"""[s] the decision step of a study's thermostat baseline (a room thermostat acts every few
minutes; at a 30-min MPC step a PI on a fast zone would oscillate)."""


@dataclass
class Thermostat:
    """Heating (and cooling) thermostat on the comfort band, with setback and optimal start.

    The set point is the lower comfort bound of each zone plus ``offset``: the band's own
    unoccupied bound is the setback (the same band the MPC keeps and the KPIs count). With
    ``optimal_start`` the thermostat raises the set point early, so the zone is warm when the
    band rises: it looks ``max_lead`` ahead, and starts when the time left is no more than the
    warm-up needed at its heating rate (``warmup_rate``, then learned from each step at full
    power: an exponential average of the measured rise), like a building automation system's
    optimal start.

    comfort_band: ``TZonMin_<z>`` [K] on a UTC index; zones: the zones to control (default:
    every ``TZonMin_<z>`` of the band); offset: set point above the lower bound [K]; mode:
    ``pi`` (proportional-integral with anti-windup) or ``hysteresis`` (on below set point -
    ``deadband``/2, off above + ``deadband``/2); kp: proportional gain [1/K]; ti: integral time
    [s]; deadband: [K]; control: name pattern of the heater signal (``conHea_{zone}``,
    0..``u_max``); optimal_start: start the morning warm-up early; warmup_rate: first guess of
    the rise at full power [K/s]; max_lead: [s] the longest early start; learn: adapt the rate.

    Cooling, for the ``cooling_zones`` (each needs ``TZonMax_<z>`` in the band): the cooling
    set point is the upper bound minus ``cooling_offset`` [K], with its own PI (or hysteresis)
    on ``cooling_control`` (``conCoo_{zone}``, 0..``u_max``). The two set points keep at least
    ``min_gap`` [K] between them (the deadband: a narrower band moves both to its middle plus
    and minus half the gap), and a zone never heats and cools in the same step unless it is in
    ``allow_simultaneous``: while one acts, the other is off and its integral is cleared.
    """

    comfort_band: pd.DataFrame
    zones: tuple = ()
    offset: float = 0.5
    mode: str = "pi"
    kp: float = 0.5
    ti: float = 1800.0
    deadband: float = 1.0
    control: str = "conHea_{zone}"
    u_max: float = 1.0
    optimal_start: bool = False
    warmup_rate: float = 2.0 / 3600.0
    max_lead: float = 4 * 3600.0
    learn: bool = True
    cooling_zones: tuple = ()
    cooling_offset: float = 0.5
    cooling_control: str = "conCoo_{zone}"
    min_gap: float = 1.0
    allow_simultaneous: tuple = ()
    _integral: dict = field(default_factory=dict, repr=False)
    _on: dict = field(default_factory=dict, repr=False)
    _rate: dict = field(default_factory=dict, repr=False)
    _last: dict = field(default_factory=dict, repr=False)
    _bands: dict = field(default_factory=dict, repr=False)  # column -> (band, stamps, step, values)

    def __post_init__(self) -> None:
        if self.mode not in ("pi", "hysteresis"):
            raise DataError(
                "unknown thermostat mode", expected="'pi' or 'hysteresis'", found=repr(self.mode)
            )
        if not self.zones:
            self.zones = tuple(
                c.removeprefix("TZonMin_")
                for c in self.comfort_band.columns
                if c.startswith("TZonMin_")
            )
        missing = [z for z in self.zones if f"TZonMin_{z}" not in self.comfort_band.columns]
        if missing:
            raise DataError(
                "the comfort band lacks a zone",
                column=f"TZonMin_{missing[0]}",
                expected="TZonMin_<zone>",
                found=str(list(self.comfort_band.columns)),
            )

        self.cooling_zones = tuple(self.cooling_zones)
        missing = [z for z in self.cooling_zones if f"TZonMax_{z}" not in self.comfort_band.columns]
        if missing:
            raise DataError(
                "the comfort band lacks the upper bound of a cooled zone",
                column=f"TZonMax_{missing[0]}",
                expected="TZonMax_<zone>",
                found=str(list(self.comfort_band.columns)),
            )
        if not self.min_gap >= 0:
            raise DataError(
                "the thermostat's deadband between heating and cooling must be >= 0",
                expected="min_gap >= 0 [K]",
                found=str(self.min_gap),
            )
        if not (self.warmup_rate > 0 and self.max_lead >= 0):
            raise DataError(
                "optimal start needs a positive warm-up rate and a lead >= 0",
                expected="warmup_rate > 0 [K/s], max_lead >= 0 [s]",
                found=f"warmup_rate={self.warmup_rate}, max_lead={self.max_lead}",
            )

    def reset(self) -> None:
        """Forget the run so far; the comfort band is read again (once) at the next step."""
        self._integral.clear()
        self._on.clear()
        self._rate.clear()
        self._last.clear()
        self._bands.clear()

    def _bound(self, column: str, t: pd.Timestamp) -> float:
        """``hold(comfort_band[column], [t], "comfort band")[0]``, the same value and the same
        error; the column's stamps and values are read once per run (at the first step after
        :meth:`reset`) and each step is one ``searchsorted``."""
        band = self.comfort_band
        hit = self._bands.get(column)
        if hit is None or hit[0] is not band:
            hit = self._bands[column] = (band, *_held_reader(band, column))
        _, src, late, values = hit
        if src is not None and isinstance(t, pd.Timestamp) and t.tzinfo is not None:
            ns = t.value
            if src[0] <= ns <= src[-1] + late:
                v = float(values[max(int(src.searchsorted(ns, side="right")) - 1, 0)])
                if math.isfinite(v):
                    return v
        return float(hold(band[column], pd.DatetimeIndex([t]), "comfort band")[0])

    def setpoint(self, t: pd.Timestamp, zone: str) -> float:
        """Set point at ``t`` [K]: the lower comfort bound plus ``offset``."""
        return self._bound(f"TZonMin_{zone}", t) + self.offset

    def setpoints(self, t: pd.Timestamp, zone: str) -> tuple[float, float]:
        """``(heating, cooling)`` set points at ``t`` [K], at least ``min_gap`` apart."""
        heat = self.setpoint(t, zone)
        cool = self._bound(f"TZonMax_{zone}", t) - self.cooling_offset
        if cool - heat < self.min_gap:
            mid = 0.5 * (heat + cool)
            heat, cool = mid - 0.5 * self.min_gap, mid + 0.5 * self.min_gap
        return heat, cool

    def _act(self, key, err: float, dt: float) -> float:
        """PI (or hysteresis) output 0..``u_max`` for an error [K] (positive: act)."""
        if self.mode == "hysteresis":
            on = self._on.get(key, False)
            if err > self.deadband / 2:
                on = True
            elif err < -self.deadband / 2:
                on = False
            self._on[key] = on
            return self.u_max if on else 0.0
        i_prev = self._integral.get(key, 0.0)
        u_raw = self.kp * (err + i_prev / self.ti)
        u = 0.0 if u_raw < 0.0 else (1.0 if u_raw > 1.0 else u_raw)  # np.clip to 0..1
        if u == u_raw or (u_raw > 1.0 and err < 0) or (u_raw < 0.0 and err > 0):
            self._integral[key] = i_prev + err * dt  # integrate unless it winds up
        return u * self.u_max

    def _early(self, t: pd.Timestamp, zone: str, temp: float, now: float, dt: float) -> float:
        """The set point with optimal start: the next higher set point within ``max_lead`` if
        the warm-up to it takes at least the time left (minus this step)."""
        band = self.comfort_band[f"TZonMin_{zone}"]
        i0 = int(band.index.searchsorted(t, side="right"))
        i1 = int(band.index.searchsorted(t + pd.Timedelta(seconds=self.max_lead), side="right"))
        ahead = band.iloc[i0:i1]
        higher = ahead[ahead.to_numpy(dtype=float) + self.offset > now + 1e-9]
        if higher.empty:
            return now
        t_rise, target = higher.index[0], float(higher.iloc[0]) + self.offset
        rate = self._rate.get(zone, self.warmup_rate)
        needed = max(target - temp, 0.0) / rate  # [s]
        left = (t_rise - t).total_seconds()
        return target if left <= needed + dt else now

    def _learn(self, zone: str, t: pd.Timestamp, temp: float) -> None:
        last = self._last.get(zone)
        if last is not None and self.learn:
            t_prev, temp_prev, u_prev = last
            span = (t - t_prev).total_seconds()
            rise = (temp - temp_prev) / span if span > 0 else 0.0
            if u_prev >= 0.99 * self.u_max and rise > 0:
                old = self._rate.get(zone, self.warmup_rate)
                self._rate[zone] = 0.7 * old + 0.3 * rise

    def decide(self, t: pd.Timestamp, measurement: pd.Series, dt: float) -> dict[str, float]:
        out = {}
        for z in self.zones:
            name = f"TZon_{z}"
            if name not in measurement.index:
                raise DataError(
                    "the thermostat needs the zone temperature",
                    column=name,
                    expected=name,
                    found=str(list(measurement.index)),
                )
            temp = float(measurement[name])
            sp = self.setpoint(t, z)
            if self.optimal_start:
                self._learn(z, t, temp)
                sp = self._early(t, z, temp, sp, dt)
            cooled = z in self.cooling_zones
            if cooled:
                sp_heat, sp_cool = self.setpoints(t, z)
                sp = sp + (sp_heat - self.setpoint(t, z))  # the gap may lower it
            u = self._act(z, sp - temp, dt)
            if cooled:
                u_cool = self._act(("cool", z), temp - sp_cool, dt)
                if z not in self.allow_simultaneous and u > 0 and u_cool > 0:
                    # one acts: the one whose set point is further off
                    if sp - temp >= temp - sp_cool:
                        u_cool = 0.0
                    else:
                        u = 0.0
                if z not in self.allow_simultaneous:
                    if u_cool > 0:
                        self._integral.pop(z, None)
                        self._on[z] = False
                    elif u > 0:
                        self._integral.pop(("cool", z), None)
                        self._on[("cool", z)] = False
                out[self.cooling_control.format(zone=z)] = u_cool
            self._last[z] = (t, temp, u)
            out[self.control.format(zone=z)] = u
        return out


def _held_reader(band: pd.DataFrame, column: str) -> tuple:
    """``(ns stamps, typical step [ns], float values)`` of a band column for
    :meth:`Thermostat._bound`, or ``(None, 0, None)`` when :func:`hold` must read it (a column
    missing, repeated or not numeric, an index that is not UTC-aware, sorted and unique)."""
    if column not in band.columns:
        return None, 0, None
    series = band[column]
    index = series.index if isinstance(series, pd.Series) else None
    if not (
        isinstance(index, pd.DatetimeIndex)
        and index.tz is not None
        and len(index) > 0
        and index.is_monotonic_increasing
        and index.is_unique
    ):
        return None, 0, None
    try:
        values = series.to_numpy(dtype=float)
    except (TypeError, ValueError):
        return None, 0, None
    src = index.as_unit("ns").asi8
    late = pd.Timedelta(np.median(np.diff(src)), "ns").value if src.size > 1 else 0  # as hold
    return src, late, values


@dataclass
class FixedSchedule:
    """Controls from a fixed schedule: a DataFrame of control values on a UTC index (held).

    Use :meth:`daily` for "heat at ``level`` from ``on_hour`` to ``off_hour`` local time".
    """

    schedule: pd.DataFrame

    def reset(self) -> None:
        """A schedule keeps no state."""

    def decide(self, t: pd.Timestamp, measurement: pd.Series, dt: float) -> dict[str, float]:
        times = pd.DatetimeIndex([t])
        return {
            c: float(hold(self.schedule[c], times, f"schedule of {c}")[0])
            for c in self.schedule.columns
        }

    @classmethod
    def daily(
        cls,
        index: pd.DatetimeIndex,
        controls,
        on_hour: float,
        off_hour: float,
        level: float = 1.0,
        off_level: float = 0.0,
        tz: str | None = None,
    ) -> FixedSchedule:
        """The same local-time window every day: ``level`` inside, ``off_level`` outside."""
        local = index.tz_convert(tz) if tz else index
        hour = np.asarray(local.hour + local.minute / 60.0, dtype=float)
        inside = (
            (hour >= on_hour) & (hour < off_hour)
            if on_hour <= off_hour
            else ((hour >= on_hour) | (hour < off_hour))
        )
        values = np.where(inside, level, off_level)
        return cls(pd.DataFrame({c: values for c in controls}, index=index))
