"""``mpc-studio``: run a scenario or a sweep headless, list/compare/export runs, serve the app.

Every command takes ``--db FILE`` (default ``$MPC_STUDIO_DB`` or ``~/.mpc_studio/store.duckdb``).
A failure prints one sentence on stderr (``error: ...``) and exits non-zero, without a
traceback (``--debug`` shows it): 1 for a study or data error, 2 for bad usage, 3 for an
unexpected error.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import logging
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pandas as pd

from core.errors import MPCStudioError, StoreError

APP_MAIN = Path(__file__).resolve().parents[1] / "app" / "main.py"

log = logging.getLogger("mpc_studio.cli")


def _store(args, read_only: bool = False):
    """The store of ``--db``; ``read_only`` for commands that only read, which also refuse to
    create a new store (a mistyped ``--db`` would otherwise list an empty new file)."""
    from core.store import Store, default_store_path

    if not read_only:
        return Store(args.db)
    path = Path(args.db).expanduser() if args.db else default_store_path()
    if not path.exists():
        raise StoreError(
            f"no store at {path}: run a study first (mpc-studio run SCENARIO.json) "
            "or give the store file with --db"
        )
    try:
        return Store(path, read_only=True)
    except StoreError as err:
        if "needs migrating" not in str(err):
            raise
        return Store(path)  # an older store is brought forward once, then read


def _print_json(data) -> None:
    print(json.dumps(data, indent=2, default=str, allow_nan=True))


def _frame_text(frame: pd.DataFrame) -> str:
    if frame.empty:
        return "  (none)"
    with pd.option_context("display.width", 120, "display.max_columns", 20):
        return "\n".join("  " + line for line in frame.to_string(index=False).splitlines())


def _progress(quiet: bool):
    def report(fraction: float, message: str) -> None:
        if not quiet:
            print(f"[{fraction:4.0%}] {message}", file=sys.stderr, flush=True)

    return report


def _collect(stats: dict, key: str) -> list[str]:
    """Every ``stats[section][key]`` list of a run's solver statistics, the system's first."""
    sections = sorted(stats, key=lambda name: name != "system")
    return [
        str(item)
        for name in sections
        if isinstance(stats[name], dict)
        for item in stats[name].get(key) or []
    ]


def _run_summary(store, run_id: int) -> dict:
    info = store.run_info(run_id)
    stats = info["solver_stats"] or {}
    system = stats.get("system") if isinstance(stats.get("system"), dict) else {}
    return {
        "run_id": run_id,
        "name": info["name"],
        "kind": info.get("kind"),
        "status": info["status"],
        "error": info["error"],
        "kpis": store.kpis(run_id).to_dict(orient="records"),
        "metrics": store.metrics(run_id).to_dict(orient="records"),
        "notes": _collect(stats, "notes"),
        "warnings": _collect(stats, "warnings"),
        "data_issues": [str(i) for i in system.get("issues") or []],
    }


def _number(value) -> str:
    return "" if value is None or pd.isna(value) else f"{value:.4g}"


def _wide(frame: pd.DataFrame, rows: str, columns: str) -> pd.DataFrame:
    """``frame[value]`` with one row per ``rows`` and one column per ``columns`` value, both in
    the order they first appear, the numbers written with 4 significant digits."""
    wide = frame.pivot(index=rows, columns=columns, values="value")
    wide = wide.reindex(index=frame[rows].unique(), columns=frame[columns].unique())
    return wide.map(_number).rename_axis(columns=None).reset_index()


def _kpi_table(kpis: list[dict]) -> pd.DataFrame:
    """KPIs as ``kpi unit <controller>...`` (one row per KPI)."""
    frame = pd.DataFrame(kpis, columns=["controller", "kpi", "value", "unit"])
    if frame.empty:
        return frame
    wide = _wide(frame, "kpi", "controller")
    units = frame.drop_duplicates("kpi").set_index("kpi")["unit"].fillna("")
    wide.insert(1, "unit", units.reindex(wide["kpi"]).to_numpy())
    return wide


def _metric_table(metrics: list[dict]) -> pd.DataFrame:
    """Validation metrics as ``output <metric>...`` (one row per output)."""
    frame = pd.DataFrame(metrics, columns=["output", "metric", "value"])
    return frame if frame.empty else _wide(frame, "output", "metric")


def _print_summary(summary: dict) -> None:
    """The text form of a run: id and status, its error, KPIs, metrics, then its notes."""
    print(f"run {summary['run_id']} {summary['status']}: {summary['name']}")
    if summary["error"]:
        print(f"error: {summary['error']}", file=sys.stderr)
    print("KPIs:\n" + _frame_text(_kpi_table(summary["kpis"])))
    print("Metrics:\n" + _frame_text(_metric_table(summary["metrics"])))
    for title, key in (
        ("Notes", "notes"),
        ("Data issues", "data_issues"),
        ("Warnings", "warnings"),
    ):
        if summary[key]:
            print(f"{title}:\n" + "\n".join(f"  - {line}" for line in summary[key]))


def cmd_run(args) -> int:
    """Run the whole study (MPC and baseline closed loops) and store the run."""
    from core.scenario import run
    from core.store.records import CLOSED_LOOP

    return _stored_run(args, run, CLOSED_LOOP)


def cmd_train(args) -> int:
    """Train and validate the scenario's model only, and store a training run."""
    from core.scenario import run_training
    from core.store.records import TRAINING

    return _stored_run(args, run_training, TRAINING)


