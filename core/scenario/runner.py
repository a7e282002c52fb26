"""Run a Scenario end to end: data -> emulator experiment -> estimation -> validation -> MPC and
baseline closed loops -> KPIs -> one run record in the store.

:func:`execute` does the work and returns a :class:`~core.store.RunRecord` without touching the
store (so a Dask worker can run it); :func:`resolve_inputs` reads the scenario's input files
(from the store or from disk) into bytes; :func:`run` ties the three together.
"""

from __future__ import annotations

import datetime as dt
import io
import logging
import tempfile
import time
from collections.abc import Callable
from math import gcd
from pathlib import Path

import numpy as np
import pandas as pd

from core.errors import MPCStudioError, ScenarioError
from core.scenario.schema import BUILTIN_SAMPLE_FMU, Scenario
from core.store.records import RunRecord, code_version, kpi_frame, metric_frame

log = logging.getLogger(__name__)

Progress = Callable[[float, str], None]


def _noop(fraction: float, message: str) -> None:
    return None


def _scaled(progress: Progress, lo: float, hi: float) -> Progress:
    return lambda f, m: progress(lo + (hi - lo) * min(max(float(f), 0.0), 1.0), m)


# -- inputs -------------------------------------------------------------------------------------


def resolve_inputs(scenario: Scenario, store=None) -> dict[str, bytes]:
    """The bytes of every source of ``scenario``: ``{source name: bytes}``.

    A ``sha256`` source is read from ``store``; a ``path`` source from disk, relative to the
    scenario's folder (``scenario.base_dir``); ``builtin:sample_fmu`` is the sample emulator.
    Raises :class:`ScenarioError` naming the source when a file cannot be found.
    """
    out: dict[str, bytes] = {}
    for name, source in scenario.sources.items():
        where = f"sources.{name}"
        if source.sha256 is not None:
            if store is None:
                raise ScenarioError(f"{where}.sha256: a stored file needs a store to read it from")
            if not store.has_file(source.sha256):
                raise ScenarioError(
                    f"{where}.sha256: no file {source.sha256[:12]}... in store {store.path}"
                )
            out[name] = store.get_file(source.sha256)
        elif source.path == BUILTIN_SAMPLE_FMU:
            from core.systems import sample_fmu_path

            out[name] = Path(sample_fmu_path()).read_bytes()
        else:
            path = Path(source.path)
            path = path if path.is_absolute() else scenario.base_dir / path
            if not path.is_file():
                raise ScenarioError(f"{where}.path: file not found: {path}")
            out[name] = path.read_bytes()
    return out


# -- the pieces ---------------------------------------------------------------------------------


def _study_span(scenario: Scenario, tz: str | None) -> tuple[pd.Timestamp, pd.Timestamp]:
    periods = [scenario.estimation.period, scenario.validation.period, scenario.control.period]
    bounds = [p.bounds(tz) for p in periods]
    start = min(b[0] for b in bounds)
    end = max(b[1] for b in bounds) + pd.Timedelta(seconds=scenario.control.horizon)
    return start, end


def _weather(scenario: Scenario, inputs: dict[str, bytes]):
    from core.exodata import read_epw

    name = scenario.weather.source
    source = scenario.sources[name]
    if source.kind != "epw":
        raise ScenarioError(f"weather.source: only EPW weather runs end to end so far ({name})")
    year = source.year
    if year is None:
        year = pd.Timestamp(scenario.estimation.period.start).year
    buffer = io.BytesIO(inputs[name])
    buffer.name = source.original_name or Path(source.path or name).name
    return read_epw(buffer, year=year)


def _site(scenario: Scenario, meta: dict) -> dict:
    site = scenario.site
    lat = site.latitude if site.latitude is not None else meta.get("latitude")
    lon = site.longitude if site.longitude is not None else meta.get("longitude")
    if lat is None or lon is None:
        raise ScenarioError("site: latitude and longitude are unknown (not in the weather file)")
    tz = site.tz or meta.get("tz")
    if tz is None:
        from core.exodata import iana_zone

        tz = iana_zone(lat, lon)
    elevation = site.elevation if site.elevation is not None else meta.get("elevation") or 0.0
    return {"latitude": lat, "longitude": lon, "tz": tz, "elevation": elevation,
            "tz_offset_hours": meta.get("tz_offset_hours")}  # fmt: skip


