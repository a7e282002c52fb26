"""Studies on measured data: a BMS export replayed through :class:`core.systems.MeasuredSystem`.

A study whose ``system.kind`` is ``"measured"`` reads the measurements CSV with its column map
(:func:`core.exodata.read_csv`: units, time zone, cleaning), puts it on the study's measurement
grid, derives the RC model's controls from what was recorded, fits and validates the model on
the recorded periods, and then runs MPC and the baseline **on the fitted model as the plant**
(:class:`core.control.ModelSystem`): a recorded building cannot be driven from here.

Policies
--------
* **Grid.** Rows are used as they are when they are ``system.step`` apart, none missing, on
  whole multiples of it (10-minute rows at :00, :10...); otherwise (another rate, skipped rows,
  stamps at :05) the reader resamples them to that grid: temperatures interpolated, powers and
  signals time-weighted over ``[t, t + step)``.
* **Controls.** A model control (``conHea_<z>``, ``QHea_<z>``) is taken from its own column when
  mapped, else from the heater power the model computes from it alone (``PHea_<z> =
  QHeaMax_<z> * conHea_<z>`` for the signal heater, so ``conHea_<z> = PHea_<z> /
  QHeaMax_<z>``). As for every rate the readers handle, a heater power or signal stamped ``t``
  holds over ``[t, t + step)``. A derived signal above 1 means the measured power exceeds the
  model's heater capacity, which a note reports.
* **Weather and gains.** A measured column that is an exogenous variable (``weaTDryBul``,
  ``intConGai_<z>``...) replaces the weather file's or load profile's values where it was
  measured (a note names the span); elsewhere (e.g. the closed-loop period) those stay.
* **Coverage.** The data must cover the training and validation periods (first row at or before
  the start, last row at or after the end) and hold at least 3 samples of each fitted output
  and no missing control inside them; otherwise a :class:`ScenarioError` names the period, the
  file and the span it covers.
* **Plant start.** Both closed loops start from the same state: zone air at the scenario's
  initial temperature, the other nodes of the fitted model in steady state with that air and
  the outdoor temperatures at the start, without sun, internal gains or heating (as the
  emulator starts its walls).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from core.errors import ScenarioError
from core.scenario import inputs as ins
from core.scenario.schema import Scenario

PLANT_NOTE = (
    "measured system: a recorded building cannot be driven from here, so the MPC and the "
    "baseline run on the fitted RC model as the plant; there is no plant-model mismatch, so "
    "their KPIs are those of the model, not measurements of the building"
)
_EXOGENOUS_KINDS = ("weather", "gains")


@dataclass(frozen=True)
class MeasuredData:
    """The measured CSV on the study's measurement grid (UTC, glossary names, base units).

    frame: every mapped column plus the derived controls; controls: the model's controls;
    exogenous: measured columns that are weather or internal gains; meta: the reader's metadata;
    notes: plain sentences on what was derived, replaced or resampled.
    """

    frame: pd.DataFrame
    controls: pd.DataFrame
    exogenous: tuple[str, ...]
    meta: dict
    notes: list[str] = field(default_factory=list)

    @property
    def label(self) -> str:
        """``sources.<name> (<file>)`` for messages."""
        return self.meta.get("label", "the measured data")


def _local(ts: pd.Timestamp, tz: str | None) -> str:
    return f"{ts.tz_convert(tz or 'UTC'):%Y-%m-%d %H:%M}"


def read_measured(scenario: Scenario, inputs: dict[str, bytes], model, tz: str | None):
    """Read the ``system.source`` CSV and derive the model's controls: a :class:`MeasuredData`.

    Raises :class:`ScenarioError` when a fitted output or a control cannot be found, or the
    data do not cover the training or validation period; the reader's :class:`DataError` (bad
    cell, unit, time stamp) passes through as is.
    """
    from core.variables import lookup

    name = scenario.system.source
    step = float(scenario.system.step)
    # read once: resampled to the study's step only when the rows are not on it already
    frame, meta = ins.read_csv_source(scenario, inputs, name, resample=f"{step:g}s",
                                      resample_off_grid_only=True)  # fmt: skip
    label = f"the measured data ({meta.get('file') or name})"
    notes: list[str] = []
    if len(frame) < 2:
        raise ScenarioError(
            f"{ins.where('sources.measured')}: {label} hold {len(frame)} row(s); the fit needs "
            "a series"
        )
    if meta["resampled"]:
        file_step = float(meta.get("source_step_s") or np.nan)
        notes.append(
            f"{label}: sampled every {file_step:g} s (median), resampled to the study's "
            f"sample interval of {step:g} s"
        )
    meta = dict(meta, label=label)
    outputs = ins.fitted_outputs(scenario, model)
    missing = [o for o in outputs if o not in frame.columns]
    if missing:
        raise ScenarioError(
            f"{ins.where('sources.measured')}: no column of {label} is the "
            f"{_plain(missing[0])}, which the model is fitted to; pick that column's variable "
            f"in the mapping table (mapped now: {_plain_list(frame.columns)})"
        )
    controls, more = model_controls(model, frame, label)
    notes += more
    data = frame.join(controls[[c for c in controls.columns if c not in frame.columns]])
    _check_periods(scenario, data, controls, outputs, label, tz)
    exo_cols = [c for c in frame.columns if lookup(c).kind in _EXOGENOUS_KINDS]
    return MeasuredData(data, controls, tuple(exo_cols), meta, notes)


def _plain(name: str) -> str:
    """A variable as the wizard shows it, with its code: ``'Zone air temperature (z1)'
    (TZon_z1)`` (:func:`core.variables.plain_label`)."""
    from core.variables import plain_label

    plain = plain_label(name)
    return name if plain == name else f"'{plain}' ({name})"


def _plain_list(names) -> str:
    return ", ".join(_plain(n) for n in sorted(names)) or "nothing"


def model_controls(model, frame: pd.DataFrame, label: str = "the measured data"):
    """The model's controls from the measured columns: ``(DataFrame, notes)``.

    A control is its own column when mapped, else the power output that depends on it alone
    divided by its factor (``conHea_<z> = PHea_<z> / QHeaMax_<z>``, ``conCoo_<z> = PCoo_<z> /
    QCooMax_<z>``; a heat pump's times its COP at the measured outdoor temperature) [1 or W].
    """
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model: its linear rows
        from core.models.nonlinear import output_rows

        C, D = output_rows(model)
    else:
        _, _, _, C, D, _F = model.linear()
    out, notes = {}, []
    for j, control in enumerate(model.controls):
        if control in frame.columns:
            out[control] = frame[control]
            continue
        source = None
        for i, name in enumerate(model.outputs):
            row = D[i]
            if (
                name in frame.columns
                and abs(row[j]) > 0
                and np.count_nonzero(row) == 1
                and not np.any(C[i])
            ):
                source, factor = name, float(row[j])
                break
        if source is None:
            powers = [o for i, o in enumerate(model.outputs) if abs(D[i, j]) > 0 and o != "PTot"]
            also = f", or its {_plain(powers[0])} column [kW]" if powers else ""
            what = "cooling" if control.startswith(("conCoo_", "QCoo_")) else "heater"
            raise ScenarioError(
                f"Building data > Measured data: no column of {label} gives the "
                f"{_plain(control)}, which the model needs; map the {what} command column "
                f"[% or 0..1] to it{also} (mapped now: {_plain_list(frame.columns)})"
            )
        curve = model.power_curves.get(source, (None, None))[0]
        if curve is not None:  # a heat pump: the signal is P * COP(T_out) / capacity
            if "weaTDryBul" not in frame.columns:
                raise ScenarioError(
                    f"Building data > Measured data: {label} gives the {_plain(source)} of a heat "
                    f"pump but no outdoor temperature, so its COP and the {_plain(control)} are "
                    f"not known; map the outdoor temperature column, or the signal itself"
                )
            out[control] = frame[source] * curve.cop(frame["weaTDryBul"].to_numpy()) / factor
            notes.append(f"{control} = {source} * COP(weaTDryBul) / {factor:g} (heat pump)")
        else:
            out[control] = frame[source] / factor
            notes.append(f"{control} = {source} / {factor:g} (the model's heater factor)")
        hi = model.control_bounds.get(control, (None, None))[1]
        if hi is not None and np.isfinite(hi) and float(out[control].max()) > 1.02 * hi:
            notes.append(
                f"{control} reaches {float(out[control].max()):.2f} from {source}: the measured "
                f"power exceeds the model's heater capacity (check its parameters)"
            )
    return pd.DataFrame(out, index=frame.index), notes


def _check_periods(scenario, data, controls, outputs, label, tz) -> None:
    first, last = data.index[0], data.index[-1]
    span = f"{_local(first, tz)} to {_local(last, tz)}"
    for path, period in (
        ("estimation.period", scenario.estimation.period),
        ("validation.period", scenario.validation.period),
    ):
        if period is None:  # not set yet (a preview); a run asks for it first
            continue
        p0, p1 = period.bounds(tz)
        what = f"{ins.where(path)} ({_local(p0, tz)} to {_local(p1, tz)}, local time)"
        inside = data.loc[(data.index >= p0) & (data.index <= p1)]
        counts = inside[outputs].notna().sum() if len(inside) else pd.Series(0, index=outputs)
        if counts.max() == 0:
            raise ScenarioError(
                f"{what}: {label} have no measurements of {_plain_list(outputs)} in it "
                f"(they cover {span}); move the period inside that span"
            )
        if first > p0 or last < p1:
            raise ScenarioError(
                f"{what}: {label} cover only part of it (they cover {span}); move the period "
                "inside that span"
            )
        if counts.min() < 3:
            raise ScenarioError(
                f"{what}: {label} hold only {int(counts.min())} values of "
                f"{_plain(counts.idxmin())} "
                "in it (the fit needs at least 3)"
            )
        gaps = controls.loc[inside.index].isna()
        if gaps.any().any():
            col = gaps.any().idxmax()
            at = gaps.index[gaps[col]][0]
            raise ScenarioError(
                f"{what}: {label} miss the {_plain(col)} from {_local(at, tz)} (a gap longer than the "
                f"reader fills); the fit needs every heater signal, so move the period or fill "
                "the file"
            )


def with_measured_exogenous(exo: pd.DataFrame, data: MeasuredData, tz=None):
    """``exo`` with the measured weather/gain columns where they were measured: ``(frame,
    notes)``; values are interpolated in time onto ``exo``'s grid inside the measured span."""
    out = exo.copy()
    notes = []
    for col in data.exogenous:
        series = data.frame[col].dropna()
        if series.empty:
            continue
        inside = out.index[(out.index >= series.index[0]) & (out.index <= series.index[-1])]
        union = series.index.union(inside)
        values = series.reindex(union).interpolate(method="time").reindex(inside)
        out.loc[inside, col] = values.to_numpy()
        notes.append(
            f"{col}: measured values replace the weather file's / load profile's from "
            f"{_local(inside[0], tz)} to {_local(inside[-1], tz)}"
        )
    return out, notes


def plant_state(model, zone_temps: dict[str, float], d: np.ndarray) -> dict[str, float]:
    """A full state of ``model`` [K]: the given zone air temperatures [K], every other node in
    steady state with them under the disturbances ``d`` (model order, base units) and the
    controls at zero."""
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model: Newton on f
        from core.models.nonlinear import steady_state

        return steady_state(model, zone_temps, d)
    A, _B, E, *_ = model.linear()
    states = list(model.states)
    fixed = [i for i, s in enumerate(states) if s in zone_temps]
    free = [i for i, s in enumerate(states) if s not in zone_temps]
    x = np.zeros(len(states))
    x[fixed] = [zone_temps[states[i]] for i in fixed]
    if free:
        rhs = -(A[np.ix_(free, fixed)] @ x[fixed] + E[free] @ np.asarray(d, dtype=float))
        x[free] = np.linalg.solve(A[np.ix_(free, free)], rhs)
    return dict(zip(states, map(float, x), strict=True))


def model_plant(model, scenario: Scenario, exo: pd.DataFrame, start: pd.Timestamp, step: float):
    """The fitted model as the plant of the closed loops: ``(ModelSystem, x_init)``, where
    ``x_init`` names every state (see *Plant start*); measurements every ``step`` [s]."""
    from core.control import ModelSystem
    from core.optimization.series import interpolate
    from core.variables import lookup

    d0 = interpolate(exo, pd.DatetimeIndex([start]), model.disturbances, "exogenous data")[0]
    # the envelope on the steady profile between the zone air and the outdoor (and sky)
    # temperatures, without sun or internal gains (as the emulator starts its walls)
    d0 = np.where([lookup(n).quantity == "temperature" for n in model.disturbances], d0, 0.0)
    x_init = plant_state(model, ins.initial_state(scenario), d0)
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model: RK4 plant
        from core.control.nonlinear_plant import model_system

        return model_system(model, x0=x_init, output_step=step), x_init
    return ModelSystem(model, x0=x_init, output_step=step), x_init
