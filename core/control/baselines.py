"""Baseline controllers to compare MPC against: a thermostat and a fixed schedule.

A controller has ``reset()`` and ``decide(t, measurement, dt) -> {control: value}``: ``t`` is
the start of the control step [UTC], ``measurement`` the latest measured values (a Series of
glossary names, base units), ``dt`` the step [s]. They run in the same loop, on the same
system and period as the MPC (:func:`core.control.run_baseline`), so the KPIs compare.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from core.errors import DataError
from core.optimization.series import hold


@dataclass
class Thermostat:
    """Heating thermostat following the lower comfort bound of each zone.

    comfort_band: ``TZonMin_<z>`` [K] on a UTC index (the same band the MPC uses); zones: the
    zones to control (default: every ``TZonMin_<z>`` of the band); offset: set point above the
    lower bound [K]; mode: ``pi`` (proportional-integral with anti-windup) or ``hysteresis``
    (on below set point - ``deadband``/2, off above + ``deadband``/2); kp: proportional gain
    [1/K]; ti: integral time [s]; deadband: [K]; control: name pattern of the heater signal
    (``conHea_{zone}``, 0..``u_max``).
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
    _integral: dict = field(default_factory=dict, repr=False)
    _on: dict = field(default_factory=dict, repr=False)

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

    def reset(self) -> None:
        self._integral.clear()
        self._on.clear()

    def setpoint(self, t: pd.Timestamp, zone: str) -> float:
        """Set point at ``t`` [K]: the lower comfort bound plus ``offset``."""
        lo = hold(self.comfort_band[f"TZonMin_{zone}"], pd.DatetimeIndex([t]), "comfort band")
        return float(lo[0]) + self.offset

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
            err = self.setpoint(t, z) - float(measurement[name])
            if self.mode == "hysteresis":
                on = self._on.get(z, False)
                if err > self.deadband / 2:
                    on = True
                elif err < -self.deadband / 2:
                    on = False
                self._on[z] = on
                u = self.u_max if on else 0.0
            else:
                i_prev = self._integral.get(z, 0.0)
                u_raw = self.kp * (err + i_prev / self.ti)
                u = float(np.clip(u_raw, 0.0, 1.0))
                if u == u_raw or (u_raw > 1.0 and err < 0) or (u_raw < 0.0 and err > 0):
                    self._integral[z] = i_prev + err * dt  # integrate unless it winds up
                u *= self.u_max
            out[self.control.format(zone=z)] = u
        return out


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
