"""The receding-horizon loop: estimate, forecast, solve, apply the first step, record.

:func:`run_closed_loop` runs MPC; :func:`run_baseline` runs a baseline controller
(:mod:`core.control.baselines`) through the same loop, system and period. Both return a
:class:`ClosedLoopResult` whose ``.to_frame()`` feeds :func:`core.control.kpis`.

The system has the stepping interface of :class:`core.systems.FMUSystem`: ``reset(start,
x_init=None)``, ``advance(until, exogenous, controls) -> measurements`` (UTC, glossary names,
base units) and ``close()``; :class:`core.control.ModelSystem` is the RC model as a plant.
"""

from __future__ import annotations

import inspect
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from core.control.forecast import DEFAULT_TAU, Forecaster, error_growth, noise_spec
from core.control.kpis import electric_power
from core.control.kpis import kpis as _kpis
from core.errors import DataError, InfeasibleError, MPCStudioError, OptimizationError
from core.optimization.series import horizon_nodes, step_times
from core.systems.ongrid import FrameArrays

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Adaptive:
    """Re-estimate the model every ``every_days`` on the last ``window_days`` of measurements.

    outputs: measured outputs to fit (default: the model's ``TZon_<z>``); max_iter: IPOPT
    iterations per re-estimation.
    """

    every_days: float = 1.0
    window_days: float = 2.0
    outputs: tuple = ()
    max_iter: int = 100


@dataclass
class ClosedLoopResult:
    """Everything a closed-loop run recorded.

    measurements: what the system reported (UTC, glossary names, base units); controls: the
    control applied over each step (index = step start); steps: per step ``status``,
    ``iterations``, ``t_solver`` [s], ``t_wall`` [s] (solve), ``timCon`` [s] (whole controller
    time: estimate + forecast + solve), ``objective`` and, for MPC, ``softened`` and
    ``peak:<charge>`` (the running peak [W] of each demand charge, from measured power); predictions:
    the predicted outputs at the end of each step (to compare with the next measurement);
    estimates: the state estimate at each step [K]; parameters: the parameter values after each
    re-estimation (adaptive runs) with the prediction RMSE before it; step: control step [s];
    demand_charges: the MPC problem's (billed in :meth:`kpis`); record_step: [s] the largest
    spacing of the measurements (the record the KPIs integrate).
    """

    measurements: pd.DataFrame
    controls: pd.DataFrame
    steps: pd.DataFrame
    predictions: pd.DataFrame
    estimates: pd.DataFrame
    parameters: pd.DataFrame
    step: float
    controller: str
    warnings: list = field(default_factory=list)
    demand_charges: tuple = ()
    record_step: float | None = None

    def to_frame(self) -> pd.DataFrame:
        """Measurements with the held controls and per-step statistics on one UTC index."""
        index = self.measurements.index.union(self.controls.index)
        frame = self.measurements.reindex(index)
        ctrl = self.controls.reindex(index, method="ffill")
        for c in ctrl.columns:
            if c not in frame.columns:
                frame[c] = ctrl[c]
        for c in ("timCon", "t_solver", "iterations", "objective"):
            if c in self.steps.columns:
                frame[c] = self.steps[c].reindex(index)
        pred = self.predictions.add_prefix("pred:")
        return frame.join(pred, how="left")

    def kpis(
        self,
        comfort_band=None,
        prices=None,
        area: float = 1.0,
        emission_factor=None,
        demand_charges=None,
        **options,
    ):
        """BOPTEST KPIs of this run (:func:`core.control.kpis`) on the measurements;
        demand_charges: default the MPC problem's (``()`` for none); options: ``allow_gaps``,
        ``max_gap``, ``peak_origin``."""
        charges = self.demand_charges if demand_charges is None else demand_charges
        return _kpis(
            self.measurements,
            comfort_band,
            prices,
            area,
            emission_factor,
            step=self.step,
            control_times=self.steps["timCon"].to_numpy(),
            demand_charges=tuple(charges),
            **options,
        )


