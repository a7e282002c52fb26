"""Receding-horizon control: the closed loop, baseline controllers, forecasts and KPIs."""

from core.control.baselines import FixedSchedule, Thermostat
from core.control.forecast import error_growth, forecast, noise_spec
from core.control.kpis import (
    EXTRA_UNITS,
    KPI_UNITS,
    electric_power,
    kpis,
    peak_15min,
    thermal_discomfort,
    window_means,
)
from core.control.loop import Adaptive, ClosedLoopResult, run_baseline, run_closed_loop
from core.control.plant import ModelSystem

__all__ = [
    "EXTRA_UNITS",
    "KPI_UNITS",
    "Adaptive",
    "ClosedLoopResult",
    "FixedSchedule",
    "ModelSystem",
    "Thermostat",
    "electric_power",
    "error_growth",
    "forecast",
    "kpis",
    "noise_spec",
    "peak_15min",
    "run_baseline",
    "run_closed_loop",
    "thermal_discomfort",
    "window_means",
]
