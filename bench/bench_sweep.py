"""Benchmark a 16-variant sweep on a 2-worker Dask LocalCluster against running the same variants
one after the other in this process, in the same run.

    python bench/bench_sweep.py [--workers 2]

The study is the sample study cut down to seconds (one training day, a 6 h closed loop at 30 min
steps, 6 h horizon) on the project's sample weather; the grid is 4 base prices x 2 comfort bands
x 2 horizons. Both sides write every run to a store. The sweep's time includes starting the
cluster (a fixed cost a longer study amortises). The ideal speed-up is the worker count.

The machine is shared, so the load average is printed before each side, and the sweep's fixed
cost (starting the cluster, importing the study code on the workers) is measured on its own:
the speed-up is ``t_seq / t_par``; ``t_par`` is roughly ``fixed + n * per_variant / workers``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import core.sweep
from core.scenario import SAMPLE_DATA, Scenario, execute, resolve_inputs
from core.store import Store
from core.sweep import _client, run_sweep, variants

VARY = {
    "control.prices.base": [0.08, 0.12, 0.16, 0.20],
    "control.comfort.occupied": [[21.0, 24.0], [22.0, 25.0]],
    "control.horizon": ["3h", "6h"],
}


def small_study() -> Scenario:
    return Scenario.load(SAMPLE_DATA / "sample_study.json").with_changes(
        {
            "name": "bench study",
            "estimation.period": {"start": "2026-01-05T00:00", "end": "2026-01-06T00:00"},
            "validation.period": {"start": "2026-01-06T00:00", "end": "2026-01-06T06:00"},
            "control.horizon": "6h",
            "control.step": "30min",
            "control.period": {"start": "2026-01-07T14:00", "end": "2026-01-07T20:00"},
        }
    )


def _import_study_code() -> float:
    t0 = time.perf_counter()
    import core.control
    import core.models
    import core.optimization
    import core.scenario
    import core.systems  # noqa: F401

    return time.perf_counter() - t0


def fixed_cost(workers: int) -> tuple[float, float]:
    """[s] to start a LocalCluster of ``workers`` and to import the study code on all of them."""
    t0 = time.perf_counter()
    client, cluster = _client(None, workers)
    t_start = time.perf_counter() - t0
    try:
        t0 = time.perf_counter()
        client.run(_import_study_code)
        t_import = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    return t_start, t_import


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--fixed-cost-only", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.fixed_cost_only:
        core.sweep.START_METHOD = args.fixed_cost_only
        print(json.dumps(fixed_cost(args.workers)))
        return
    base = small_study()
    grid = variants(VARY)

    def cold_fixed_cost(method: str) -> tuple[float, float]:
        """In a fresh process, as for a CLI sweep (no forkserver up yet)."""
        cold = subprocess.run(
            [sys.executable, __file__, "--fixed-cost-only", method, "--workers", str(args.workers)],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        return json.loads(cold.stdout.splitlines()[-1])

    t_cluster, t_import = cold_fixed_cost("forkserver")
    spawn_cluster, spawn_import = cold_fixed_cost("spawn")
    with tempfile.TemporaryDirectory() as tmp:
        load_seq = os.getloadavg()[0]
        with Store(Path(tmp) / "seq.duckdb", preload_sample=False) as store:
            t0, c0 = time.perf_counter(), time.process_time()
            for change in grid:
                scenario = base.with_changes(change)
                store.save_run(execute(scenario, resolve_inputs(scenario, store)))
            t_seq = time.perf_counter() - t0
            cores_seq = (time.process_time() - c0) / t_seq
            seq_ok = int((store.runs()["status"] == "succeeded").sum())
        load_par = os.getloadavg()[0]
        with Store(Path(tmp) / "par.duckdb", preload_sample=False) as store:
            t0 = time.perf_counter()
            result = run_sweep(base, VARY, store, workers=args.workers)
            t_par = time.perf_counter() - t0
            par_ok = len(result.run_ids) - len(result.failed)
            runs = store.runs(sweep_id=result.sweep_id)
            per_variant = (runs["finished_at"] - runs["started_at"]).dt.total_seconds().mean()
    warm_cluster, warm_import = fixed_cost(args.workers)  # a second sweep in this process
    n = len(grid)
    print(f"{n} variants of a small study (1 training day, 6 h closed loop)")
    print(
        f"  one after the other : {t_seq:7.1f} s  ({seq_ok}/{n} succeeded, {t_seq / n:.2f} s each, "
        f"{cores_seq:.2f} cores busy; load before {load_seq:.2f})"
    )
    print(
        f"  sweep, {args.workers} workers    : {t_par:7.1f} s  ({par_ok}/{n} succeeded, "
        f"{per_variant:.2f} s each on a worker; load before {load_par:.2f})"
    )
    print(
        f"  fixed cost          : {t_cluster + t_import:7.1f} s  (cluster start {t_cluster:.2f} s, "
        f"study code import on the workers {t_import:.2f} s)"
    )
    print(
        f"  fixed cost, warm    : {warm_cluster + warm_import:7.1f} s  (a second sweep in the "
        "same process: its workers fork from the running forkserver)"
    )
    print(
        f"  fixed cost, spawn   : {spawn_cluster + spawn_import:7.1f} s  (Dask's default start: "
        f"cluster {spawn_cluster:.2f} s + imports {spawn_import:.2f} s; ratio forkserver/spawn "
        f"{(t_cluster + t_import) / (spawn_cluster + spawn_import):.2f})"
    )
    print(f"  load average now    : {os.getloadavg()[0]:7.2f} (on {os.cpu_count()} cores)")
    print(f"  speed-up            : {t_seq / t_par:7.2f} x  (ideal {args.workers} x)")


if __name__ == "__main__":
    main()
