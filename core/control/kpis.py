"""Key performance indicators with BOPTEST's definitions, integrated exactly on a fine record.

BOPTEST (``kpis/kpi_calculator.py`` of ibpsa/project1-boptest) defines, per zone or per floor
area:

- ``tdis_tot`` thermal discomfort [K.h/zone]: for each zone, the integral of the deviation below
  the lower and above the upper comfort bound, summed, divided by the number of zones;
- ``ener_tot`` total energy [kWh/m2]: integral of the electric power, per floor area;
- ``cost_tot`` operational cost [$/m2]: integral of price times power, per floor area (plus the
  demand charges of each billing period when ``demand_charges`` are given, also reported alone
  as ``cost_dem``; BOPTEST has no demand charges);
- ``emis_tot`` emissions [kg/m2]: integral of emission factor times power, per floor area;
- ``pele_tot`` peak electric demand [kW/m2]: the largest 15-minute mean of the total electric
  power, per floor area;
- ``time_rat`` computation time ratio [1]: mean controller wall time per control step divided
  by the control step.

How the record is integrated
----------------------------
BOPTEST samples every 30 s and applies the trapezoidal rule. Here each signal is integrated as
what it is, so the result does not depend on the sample spacing where the signal is held:

- **Power is held**: a sample at ``t_k`` is the power over ``(t_{k-1}, t_k]`` (an FMU output
  read after a communication step under held inputs, :class:`core.control.ModelSystem`'s left
  limit). The first sample only opens the record. Energy is ``sum P_k (t_k - t_{k-1})``: exact
  for piecewise-constant power whose changes fall on samples (controls held over control steps).
- **Prices, emission factors and comfort bounds are held** from their own time stamps (each
  value until the next). Their integrals are exact: each record interval is split where they
  change (no smearing of a tariff step or a band change over a sample interval).
- **Temperatures are continuous**: linear between samples (the trapezoid on the fine record),
  and the deviation from a held bound is integrated exactly for that linear interpolant,
  including where it crosses the bound inside an interval.

Record the plant finely (1 minute or finer; the closed loop's record step) so that the
trapezoid on temperatures is accurate; powers and prices need no fine record to be exact, only
samples at the control step boundaries.

Coverage
--------
A NaN sample, or a spacing wider than ``max_gap``, leaves the intervals it touches unknown; they
are never bridged. By default that is a :class:`core.errors.DataError` naming the column and the
time. With ``allow_gaps=True`` the integrals run over the known intervals only and ``coverage``
[1] says which fraction of the period they cover (the smallest over the signals used; 1.0 for a
complete record, always reported).

Peak windows
------------
``pele_tot`` takes 15-minute windows counted **from the first sample (the test start)**, like
BOPTEST (which resamples its results on a time-since-start index), and each window's mean is the
exact time average of the held power over it (the last window may be shorter: its mean is over
its own length). Why from the start: the KPIs follow BOPTEST so that results can be set beside
its own. Utility meters count clock quarter hours instead; the two agree whenever the test starts
on a quarter hour (:00, :15, :30, :45), as every study period on the hour does;
``peak_origin="clock"`` takes clock quarter hours.

Everything is in base units on the way in (K, W, $/J, kg/J, s); only the returned KPIs are in the
BOPTEST units above.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

from core.errors import DataError
from core.models.series import check_index, hold

KPI_UNITS: dict[str, str] = {
    "tdis_tot": "K.h/zone",
    "ener_tot": "kWh/m2",
    "cost_tot": "$/m2",
    "emis_tot": "kg/m2",
    "pele_tot": "kW/m2",
    "time_rat": "1",
}
"""Unit of each BOPTEST KPI, as BOPTEST reports it."""

EXTRA_UNITS: dict[str, str] = {"cost_dem": "$/m2", "coverage": "1"}
"""Units of the figures reported beside the BOPTEST KPIs: the demand-charge part of
``cost_tot`` and the record's coverage."""

