"""``mpc-studio app`` as a process: SIGTERM and SIGINT stop Streamlit with it; a busy port is
one sentence naming ``--port``."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _bindable(port: int) -> bool:
    with socket.socket() as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split(") ")[-1][0] != "Z"


def _start(port: int, db: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "core.cli", "app", "--port", str(port), "--db", str(db),
         "--server.address", "127.0.0.1"],
        cwd=REPO,
        env=dict(os.environ, PYTHONPATH=str(REPO)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip


def _wait_healthy(proc: subprocess.Popen, port: int, timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()[1]
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/_stcore/health", timeout=2):
                return
        except OSError:
            time.sleep(0.3)
    raise AssertionError(f"the app did not answer on port {port} within {timeout} s")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_streamlit_and_frees_the_port(tmp_path, signum):
    port = _free_port()
    proc = _start(port, tmp_path / "store.duckdb")
    try:
        _wait_healthy(proc, port)
        children = _children(proc.pid)
        assert children, "the CLI started no Streamlit process"
        proc.send_signal(signum)  # to the CLI only: it must pass the signal on
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 128 + signum, err
    assert not any(_alive(c) for c in children), "Streamlit outlived the CLI"
    assert _bindable(port), f"port {port} is still taken after the CLI exited"


def test_a_busy_port_is_one_sentence_naming_the_option(tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = _start(port, tmp_path / "store.duckdb")
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, err
    assert f"port {port} is in use" in lines[0] and f"--port {port + 1}" in lines[0]
    assert "Traceback" not in err


def _app_args(argv: list[str]):
    from core.cli import build_parser

    args, extra = build_parser().parse_known_args(["app", *argv])
    args.streamlit_args = extra
    return args


def test_streamlit_upload_limit_follows_the_setting(monkeypatch):
    """Streamlit refuses uploads above its own ``server.maxUploadSize`` before MPC Studio sees
    them, so ``mpc-studio app`` hands it MPC Studio's limit (``MPC_STUDIO_MAX_UPLOAD_MB``);
    an explicit Streamlit option wins and is not doubled."""
    from core.cli import streamlit_command
    from core.exodata import formats

    monkeypatch.setattr(formats, "MAX_UPLOAD_MB", 350.5)
    command = streamlit_command(_app_args([]))
    i = command.index("--server.maxUploadSize")
    assert command[i + 1] == "351"
    command = streamlit_command(_app_args(["--server.maxUploadSize", "20"]))
    assert command.count("--server.maxUploadSize") == 1
    assert command[command.index("--server.maxUploadSize") + 1] == "20"