def _stored_run(args, work, kind: str) -> int:
    """``work`` (:func:`core.scenario.run` or ``run_training``) on the scenario of ``args``, then
    its summary; an untyped error is still stored as a failed run of ``kind`` (exit 3)."""
    from core.scenario import Scenario

    scenario = Scenario.load(args.scenario)
    unexpected = None
    with _store(args) as store:
        last_scenario = _last_scenario_id(store)
        started = dt.datetime.now(dt.UTC)
        try:
            run_id = work(
                scenario,
                store,
                progress=_progress(args.quiet or args.json),
                project=args.project,
                name=args.name,
                raise_on_failure=False,
            )
        except (MPCStudioError, KeyboardInterrupt):
            raise
        except Exception as err:  # a bug: still recorded as a failed run, never an orphan row
            if args.debug:
                raise
            from core.scenario.runner import RECORDED_RUN

            unexpected = err
            run_id = getattr(err, RECORDED_RUN, None)  # stored by the runner already
            if run_id is None:
                run_id = _record_unexpected(store, scenario, args, err, started, last_scenario,
                                            kind)  # fmt: skip
        summary = _run_summary(store, run_id)
        summary["db"] = str(store.path)
    if args.json:
        _print_json(summary)
    else:
        _print_summary(summary)
    if unexpected is not None:
        log.debug("unexpected error in run %d", run_id, exc_info=unexpected)
        return 3
    return 0 if summary["status"] == "succeeded" else 1


def _last_scenario_id(store) -> int:
    return int(store.query("SELECT coalesce(max(scenario_id), 0) AS m FROM scenarios")["m"][0])


def _record_unexpected(store, scenario, args, err, started, last_scenario, kind) -> int:
    """Store the failed run of an untyped error, linked to the scenario row ``run`` saved (the
    store is this process's alone, so it is the newest one after ``last_scenario``)."""
    from core.scenario.runner import failed_record, unexpected_sentence

    project = args.project or scenario.name
    rows = store.query(
        "SELECT max(scenario_id) AS m FROM scenarios WHERE scenario_id > ?", [last_scenario]
    )["m"]
    scenario_id = None if pd.isna(rows[0]) else int(rows[0])
    if scenario_id is None:
        scenario_id = store.save_scenario(scenario, project=project)
    record = failed_record(scenario, unexpected_sentence(err), started, kind=kind)
    record.project, record.scenario_id = project, scenario_id
    record.name = args.name or scenario.name
    return store.save_run(record)


def cmd_show(args) -> int:
    with _store(args, read_only=True) as store:
        summary = _run_summary(store, args.run_id)
    if args.json:
        _print_json(summary)
    else:
        _print_summary(summary)
    return 0


def cmd_runs(args) -> int:
    with _store(args, read_only=True) as store:
        runs = store.runs(project=args.project)
    runs = runs.drop(columns=["variant", "error"])
    if args.json:
        _print_json(runs.to_dict(orient="records"))
    else:
        for col in ("started_at", "finished_at"):
            runs[col] = runs[col].dt.strftime("%Y-%m-%d %H:%M:%S")
        print(_frame_text(runs))
    return 0


def cmd_compare(args) -> int:
    with _store(args, read_only=True) as store:
        comparison = store.compare(args.run_ids)
    table = (
        comparison.table
        if args.all
        else comparison.table[
            comparison.table["differs"] | comparison.table["section"].isin(["kpi", "metric"])
        ]
    )
    if args.json:
        out = table.copy()
        out.columns = [str(c) for c in out.columns]
        _print_json(out.to_dict(orient="records"))
    else:
        out = table.copy()
        out["differs"] = out["differs"].map({True: "*", False: ""})
        print(_frame_text(out))
    return 0


def cmd_export(args) -> int:
    with _store(args, read_only=True) as store:
        out = store.export_run(args.run_id, args.directory)
    print(f"exported run {args.run_id} to {out}")
    return 0