def _grid(scenario: Scenario, tz: str | None) -> pd.DatetimeIndex:
    step = gcd(round(scenario.system.step), round(scenario.control.step))
    start, end = _study_span(scenario, tz)
    return pd.date_range(start, end, freq=pd.Timedelta(seconds=step), unit="us")


def _on_grid(frame: pd.DataFrame, grid: pd.DatetimeIndex, what: str) -> pd.DataFrame:
    if grid[0] < frame.index[0] or grid[-1] > frame.index[-1]:
        raise ScenarioError(
            f"{what} covers {frame.index[0]} to {frame.index[-1]}, but the study needs "
            f"{grid[0]} to {grid[-1]} (periods plus one horizon)"
        )
    numeric = frame.select_dtypes("number").dropna(axis=1, how="all")
    union = numeric.index.union(grid)
    out = numeric.reindex(union).interpolate(method="time", limit_area="inside").reindex(grid)
    gaps = out.columns[out.isna().any()]
    if len(gaps):
        # fields the file leaves empty (albedo, precipitation...); a needed one is then reported
        # as missing by the system or the model, by name
        log.info("%s: dropping columns with gaps in the study period: %s", what, list(gaps))
    return out.drop(columns=gaps)


def _exogenous(scenario: Scenario, weather: pd.DataFrame, site: dict, grid) -> pd.DataFrame:
    from core.exodata import derive_weather, office_loads, time_of_use
    from core.units import convert

    wea = derive_weather(weather, site["latitude"], site["longitude"], site["elevation"])
    exo = _on_grid(wea, grid, "the weather")
    loads = scenario.loads
    if loads.kind == "office":
        gains = office_loads(grid, loads.zone_areas, loads.peak_w_m2, tuple(loads.split),
                             tz=site["tz"])  # fmt: skip
        exo = exo.join(gains)
    elif loads.kind == "source":
        raise ScenarioError("loads.kind: CSV loads do not run end to end yet; use 'office'")
    prices = scenario.control.prices
    base = float(convert(prices.base, prices.unit, "$/J"))
    windows = [tuple(w) for w in prices.windows]
    tariff = time_of_use(grid, base, windows, tz=site["tz"], weekdays_only=prices.weekdays_only)
    return exo.join(tariff)


def _comfort(scenario: Scenario, grid, tz):
    from core.exodata import comfort_band
    from core.units import convert

    c = scenario.control.comfort
    occupied = tuple(float(convert(v, c.unit, "K")) for v in c.occupied)
    unoccupied = tuple(float(convert(v, c.unit, "K")) for v in c.unoccupied)
    return comfort_band(grid, scenario.zones(), occupied, unoccupied, tuple(c.schedule), tz)


def _constraints(scenario: Scenario, band: pd.DataFrame) -> list:
    from core.exodata import Constraint, comfort_constraints
    from core.units import convert
    from core.variables import base_unit_of

    out = comfort_constraints(band, scenario.control.comfort.soft_weight)
    for i, spec in enumerate(scenario.control.constraints):
        value = spec.value
        if value is not None and spec.unit:
            target = base_unit_of(spec.variable)
            if spec.kind in ("dGTE", "dLTE"):
                target = f"{target}/s"
            try:
                value = float(convert(value, spec.unit, target))
            except MPCStudioError as err:
                raise ScenarioError(f"control.constraints.{i}.unit: {err}") from None
        out.append(Constraint(spec.variable, spec.kind, value, spec.weight))
    return out


