"""The FMU sandbox: a separate worker process with a wall-time limit, a memory limit and its own
scratch directory.

The worker (``_worker.py``) is started with ``python -I`` and only imports numpy and fmpy. It
sets ``RLIMIT_AS`` (its own footprint plus ``memory_mb``), ``RLIMIT_FSIZE`` and no core dumps
before any FMU code is loaded, exits when the caller dies (a watchdog thread), and runs in a new
session so that a kill takes any process the FMU started with it. Messages are JSON + raw
float64 (never pickle) in both directions. A crash, a hang or a memory blow-up becomes
:class:`FMUCrashError`, :class:`FMUTimeoutError` or :class:`FMUMemoryError`; the worker is then
killed and reaped and the caller carries on.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from core.errors import FMUCrashError, FMUError, FMUMemoryError, FMUTimeoutError
from core.systems._worker import ProtocolError, recv_message, send_message
from core.systems.archive import ArchiveLimits

log = logging.getLogger(__name__)
WORKER_SCRIPT = Path(__file__).resolve().with_name("_worker.py")


@dataclass(frozen=True)
class SandboxLimits:
    """Limits of the worker process that runs an FMU."""

    wall_time_s: float = 600.0
    """Longest wall time of one call into the FMU (load, initialize, one simulate/advance) [s]."""
    startup_s: float = 60.0
    """Longest time for the worker process to start [s]."""
    memory_mb: float = 2048.0
    """Address space the FMU may add to the worker's own footprint [MiB]."""
    file_size_mb: float = 1024.0
    """Largest file the worker may write [MiB]."""
    archive: ArchiveLimits = field(default_factory=ArchiveLimits)
    """Caps applied to the archive before extraction."""


_ABSOLUTE_PATH = re.compile(r"(?<![\w.~-])(?:/[^\s\"'/:,()]+)+/([^\s\"'/:,()]*)")


def without_paths(text: str) -> str:
    """``text`` with every absolute path cut to its file name (no install or scratch paths
    reach a user or a stored run)."""
    return _ABSOLUTE_PATH.sub(r"\1", text)


def fmu_error(cls: type[FMUError], sentence: str, details: str = "", **attrs) -> FMUError:
    """An FMU error whose message is one sentence; the worker's traceback and output, without
    absolute paths, go to the log and to the ``details`` attribute (shown on demand)."""
    err = cls(without_paths(sentence))
    err.details = without_paths(details.strip())
    for key, value in attrs.items():
        setattr(err, key, value)
    if err.details:
        log.warning("%s\n%s", err, err.details)
    return err


def _vm_peak(pid: int) -> int:
    """Peak virtual memory of a live process [bytes] (0 if unknown)."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmPeak:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    return 0


def _kill_and_reap(proc: subprocess.Popen) -> tuple[int | None, int]:
    """SIGKILL the worker's process group, reap it; return (exit code, max RSS [bytes])."""
    if proc.returncode is not None:
        return proc.returncode, 0
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    return _reap(proc)


def _reap(proc: subprocess.Popen, timeout: float = 10.0) -> tuple[int | None, int]:
    deadline = time.monotonic() + timeout
    while True:
        try:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        except ChildProcessError:
            return proc.returncode, 0
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return proc.returncode, usage.ru_maxrss * 1024
        if time.monotonic() > deadline:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, signal.SIGKILL)
            deadline = time.monotonic() + timeout
        time.sleep(0.005)


def _cleanup(proc: subprocess.Popen, sock: socket.socket, log_file) -> None:
    """Finalizer: tell the worker to close, give it a moment to exit, then kill and reap it."""
    with contextlib.suppress(OSError):
        sock.setblocking(False)
        send_message(sock, {"op": "close"})
    with contextlib.suppress(OSError):
        sock.close()
    if proc.returncode is None:
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=2.0)
        _kill_and_reap(proc)
    with contextlib.suppress(OSError):
        log_file.close()