def cmd_import(args) -> int:
    with _store(args) as store:
        # the folder this user named is trusted as theirs; nothing inside it may lead outside
        run_id = store.import_run(args.directory, project=args.project, roots=[args.directory])
    print(f"imported run {run_id} from {args.directory}")
    return 0


def cmd_sweep(args) -> int:
    from core.scenario import Scenario
    from core.sweep import parse_vary, run_sweep

    scenario = Scenario.load(args.scenario)
    vary = parse_vary(args.vary)
    with _store(args) as store:
        result = run_sweep(
            scenario,
            vary,
            store,
            scheduler=args.scheduler,
            workers=args.workers,
            project=args.project,
            progress=_progress(args.quiet or args.json),
        )
        runs = store.runs(sweep_id=result.sweep_id).set_index("run_id")
        runs = runs.loc[result.run_ids].reset_index()  # grid order, not the order they finished
        kpis = {rid: store.kpis(rid) for rid in runs["run_id"]}
    rows = []
    for rec in runs.to_dict(orient="records"):
        row = {"run_id": rec["run_id"], "status": rec["status"]}
        row.update(json.loads(rec["variant"]) if rec["variant"] else {})
        k = kpis[rec["run_id"]]
        for c, name, value in k[["controller", "kpi", "value"]].itertuples(index=False):
            if name in ("cost_tot", "tdis_tot", "ener_tot"):
                row[f"{c}/{name}"] = value
        if rec["error"]:
            row["error"] = rec["error"]
        rows.append(row)
    if args.json:
        _print_json({"sweep_id": result.sweep_id, "elapsed_s": result.elapsed_s, "runs": rows})
    else:
        print(
            f"sweep {result.sweep_id}: {len(result.run_ids)} runs, {len(result.failed)} failed, "
            f"{result.elapsed_s:.1f} s"
        )
        print(_frame_text(pd.DataFrame(rows)))
    return 0 if not result.failed else 1


def _streamlit_option(args, name: str) -> str | None:
    """The value of a Streamlit option passed through (``--server.address 0.0.0.0`` or
    ``--server.address=0.0.0.0``), else ``None``."""
    extra = list(args.streamlit_args)
    for i, item in enumerate(extra):
        if item == name and i + 1 < len(extra):
            return extra[i + 1]
        if item.startswith(name + "="):
            return item.split("=", 1)[1]
    return None


def _port_in_use(address: str, port: int) -> bool:
    """True when ``address:port`` cannot be bound (another server listens there)."""
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((address, port))
        except OSError:
            return True
    return False


#: [s] how long the app may take to stop after SIGTERM or SIGINT before it is killed.
STOP_TIMEOUT_S = 15.0


def streamlit_command(args) -> list[str]:
    """The ``streamlit run`` command line of ``mpc-studio app``. Streamlit's own upload limit
    (``--server.maxUploadSize``) follows MPC Studio's setting ``MPC_STUDIO_MAX_UPLOAD_MB``
    unless given explicitly, so the two never disagree on what a user may upload."""
    import math

    from core.exodata import formats

    limit = []
    if _streamlit_option(args, "--server.maxUploadSize") is None:
        limit = ["--server.maxUploadSize", str(max(1, math.ceil(formats.MAX_UPLOAD_MB)))]
    return [
        sys.executable,
        "-m",
        "streamlit",
        "run",
        str(APP_MAIN),
        # always headless: a non-headless first run asks for an e-mail address on the terminal
        # and waits; ``--open`` opens the browser from here instead
        "--server.headless",
        "true",
        "--server.port",
        str(args.port),
        "--browser.gatherUsageStats",
        "false",
        *limit,
        *args.streamlit_args,
    ]