def window(frame: pd.DataFrame, t0: pd.Timestamp, t1: pd.Timestamp, margin_h: float = 3.0):
    """Rows of ``frame`` from ``margin_h`` hours before ``t0`` to as much after ``t1`` (a cheap
    slice, so that per-step interpolation does not touch the whole period)."""
    margin = pd.Timedelta(hours=margin_h)
    i0 = max(int(frame.index.searchsorted(t0 - margin, side="left")) - 1, 0)
    i1 = int(frame.index.searchsorted(t1 + margin, side="right")) + 1
    return frame.iloc[i0:i1]


def _first_measurement(init, x_init, system) -> pd.Series:
    if isinstance(init, pd.DataFrame) and len(init):
        return init.iloc[-1]
    if x_init is not None:
        return pd.Series(dict(x_init), dtype=float)
    if hasattr(system, "state"):
        return pd.Series(system.state, dtype=float)
    raise DataError("no measurement at the start of the loop", expected="x_init={'TZon_<z>': K}")


class _Record:
    """What the loop has seen so far: measurements kept as the system returned them (arrays
    from a system with ``advance_values``, else frames), one group per control step, made
    into frames only when asked (adaptive re-estimation, demand charges, the result)."""

    def __init__(self) -> None:
        self.steps: list = []  # per control step: a list of chunks, (ns, values, columns) or frames
        self.control_times: list = []
        self.control_rows: list = []  # {control: value} applied from each step start

    def add_step(self, chunks: list) -> None:
        self.steps.append(chunks)

    @staticmethod
    def _frames(chunks) -> list:
        """The chunks as frames, consecutive array chunks of the same columns in one frame
        (what concatenating their frames one by one would give)."""
        out, run = [], []

        def flush():
            if run:
                ns = np.concatenate([c[0] for c in run])
                index = pd.DatetimeIndex(ns.view("M8[ns]"), name="time").tz_localize("UTC")
                out.append(pd.DataFrame(np.vstack([c[1] for c in run]), index=index,
                                        columns=run[0][2]))  # fmt: skip
                run.clear()

        for c in chunks:
            if isinstance(c, tuple) and (not run or c[2] is run[0][2] or c[2].equals(run[0][2])):
                run.append(c)
                continue
            flush()
            if isinstance(c, tuple):
                run.append(c)
            else:
                out.append(c)
        flush()
        return out

    def last_step(self) -> pd.DataFrame:
        """The measurements of the last control step (one frame)."""
        frames = self._frames(self.steps[-1])
        return frames[0] if len(frames) == 1 else pd.concat(frames)

    def measurements(self) -> pd.DataFrame:
        out = pd.concat(self._frames([c for step in self.steps for c in step]))
        return out[~out.index.duplicated(keep="last")].sort_index()

    def control_frame(self) -> pd.DataFrame:
        return _rows_frame(self.control_rows, self.control_times)


def _rows_frame(rows: list, names: list) -> pd.DataFrame:
    """``pd.DataFrame([pd.Series(row, name=n) for ...])`` built at once: rows of the same keys
    (the usual case) go in one constructor call; anything else takes the Series path."""
    if not rows:
        return pd.DataFrame([])
    keys = list(rows[0])
    if keys and all(len(r) == len(keys) and list(r) == keys for r in rows):
        index = pd.Index(names)
        return pd.DataFrame(rows, index=index, columns=keys)
    return pd.DataFrame([pd.Series(r, name=n) for r, n in zip(rows, names, strict=True)])


class _Exogenous:
    """The exogenous frame's time stamps read once, for the per-step window (:func:`window`)."""

    def __init__(self, frame: pd.DataFrame) -> None:
        self.frame = frame
        index = frame.index
        self.ns = index.as_unit("ns").asi8 if isinstance(index, pd.DatetimeIndex) else None

    def window(self, t0: pd.Timestamp, t1: pd.Timestamp, margin_h: float = 3.0):
        if self.ns is None or t0.tz is None:
            return window(self.frame, t0, t1, margin_h)
        margin = round(margin_h * 3600e9)
        i0 = max(int(np.searchsorted(self.ns, t0.value - margin, side="left")) - 1, 0)
        i1 = int(np.searchsorted(self.ns, t1.value + margin, side="right")) + 1
        return self.frame.iloc[i0:i1]