class SandboxWorker:
    """One worker process. ``request`` sends a command and waits for the reply under limits."""

    def __init__(self, scratch: Path, limits: SandboxLimits, label: str) -> None:
        self.limits = limits
        self.label = label
        self.scratch = Path(scratch)
        work = self.scratch / "work"
        (work / "tmp").mkdir(parents=True, exist_ok=True)
        self.log_path = self.scratch / "worker.log"
        log_file = open(self.log_path, "ab")  # noqa: SIM115 (closed by the finalizer)
        parent, child = socket.socketpair()
        env = {
            "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
            "HOME": str(work),
            "TMPDIR": str(work / "tmp"),
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
            "LANG": "C.UTF-8",
        }
        memory = int(limits.memory_mb * 2**20)
        fsize = int(limits.file_size_mb * 2**20)
        self.memory_bytes = memory
        cmd = [
            sys.executable,
            "-I",
            str(WORKER_SCRIPT),
            str(child.fileno()),
            str(memory),
            str(fsize),
        ]
        self.proc = subprocess.Popen(
            cmd,
            pass_fds=(child.fileno(),),
            stdin=subprocess.DEVNULL,
            stdout=log_file,
            stderr=subprocess.STDOUT,
            cwd=work,
            env=env,
            start_new_session=True,
        )
        child.close()
        self.sock = parent
        self._finalizer = weakref.finalize(self, _cleanup, self.proc, parent, log_file)
        self.peak = 0
        self.info, _ = self._receive(limits.startup_s, 1 << 20, "starting the sandbox worker")
        self.peak = 0  # memory the FMU added beyond the worker's own footprint [bytes]

    @property
    def alive(self) -> bool:
        return self._finalizer.alive and self.proc.poll() is None

    def log_tail(self, n: int = 1500) -> str:
        """The last ``n`` characters the worker printed (FMU log messages, tracebacks)."""
        try:
            with open(self.log_path, "rb") as fh:
                fh.seek(0, os.SEEK_END)
                size = fh.tell()
                fh.seek(max(size - n, 0))
                text = fh.read().decode("utf-8", errors="replace")
        except OSError:
            return ""
        return text.strip()

    def _details(self, trace: str = "") -> str:
        tail = self.log_tail()
        parts = [trace.strip()] if trace else []
        if tail and tail not in trace:
            parts.append("Worker output:\n" + tail)
        return "\n\n".join(parts)

    def _dead(self, what: str) -> FMUError:
        # ru_maxrss from wait4 is useless here: it keeps the parent's size from before exec.
        # self.peak is VmPeak sampled every 5 ms while the call ran; a blow-up maps memory
        # in chunks and touches it, so the sample sees it before the crash.
        code, _ = _reap(self.proc, timeout=2.0)
        self._finalizer()
        peak = self.peak
        if peak >= 0.5 * self.memory_bytes:
            return fmu_error(
                FMUMemoryError,
                f"{self.label}: the FMU exceeded the memory limit of "
                f"{self.limits.memory_mb:.0f} MiB while {what} (it had taken "
                f"{peak / 2**20:.0f} MiB when it died); the worker was stopped",
                self._details(),
            )
        if code is not None and code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            reason = f"killed by {name}"
        else:
            reason = f"exit code {code}"
        return fmu_error(
            FMUCrashError,
            f"{self.label}: the FMU crashed the sandbox worker ({reason}) while {what}",
            self._details(),
        )

    def _receive(self, timeout: float, max_bytes: int, what: str) -> tuple[dict, list[np.ndarray]]:
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                _kill_and_reap(self.proc)
                self._finalizer()
                raise FMUTimeoutError(
                    f"{self.label}: the FMU did not return within the wall-time limit of "
                    f"{timeout:g} s while {what}; the worker was stopped"
                )
            ready, _, _ = select.select([self.sock], [], [], min(left, 0.005))
            if ready:
                break
            if self.info_base():  # sampled while the call runs (a blow-up shows here)
                self.peak = max(self.peak, _vm_peak(self.proc.pid) - self.info_base())
        try:
            self.sock.settimeout(max(deadline - time.monotonic(), 1.0))
            header, arrays = recv_message(self.sock, max_bytes)
        except (EOFError, ConnectionError, OSError):
            raise self._dead(what) from None
        except ProtocolError as err:
            _kill_and_reap(self.proc)
            self._finalizer()
            raise FMUCrashError(
                f"{self.label}: the sandbox worker sent a malformed reply while {what} ({err}); "
                "the worker was stopped"
            ) from None
        if not header.get("ok"):
            raise self._failure(header, what)
        return header, arrays

    def _failure(self, header: dict, what: str) -> FMUError:
        """The worker reported an error: one sentence (what failed, at what simulated time,
        doing what) and the traceback as details."""
        kind, message = header.get("kind"), str(header.get("message", ""))[:300]
        trace = str(header.get("traceback", ""))[:6000]
        details = self._details(trace)
        self.close(graceful=False)
        t = header.get("time")
        when = ""
        if isinstance(t, (int, float)):
            when = f" at simulated time {self.describe_time(float(t))}"
        doing = str(header.get("doing") or what)[:200]
        if kind == "memory":
            return fmu_error(
                FMUMemoryError,
                f"{self.label}: the FMU ran out of memory (limit {self.limits.memory_mb:.0f} "
                f"MiB){when} while {doing} ({message})",
                details,
                time=t,
            )
        return fmu_error(
            FMUError, f"{self.label}: {message}{when} while {doing}", details, time=t, doing=doing
        )

    def describe_time(self, t: float) -> str:
        """FMU time ``t`` [s] as a user reads it (the caller sets ``clock`` to map it to UTC)."""
        clock = getattr(self, "clock", None)
        if clock is not None:
            try:
                return f"{clock(t)} (FMU time {t:g} s)"
            except Exception:  # (a message must never fail)
                pass
        return f"t = {t:g} s"

    def info_base(self) -> int:
        info = getattr(self, "info", None)
        return int(info.get("vm_base", 0)) if info else 0

    def request(
        self,
        header: dict,
        arrays: tuple = (),
        *,
        what: str,
        max_reply_bytes: int = 1 << 20,
        timeout: float | None = None,
    ) -> tuple[dict, list[np.ndarray]]:
        """Send a command and return the reply; raise the FMU errors described above."""
        if not self.alive:
            raise FMUCrashError(f"{self.label}: the sandbox worker is not running")
        try:
            send_message(self.sock, header, arrays)
        except OSError:
            raise self._dead(what) from None
        limit = self.limits.wall_time_s if timeout is None else timeout
        return self._receive(limit, max_reply_bytes, what)

    def close(self, graceful: bool = True) -> None:
        """Stop the worker (politely first if ``graceful``) and reap it. Idempotent."""
        if not self._finalizer.alive:
            return
        if graceful and self.proc.poll() is None:
            with contextlib.suppress(FMUError):
                self.request({"op": "close"}, what="closing the FMU", timeout=5.0)
        self._finalizer()


def new_scratch() -> Path:
    """A fresh private scratch folder for one FMU system."""
    return Path(tempfile.mkdtemp(prefix="mpc_fmu_"))