def cmd_app(args) -> int:
    """Serve the web app; SIGTERM and SIGINT are passed on to Streamlit, and the command exits
    with it (its exit code), so the port and the store file are free when it returns."""
    import signal

    from core.store import default_store_path

    if not APP_MAIN.exists():
        raise MPCStudioError(f"the web app is not installed: {APP_MAIN} does not exist")
    address = _streamlit_option(args, "--server.address") or ""
    if _port_in_use(address, args.port):
        raise MPCStudioError(
            f"port {args.port} is in use (another MPC Studio or another server is listening "
            f"there): stop it, or start on a free port with --port {args.port + 1}"
        )
    db = Path(args.db).expanduser().resolve() if args.db else default_store_path().resolve()
    env = dict(os.environ, MPC_STUDIO_DB=str(db))
    command = streamlit_command(args)
    url = f"http://localhost:{args.port}"
    print(f"MPC Studio on {url} (store {db}); Ctrl+C stops it", file=sys.stderr)
    # the child has its own session: a signal reaches it once, from here, never twice
    proc = subprocess.Popen(command, env=env, start_new_session=True)
    received: list[int] = []

    def forward(signum, _frame) -> None:
        received.append(signum)
        if proc.poll() is None:
            proc.send_signal(signum)

    previous = {sig: signal.signal(sig, forward) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        if args.open:
            _open_when_up(url, proc)
        deadline = None
        while True:
            try:
                code = proc.wait(timeout=0.5)
                break
            except subprocess.TimeoutExpired:
                if received and deadline is None:
                    deadline = time.monotonic() + STOP_TIMEOUT_S
                if deadline is not None and time.monotonic() > deadline:
                    proc.kill()  # asked to stop and still running after the timeout
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if received and code in (0, -received[0]):
        return 128 + received[0]  # stopped on request: the shell's code for that signal
    return code


def _open_when_up(url: str, proc: subprocess.Popen, timeout_s: float = 60.0) -> None:
    """Open ``url`` in the default browser once the app answers its health check."""
    import urllib.request
    import webbrowser

    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with urllib.request.urlopen(f"{url}/_stcore/health", timeout=2):
                webbrowser.open(url)
                return
        except OSError:
            time.sleep(0.5)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings (e.g. an estimation hitting a bound) as one ``warning: ...`` line on stderr."""
    print(f"warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mpc-studio``."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--db",
        default=argparse.SUPPRESS,
        help="store file (default $MPC_STUDIO_DB or ~/.mpc_studio/store.duckdb)",
    )
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS)
    parser = argparse.ArgumentParser(
        prog="mpc-studio",
        description="Model predictive control for buildings: run studies, sweeps and the app.",
        parents=[common],
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", parents=[common], help="run a scenario and store the run")
    p.add_argument("scenario", help="scenario JSON file")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--project", default=None, help="project to file the run under")
    p.add_argument("--name", default=None, help="label of the run (default: the scenario name)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "train", parents=[common], help="train and validate a scenario's model, store the run"
    )
    p.add_argument("scenario", help="scenario JSON file")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--project", default=None, help="project to file the run under")
    p.add_argument("--name", default=None, help="label of the run")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("runs", parents=[common], help="list stored runs")
    p.add_argument("--project", default=None)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_runs)

    p = sub.add_parser("show", parents=[common], help="a stored run's KPIs, metrics and notes")
    p.add_argument("run_id", type=int, metavar="ID")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_show)

    p = sub.add_parser("compare", parents=[common], help="compare runs side by side")
    p.add_argument("run_ids", nargs="+", type=int, metavar="ID")
    p.add_argument(
        "--all", action="store_true", help="show every key setting, not only differences"
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("export", parents=[common], help="export a run to a folder")
    p.add_argument("run_id", type=int, metavar="ID")
    p.add_argument("directory", metavar="DIR")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("import", parents=[common], help="import an exported run")
    p.add_argument("directory", metavar="DIR")
    p.add_argument("--project", default=None)
    p.set_defaults(func=cmd_import)

    p = sub.add_parser("sweep", parents=[common], help="run variants of a scenario on Dask")
    p.add_argument("scenario", help="scenario JSON file")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="FIELD=V1,V2",
        help="dotted Scenario field and its values (repeat for a grid); a JSON list also works",
    )
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (default: local)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    p.add_argument("--project", default=None)
    p.add_argument("--json", action="store_true")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("app", parents=[common], help="launch the web app (streamlit)")
    p.add_argument("--port", type=int, default=8501)
    p.add_argument("--open", action="store_true", help="open the app in the default browser")
    p.add_argument(
        "--headless", action="store_true", help="(the default) serve without opening a browser"
    )
    p.set_defaults(func=cmd_app, streamlit_args=[])
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``mpc-studio`` console script; returns the exit code."""
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # unknown options are Streamlit's (``--server.address 0.0.0.0``), for ``app`` only
        if getattr(args, "func", None) is not cmd_app:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
        args.streamlit_args = extra
    args.db = getattr(args, "db", None)
    args.debug = getattr(args, "debug", False)
    logging.basicConfig(
        level=logging.DEBUG if args.debug else logging.WARNING, format="%(levelname)s: %(message)s"
    )
    if not args.debug:
        logging.getLogger("pint").setLevel(logging.ERROR)  # unit redefinitions are not news
        # a sweep's cluster chatter (dask reads this when distributed is first imported)
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
        warnings.showwarning = _show_warning
    try:
        return args.func(args)
    except MPCStudioError as err:
        if args.debug:
            raise
        print(f"error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `mpc-studio runs | head`: the reader left, that is all
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as err:
        if args.debug:
            raise
        print(
            f"error: unexpected {type(err).__name__}: {err} (run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 3


if __name__ == "__main__":
    sys.exit(main())
