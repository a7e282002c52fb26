"""Figures of issue 14: exact KPIs, savings at equal comfort and forecast uncertainty.

``python bench/kpi_figures.py sample`` runs the sample study with the trade-off and the seeds
(``control.evaluation``), re-records its MPC and thermostat runs on the emulator every 30 s
and prints the KPIs against that re-record, the two trade-off curves, the saving at equal
comfort and the seed spread. ``python bench/kpi_figures.py 14d`` does the same on the 14-day
January case of ``tests/control/test_control_closed_loop_14d.py``. Not a timing benchmark.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import warnings
from pathlib import Path

import pandas as pd

from core.control import (
    FixedSchedule,
    Thermostat,
    curves_from_kpis,
    equal_comfort,
    noise_for,
    run_baseline,
    run_closed_loop,
    seed_runs,
    seeds_from_kpis,
    spread,
    tradeoff_curves,
)
from core.systems import FMUSystem, sample_fmu_path

SAMPLE_EVALUATION = {
    "weights": [0.36, 1.2, 12.0],
    "offsets": [0.0, 0.5, 1.0, 1.5],
    "seeds": 5,
    "hedge": 0.3,
}


def _show(title: str, curves: pd.DataFrame, own: dict, seeds: pd.DataFrame | None, base_cost):
    print(f"\n== {title}")
    print(curves.to_string(index=False))
    found = equal_comfort(curves, own["tdis_tot"], own["cost_tot"])
    print("MPC (study weight):", {k: round(v, 4) for k, v in own.items() if v is not None})
    print("equal comfort:", found.bound, found.saving_pct, found.bound_pct)
    print(found.sentence)
    if seeds is not None and len(seeds):
        print(seeds.to_string(index=False))
        print(spread(seeds).round(3).to_string())
    return found


def _rerecord(runs: dict, exo, band, prices, area, x_init, step_of, start, end, **fmu_kw):
    """KPIs of each run's applied controls replayed on the emulator recorded every 30 s."""
    out = {}
    with FMUSystem(sample_fmu_path(), step=30.0, **fmu_kw) as fine:
        for name, run in runs.items():
            replay = run_baseline(fine, FixedSchedule(run.controls), exo, start, end,
                                  step_of(name), x_init=x_init)  # fmt: skip
            got, exact = run.kpis(band, prices, area), replay.kpis(band, prices, area)
            out[name] = {
                k: (got[k], exact[k], (got[k] - exact[k]) / exact[k] * 100 if exact[k] else 0.0)
                for k in ("tdis_tot", "ener_tot", "cost_tot", "pele_tot")
            }
    print("\nKPI at the 60-s record, at the 30-s re-record, difference [%]:")
    for name, rows in out.items():
        for k, (a, b, d) in rows.items():
            print(f"  {name:10s} {k:9s} {a:10.5f} {b:10.5f} {d:+8.3f} %")
    return out


def sample(args) -> dict:
    from math import gcd

    from core.control.baselines import THERMOSTAT_STEP
    from core.scenario import SAMPLE_DATA, Scenario, resolve_inputs, stages
    from core.scenario import inputs as steps

    sc = Scenario.load(SAMPLE_DATA / "sample_study.json")
    evaluation = dict(SAMPLE_EVALUATION, seeds=args.seeds, hedge=args.hedge)
    sc = sc.with_changes({"control.evaluation": evaluation})
    inputs = resolve_inputs(sc)
    prep = stages.prepare(sc, inputs)
    area = sum(sc.loads.zone_areas.values())
    with (
        tempfile.TemporaryDirectory() as scratch,
        stages.build_system(sc, prep, Path(scratch)) as system,
    ):
        exp = stages.emulate(sc, prep, system=system)
        training = stages.train(sc, prep, exp)
        loops = stages.closed_loop(sc, prep, training, exp, system=system)
        extra = stages.evaluate(sc, prep, training, exp, system=system)
    exo, band = exp.exogenous, prep.band
    prices = exo[["price"]]
    own = {n: r.kpis(band, prices, area) for n, r in loops.results.items()}
    c0, c1 = sc.control.period.bounds(prep.tz)
    base_step = gcd(round(sc.control.step), round(THERMOSTAT_STEP))
    record = _rerecord(loops.results, exo, band, prices, area, steps.initial_state(sc),
                       lambda n: sc.control.step if n == "mpc" else base_step, c0, c1,
                       tz_offset_hours=prep.site.get("tz_offset_hours"))  # fmt: skip
    rows = [{"controller": c, "kpi": k, "value": v} for c, d in {**own, **extra}.items()
            for k, v in d.items() if v is not None]  # fmt: skip
    long = pd.DataFrame(rows)
    curves = curves_from_kpis(long)
    mpc_w = sc.control.comfort.soft_weight
    curves = pd.concat([curves, _row("mpc", mpc_w, own["mpc"]),
                        _row("baseline", 0.5, own["baseline"])], ignore_index=True)  # fmt: skip
    seeds = seeds_from_kpis(long)
    found = _show("sample study", curves, own["mpc"], seeds, own["baseline"]["cost_tot"])
    return {"own": own, "record": record, "curves": curves.to_dict("records"),
            "equal_comfort": found.__dict__, "seeds": seeds.to_dict("records")}  # fmt: skip