def _chunks(
    t: pd.Timestamp, step: float, record_step: float | None, until: pd.Timestamp | None = None
) -> list[pd.Timestamp]:
    """The ends of the advances inside the control step from ``t``: one, or every
    ``record_step`` (until: ``t + step``, if already known)."""
    if record_step is None:
        return [t + pd.Timedelta(seconds=step) if until is None else until]
    n = round(step / record_step)
    return [t + pd.Timedelta(seconds=record_step * (j + 1)) for j in range(n)]


def _check_record_step(step: float, record_step: float | None) -> float | None:
    if record_step is None:
        return None
    record_step = float(record_step)
    n = step / record_step if record_step > 0 else 0.0
    if not (record_step > 0 and n >= 1 and abs(n - round(n)) < 1e-9):
        raise DataError(
            "the record step must divide the control step",
            expected=f"a record step that divides {step:g} s (e.g. 60 s)",
            found=f"{record_step:g} s",
        )
    return record_step


def _run(
    system, controller, exogenous, start, end, step, progress, x_init, name, record_step=None
) -> ClosedLoopResult:
    record_step = _check_record_step(float(step), record_step)
    times = step_times(start, end, step)
    init = system.reset(times[0], x_init=x_init)
    meas = _first_measurement(init, x_init, system)
    rec = _Record()
    rec.add_step([pd.DataFrame([meas.to_numpy()], index=[times[0]], columns=meas.index)])
    stats, preds, ests = [], [], []
    pred_times, est_times = [], []
    exo = _Exogenous(exogenous)
    fast = getattr(system, "advance_values", None)  # arrays, controls as {name: value}
    # a system that samples a frame read once (the FMU) gets the whole frame so, not a window
    # of it each step
    whole = None
    if getattr(system, "samples_frame_arrays", False) and isinstance(exogenous, pd.DataFrame):
        whole = FrameArrays(exogenous)
    period = pd.Timedelta(seconds=step)
    for k, t in enumerate(times):
        t0 = time.perf_counter()
        u, info = controller(t, meas, float(step), rec)
        info["timCon"] = time.perf_counter() - t0
        until = t + period
        ex = whole if whole is not None else exo.window(t, until)
        held = u if fast is not None else pd.DataFrame([u], index=[t])  # held over the step
        parts = []
        for chunk_end in _chunks(t, float(step), record_step, until):
            if fast is not None:
                part = fast(chunk_end, ex, held)
                n = len(part[0])
            else:
                part = system.advance(chunk_end, ex, held)
                n = 0 if part is None else len(part)
            if n == 0:
                raise DataError(f"the system returned no measurement for {t} to {chunk_end}")
            parts.append(part)
        rec.add_step(parts)
        last = parts[-1]
        if fast is not None:
            meas = pd.Series(last[1][-1], index=last[2], name=pd.Timestamp(int(last[0][-1]), tz="UTC"))
        else:
            meas = last.iloc[-1]
        rec.control_times.append(t)
        rec.control_rows.append(dict(u))
        pred = info.pop("pred", None)
        x_hat = info.pop("x_hat", None)
        if pred is not None:
            preds.append(pred)
            pred_times.append(until)
            for c, v in pred.items():
                if c in meas.index:
                    info[f"err:{c}"] = float(meas[c]) - v
        if x_hat is not None:
            ests.append(x_hat)
            est_times.append(t)
        stats.append(info)
        if progress is not None:
            progress((k + 1) / len(times), f"{name}: step {k + 1} of {len(times)} ({t:%Y-%m-%d %H:%M})")
    measured = rec.measurements()
    spacing = (measured.index[1:] - measured.index[:-1]).total_seconds().to_numpy()
    spacing = spacing if len(spacing) else np.array([np.nan])
    return ClosedLoopResult(
        measurements=measured,
        controls=rec.control_frame(),
        steps=_rows_frame(stats, list(times)),
        predictions=_rows_frame(preds, pred_times),
        estimates=_rows_frame(ests, est_times),
        parameters=getattr(controller, "history", pd.DataFrame()),
        step=float(step),
        controller=name,
        warnings=list(getattr(controller, "warnings", [])),
        demand_charges=tuple(getattr(getattr(controller, "problem", None), "demand_charges", ())),
        record_step=float(np.max(spacing)),
    )