ALIASES: dict[str, str] = {"time_rat_tot": "time_rat"}
"""Old KPI names of stored runs -> BOPTEST's names (for readers of older stores)."""

RECORD_STEP = 60.0
"""[s] the record step of a study's closed loops (BOPTEST samples every 30 s; 60 s keeps the
trapezoid on zone temperatures within 0.1 % of a 30-s record on the sample study)."""

PEAK_WINDOW_S = 900.0
"""[s] the averaging window of the peak-demand KPI."""

_J_PER_KWH = 3.6e6
_ZONE_TEMP = re.compile(r"^TZon_(.+)$")


# -- the record ---------------------------------------------------------------------------------


class _Record:
    """The record's time axis [s since its first sample] and which intervals are known."""

    def __init__(self, index: pd.DatetimeIndex, max_gap: float | None) -> None:
        self.index = index
        self.t = (index - index[0]).total_seconds().to_numpy(dtype=float)
        self.dt = np.diff(self.t)
        if max_gap is None:
            max_gap = 2.0 * float(np.median(self.dt)) if len(self.dt) else np.inf
        self.max_gap = float(max_gap)
        self.gap = self.dt > self.max_gap * (1 + 1e-9)

    @property
    def span(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    def coverage(self, known: np.ndarray) -> float:
        return float(np.sum(self.dt[known]) / self.span) if self.span > 0 else 0.0

    def seconds(self, times) -> np.ndarray:
        return (pd.DatetimeIndex(times) - self.index[0]).total_seconds().to_numpy(dtype=float)


def _refuse_unknown(record: _Record, known: np.ndarray, column: str, allow_gaps: bool) -> None:
    if allow_gaps or known.all():
        return
    k = int(np.argmin(known))
    t0, t1 = record.index[k], record.index[k + 1]
    why = "a gap" if record.gap[k] else "a missing (NaN) sample"
    raise DataError(
        f"the record has {why} between {t0} and {t1}: the KPIs would bridge it",
        column=column,
        expected=f"finite samples at most {record.max_gap:g} s apart (or allow_gaps=True for "
        "KPIs over the known intervals with their coverage)",
        found=f"{why} from {t0} to {t1}",
    )


def _series_of(values, name: str):
    """A number or a Series (from a Series or a DataFrame with column ``name``/one column)."""
    if values is None or np.isscalar(values):
        return values
    if isinstance(values, pd.DataFrame):
        if name in values.columns:
            values = values[name]
        elif values.shape[1] == 1:
            values = values.iloc[:, 0]
        else:
            raise DataError(
                f"cannot tell which column holds '{name}'",
                column=name,
                expected=f"a column named '{name}'",
                found=f"columns {list(values.columns)}",
            )
    if not isinstance(values, pd.Series):
        raise DataError(
            f"'{name}' must be a number or a time series",
            column=name,
            expected="float, Series or DataFrame",
            found=type(values).__name__,
        )
    check_index(values, f"'{name}'")
    return values.astype(float)


def _split(record: _Record, held, name: str):
    """The record's intervals split where the held signal ``held`` changes.

    Returns ``(g, v, owner)``: sub-interval edges [s] (every record time and every change of
    ``held`` inside the record), the held value on each sub-interval, and the record interval
    each sub-interval belongs to. ``held`` must start at or before the first sample (nothing is
    back-filled) and reach the last.
    """
    t = record.t
    if held is None or np.isscalar(held):
        v = np.full(len(t) - 1, np.nan if held is None else float(held))
        return t, v, np.arange(len(t) - 1)
    inside = held.index[(held.index > record.index[0]) & (held.index < record.index[-1])]
    g = np.union1d(t, record.seconds(inside))
    starts = record.index[0] + pd.to_timedelta(g[:-1], unit="s")
    # the value held at each sub-interval start; ``hold`` refuses a series that starts after
    # the record or stops short of it, and NaN where it is read
    v = hold(held, pd.DatetimeIndex(starts).as_unit("ns"), f"'{name}'")
    if len(g) > 1:
        hold(held, record.index[-1:], f"'{name}'")  # it must reach the record's end
    owner = np.searchsorted(t, g[:-1], side="right") - 1
    return g, v, owner


def _held_integral(record: _Record, held, name: str) -> np.ndarray:
    """The integral of a held signal over each record interval [unit.s]."""
    g, v, owner = _split(record, held, name)
    return np.bincount(owner, weights=v * np.diff(g), minlength=len(record.dt))


# -- signals ------------------------------------------------------------------------------------


POWER_PREFIXES = ("PHea_", "PCoo_")
"""Electric powers per zone that the total sums when no ``PTot`` is recorded (heating and
cooling: BOPTEST's energy and peak KPIs cover all electric power)."""


def electric_power(frame: pd.DataFrame) -> pd.Series:
    """Total electric power [W]: ``PTot`` if recorded, else the sum of the ``PHea_<z>`` and
    ``PCoo_<z>`` columns (NaN where a sample lacks a zone's power)."""
    if "PTot" in frame.columns:
        return frame["PTot"].astype(float)
    cols = [c for c in frame.columns if c.startswith(POWER_PREFIXES)]
    if not cols:
        raise DataError(
            "no electric power in the results",
            expected="a column PTot or PHea_<zone> or PCoo_<zone>",
            found=f"columns {list(frame.columns)}",
        )
    return frame[cols].astype(float).sum(axis=1, min_count=len(cols))


def _positive_part_integral(d0: np.ndarray, d1: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Exact integral of ``max(d, 0)`` for ``d`` linear from ``d0`` to ``d1`` over ``h``."""
    both = (d0 >= 0) & (d1 >= 0)
    cross = (d0 > 0) != (d1 > 0)
    out = np.where(both, 0.5 * (d0 + d1) * h, 0.0)
    pos = np.maximum(d0, d1)
    width = np.abs(d0) + np.abs(d1)
    with np.errstate(invalid="ignore", divide="ignore"):
        tri = np.where(width > 0, 0.5 * pos * pos / width * h, 0.0)
    return np.where(cross & ~both, tri, out)


def _zone_discomfort(record: _Record, temp: np.ndarray, lo, hi, zone: str):
    """[K.s] per record interval and the known mask, for one zone."""
    known = np.isfinite(temp[:-1]) & np.isfinite(temp[1:]) & ~record.gap
    total = np.zeros(len(record.dt))
    T = np.where(np.isfinite(temp), temp, 0.0)
    for bound, sign, name in ((lo, 1.0, f"TZonMin_{zone}"), (hi, -1.0, f"TZonMax_{zone}")):
        if bound is None:
            continue
        g, v, owner = _split(record, bound, name)
        Tg = np.interp(g, record.t, T)
        d0 = sign * (v - Tg[:-1])
        d1 = sign * (v - Tg[1:])
        part = _positive_part_integral(d0, d1, np.diff(g))
        total += np.bincount(owner, weights=part, minlength=len(record.dt))
    return np.where(known, total, 0.0), known


def thermal_discomfort(
    frame: pd.DataFrame,
    comfort_band: pd.DataFrame,
    zones: list[str] | None = None,
    *,
    allow_gaps: bool = False,
    max_gap: float | None = None,
) -> dict[str, float]:
    """Thermal discomfort per zone [K.h] (BOPTEST's ``tdis`` per zone, integrated exactly for
    temperatures linear between samples and bounds held from their own time stamps).

    frame: ``TZon_<z>`` [K] on a UTC index; comfort_band: ``TZonMin_<z>``, ``TZonMax_<z>`` [K]
    (a missing bound is no bound); allow_gaps, max_gap: see the module's *Coverage*.
    """
    check_index(frame, "KPI input")
    record = _Record(frame.index, max_gap)
    out, _ = _discomfort(record, frame, comfort_band, zones, allow_gaps)
    return out


def _discomfort(record, frame, band, zones, allow_gaps):
    if zones is None:
        zones = [m.group(1) for c in frame.columns if (m := _ZONE_TEMP.match(c))]
    out, coverage = {}, 1.0
    for z in zones:
        col = f"TZon_{z}"
        if col not in frame.columns:
            raise DataError(
                f"no temperature for zone '{z}'", column=col, expected=col, found="no such column"
            )
        lo = _series_of(band[f"TZonMin_{z}"], f"TZonMin_{z}") if f"TZonMin_{z}" in band else None
        hi = _series_of(band[f"TZonMax_{z}"], f"TZonMax_{z}") if f"TZonMax_{z}" in band else None
        per, known = _zone_discomfort(record, frame[col].to_numpy(dtype=float), lo, hi, z)
        _refuse_unknown(record, known, col, allow_gaps)
        coverage = min(coverage, record.coverage(known))
        out[z] = float(np.sum(per) / 3600.0)
    return out, coverage


def window_means(
    power: pd.Series, window: float = PEAK_WINDOW_S, origin: str = "start", max_gap=None
) -> pd.Series:
    """Exact mean of a held power [W] over consecutive windows of ``window`` [s].

    Windows start at the first sample (``origin="start"``, BOPTEST's) or on the clock
    (``"clock"``: multiples of ``window`` since midnight UTC, i.e. clock quarter hours for 15
    min); each mean is over the part of the window the record covers and knows (NaN where none).
    Indexed by window start.
    """
    check_index(power, "power")
    record = _Record(power.index, max_gap)
    p = power.to_numpy(dtype=float)[1:]
    known = np.isfinite(p) & ~record.gap
    energy = np.concatenate([[0.0], np.cumsum(np.where(known, p, 0.0) * record.dt)])
    covered = np.concatenate([[0.0], np.cumsum(np.where(known, record.dt, 0.0))])
    if origin == "start":
        first = 0.0
    elif origin == "clock":
        t0 = power.index[0]
        since = (t0 - t0.normalize()).total_seconds()
        first = -(since % window)
    else:
        raise DataError("unknown peak origin", expected="'start' or 'clock'", found=repr(origin))
    edges = np.arange(first, record.t[-1], window)
    edges = np.append(edges, record.t[-1])
    q = np.clip(edges, 0.0, record.t[-1])
    r = np.clip(np.searchsorted(record.t, q, side="left"), 1, len(record.t) - 1)
    frac = q - record.t[r - 1]
    rate = np.where(known, p, 0.0)[r - 1]
    on = np.where(known, 1.0, 0.0)[r - 1]
    E = energy[r - 1] + rate * frac
    C = covered[r - 1] + on * frac
    dE, dC = np.diff(E), np.diff(C)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = np.where(dC > 0, dE / dC, np.nan)
    starts = power.index[0] + pd.to_timedelta(edges[:-1], unit="s")
    return pd.Series(means, index=pd.DatetimeIndex(starts), name="power")


def peak_15min(power: pd.Series, origin: str = "start") -> float:
    """Largest 15-minute mean of a held power series [W] (windows from the first sample, like
    BOPTEST; ``origin="clock"`` for clock quarter hours)."""
    return float(np.nanmax(window_means(power, PEAK_WINDOW_S, origin).to_numpy()))


def kpis(
    frame: pd.DataFrame,
    comfort_band: pd.DataFrame | None = None,
    prices=None,
    area: float = 1.0,
    emission_factor=None,
    step: float | None = None,
    control_times=None,
    *,
    demand_charges=(),
    allow_gaps: bool = False,
    max_gap: float | None = None,
    peak_origin: str = "start",
) -> dict[str, float | None]:
    """BOPTEST's core KPIs of a run (see the module docstring for how each is integrated).

    frame: the record on a UTC index with ``TZon_<z>`` [K] and ``PTot`` or ``PHea_<z>`` [W];
    its column ``timCon`` [s] (controller wall time per control step), if present, feeds the
    time ratio unless ``control_times`` is given.
    comfort_band: ``TZonMin_<z>``, ``TZonMax_<z>`` [K] held; prices: ``price`` [$/J] held
    (number, Series or DataFrame); area: floor area [m2]; emission_factor: [kg/J] held (number,
    Series or DataFrame with ``emiFac``); step: control step [s]; control_times: wall time of
    each control step [s]; demand_charges: :class:`core.exodata.DemandCharge` list, billed per
    billing period on the 15-minute window means (added to ``cost_tot``, alone in
    ``cost_dem``); allow_gaps, max_gap [s]: see *Coverage*; peak_origin: see *Peak windows*.

    Returns ``tdis_tot`` [K.h/zone], ``ener_tot`` [kWh/m2], ``cost_tot`` [$/m2], ``emis_tot``
    [kg/m2], ``pele_tot`` [kW/m2], ``time_rat`` [1], ``coverage`` [1] and, with demand charges,
    ``cost_dem`` [$/m2]; a KPI without its inputs is None.
    """
    check_index(frame, "KPI input")
    if not area > 0:
        raise DataError("floor area must be positive", expected="area > 0 [m2]", found=str(area))
    if len(frame) < 2:
        raise DataError(
            "the record needs at least two samples to integrate",
            expected=">= 2 rows",
            found=f"{len(frame)} rows",
        )
    out: dict[str, float | None] = dict.fromkeys(KPI_UNITS)
    record = _Record(frame.index, max_gap)
    coverage = 1.0
    zones = [m.group(1) for c in frame.columns if (m := _ZONE_TEMP.match(c))]
    if comfort_band is not None and zones:
        per_zone, cov = _discomfort(record, frame, comfort_band, zones, allow_gaps)
        out["tdis_tot"] = sum(per_zone.values()) / len(zones)
        coverage = min(coverage, cov)
    power_series = electric_power(frame)
    p = power_series.to_numpy(dtype=float)[1:]  # held over the interval ending at each sample
    known = np.isfinite(p) & ~record.gap
    _refuse_unknown(
        record, known, "PTot" if "PTot" in frame else "PHea_<zone>/PCoo_<zone>", allow_gaps
    )
    coverage = min(coverage, record.coverage(known))
    p = np.where(known, p, 0.0)
    out["ener_tot"] = float(np.sum(p * record.dt) / _J_PER_KWH / area)
    if prices is not None:
        per = _held_integral(record, _series_of(prices, "price"), "price")
        out["cost_tot"] = float(np.sum(p * per) / area)
    if emission_factor is not None:
        per = _held_integral(record, _series_of(emission_factor, "emiFac"), "emiFac")
        out["emis_tot"] = float(np.sum(p * per) / area)
    means = window_means(power_series, PEAK_WINDOW_S, peak_origin, record.max_gap)
    out["pele_tot"] = float(np.nanmax(means.to_numpy())) / 1000.0 / area
    if demand_charges:
        dem = float(sum(ch.cost(means.dropna()) for ch in demand_charges)) / area
        out["cost_dem"] = dem
        out["cost_tot"] = (out["cost_tot"] or 0.0) + dem
    if control_times is None and "timCon" in frame.columns:
        control_times = frame["timCon"].dropna().to_numpy(dtype=float)
    if control_times is not None and step:
        times = np.asarray(control_times, dtype=float)
        if times.size:
            out["time_rat"] = float(np.mean(times) / step)
    out["coverage"] = coverage
    return out


def canonical(name: str) -> str:
    """A stored KPI name in BOPTEST's spelling (``time_rat_tot`` -> ``time_rat``)."""
    return ALIASES.get(name, name)