def _demand_charges(scenario: Scenario, tz) -> list:
    from core.exodata import DemandCharge
    from core.units import convert

    return [
        DemandCharge(float(convert(d.price, d.unit, "$/W")), d.start_hour, d.end_hour, tz, d.name)
        for d in scenario.control.prices.demand_charges
    ]


def _model(scenario: Scenario, inputs: dict[str, bytes]):
    from core.models import TEMPLATES
    from core.units import convert

    spec = scenario.model
    if spec.template not in TEMPLATES:
        raise ScenarioError(
            f"model.template: unknown template {spec.template!r} "
            f"(expected one of {', '.join(TEMPLATES)})"
        )
    try:
        model = TEMPLATES[spec.template].build(**spec.options)
    except TypeError as err:
        raise ScenarioError(f"model.options: {err}") from None
    table = model.parameters.copy()
    if spec.parameters_source:
        from core.exodata import read_parameters

        buffer = io.BytesIO(inputs[spec.parameters_source])
        buffer.name = spec.parameters_source
        given = read_parameters(buffer)
        for name in given.index:
            if name in table.index:
                table.loc[name, ["Free", "Value", "Minimum", "Maximum"]] = given.loc[
                    name, ["Free", "Value", "Minimum", "Maximum"]
                ]
    for i, row in enumerate(spec.parameters):
        if row.name not in table.index:
            raise ScenarioError(
                f"model.parameters.{i}.name: {row.name!r} is not a parameter of "
                f"{spec.template} (it has {', '.join(table.index)})"
            )
        unit = table.at[row.name, "Unit"]
        for field, column in (("value", "Value"), ("minimum", "Minimum"), ("maximum", "Maximum")):
            value = getattr(row, field)
            if value is not None:
                table.at[row.name, column] = (
                    float(convert(value, row.unit, unit)) if row.unit else float(value)
                )
        if row.free is not None:
            table.at[row.name, "Free"] = bool(row.free)
    return model.with_table(table)


def _system(scenario: Scenario, inputs: dict[str, bytes], scratch: Path, site: dict):
    from core.systems import FMUSystem

    spec = scenario.system
    if spec.kind != "fmu":
        raise ScenarioError("system.kind: only FMU systems run end to end so far")
    path = scratch / "system.fmu"
    path.write_bytes(inputs[spec.source])
    kwargs = {}
    if site.get("tz_offset_hours") is not None:
        kwargs["tz_offset_hours"] = site["tz_offset_hours"]
    step = gcd(round(spec.step), round(scenario.control.step))
    return FMUSystem(path, inputs_map=spec.inputs_map, outputs=spec.outputs,
                     parameters=spec.parameters or None, step=step, **kwargs)  # fmt: skip


def _initial_state(scenario: Scenario) -> dict[str, float]:
    """``{TZon_<z>: K}`` at the start of the closed loops (the same for MPC and baseline)."""
    from core.units import convert

    comfort = scenario.control.comfort
    value = scenario.control.initial_temperature
    if value is None:
        value = 0.5 * (comfort.occupied[0] + comfort.occupied[1])
    kelvin = float(convert(value, comfort.unit, "K"))
    return {f"TZon_{z}": kelvin for z in scenario.zones()}


def _validation_frame(check) -> pd.DataFrame:
    """Measured outputs as is and the model's predictions as ``pred:<output>``."""
    series = getattr(check, "series", None) or {}
    parts = []
    if "measured" in series:
        parts.append(series["measured"])
    if "predicted" in series:
        parts.append(series["predicted"].add_prefix("pred:"))
    return _numeric(pd.concat(parts, axis=1)) if parts else pd.DataFrame()