class _MPC:
    """The MPC controller: estimate the state, forecast, solve, keep the first control."""

    def __init__(
        self,
        system,
        model,
        problem,
        exogenous,
        estimator,
        noise,
        seed,
        adaptive,
        prices,
        x0,
        noise_tau=DEFAULT_TAU,
        hedge=0.0,
    ):
        self.system, self.model, self.problem = system, model, problem
        self.exogenous = exogenous
        self.estimator = estimator
        self.noise = noise_spec(noise)
        self.noise_tau = float(noise_tau)
        self.hedge = float(hedge)
        self.rng = np.random.default_rng(seed)
        self.adaptive = adaptive
        self.prices = prices
        self.x_hat = None if x0 is None else dict(x0)
        self.last_u: dict | None = None
        self.last_t: pd.Timestamp | None = None
        self.last_pred: dict = {}
        self.last_pred_state: dict | None = None
        self.last_d: np.ndarray | None = None
        self.peaks: dict = {}
        self.period_peaks: dict = {}  # {charge: {billing period: measured peak [W]}}
        self.history = pd.DataFrame()
        self.warnings: list = []
        self.start: pd.Timestamp | None = None
        self.next_fit: pd.Timestamp | None = None
        self.errors: list = []
        self._prices = prices
        if prices is None and "price" in exogenous.columns:
            self._prices = {"price": exogenous["price"]}
        self._forecaster = None
        self._kf_foh: tuple | None = None  # (estimator, whether update takes d_next)
        self._y_pos: tuple | None = None  # (measurement index, outputs, their positions)

    def _forecast(self, t) -> np.ndarray:
        """The disturbances on the horizon nodes from ``t`` (model order), with the errors."""
        names = list(self.model.disturbances)
        fc = self._forecaster
        if fc is None or fc.columns != list(dict.fromkeys(names)):
            fc = self._forecaster = Forecaster(self.exogenous, names)
        p = self.problem
        values = fc(t, p.dt, p.N, self.noise, self.rng, self.noise_tau)
        if len(fc.columns) != len(names):  # a name listed twice
            values = values[:, [fc.columns.index(n) for n in names]]
        return values

    def _measured(self, meas: pd.Series, outputs) -> np.ndarray:
        """``meas[outputs]`` as floats (positions looked up once per measurement layout)."""
        key = self._y_pos
        if key is None or key[0] is not meas.index or key[1] != outputs:
            missing = [o for o in outputs if o not in meas.index]
            if missing:
                raise DataError(
                    "the system does not report a measured output the estimator needs",
                    column=missing[0],
                    expected=str(list(outputs)),
                    found=str(list(meas.index)),
                )
            if not meas.index.is_unique:
                return meas[list(outputs)].to_numpy(dtype=float)
            key = self._y_pos = (meas.index, list(outputs), meas.index.get_indexer(outputs))
        return meas.to_numpy(dtype=float)[key[2]]

    def _estimate(self, t, meas: pd.Series, d_now: np.ndarray) -> dict:
        """State estimate at ``t`` from the latest measurement ``meas`` (``d_now``: the
        disturbances at ``t``, exact: a forecast has no error at lead 0)."""
        if self.estimator == "plant":
            return dict(self.system.state)
        if self.estimator is None:
            if self.x_hat is None:
                self.x_hat = _guess_state(self.model, meas)
            elif self.last_pred_state is not None:
                self.x_hat = self.last_pred_state  # open loop on the model between solves
            return self.x_hat
        kf = self.estimator
        outputs = getattr(kf, "outputs", None) or [
            o for o in self.model.outputs if o.startswith("TZon_")
        ]
        y = self._measured(meas, list(outputs))
        if self.last_u is None:
            if hasattr(kf, "reset"):
                kf.reset(self.x_hat if self.x_hat is not None else _guess_state(self.model, meas))
            u = np.zeros(len(self.model.controls))
            d = d_now
        else:
            u = np.array([self.last_u[c] for c in self.model.controls])
            d = self.last_d
        if self._kf_foh is None or self._kf_foh[0] is not kf:
            self._kf_foh = (kf, "d_next" in inspect.signature(kf.update).parameters)
        # disturbances linear over the step, as the model discretises them
        x = kf.update(y, u, d, d_next=d_now) if self._kf_foh[1] else kf.update(y, u, d)
        self.last_d = d_now
        return dict(zip(self.model.states, np.asarray(x, dtype=float).ravel(), strict=True))

    def __call__(self, t, meas: pd.Series, dt: float, rec: _Record):
        if self.start is None:
            self.start = t
        if self.adaptive is not None:
            self._maybe_refit(t, rec)
        if self.last_pred:
            self.errors += [
                (t, float(meas[c]) - v) for c, v in self.last_pred.items() if c in meas.index
            ]
        fc = self._forecast(t)
        x = self._estimate(t, meas, fc[0])
        prices = self._prices
        if self.last_t is not None:
            self._measured_peaks(self.last_t, rec)
        self._billing_peaks(t)
        bounds = self._hedged_bounds(t) if self.hedge else None
        try:
            sol = self.problem.solve(  # rate limits on controls bind against the last one
                x, fc, prices=prices, start=t, peaks=self.peaks, bounds=bounds,
                previous=self.last_u,
            )
        except InfeasibleError as err:  # say which control step it stopped at
            log.error("MPC solve infeasible at %s", t)
            new = InfeasibleError(f"MPC step at {t}: {err}")
            new.violations = getattr(err, "violations", [])
            raise new from err
        model = self.model  # arrays in the model's order: no frame on the hot path
        u = dict(zip(model.controls, sol.values("controls")[0].tolist(), strict=True))
        self.last_u, self.last_t, self.x_hat = u, t, x
        if sol.softened:
            self.warnings.extend(sol.warnings)
        y1 = sol.values("outputs")[1].tolist()
        pred = {c: y for c, y in zip(model.outputs, y1, strict=True) if c.startswith("TZon_")}
        self.last_pred = pred
        self.last_pred_state = dict(zip(model.states, sol.values("states")[1].tolist(), strict=True))
        info = dict(sol.stats)
        info.update(objective=sol.objective, softened=sol.softened, pred=pred, x_hat=x)
        info.update({f"peak:{name}": value for name, value in self.peaks.items()})
        return u, info

    def _measured_peaks(self, t_prev: pd.Timestamp, rec: _Record) -> None:
        """Raise each demand charge's running peak [W] to the measured mean electric power of
        the step that began at ``t_prev`` (if that step lies in the charge's window).

        The record's last step holds the samples in ``(t_prev, t]``; each is the power held
        just before its time stamp, so their mean is the step's mean power: what the problem's
        peak variable bounds, measured on the system instead of predicted by the model.
        """
        charges = [
            ch
            for ch in self.problem.demand_charges
            if bool(np.asarray(ch.active(pd.DatetimeIndex([t_prev])))[0])
        ]
        if not charges:
            return
        measured = rec.last_step()
        power = electric_power(measured).dropna()
        if power.empty:
            raise DataError(
                f"the system reported no electric power for the step from {t_prev}, which the "
                "demand charge needs",
                expected="PTot or PHea_<zone> samples",
                found=f"columns {list(measured.columns)}",
            )
        edges = power.index.insert(0, t_prev)
        held = np.diff((edges - t_prev).total_seconds().to_numpy(dtype=float))  # [s]
        mean = float(np.sum(power.to_numpy(dtype=float) * held) / np.sum(held))
        for ch in charges:
            label = str(ch.period(pd.DatetimeIndex([t_prev]))[0])
            seen = self.period_peaks.setdefault(ch.name, {})
            seen[label] = max(seen.get(label, 0.0), mean)

    def _billing_peaks(self, t: pd.Timestamp) -> None:
        """The peak each demand charge has already reached in the billing period of ``t`` [W]
        (what the problem pays only to raise): the period's measured peak, or the ratchet's
        floor from earlier periods if higher; a new period starts from the floor."""
        for ch in self.problem.demand_charges:
            label = str(ch.period(pd.DatetimeIndex([t]))[0])
            seen = self.period_peaks.get(ch.name, {})
            self.peaks[ch.name] = max(seen.get(label, 0.0), ch.floor(seen, label))

    def _hedged_bounds(self, t: pd.Timestamp) -> dict:
        """Comfort bounds tightened by a margin growing with lead time like the forecast error
        (``hedge`` [K] at 24 h lead, 0 now): lower zone-temperature bounds raised, upper ones
        lowered, as overrides of :meth:`Problem.solve`'s ``bounds``."""
        p = self.problem
        end = t + pd.Timedelta(seconds=p.dt * p.N)
        out = {}
        labels = getattr(p, "labels", None) or [f"{c.variable} {c.kind}" for c in p.constraints]
        for c, label in zip(p.constraints, labels, strict=True):
            if not str(c.variable).startswith("TZon_") or c.kind not in (
                "GTE", "sGTE", "LTE", "sLTE"
            ):  # fmt: skip
                continue
            sign = 1.0 if c.kind.endswith("GTE") else -1.0
            value = c.value
            if isinstance(value, pd.DataFrame):
                value = value.iloc[:, 0]
            if isinstance(value, pd.Series):
                i0 = max(int(value.index.searchsorted(t, side="right")) - 2, 0)
                i1 = int(value.index.searchsorted(end, side="right")) + 1
                series = value.iloc[i0:i1].astype(float)
            else:
                series = pd.Series(float(value), index=horizon_nodes(t, p.dt, p.N))
            lead = np.clip((series.index - t).total_seconds().to_numpy(dtype=float), 0.0, None)
            margin = self.hedge * error_growth(lead, p.dt, self.noise_tau)
            out[label] = series + sign * margin
        return out

    def _maybe_refit(self, t: pd.Timestamp, rec: _Record) -> None:
        from core.models import estimate

        ad = self.adaptive
        if self.next_fit is None:
            self.next_fit = self.start + pd.Timedelta(days=ad.every_days)
        if t < self.next_fit:
            return
        self.next_fit = t + pd.Timedelta(days=ad.every_days)
        meas = rec.measurements()
        meas = meas[meas.index >= max(self.start, t - pd.Timedelta(days=ad.window_days))]
        outputs = list(ad.outputs) or [o for o in self.model.outputs if o.startswith("TZon_")]
        ctrl = rec.control_frame().reindex(meas.index, method="ffill").bfill()
        errs = [e for (te, e) in self.errors if te >= meas.index[0]]
        rmse_before = float(np.sqrt(np.mean(np.square(errs)))) if errs else float("nan")
        try:
            fit = estimate(
                self.model,
                meas[outputs],
                self.exogenous,
                (meas.index[0], meas.index[-1]),
                outputs,
                controls=ctrl,
                max_iter=ad.max_iter,
            )
        except MPCStudioError as err:
            self.warnings.append(f"re-estimation at {t} failed, model kept: {err}")
            return
        self.model = fit.model
        self.problem = self.problem.with_model(fit.model)
        if hasattr(self.estimator, "with_model"):  # a Kalman filter (not None or "plant")
            self.estimator = self.estimator.with_model(fit.model)
        row = fit.model.parameters["Value"].copy()
        row["rmse_before"] = rmse_before
        row["rmse_fit"] = float(np.mean(list(fit.rmse.values())))
        row["time_s"] = float(fit.time_s)
        row.name = t
        self.history = pd.concat([self.history, row.to_frame().T])


