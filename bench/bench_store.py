"""Benchmark the run store against Parquet files measured in the same run.

    python bench/bench_store.py [--repeat 3]

1. Store one run with a year of 1-minute data for 10 variables (5.3 M values; aim < 2 s) and
   read it back (aim < 0.5 s); baseline: the same frame written to / read from one Parquet file.
2. Compare 20 runs (KPIs, metrics, settings, a week of 15-minute series each; aim < 1 s);
   baseline: reading the same 20 series from Parquet files and joining them with pandas.

Times are the best of ``--repeat`` tries (the machine is shared; the best is the least noisy).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from core.store import RunRecord, Store, kpi_frame


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _year_frame() -> pd.DataFrame:
    index = pd.date_range("2025-01-01", "2026-01-01", freq="1min", tz="UTC", inclusive="left")
    rng = np.random.default_rng(0)
    names = [f"TZon_z{i}" for i in range(5)] + [f"PHea_z{i}" for i in range(5)]
    return pd.DataFrame(rng.normal(size=(len(index), 10)), index=index, columns=names)


def _small_record(seed: int) -> RunRecord:
    rng = np.random.default_rng(seed)
    index = pd.date_range("2026-01-12", periods=7 * 96, freq="15min", tz="UTC")
    frame = pd.DataFrame(rng.normal(size=(len(index), 5)), index=index,
                         columns=["TZon_wes", "TZon_hal", "TZon_eas", "PTot", "price"])  # fmt: skip
    return RunRecord(
        name=f"run {seed}",
        scenario_json=json.dumps({"control": {"horizon": 3600.0 * (1 + seed % 3), "step": 900}}),
        kpis=kpi_frame({"mpc": {"cost_tot": rng.uniform(), "tdis_tot": rng.uniform()},
                        "baseline": {"cost_tot": rng.uniform(), "tdis_tot": rng.uniform()}}),
        metrics=pd.DataFrame({"output": ["TZon_wes"], "metric": ["RMSE"], "value": [0.3]}),
        timeseries={"mpc": frame},
    )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        frame = _year_frame()
        with Store(tmp / "bench.duckdb", preload_sample=False) as store:
            record = RunRecord(name="year", scenario_json="{}", timeseries={"mpc": frame})
            ids: list[int] = []
            t_write, _ = _best(lambda: ids.append(store.save_run(record)), args.repeat)
            t_pq_write, _ = _best(lambda: frame.to_parquet(tmp / "year.parquet"), args.repeat)
            t_read, back = _best(lambda: store.timeseries(ids[-1], "mpc"), args.repeat)
            assert back.shape == frame.shape and np.array_equal(back.to_numpy(), frame.to_numpy())
            t_pq_read, _ = _best(lambda: pd.read_parquet(tmp / "year.parquet"), args.repeat)
            rows += [
                ("store a year of 1-min data, 10 vars", t_write, 2.0, "parquet write", t_pq_write),
                ("read it back", t_read, 0.5, "parquet read", t_pq_read),
            ]
            run_ids = [store.save_run(_small_record(s)) for s in range(20)]
            for rid in run_ids:
                store.timeseries(rid, "mpc").to_parquet(tmp / f"r{rid}.parquet")
            t_cmp, cmp = _best(lambda: store.compare(run_ids), args.repeat)
            assert cmp.series.shape[1] == 20 * 5

            def parquet_join():
                parts = {r: pd.read_parquet(tmp / f"r{r}.parquet") for r in run_ids}
                return pd.concat(parts, axis=1)

            t_pq_cmp, _ = _best(parquet_join, args.repeat)
            rows.append(("compare 20 runs", t_cmp, 1.0, "20 parquet reads + join", t_pq_cmp))
    print(
        f"{'what':40s} {'time [s]':>9s} {'aim [s]':>8s}  {'baseline':24s} {'[s]':>7s} {'ratio':>6s}"
    )
    for what, t, aim, base, tb in rows:
        flag = "ok" if t <= aim else "SLOW"
        print(f"{what:40s} {t:9.3f} {aim:8.2f}  {base:24s} {tb:7.3f} {t / tb:6.1f}  {flag}")


if __name__ == "__main__":
    main()