def _numeric(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.select_dtypes(include=["number", "bool"]).astype(float)


# -- the study ----------------------------------------------------------------------------------


def execute(scenario: Scenario, inputs: dict[str, bytes], progress: Progress | None = None):
    """Run the study and return its :class:`~core.store.RunRecord` (nothing is stored).

    ``inputs`` is what :func:`resolve_inputs` returns. Raises an :class:`MPCStudioError` subclass
    when a step fails (bad data, estimation or solver failure, emulator crash).
    """
    from core.control import Thermostat, run_baseline, run_closed_loop
    from core.models import estimate, validate
    from core.optimization import Problem
    from core.systems import excitation

    report = progress or _noop
    started = dt.datetime.now(dt.UTC)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}

    def lap(name: str, since: float) -> float:
        now = time.perf_counter()
        timings[name] = now - since
        return now

    report(0.0, "reading the weather")
    weather, meta = _weather(scenario, inputs)
    site = _site(scenario, meta)
    tz = site["tz"]
    grid = _grid(scenario, tz)
    exo = _exogenous(scenario, weather, site, grid)
    band = _comfort(scenario, grid, tz)
    area = sum(scenario.loads.zone_areas.values())
    if not area > 0:
        raise ScenarioError("loads.zone_areas: the KPIs need the floor area of each zone [m2]")
    t = lap("inputs", t_start)
    controls = [f"conHea_{z}" for z in scenario.zones()]
    e0, e1 = scenario.estimation.period.bounds(tz)
    v0, v1 = scenario.validation.period.bounds(tz)
    c0, c1 = scenario.control.period.bounds(tz)
    sys_step = scenario.system.step
    ctl_step = scenario.control.step

    with tempfile.TemporaryDirectory(prefix="mpc_studio_run_") as scratch:
        system = _system(scenario, inputs, Path(scratch), site)
        with system:
            report(0.05, "emulating the training and validation experiments")
            x = scenario.estimation.excitation
            # controls must cover each period's end too (zero-order hold onto the end sample)
            train_index = grid[(grid >= e0) & (grid <= e1)]
            val_index = grid[(grid >= v0) & (grid <= v1)]
            u_train = excitation(train_index, controls, kind=x.kind, seed=x.seed, **x.options)
            u_val = excitation(val_index, controls, kind=x.kind, seed=scenario.validation.seed,
                               **x.options)  # fmt: skip
            u_exp = pd.concat([u_train, u_val]).sort_index()
            u_exp = u_exp[~u_exp.index.duplicated(keep="last")]
            e_start, e_end = min(e0, v0), max(e1, v1)
            measured = system.simulate(e_start, e_end, exo, u_exp, step=sys_step)
            t = lap("experiment", t)

            report(0.25, "estimating the model parameters")
            model = _model(scenario, inputs)
            outputs = list(scenario.estimation.outputs)
            fit = estimate(model, measured, exo, (e0, e1), outputs, controls=u_exp,
                           progress=_scaled(report, 0.25, 0.45),
                           **scenario.estimation.options)  # fmt: skip
            t = lap("estimation", t)
            report(0.45, "validating on the held-out period")
            # the validation day follows the training days: start it from the fitted end state
            x_end = getattr(fit, "x_end", None) if v0 == e1 else None
            check = validate(fit.model, measured, exo, (v0, v1), outputs, x0=x_end,
                             controls=u_exp)  # fmt: skip
            t = lap("validation", t)

            report(0.5, "building the MPC problem")
            n_horizon = round(scenario.control.horizon / ctl_step)
            constraints = _constraints(scenario, band)
            problem = Problem(fit.model, scenario.control.problem, n_horizon, ctl_step,
                              constraints, _demand_charges(scenario, tz),
                              **scenario.control.options)  # fmt: skip
            estimator = None
            if scenario.control.estimator == "kalman":
                from core.models import KalmanFilter

                estimator = KalmanFilter(fit.model, ctl_step)
            x_init = _initial_state(scenario)
            report(0.52, "running the MPC closed loop")
            mpc = run_closed_loop(system, fit.model, problem, exo, c0, c1, ctl_step, estimator,
                                  forecast_noise=scenario.control.forecast_noise,
                                  progress=_scaled(report, 0.52, 0.85),
                                  x_init=x_init)  # fmt: skip
            t = lap("mpc", t)
            results = {"mpc": mpc}
            if scenario.control.baseline.kind == "thermostat":
                report(0.85, "running the thermostat baseline")
                thermostat = Thermostat(band, **scenario.control.baseline.options)
                results["baseline"] = run_baseline(system, thermostat, exo, c0, c1, ctl_step,
                                                   progress=_scaled(report, 0.85, 0.97),
                                                   x_init=x_init)  # fmt: skip
                t = lap("baseline", t)

    report(0.97, "computing the KPIs")
    prices = exo[["price"]]
    kpis = {name: r.kpis(band, prices, area) for name, r in results.items()}
    kpis = {c: {k: v for k, v in values.items() if v is not None} for c, values in kpis.items()}
    timeseries = {
        "experiment": _numeric(measured.join(u_exp, how="left", rsuffix="_applied")),
        "validation": _validation_frame(check),
        "exogenous": _numeric(exo.join(band).loc[c0:c1]),
    }
    for name, r in results.items():
        timeseries[name] = _numeric(r.to_frame())
    timeseries = {k: v for k, v in timeseries.items() if v.shape[1]}
    stats = {
        "estimation": {
            "status": str(fit.status),
            "iterations": int(fit.iterations),
            "objective": float(fit.objective),
            "time_s": float(fit.time_s),
            "warnings": [str(w) for w in fit.warnings],
        },
        "validation": {"notes": [str(n) for n in getattr(check, "notes", [])]},
        "problem_build_s": float(getattr(problem, "build_time", float("nan"))),
        "timings_s": timings,
        "total_s": time.perf_counter() - t_start,
    }
    for name, r in results.items():
        steps = r.steps
        stats[name] = {
            "steps": len(steps),
            "statuses": {str(k): int(v) for k, v in steps["status"].value_counts().items()}
            if "status" in steps
            else {},
            "iterations": int(np.nansum(steps["iterations"])) if "iterations" in steps else 0,
            "t_solver_s": float(np.nansum(steps["t_solver"])) if "t_solver" in steps else 0.0,
            "warnings": [str(w) for w in r.warnings],
        }
    report(1.0, "done")
    return RunRecord(
        name=scenario.name,
        scenario_json=scenario.to_json(),
        status="succeeded",
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        solver_stats=stats,
        parameters=fit.parameters,
        metrics=metric_frame(check.metrics),
        kpis=kpi_frame(kpis),
        timeseries=timeseries,
    )


