"""Receding-horizon control: the closed loop, baseline controllers, forecasts and KPIs."""

from core.control.baselines import FixedSchedule, Thermostat
from core.control.evaluation import Evaluation, evaluate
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
from core.control.tradeoff import EqualComfort, curves_from_kpis, equal_comfort, tradeoff_curves
from core.control.uncertainty import noise_for, seed_runs, seeds_from_kpis, spread

__all__ = [
    "EXTRA_UNITS",
    "KPI_UNITS",
    "Adaptive",
    "ClosedLoopResult",
    "EqualComfort",
    "Evaluation",
    "FixedSchedule",
    "ModelSystem",
    "Thermostat",
    "curves_from_kpis",
    "electric_power",
    "equal_comfort",
    "error_growth",
    "evaluate",
    "forecast",
    "kpis",
    "noise_for",
    "noise_spec",
    "peak_15min",
    "run_baseline",
    "run_closed_loop",
    "seed_runs",
    "seeds_from_kpis",
    "spread",
    "thermal_discomfort",
    "tradeoff_curves",
    "window_means",
]