def _row(kind, setting, k):
    return pd.DataFrame([{"controller": kind, "setting": setting, "tdis_tot": k["tdis_tot"],
                          "cost_tot": k["cost_tot"], "ener_tot": k["ener_tot"]}])  # fmt: skip


def fourteen_days(args) -> dict:
    from core.exodata import (
        comfort_band,
        comfort_constraints,
        derive_weather,
        office_loads,
        read_epw,
        time_of_use,
    )
    from core.models import KalmanFilter, estimate, lbnl71t
    from core.optimization import Problem
    from core.scenario import SAMPLE_DATA
    from core.systems import excitation

    tz = "America/Chicago"
    areas = {"wes": 25.0, "hal": 20.0, "eas": 25.0}
    weather, meta = read_epw(SAMPLE_DATA / "weather" / "MPCStudio_Sample_Chicago.epw", year=2017)
    weather = derive_weather(weather, meta["latitude"], meta["longitude"], meta["elevation"])
    weather = weather.loc["2017-01-01":"2017-02-01"]
    ex = weather.join(office_loads(weather.index, areas, tz=tz))
    ex = ex.join(time_of_use(ex.index, 0.12 / 3.6e6, [(18.0, 21.0, 5.0)], tz))
    train = (pd.Timestamp("2017-01-01 12:00", tz="UTC"), pd.Timestamp("2017-01-04 12:00", tz="UTC"))
    controls = [f"conHea_{z}" for z in areas]
    u = excitation(pd.date_range(*train, freq="10min"), controls, kind="prbs", seed=0)
    with FMUSystem(sample_fmu_path(), step=600.0) as system:
        meas = system.simulate(train[0], train[1], ex, u, step=600.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = estimate(lbnl71t(q_max={"wes": 1850.0, "hal": 1070.0, "eas": 1850.0}), meas, ex,
                       train, [f"TZon_{z}" for z in areas], controls=u)  # fmt: skip
    model = fit.model
    start = pd.Timestamp("2017-01-09 06:00", tz="UTC")
    end = start + pd.Timedelta(days=args.days)
    idx = pd.date_range(start - pd.Timedelta("1D"), end + pd.Timedelta("2D"), freq="15min")
    band = comfort_band(idx, list(areas), (295.15, 298.15), (289.15, 303.15), (8.0, 18.0), tz)
    x_init = {f"TZon_{z}": 294.15 for z in areas}
    area = sum(areas.values())
    prices = ex["price"]

    def mpc(weight=2e-4, seed=None, hedge=0.0, keep=None):
        problem = Problem(model, "cost", 96, 900.0, comfort_constraints(band, soft_weight=weight))
        noise = 0.0 if seed is None else noise_for(ex, model.disturbances)
        with FMUSystem(sample_fmu_path(), step=60.0) as system:
            res = run_closed_loop(system, model, problem, ex, start, end,
                                  estimator=KalmanFilter(model, 900.0, q=1e-2), x_init=x_init,
                                  forecast_noise=noise, seed=seed or 0, hedge=hedge)  # fmt: skip
        if keep is not None:
            keep["mpc"] = res
        return res.kpis(band, prices, area)

    def thermostat(offset, keep=None):
        with FMUSystem(sample_fmu_path(), step=60.0) as system:
            res = run_baseline(system, Thermostat(band, offset=offset, optimal_start=True), ex,
                               start, end, 300.0, x_init=x_init)  # fmt: skip
        if keep is not None:
            keep["baseline"] = res
        return res.kpis(band, prices, area)

    runs: dict = {}
    own = {"mpc": mpc(keep=runs), "baseline": thermostat(0.5, keep=runs)}
    record = None
    if args.rerecord:
        record = _rerecord(runs, ex, band, prices, area, x_init,
                           lambda n: 900.0 if n == "mpc" else 300.0, start, end)  # fmt: skip
    curves = tradeoff_curves(lambda w: mpc(weight=w), thermostat, args.weights, args.offsets)
    curves = pd.concat([curves, _row("mpc", 2e-4, own["mpc"]), _row("baseline", 0.5,
                        own["baseline"])], ignore_index=True)  # fmt: skip
    seeds = None
    if args.seeds:
        seeds = seed_runs(lambda s, h: mpc(seed=s, hedge=h), own["baseline"]["cost_tot"],
                          range(args.seeds),
                          hedges=(0.0, args.hedge) if args.hedge else (0.0,))  # fmt: skip
    found = _show(f"{args.days}-day January case", curves, own["mpc"], seeds,
                  own["baseline"]["cost_tot"])  # fmt: skip
    return {"own": own, "record": record, "curves": curves.to_dict("records"),
            "equal_comfort": found.__dict__,
            "seeds": [] if seeds is None else seeds.to_dict("records")}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("case", choices=["sample", "14d"])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--hedge", type=float, default=0.3)
    parser.add_argument("--days", type=float, default=14.0)
    parser.add_argument("--weights", type=float, nargs="*", default=[2e-5, 1e-3])
    parser.add_argument("--offsets", type=float, nargs="*", default=[0.0, 1.0, 1.5])
    parser.add_argument("--no-rerecord", dest="rerecord", action="store_false",
                        help="14d: skip the 30-s re-record of the two runs")
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    args = parser.parse_args()
    out = sample(args) if args.case == "sample" else fourteen_days(args)
    if args.json:
        args.json.write_text(json.dumps(out, indent=1, default=str))


if __name__ == "__main__":
    main()
