"""Benchmark: core.exodata.read_csv against plain pandas, and peek_csv on small and large files.

Generates its files into a temporary directory:

* a year of 1-minute data for two zones (525,600 rows, 7 columns, 12-hour clock
  ``03/12/2023 02:15 AM`` in America/Chicago local time, with the DST gap and repeated hour);
* CSV files of about 1 MB and 100 MB for ``peek_csv``.

The peer is plain pandas with the right format given: ``pandas.read_csv``, ``to_datetime`` with
the explicit format, ``tz_localize`` (repeated hour inferred), ``tz_convert("UTC")``. Ours is
``read_csv`` with the format *inferred* (no ``time_format``). Repetitions are interleaved
(ours, peer, ours, peer...) and the medians are compared. Aim: ratio ours/pandas <= 2;
``peek_csv`` <= 50 ms on either file.

    python bench/bench_csv.py [--repeat 3] [--peek-repeat 7] [--big-mb 100]
    python bench/bench_csv.py --study [--train-days 3]

``--study`` runs the measured-data sample study (``sample_data/measured``) on a year of
1-minute BMS data instead of its 4 days of 10-minute rows: the 4 recorded days interpolated to
1 minute (temperatures linear, heater signals held) and repeated over 2026, written like the
export (local clock, America/Chicago). The study reads the year, resamples it to its 10-minute
step, fits on ``--train-days`` days, validates on the next, and runs the closed loop; it prints
the wall time of each progress report, the peak RSS of the process and the run's status.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from core.exodata import peek_csv, read_csv

FORMAT = "%m/%d/%Y %I:%M %p"
ZONE = "America/Chicago"
COLUMNS = {
    "Outdoor Temp (F)": ("weaTDryBul", "degF"),
    "Zone A Temp (F)": ("TZon_a", "degF"),
    "Zone B Temp (F)": ("TZon_b", "degF"),
    "Zone A Heat (kW)": ("PHea_a", "kW"),
    "Zone B Heat (kW)": ("PHea_b", "kW"),
    "Global Horiz (W/m2)": ("weaHGloHor", "W/m2"),
}


def year_frame(year: int = 2023, seed: int = 1, fmt: str = FORMAT) -> pd.DataFrame:
    """A year of 1-minute rows in local clock time (every UTC minute of the local year)."""
    start = pd.Timestamp(f"{year}-01-01", tz=ZONE).tz_convert("UTC")
    end = pd.Timestamp(f"{year + 1}-01-01", tz=ZONE).tz_convert("UTC")
    utc = pd.date_range(start, end, freq="1min", inclusive="left")
    local = utc.tz_convert(ZONE).tz_localize(None)
    rng = np.random.default_rng(seed)
    n = len(utc)
    day = np.sin(2 * np.pi * np.arange(n) / 1440.0)
    data = {
        "Time": local.strftime(fmt),
        "Outdoor Temp (F)": np.round(50 + 20 * day + rng.normal(0, 1, n), 1),
        "Zone A Temp (F)": np.round(70 + 2 * day + rng.normal(0, 0.2, n), 2),
        "Zone B Temp (F)": np.round(69 + 2 * day + rng.normal(0, 0.2, n), 2),
        "Zone A Heat (kW)": np.round(np.clip(5 - 5 * day, 0, None), 3),
        "Zone B Heat (kW)": np.round(np.clip(4 - 4 * day, 0, None), 3),
        "Global Horiz (W/m2)": np.round(np.clip(800 * day, 0, None), 1),
    }
    return pd.DataFrame(data)


def write_sized(path: Path, megabytes: float) -> Path:
    """A CSV of about ``megabytes`` MB (ISO stamps, 5 numeric columns)."""
    rows_per_mb = 1e6 / 50.4  # bytes per row of this layout
    n = int(megabytes * rows_per_mb)
    idx = pd.date_range("2020-01-01", periods=n, freq="1min", tz="UTC")
    rng = np.random.default_rng(2)
    frame = pd.DataFrame(
        {"Time": idx.strftime("%Y-%m-%dT%H:%M:%SZ")}
        | {f"v{k}": np.round(rng.normal(20, 5, n), 2) for k in range(5)}
    )
    frame.to_csv(path, index=False)
    return path


def pandas_peer(path: Path, fmt: str = FORMAT) -> pd.DataFrame:
    """Plain pandas with the right format given: read, parse, localise, convert."""
    frame = pd.read_csv(path)
    times = pd.to_datetime(frame.pop("Time"), format=fmt)
    frame.index = pd.DatetimeIndex(times).tz_localize(ZONE, ambiguous="infer").tz_convert("UTC")
    return frame


def ours(path: Path) -> pd.DataFrame:
    frame, _ = read_csv(path, COLUMNS, tz=ZONE)
    return frame


def _timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


def bench_year(path: Path, repeat: int, fmt: str = FORMAT) -> None:
    a, b = ours(path), pandas_peer(path, fmt)  # warm-up, and the same instants
    assert len(a) == len(b) and (a.index == b.index).all(), "ours and pandas disagree"
    t_ours, t_pd = [], []
    for _ in range(repeat):
        t_ours.append(_timed(ours, path))
        t_pd.append(_timed(pandas_peer, path, fmt))
    mo, mp = statistics.median(t_ours), statistics.median(t_pd)
    size = path.stat().st_size / 1e6
    print(
        f"year of 1-min data, {fmt!r} ({len(a):,} rows, {size:.0f} MB): read_csv (format "
        f"inferred) {mo:.2f} s, pandas (format given) {mp:.2f} s, ratio ours/pandas {mo / mp:.2f}"
    )


def bench_peek(paths: list[Path], repeat: int) -> None:
    for path in paths:
        peek_csv(path)
        times = [_timed(peek_csv, path) for _ in range(repeat)]
        size = path.stat().st_size / 1e6
        print(f"peek_csv on {size:.0f} MB: median {statistics.median(times) * 1e3:.1f} ms")


REPO = Path(__file__).resolve().parents[1]


def year_of_bms(path: Path) -> int:
    """The sample BMS export (4 days, 10 min) as a year of 1-minute rows, same layout."""
    src = REPO / "sample_data" / "measured" / "bms_export.csv"
    raw = pd.read_csv(src, dtype={"Notes": str}, keep_default_na=False)
    fmt = "%m/%d/%Y %H:%M"
    local = pd.to_datetime(raw.pop("Timestamp (local)"), format=fmt)
    raw.pop("Notes")
    numeric = raw.apply(pd.to_numeric, errors="coerce")
    numeric["Zone East Temp [°F]"] = pd.to_numeric(
        raw["Zone East Temp [°F]"].str.replace("°F", "").str.strip(), errors="coerce"
    )
    numeric.index = local.to_numpy()
    fine_index = pd.date_range(local.iloc[0], local.iloc[-1], freq="1min")
    held = [c for c in numeric.columns if "heater" in c]
    fine = numeric.reindex(numeric.index.union(fine_index))
    fine[held] = fine[held].ffill()
    fine = fine.interpolate(method="time").reindex(fine_index)
    period = len(fine)
    year = pd.date_range("2026-01-01", "2026-12-31 23:59", freq="1min")
    offset = int((local.iloc[0] - year[0]) / pd.Timedelta(minutes=1))
    take = (np.arange(len(year)) - offset) % period  # the recorded days sit at their dates
    out = pd.DataFrame(fine.to_numpy()[take], columns=fine.columns).round(3)
    out.insert(0, "Timestamp (local)", year.strftime(fmt))
    out.to_csv(path, index=False)
    return len(out)


def bench_study(tmp: Path, train_days: int) -> None:
    from core.scenario import Scenario, run
    from core.store import Store

    rows = year_of_bms(tmp / "bms_year.csv")
    spec = json.loads((REPO / "sample_data" / "measured" / "measured_study.json").read_text())
    spec["sources"]["bms"]["path"] = "bms_year.csv"
    weather = REPO / "sample_data" / "weather" / "MPCStudio_Sample_Chicago.epw"
    (tmp / "weather.epw").write_bytes(weather.read_bytes())
    spec["sources"]["weather"]["path"] = "weather.epw"
    start = pd.Timestamp("2026-01-05")
    spec["estimation"]["period"] = {
        "start": start.isoformat(),
        "end": (start + pd.Timedelta(days=train_days)).isoformat(),
    }
    spec["validation"]["period"] = {
        "start": (start + pd.Timedelta(days=train_days)).isoformat(),
        "end": (start + pd.Timedelta(days=train_days + 1)).isoformat(),
    }
    (tmp / "study.json").write_text(json.dumps(spec))
    scenario = Scenario.load(tmp / "study.json")
    t0 = time.perf_counter()
    reports: list[tuple[float, float, str]] = []

    def progress(fraction: float, message: str) -> None:
        reports.append((time.perf_counter() - t0, fraction, message))

    store = Store(str(tmp / "study.duckdb"))
    run_id = run(scenario, store, progress=progress, raise_on_failure=False)
    wall = time.perf_counter() - t0
    info = store.run_info(run_id)
    status = f"{info.get('status')} {info.get('error') or ''}".strip()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # [MB] (Linux: kB)
    size = (tmp / "bms_year.csv").stat().st_size / 1e6
    print(f"study on a year of 1-min data ({rows:,} rows, {size:.0f} MB), training {train_days} d:")
    loop = [r for r in reports if " of " in r[2] and "step" in r[2]]
    shown = [r for r in reports if r not in loop] + loop[:: max(1, len(loop) // 8)]
    for t, f, m in sorted(shown):
        print(f"  {t:7.1f} s  {f:5.0%}  {m}")
    print(f"  run {run_id} status {status}, wall {wall:.1f} s, peak RSS {rss:.0f} MB, "
          f"{len(reports)} progress reports")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--peek-repeat", type=int, default=7)
    parser.add_argument("--big-mb", type=float, default=100.0)
    parser.add_argument("--study", action="store_true", help="run the year study instead")
    parser.add_argument("--train-days", type=int, default=3)
    args = parser.parse_args()
    if args.study:
        with tempfile.TemporaryDirectory() as tmp:
            bench_study(Path(tmp), args.train_days)
        return
    print(f"pandas {pd.__version__}")
    with tempfile.TemporaryDirectory() as tmp:
        year = Path(tmp) / "year.csv"
        year_frame().to_csv(year, index=False)
        bench_year(year, args.repeat)
        iso = Path(tmp) / "year_iso.csv"  # pandas' fast ISO path, for a harder peer
        year_frame(fmt="%Y-%m-%d %H:%M").to_csv(iso, index=False)
        bench_year(iso, args.repeat, "%Y-%m-%d %H:%M")
        small = write_sized(Path(tmp) / "small.csv", 1)
        big = write_sized(Path(tmp) / "big.csv", args.big_mb)
        bench_peek([small, big], args.peek_repeat)


if __name__ == "__main__":
    main()
