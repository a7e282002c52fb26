"""The stages of a study as public functions: one code path for the runner and the wizard.

:func:`prepare` reads the inputs onto the study grid; :func:`emulate` runs the training and
validation experiments on the emulator (or reads the measured data of a ``measured`` system);
:func:`train` fits and validates the RC model; :func:`closed_loop` runs MPC and the baseline;
:func:`open_loop` plans one stretch with a model. :func:`core.scenario.execute` is these stages
in a row; the app's jobs call them one at a time.

Policies
--------
* **Experiment signals.** The training period gets the excitation with ``estimation.excitation``
  (its seed), the validation period the same kind with ``validation.seed``; each covers its
  period's end sample (zero-order hold). When the periods are not back to back, the time between
  them is filled with the training excitation continued, so the emulator sees one unbroken
  signal (a hole would be a data gap it refuses); that stretch is simulated but not fitted.
* **Closed-loop start.** An emulator starts from ``control.initial_temperature`` in every zone
  (its walls as the FMU starts them); the fitted model as the plant of a measured study starts
  from the same air temperature with its other nodes in steady state
  (:func:`core.scenario.measured.plant_state`). An open-loop plan starts from that model state.
"""

from __future__ import annotations

import tempfile
from contextlib import ExitStack
from dataclasses import dataclass, field
from math import gcd
from pathlib import Path

import pandas as pd

from core.errors import ScenarioError
from core.scenario import inputs as ins
from core.scenario.progress import noop, scaled
from core.scenario.schema import Scenario


@dataclass(frozen=True)
class Prepared:
    """The study's inputs on its time grid (UTC, base units).

    inputs: source bytes; site: ``latitude longitude tz elevation tz_offset_hours``;
    exogenous: weather, gains, ``price`` [$/J]; band: ``TZonMin_<z> TZonMax_<z>`` [K]; model:
    the RC model from its template (not fitted); notes: where uploaded series were used.
    """

    inputs: dict[str, bytes]
    site: dict
    grid: pd.DatetimeIndex
    exogenous: pd.DataFrame
    band: pd.DataFrame
    model: object
    notes: list[str] = field(default_factory=list)

    @property
    def tz(self) -> str | None:
        return self.site["tz"]

    def controls(self) -> list[str]:
        """The model's controls (``conHea_<z>``...)."""
        return list(self.model.controls)


@dataclass(frozen=True)
class Experiment:
    """What the model is fitted on: the measured outputs and the controls that were applied
    (emulator) or derived from the recordings (measured data), and the exogenous inputs with
    any measured weather in them. ``system``: the run record's ``solver_stats["system"]``."""

    measured: pd.DataFrame
    controls: pd.DataFrame
    exogenous: pd.DataFrame
    system: dict
    is_measured: bool = False


@dataclass(frozen=True)
class Training:
    """A fitted and validated model: ``fit`` (:class:`core.models.EstimationResult`) and
    ``check`` (:class:`core.models.ValidationResult`)."""

    fit: object
    check: object

    @property
    def model(self):
        return self.fit.model


