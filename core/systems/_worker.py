"""Message framing between the calling process and the FMU sandbox worker.

The worker runs native code from whoever uploaded the FMU, so the caller never unpickles what it
sends. A message is ``MAGIC``, a 4-byte header length, a JSON header, then the raw float64
arrays it declares (``header["arrays"]``: a list of ``[rows, cols]``). The reader caps the
header and array sizes, so a hostile worker cannot make the caller allocate without bound.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import struct
import sys

import numpy as np

MAGIC = b"MPCS"
MAX_HEADER_BYTES = 1 << 20


class ProtocolError(Exception):
    """The peer sent something that is not a well-formed message (internal; mapped by callers)."""


def send_message(sock: socket.socket, header: dict, arrays: tuple[np.ndarray, ...] = ()) -> None:
    """Send a JSON header and float64 arrays (each 2-D) over ``sock``."""
    mats = [np.ascontiguousarray(np.atleast_2d(a), dtype="<f8") for a in arrays]
    head = dict(header)
    head["arrays"] = [list(m.shape) for m in mats]
    raw = json.dumps(head).encode("utf-8")
    sock.sendall(MAGIC + struct.pack("<I", len(raw)) + raw)
    for m in mats:
        if m.size:
            sock.sendall(memoryview(m).cast("B"))


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = bytearray(n)
    view = memoryview(buf)
    got = 0
    while got < n:
        k = sock.recv_into(view[got:], n - got)
        if k == 0:
            raise EOFError("connection closed")
        got += k
    return bytes(buf)


def recv_message(sock: socket.socket, max_array_bytes: int) -> tuple[dict, list[np.ndarray]]:
    """Receive one message; raise :class:`ProtocolError` on malformed or oversized input.

    Raises ``EOFError`` when the peer closed the connection and ``TimeoutError`` (``socket``'s)
    when the socket's timeout expires.
    """
    start = _recv_exact(sock, 8)
    if start[:4] != MAGIC:
        raise ProtocolError("bad message start")
    (n,) = struct.unpack("<I", start[4:])
    if n > MAX_HEADER_BYTES:
        raise ProtocolError(f"header of {n} bytes exceeds {MAX_HEADER_BYTES}")
    try:
        header = json.loads(_recv_exact(sock, n).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ProtocolError(f"header is not JSON: {err}") from err
    shapes = header.get("arrays", []) if isinstance(header, dict) else None
    if not isinstance(shapes, list):
        raise ProtocolError("header is not a JSON object with an 'arrays' list")
    total = 0
    for shape in shapes:
        if (
            not (
                isinstance(shape, list)
                and len(shape) == 2
                and all(isinstance(k, int) for k in shape)
            )
            or min(shape) < 0
        ):
            raise ProtocolError(f"bad array shape {shape!r}")
        total += shape[0] * shape[1] * 8
    if total > max_array_bytes:
        raise ProtocolError(f"arrays of {total} bytes exceed the expected {max_array_bytes}")
    arrays = []
    for rows, cols in shapes:
        data = _recv_exact(sock, rows * cols * 8)
        arrays.append(np.frombuffer(data, dtype="<f8").reshape(rows, cols).copy())
    return header, arrays


# ---------------------------------------------------------------------------- worker side
# Everything below runs in the sandbox process (``python -I _worker.py ARGS``). It imports only
# the standard library, numpy and fmpy, so starting it does not import the rest of MPC Studio.


def _vm_kib(field: str) -> int:
    """A ``Vm*`` field of ``/proc/self/status`` [KiB] (0 where unavailable)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


_PARENT = [os.getppid()]


def _remove_orphaned_scratch() -> None:
    """The caller died and cannot delete our scratch folder (``.../mpc_fmu_*/work``): do it."""
    import shutil
    from pathlib import Path

    scratch = Path.cwd().parent
    if scratch.name.startswith("mpc_fmu_"):
        shutil.rmtree(scratch, ignore_errors=True)


def _die_with_parent() -> None:
    """Exit when the calling process dies, even while the FMU's code is busy: a daemon thread
    watches the parent PID (ctypes releases the GIL during FMU calls, so it keeps running).
    Linux's PR_SET_PDEATHSIG would fire when the *thread* that started us exits, which is
    wrong for callers that create systems in short-lived job threads."""
    import threading
    import time

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != _PARENT[0]:
                _remove_orphaned_scratch()
                os._exit(3)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _apply_limits(memory_bytes: int, file_bytes: int) -> dict:
    import resource

    base = _vm_kib("VmSize") * 1024
    limit = base + memory_bytes
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    resource.setrlimit(resource.RLIMIT_FSIZE, (file_bytes, file_bytes))
    return {"vm_base": base, "rss_base": _vm_kib("VmRSS") * 1024, "as_limit": limit}


class _NoInput:
    """CVodeSolver wants an input object for its root function; the loop sets inputs itself."""

    def apply(self, time, continuous=True, discrete=True, after_event=False):
        return None


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


#: FMI type names of each version for the three value groups the protocol carries.
_GROUPS = {
    2: {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean"},
    3: {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"},
}


class _Session:
    """One FMU instance inside the worker (FMI 2.0 or 3.0, co-simulation or model exchange)."""

    def __init__(self, cmd: dict) -> None:
        self.me = cmd["interface"] == "me"
        self.fmi = int(cmd.get("fmi", 2))
        kwargs = dict(
            guid=cmd["guid"],
            unzipDirectory=cmd["unzipdir"],
            modelIdentifier=cmd["model_identifier"],
            instanceName=cmd.get("instance_name", "instance"),
        )
        if self.fmi == 3:
            from fmpy.fmi3 import FMU3Model, FMU3Slave

            self.fmu = (FMU3Model if self.me else FMU3Slave)(**kwargs)
        else:
            from fmpy.fmi2 import FMU2Model, FMU2Slave

            self.fmu = (FMU2Model if self.me else FMU2Slave)(**kwargs)
        self.fmu.instantiate(loggingOn=False)
        self.nx = int(cmd.get("nx", 0))
        self.nz = int(cmd.get("nz", 0))
        self.rtol = float(cmd.get("rtol", 1e-6))
        self.solver = None
        self.next_event = None
        self.time = 0.0

    def _accessor(self, kind: str, verb: str):
        """fmpy's ``setReal``/``getFloat64``... for a type name of either FMI version."""
        if kind == "Enumeration":
            kind = "Int64" if self.fmi == 3 else "Integer"
        return getattr(self.fmu, verb + kind)

    def _set(self, typed: list) -> None:
        for kind, vr, value in typed:
            if kind == "Boolean":
                value = bool(value)
            elif kind.startswith(("Int", "UInt")) or kind == "Enumeration":
                value = int(value)
            self._accessor(kind, "set")([vr], [value])

    def _get(self, out: dict):
        import numpy as np

        row = np.empty(len(out["Real"]) + len(out["Integer"]) + len(out["Boolean"]))
        k = 0
        for group, kind in _GROUPS[self.fmi].items():
            vrs = out[group]
            if vrs:
                row[k : k + len(vrs)] = self._accessor(kind, "get")(vrs)
                k += len(vrs)
        return row

    def _discrete_states(self):
        """FMI 2.0 ``newDiscreteStates`` / FMI 3.0 ``updateDiscreteStates`` (same 6 results)."""
        if self.fmi == 3:
            return self.fmu.updateDiscreteStates()
        return self.fmu.newDiscreteStates()

    def init(self, cmd: dict, u0) -> object:
        fmu = self.fmu
        self.time = float(cmd["t0"])
        if self.fmi == 2:
            fmu.setupExperiment(startTime=self.time)
        self._set(cmd["parameters"])
        if self.fmi == 3:
            fmu.enterInitializationMode(startTime=self.time)
        else:
            fmu.enterInitializationMode()
        if cmd["input_vrs"]:
            self._accessor(_GROUPS[self.fmi]["Real"], "set")(cmd["input_vrs"], list(u0[0]))
        fmu.exitInitializationMode()
        if self.me:
            self._event_iteration(self.time, "during initialization")
            fmu.enterContinuousTimeMode()
            from fmpy.sundials import CVodeSolver

            self.solver = CVodeSolver(
                nx=self.nx,
                nz=self.nz,
                get_x=fmu.getContinuousStates,
                set_x=fmu.setContinuousStates,
                get_dx=fmu.getContinuousStateDerivatives if self.fmi == 3 else fmu.getDerivatives,
                get_z=fmu.getEventIndicators,
                get_nominals=fmu.getNominalsOfContinuousStates,
                set_time=fmu.setTime,
                input=_NoInput(),
                startTime=self.time,
                relativeTolerance=self.rtol,
                maxNumSteps=100000,
            )
        # an FMI 3.0 co-simulation FMU instantiated without event mode is in Step Mode now
        return self._get(cmd["outputs"])

    def _real_io(self, in_vrs: list, real_out: list):
        """Set-inputs and get-outputs closures over preallocated C arrays (fmpy's
        ``setReal``/``getReal`` build new ctypes arrays from lists on every call, which
        dominates a year of 10-minute steps)."""
        import ctypes

        fmu = self.fmu
        vr_in = (ctypes.c_uint32 * len(in_vrs))(*in_vrs)
        vr_out = (ctypes.c_uint32 * len(real_out))(*real_out)
        dbl = ctypes.POINTER(ctypes.c_double)
        m, p = len(in_vrs), len(real_out)
        if self.fmi == 3:
            set_c, get_c = fmu.fmi3SetFloat64, fmu.fmi3GetFloat64

            def set_in(row):
                set_c(fmu.component, vr_in, m, row.ctypes.data_as(dbl), m)

            def get_out(row):
                get_c(fmu.component, vr_out, p, row.ctypes.data_as(dbl), p)

        else:
            set_c, get_c = fmu.fmi2SetReal, fmu.fmi2GetReal

            def set_in(row):
                set_c(fmu.component, vr_in, m, row.ctypes.data_as(dbl))

            def get_out(row):
                get_c(fmu.component, vr_out, p, row.ctypes.data_as(dbl))

        return set_in, get_out

    def _cs_step(self, t: float, h: float) -> None:
        if self.fmi == 3:
            _, terminate, _, _ = self.fmu.doStep(t, h)
            if terminate:
                raise RuntimeError(f"the FMU requested termination at t = {t + h} s")
        else:
            self.fmu.fmi2DoStep(self.fmu.component, t, h, 1)

    def run(self, cmd: dict, U):
        """Step ``n`` times; inputs ``U[k]`` held over step k; outputs after each step."""
        import numpy as np

        t0, h, n = float(cmd["t0"]), float(cmd["h"]), int(cmd["n"])
        in_vrs, out = cmd["input_vrs"], cmd["outputs"]
        n_out = len(out["Real"]) + len(out["Integer"]) + len(out["Boolean"])
        Y = np.empty((n, n_out))
        U = np.ascontiguousarray(U, dtype=np.float64) if in_vrs else None
        only_real = len(out["Real"]) == n_out
        set_in, get_out = self._real_io(in_vrs, out["Real"])
        for k in range(n):
            t = t0 + k * h
            if in_vrs:
                set_in(U[k])
            if self.me:
                self._me_step(t, t + h)
            else:
                self._cs_step(t, h)
            if only_real:
                get_out(Y[k])
            else:
                Y[k] = self._get(out)
        self.time = t0 + n * h
        return Y

    def _event_iteration(self, t: float, where: str) -> None:
        """FMI event iteration; remembers the next time event."""
        more = True
        while more:
            more, terminate, _, _, defined, next_time = self._discrete_states()
            if terminate:
                raise RuntimeError(f"the FMU requested termination {where} (t = {t} s)")
        self.next_event = next_time if defined else None

    def _me_step(self, t: float, t_end: float) -> None:
        """Integrate a model-exchange FMU from t to t_end, handling state, step and time
        events. The inputs changed at t, so CVode restarts there."""
        fmu, solver = self.fmu, self.solver
        solver.reset(t)
        while t < t_end and not _close(t, t_end):
            target = t_end
            if self.next_event is not None and t < self.next_event < t_end:
                target = self.next_event
            state_event, _, t = solver.step(t, target)
            fmu.setTime(t)
            step_event, terminate = fmu.completedIntegratorStep()
            if terminate:
                raise RuntimeError(f"the FMU requested termination at t = {t} s")
            time_event = self.next_event is not None and _close(t, self.next_event)
            if state_event or step_event or time_event:
                fmu.enterEventMode()
                self._event_iteration(t, "in an event")
                fmu.enterContinuousTimeMode()
                solver.reset(t)
        fmu.setTime(t_end)

    def close(self) -> None:
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def _error_kind(err: BaseException, info: dict, memory_bytes: int) -> str:
    """``memory`` when the error came with the address space (nearly) exhausted."""
    if isinstance(err, MemoryError):
        return "memory"
    added = _vm_kib("VmPeak") * 1024 - info["vm_base"]
    return "memory" if added > 0.5 * memory_bytes else "fmu"


def worker_main(argv: list[str]) -> int:
    """Entry point of the sandbox process: ``_worker.py FD MEMORY_BYTES FILE_BYTES``."""
    import faulthandler
    import traceback

    faulthandler.enable()
    # load fmpy and CVode before the address-space limit
    import fmpy.fmi2
    import fmpy.fmi3
    import fmpy.sundials  # noqa: F401

    fd, memory_bytes, file_bytes = (int(a) for a in argv[:3])
    sock = socket.socket(fileno=fd)
    _die_with_parent()
    info = _apply_limits(memory_bytes, file_bytes)
    send_message(sock, {"ok": True, "pid": os.getpid(), **info})
    session = None
    while True:
        try:
            cmd, arrays = recv_message(sock, max_array_bytes=1 << 34)
        except (EOFError, ConnectionError):
            # the caller closes politely (an "op": "close" first); a bare EOF means it died
            import time

            for _ in range(100):
                if os.getppid() != _PARENT[0]:
                    _remove_orphaned_scratch()
                    break
                time.sleep(0.01)
            return 0
        op = cmd.get("op")
        try:
            if op == "load":
                if session is not None:
                    old, session = session, None
                    old.close()
                session = _Session(cmd)
                send_message(sock, {"ok": True})
            elif op == "init":
                y0 = session.init(cmd, arrays[0] if arrays else None)
                send_message(sock, {"ok": True}, (y0,))
            elif op == "run":
                Y = session.run(cmd, arrays[0] if arrays else None)
                send_message(sock, {"ok": True, "time": session.time}, (Y,))
            elif op == "close":
                if session is not None:
                    session.close()
                with contextlib.suppress(OSError):
                    send_message(sock, {"ok": True})
                return 0
            else:
                send_message(sock, {"ok": False, "kind": "protocol", "message": f"unknown op {op}"})
        except BaseException as err:
            kind = _error_kind(err, info, memory_bytes)
            text = f"{type(err).__name__}: {err}"
            print(traceback.format_exc(), file=sys.stderr, flush=True)
            send_message(sock, {"ok": False, "kind": kind, "message": text})


if __name__ == "__main__":
    sys.exit(worker_main(sys.argv[1:]))