def failed_record(scenario, error: str, started: dt.datetime | None) -> RunRecord:
    """The record of a study that failed with ``error`` (``scenario``: a Scenario or its JSON)."""
    text = scenario if isinstance(scenario, str) else scenario.to_json()
    name = scenario.name if isinstance(scenario, Scenario) else "scenario"
    return RunRecord(
        name=name,
        scenario_json=text,
        status="failed",
        started_at=started,
        finished_at=dt.datetime.now(dt.UTC),
        code_version=code_version(),
        error=error,
    )


def run(
    scenario: Scenario,
    store,
    progress: Progress | None = None,
    *,
    project: str | None = None,
    name: str | None = None,
    raise_on_failure: bool = True,
) -> int:
    """Run ``scenario`` end to end and store one run record; return its run id.

    The run is filed under ``project`` (default: the scenario's name). A failing study is stored
    as a failed run with its error sentence, then the error is raised again (unless
    ``raise_on_failure`` is False: then the failed run's id is returned).
    """
    report = progress or _noop
    started = dt.datetime.now(dt.UTC)
    project = project or scenario.name
    scenario_id = store.save_scenario(scenario, project=project)
    try:
        inputs = resolve_inputs(scenario, store)
        record = execute(scenario, inputs, progress=report)
    except MPCStudioError as err:
        record = failed_record(scenario, str(err), started)
        record.project, record.scenario_id = project, scenario_id
        record.name = name or scenario.name
        run_id = store.save_run(record)
        log.warning("run %d failed: %s", run_id, err)
        if raise_on_failure:
            raise
        return run_id
    record.project, record.scenario_id = project, scenario_id
    record.name = name or scenario.name
    return store.save_run(record)