def _guess_state(model, meas: pd.Series) -> dict:
    """A first state guess: measured zone temperatures; other nodes at their zone's value."""
    temps = {s: float(meas[s]) for s in model.states if s in meas.index}
    if not temps:
        raise OptimizationError("no measured state to start the estimator from")
    mean = float(np.mean(list(temps.values())))
    out = {}
    for s in model.states:
        zone = s.split("_", 1)[1] if "_" in s else ""
        out[s] = temps.get(s, temps.get(f"TZon_{zone}", mean))
    return out


def run_closed_loop(
    system,
    model,
    problem,
    exogenous: pd.DataFrame,
    start,
    end,
    step: float | None = None,
    estimator=None,
    forecast_noise=0.0,
    adaptive: Adaptive | None = None,
    progress: Callable[[float, str], None] | None = None,
    seed: int = 0,
    prices=None,
    x_init=None,
    x0=None,
    *,
    record_step: float | None = None,
    noise_tau: float = DEFAULT_TAU,
    hedge: float = 0.0,
) -> ClosedLoopResult:
    """Run MPC on ``system`` from ``start`` to ``end`` every ``step`` [s] (default: problem.dt).

    model: the controller's RC model; problem: a :class:`core.optimization.Problem` built for
    it; exogenous: disturbances (and ``price``) covering the period plus one horizon;
    estimator: an object with ``update(y, u, d) -> x_hat`` (e.g. the models engineer's
    ``KalmanFilter``), ``"plant"`` to read the true state of a :class:`ModelSystem`, or None to
    trust ``x_init`` and the model; forecast_noise: std [K] of the outdoor temperature forecast
    at 24 h lead, or ``{variable or pattern: std}``, AR(1) errors with correlation time
    ``noise_tau`` [s] (:mod:`core.control.forecast`) drawn from ``seed``; adaptive: re-estimation settings;
    progress: ``progress(fraction, message)``; prices: ``{'price': Series [$/J]}`` (default:
    the ``price`` column of ``exogenous``); x_init: start values for the system (e.g.
    ``{'TZon_z1': K}``, passed to ``system.reset``); x0: the controller's initial state
    estimate ``{state: K}`` (default: ``x_init`` if it names every model state, else the
    measured zone temperatures for their zone's nodes); record_step: [s] advance the system in
    chunks of this length inside each control step, controls held, so that the record has a
    sample at least this often whatever the system's own output interval (None: one advance
    per control step, the system's own output grid); hedge: [K] comfort margin at 24 h lead
    that tightens the zone-temperature bounds, growing with lead time like the forecast error
    (:func:`core.control.forecast.error_growth`; 0 at lead 0).
    """
    step = float(problem.dt if step is None else step)
    if step != float(problem.dt):
        # the prediction and the open-loop state estimate are read one problem step ahead
        raise OptimizationError(
            f"the closed loop steps every {step:g} s but the MPC problem was built for steps of "
            f"{problem.dt:g} s; build the Problem with dt={step:g} (or leave step out)"
        )
    if x0 is None and x_init is not None and all(s in x_init for s in model.states):
        x0 = {s: float(x_init[s]) for s in model.states}
    ctrl = _MPC(
        system, model, problem, exogenous, estimator, forecast_noise, seed, adaptive, prices, x0,
        noise_tau, hedge,
    )  # fmt: skip
    return _run(system, ctrl, exogenous, start, end, step, progress, x_init, "mpc", record_step)


def run_baseline(
    system,
    controller,
    exogenous: pd.DataFrame,
    start,
    end,
    step: float,
    progress=None,
    x_init=None,
    *,
    record_step: float | None = None,
) -> ClosedLoopResult:
    """Run a baseline controller (``decide(t, measurement, dt)``) through the same loop
    (record_step: as in :func:`run_closed_loop`)."""
    controller.reset()

    def decide(t, meas, dt, rec):
        return controller.decide(t, meas, dt), {
            "status": "baseline",
            "iterations": 0,
            "t_solver": 0.0,
            "t_wall": 0.0,
        }

    name = type(controller).__name__.lower()
    return _run(system, decide, exogenous, start, end, step, progress, x_init, name, record_step)