def with_options(fn, where: str):
    """``fn`` whose unknown keyword arguments (a Scenario's ``options``) raise ScenarioError."""

    def call(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except TypeError as err:
            if "keyword argument" not in str(err):
                raise
            raise ScenarioError(f"{where}: {err}") from None

    return call


def check_runnable(scenario: Scenario, closed_loop: bool = True) -> None:
    """Raise a :class:`ScenarioError` naming the wizard page and field of the first thing the
    study still lacks to train (``closed_loop=False``) or to run its closed loops: weather,
    zones, a system, the periods, a tariff for a cost problem."""
    if scenario.weather.source is None:
        ins.read_weather(scenario, {})  # raises, naming the weather page
    if not scenario.zones():
        raise ScenarioError(
            f"{ins.where('system.zones')}: the study has no zones yet; map the measured zone "
            "temperatures, pick an FMU, or type the zones"
        )
    if scenario.system.source is None:
        raise ScenarioError(
            f"{ins.where('system.source')}: the study has neither an emulator (FMU) nor "
            "measured data to train on; pick an FMU or keep the measured data"
        )
    which = ["estimation", "validation"] + (["control"] if closed_loop else [])
    ins.periods_of(scenario, which)
    if closed_loop and scenario.control.prices is None and scenario.control.problem in (
        "cost",
        "cost_demand",
    ):
        raise ScenarioError(
            f"{ins.where('control.prices')}: a {scenario.control.problem} problem needs a "
            "tariff; give a base price (or pick the energy problem on Control > Problem)"
        )


def floor_area(scenario: Scenario) -> float:
    """[m2] the study's floor area (the sum over its zones; the KPIs are per m2)."""
    return float(sum(ins.floor_areas(scenario).values()))


def _bounds(scenario: Scenario, field: str, tz) -> tuple[pd.Timestamp, pd.Timestamp]:
    name = field.split(".")[0]
    return ins.periods_of(scenario, [name])[field].bounds(tz)


def prepare(scenario: Scenario, inputs: dict[str, bytes]) -> Prepared:
    """Weather, site, grid, exogenous inputs, comfort band and the (unfitted) model."""
    weather, meta = ins.read_weather(scenario, inputs)
    site = ins.site_of(scenario, meta)
    grid = ins.study_grid(scenario, site["tz"])
    notes: list[str] = []
    exo = ins.exogenous(scenario, weather, site, grid, inputs, notes)
    band = ins.comfort(scenario, grid, site["tz"], inputs, notes)
    model = ins.build_model(scenario, inputs)  # a bad template fails before the emulator
    notes.extend(ins.plant_notes(scenario))
    return Prepared(inputs, site, grid, exo, band, model, notes)


def system_step(scenario: Scenario) -> int:
    """[s] the emulator's communication step: divides both the sample and the control step."""
    return gcd(round(scenario.system.step), round(scenario.control.step))


def experiment_controls(scenario: Scenario, prepared: Prepared) -> pd.DataFrame:
    """The heater signals of the training and validation experiments (see *Experiment
    signals*) on the study grid, from the earlier period's start to the later one's end."""
    from core.systems import excitation

    tz, grid, controls = prepared.tz, prepared.grid, prepared.controls()
    e0, e1 = _bounds(scenario, "estimation.period", tz)
    v0, v1 = _bounds(scenario, "validation.period", tz)
    x = scenario.estimation.excitation
    excite = with_options(excitation, "estimation.excitation.options")
    parts = [excite(grid[(grid >= e0) & (grid <= e1)], controls, kind=x.kind, seed=x.seed,
                    **x.options)]  # fmt: skip
    lo, hi = (e1, v0) if e1 < v0 else (v1, e0)
    between = grid[(grid > lo) & (grid < hi)]
    if len(between):
        parts.append(excite(between, controls, kind=x.kind, seed=x.seed, **x.options))
    parts.append(excite(grid[(grid >= v0) & (grid <= v1)], controls, kind=x.kind,
                        seed=scenario.validation.seed, **x.options))  # fmt: skip
    u = pd.concat(parts).sort_index()
    return u[~u.index.duplicated(keep="last")]


def build_system(scenario: Scenario, prepared: Prepared, scratch: Path):
    """The emulator (:class:`core.systems.FMUSystem`; its file written in ``scratch``)."""
    return ins.build_system(scenario, prepared.inputs, scratch, prepared.site)


def simulate(scenario, prepared, start, end, controls, system=None) -> pd.DataFrame:
    """Simulate the emulator from ``start`` to ``end`` (UTC) under ``controls``: its outputs
    every ``system.step`` (a new emulator is started when ``system`` is None)."""
    with ExitStack() as stack:
        if system is None:
            scratch = stack.enter_context(tempfile.TemporaryDirectory(prefix="mpc_studio_sim_"))
            system = stack.enter_context(build_system(scenario, prepared, Path(scratch)))
        return system.simulate(start, end, prepared.exogenous, controls, step=scenario.system.step)


def emulate(scenario: Scenario, prepared: Prepared, progress=None, *, system=None) -> Experiment:
    """The data the model is fitted on: the emulator run through the training and validation
    experiments, or, for a ``measured`` system, the recorded data with the controls derived
    from them (:func:`core.scenario.measured.read_measured`)."""
    report = progress or noop
    tz = prepared.tz
    e0, e1 = _bounds(scenario, "estimation.period", tz)
    v0, v1 = _bounds(scenario, "validation.period", tz)
    start, end = min(e0, v0), max(e1, v1)
    if scenario.system.kind == "measured":
        from core.scenario import measured as recorded
        from core.systems import MeasuredSystem

        report(0.0, "reading the measured data")
        data = recorded.read_measured(scenario, prepared.inputs, prepared.model, tz)
        exo, exo_notes = recorded.with_measured_exogenous(prepared.exogenous, data, tz)
        with MeasuredSystem(data.frame) as replay:
            measured = replay.simulate(start, end)
        stats = {
            "kind": "measured",
            "file": data.meta.get("file"),
            "rows": int(data.meta.get("rows") or len(data.frame)),
            "issues": [str(i) for i in data.meta.get("issues", [])],
            "notes": [recorded.PLANT_NOTE, *data.notes, *exo_notes],
        }
        report(1.0, "measured data read")
        return Experiment(measured, data.controls, exo, stats, is_measured=True)
    report(0.0, "emulating the training and validation experiments")
    u = experiment_controls(scenario, prepared)
    measured = simulate(scenario, prepared, start, end, u, system)
    report(1.0, "experiments emulated")
    return Experiment(measured, u, prepared.exogenous, {"kind": "fmu"})


def train(scenario: Scenario, prepared: Prepared, experiment: Experiment, progress=None):
    """Fit the model on the training period and validate it on the held-out one: a
    :class:`Training`. A validation after the training starts from the fitted end state (carried
    over any gap by the fitted model under the applied inputs); one before it is left to
    :func:`core.models.validate` to start."""
    from core.models import estimate, validate

    report = progress or noop
    tz = prepared.tz
    e0, e1 = _bounds(scenario, "estimation.period", tz)
    v0, v1 = _bounds(scenario, "validation.period", tz)
    outputs = ins.fitted_outputs(scenario, prepared.model)
    exo, u = experiment.exogenous, experiment.controls
    report(0.0, "estimating the model parameters")
    fit = with_options(estimate, "estimation.options")(
        prepared.model, experiment.measured, exo, (e0, e1), outputs, controls=u,
        progress=scaled(report, 0.0, 0.9), **scenario.estimation.options,
    )  # fmt: skip
    report(0.9, "validating on the held-out period")
    x_end = getattr(fit, "x_end", None)
    if x_end is not None and v0 > e1:
        # the validation comes later: carry the fitted end state over the gap under the
        # inputs the experiment applied there (simulated, not fitted)
        from core.models import simulate

        index = prepared.grid[(prepared.grid >= e1) & (prepared.grid <= v0)]
        carried = simulate(fit.model, exo.reindex(index), u.reindex(index, method="ffill"), x_end)
        x_end = {s: float(carried[s].iloc[-1]) for s in fit.model.states}
    elif v0 < e1:
        x_end = None
    check = validate(fit.model, experiment.measured, exo, (v0, v1), outputs, x0=x_end,
                     controls=u)  # fmt: skip
    report(1.0, "model trained")
    return Training(fit, check)


def problem(scenario: Scenario, prepared: Prepared, model):
    """The MPC problem (:class:`core.optimization.Problem`) on ``model``, built once."""
    from core.optimization.nlp import problem_for  # IPOPT for a nonlinear Modelica model

    n_horizon = round(scenario.control.horizon / scenario.control.step)
    options = {"allow_simultaneous": ins.simultaneous_zones(scenario),
               **scenario.control.options}  # fmt: skip
    return with_options(problem_for, "control.options")(
        model, scenario.control.problem, n_horizon, scenario.control.step,
        ins.constraints(scenario, prepared.band), ins.demand_charges(scenario, prepared.tz),
        **options,
    )  # fmt: skip


def thermostat(scenario: Scenario, band, model, **changes):
    """The baseline thermostat on ``band``: ``control.baseline.options`` (and ``changes``),
    cooling the zones whose model has a cooling signal unless the options say otherwise."""
    from core.control import Thermostat

    options = {"cooling_zones": ins.cooled_zones(model),
               "allow_simultaneous": ins.simultaneous_zones(scenario),
               **scenario.control.baseline.options, **changes}  # fmt: skip
    return with_options(Thermostat, "control.baseline.options")(band, **options)


def model_start(scenario: Scenario, prepared: Prepared, model, start) -> dict[str, float]:
    """A full state of ``model`` [K] at ``start``: the closed loops' initial air temperature,
    the other nodes in steady state (see *Closed-loop start*)."""
    from core.scenario import measured as recorded

    _, x_init = recorded.model_plant(model, scenario, prepared.exogenous, start, 60.0)
    return x_init


@dataclass(frozen=True)
class ClosedLoops:
    """``results``: ``{"mpc": ClosedLoopResult, "baseline": ...}``; ``plant``: what the run
    record's ``solver_stats["system"]`` adds (the plant of a measured study); ``build_s``: [s]
    building the MPC problem."""

    results: dict
    plant: dict
    build_s: float


def closed_loop(scenario, prepared, training, experiment, progress=None, *, system=None):
    """MPC (and the baseline, if any) over ``control.period``: :class:`ClosedLoops`. The plant
    is the emulator (``system``, or a new one) or, for a measured study, the fitted model."""
    from core.control import run_baseline, run_closed_loop
    from core.control.baselines import THERMOSTAT_STEP

    report = progress or noop
    tz, exo = prepared.tz, experiment.exogenous
    c0, c1 = _bounds(scenario, "control.period", tz)
    ctl_step = scenario.control.step
    model = training.model
    report(0.0, "building the MPC problem")
    ocp = problem(scenario, prepared, model)
    estimator = None
    if scenario.control.estimator == "kalman":
        from core.models.nonlinear import kalman_for

        estimator = kalman_for(model, ctl_step)
    stats: dict = {}
    with ExitStack() as stack:
        if experiment.is_measured:
            # the fitted model is the plant (a recorded building cannot be driven)
            from core.control.kpis import RECORD_STEP
            from core.scenario import measured as recorded

            plant_step = gcd(round(scenario.system.step), round(ctl_step), round(RECORD_STEP))
            plant, x_init = recorded.model_plant(model, scenario, exo, c0, plant_step)
            stats = {"plant": "fitted RC model (core.control.ModelSystem)",
                     "plant_x_init": x_init}  # fmt: skip
        else:
            if system is None:
                scratch = stack.enter_context(tempfile.TemporaryDirectory(prefix="mpc_studio_cl_"))
                system = stack.enter_context(build_system(scenario, prepared, Path(scratch)))
            plant, x_init = system, ins.initial_state(scenario)
        has_baseline = scenario.control.baseline.kind == "thermostat"
        split = 0.75 if has_baseline else 1.0
        report(0.02, "running the MPC closed loop")
        results = {
            "mpc": run_closed_loop(
                plant,
                model,
                ocp,
                exo,
                c0,
                c1,
                ctl_step,
                estimator,
                forecast_noise=scenario.control.forecast_noise,
                progress=scaled(report, 0.02, split),
                x_init=x_init,
            )
        }
        if has_baseline:
            report(split, "running the thermostat baseline")
            baseline = thermostat(scenario, prepared.band, model)
            # the thermostat decides every few minutes, as a room thermostat does
            base_step = gcd(round(ctl_step), round(THERMOSTAT_STEP))
            results["baseline"] = run_baseline(plant, baseline, exo, c0, c1, base_step,
                                               progress=scaled(report, split, 1.0),
                                               x_init=x_init)  # fmt: skip
    report(1.0, "closed loops done")
    return ClosedLoops(results, stats, float(getattr(ocp, "build_time", float("nan"))))


def tariff_demand_charges(scenario: Scenario, tz) -> list:
    """The tariff's demand charges (none without a tariff): what every controller is billed."""
    return ins.demand_charges(scenario, tz) if scenario.control.prices is not None else []


def evaluate(scenario, prepared, training, experiment, progress=None, *, system=None) -> dict:
    """KPIs of the extra closed loops of ``control.evaluation`` (:class:`core.control.Evaluation`):
    ``{controller name: KPIs}``, on the same plant, period and start as :func:`closed_loop`."""
    from core.control import Evaluation, evaluate, noise_for
    from core.control import run_baseline as baseline_loop
    from core.control import run_closed_loop as mpc_loop
    from core.control.baselines import THERMOSTAT_STEP
    from core.control.kpis import RECORD_STEP

    settings = with_options(Evaluation, "control.evaluation")(**scenario.control.evaluation)
    if not settings.active:
        return {}
    tz, exo, band = prepared.tz, experiment.exogenous, prepared.band
    c0, c1 = _bounds(scenario, "control.period", tz)
    ctl = scenario.control
    model = training.model
    area = sum(scenario.loads.zone_areas.values())
    prices = exo[["price"]]
    charges = tariff_demand_charges(scenario, tz)
    if experiment.is_measured:
        from core.scenario import measured as recorded

        plant_step = gcd(round(scenario.system.step), round(ctl.step), round(RECORD_STEP))
        plant, x_init = recorded.model_plant(model, scenario, exo, c0, plant_step)
    else:
        plant, x_init = system, ins.initial_state(scenario)
    noise = noise_for(exo, model.disturbances, settings.load_error,
                      settings.weather_error or None)  # fmt: skip

    def run_mpc(weight=None, seed=None, hedge=0.0):
        sc = scenario if weight is None else scenario.with_changes(
            {"control.comfort.soft_weight": weight}
        )  # fmt: skip
        estimator = None
        if ctl.estimator == "kalman":
            from core.models.nonlinear import kalman_for

            estimator = kalman_for(model, ctl.step)
        res = mpc_loop(plant, model, problem(sc, prepared, model), exo, c0, c1, ctl.step,
                       estimator, forecast_noise=ctl.forecast_noise if seed is None else noise,
                       seed=0 if seed is None else seed, x_init=x_init, noise_tau=settings.tau,
                       hedge=hedge)  # fmt: skip
        return res.kpis(band, prices, area, demand_charges=charges)

    def run_base(offset):
        res = baseline_loop(plant, thermostat(scenario, band, model, offset=offset), exo, c0, c1,
                            gcd(round(ctl.step), round(THERMOSTAT_STEP)), x_init=x_init)  # fmt: skip
        return res.kpis(band, prices, area, demand_charges=charges)

    return evaluate(settings, run_mpc, run_base, progress)


def open_loop(scenario: Scenario, prepared: Prepared, model, start, end=None, x0=None):
    """Solve the control problem once from ``start`` to ``end`` (UTC; default one horizon)
    with ``model``: a :class:`core.optimization.Solution`. ``x0`` defaults to
    :func:`model_start`; an infeasible plan is softened rather than refused."""
    from core.optimization import solve

    start = pd.Timestamp(start)
    end = start + pd.Timedelta(seconds=scenario.control.horizon) if end is None else end
    x0 = model_start(scenario, prepared, model, start) if x0 is None else x0
    return solve(model, start, pd.Timestamp(end), scenario.control.step, prepared.exogenous,
                 ins.constraints(scenario, prepared.band), kind=scenario.control.problem,
                 x0=x0, demand_charges=ins.demand_charges(scenario, prepared.tz),
                 on_infeasible="soften")  # fmt: skip
