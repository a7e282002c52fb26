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
    parts = [MAGIC + struct.pack("<I", len(raw)) + raw]
    parts += [memoryview(m).cast("B") for m in mats if m.size]
    # one gathered write: a write per part wakes the peer once per part (a step of a closed
    # loop sends a header and one small array each way)
    sent = sock.sendmsg(parts)
    for part in parts:  # what a partial write left (large arrays)
        if sent >= len(part):
            sent -= len(part)
            continue
        sock.sendall(memoryview(part)[sent:])
        sent = 0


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


class _Stop(Exception):  # noqa: N818 (a request, not an error)
    """The FMU asked to terminate the simulation (not an error: the rows so far are valid)."""

    def __init__(self, time: float, reason: str) -> None:
        super().__init__(reason)
        self.time = float(time)
        self.reason = reason


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


#: The C function suffix (``fmi2Set<X>``/``fmi3Get<X>``) of each FMI type per version.
_C_KIND = {
    2: {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"},
    3: {
        "Float64": "Float64", "Float32": "Float32", "Boolean": "Boolean",
        "Enumeration": "Int64",
        **{f"{u}Int{b}": f"{u}Int{b}" for u in ("", "U") for b in (8, 16, 32, 64)},
    },
}  # fmt: skip
#: Largest integer a float64 holds exactly.
_EXACT = 2.0**53
#: Events at one instant before the FMU is taken to chatter.
_MAX_EVENTS_PER_STEP = 10000


class _Group:
    """Values of one FMI type for a set of value references, moved with one C call.

    fmpy's ``setReal``/``getFloat64``... build ctypes arrays from lists on every call, which
    dominates a year of 10-minute steps; this keeps one buffer and one pointer per group."""

    def __init__(self, fmu, fmi: int, spec: dict, verb: str) -> None:
        import ctypes

        import numpy as np

        self.kind, self.names = spec["kind"], spec["names"]
        self.discrete = bool(spec.get("discrete", False))
        self.n = int(spec["n"])
        fname = f"fmi{fmi}{verb}{_C_KIND[fmi][self.kind]}"
        self.call = getattr(fmu, fname)
        ptr_type = fmu._functions[fname].argtypes[3]
        self.buf = np.zeros(self.n, dtype=np.dtype(ptr_type._type_))
        self.ptr = self.buf.ctypes.data_as(ptr_type)
        vrs = spec["vrs"]
        self.vrs = (ctypes.c_uint32 * len(vrs))(*vrs)
        self.nvr = len(vrs)
        self.comp = fmu.component
        self.fmi3 = fmi == 3
        self.is_int = np.issubdtype(self.buf.dtype, np.integer)
        self.is_real = self.kind in ("Real", "Float64")

    def put(self, values) -> None:
        import numpy as np

        if self.buf.dtype == np.bool_:
            self.buf[:] = values != 0.0
        elif self.is_int:
            self.buf[:] = np.rint(values)
        else:
            self.buf[:] = values
        if self.fmi3:
            self.call(self.comp, self.vrs, self.nvr, self.ptr, self.n)
        else:
            self.call(self.comp, self.vrs, self.nvr, self.ptr)

    def take(self, out) -> None:
        if self.fmi3:
            self.call(self.comp, self.vrs, self.nvr, self.ptr, self.n)
        else:
            self.call(self.comp, self.vrs, self.nvr, self.ptr)
        if self.kind in ("Int64", "UInt64", "Enumeration") and self.fmi3:
            import numpy as np

            big = np.abs(self.buf.astype(float)) > _EXACT
            if big.any():
                name = self.names[int(np.argmax(big))]
                raise ValueError(
                    f"output {name!r} = {self.buf[int(np.argmax(big))]} is beyond 2**53, "
                    "which a float64 series cannot hold exactly"
                )
        out[:] = self.buf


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
        from fmpy.fmi1 import FMICallException

        self._call_error = FMICallException
        self.nx = int(cmd.get("nx", 0))
        self.nz = int(cmd.get("nz", 0))
        self.rtol = float(cmd.get("rtol", 1e-6))
        self.solver = None
        self.next_event = None
        self.time = 0.0
        self.now = 0.0  # the simulated time of the call in progress [s] (for error messages)
        self.doing = "loading the FMU"  # what the call in progress does (for error messages)
        self.ios: dict = {}
        self.io = ([], [])
        self.u_last = None
        self.stopped: _Stop | None = None
        self.counts = {"events": 0, "restarts": 0}

    # ------------------------------------------------------------------ values

    def _io(self, cmd: dict) -> tuple[list, list]:
        """The input and output groups of ``cmd``: sent once per wiring with an id, then
        named by that id only."""
        key = cmd.get("io")
        if "inputs" in cmd:
            ins, offset = [], 0
            for spec in cmd["inputs"]:
                g = _Group(self.fmu, self.fmi, spec, "Set")
                ins.append((offset, offset + g.n, g))
                offset += g.n
            outs, offset = [], 0
            for spec in cmd["outputs"]:
                g = _Group(self.fmu, self.fmi, spec, "Get")
                outs.append((offset, offset + g.n, g))
                offset += g.n
            self.ios[key] = (ins, outs)
        self.io = self.ios[key]
        return self.io

    def _set_typed(self, typed: list) -> None:
        """Parameters and start values: ``[type, vr, value]`` triples."""
        for kind, vr, value in typed:
            self.doing = f"setting {kind} value reference {vr}"
            if kind == "String":
                self.fmu.setString([vr], [str(value)])
                continue
            fname = _C_KIND[self.fmi][kind]
            if kind == "Boolean":
                value = bool(value)
            elif fname.startswith(("Int", "UInt", "Integer")):
                value = int(value)
            getattr(self.fmu, "set" + fname)([vr], [value])

    def _put(self, groups: list, row, only_changed: bool) -> bool:
        """Set the inputs of ``row``; with ``only_changed`` only the groups whose values
        differ from the last ones set. Returns True if any discrete input changed."""
        last = self.u_last
        discrete = False
        for a, b, g in groups:
            values = row[a:b]
            if only_changed and last is not None and (values == last[a:b]).all():
                continue
            self.doing = f"setting input {g.names[0]!r}" + (" ..." if len(g.names) > 1 else "")
            g.put(values)
            discrete = discrete or g.discrete
        self.u_last = row.copy()
        return discrete

    def _changed(self, row) -> bool:
        return self.u_last is None or not (row == self.u_last).all()

    def _take(self, groups: list, out) -> None:
        self.doing = "reading the outputs"
        for a, b, g in groups:
            g.take(out[a:b])

    def _discrete_states(self):
        """FMI 2.0 ``newDiscreteStates`` / FMI 3.0 ``updateDiscreteStates`` (same 6 results)."""
        if self.fmi == 3:
            return self.fmu.updateDiscreteStates()
        return self.fmu.newDiscreteStates()

    # ------------------------------------------------------------------ initialization

    def init(self, cmd: dict, u0):
        import numpy as np

        fmu = self.fmu
        self.time = self.now = float(cmd["t0"])
        ins, outs = self._io(cmd)
        self.doing = "setting up the experiment"
        if self.fmi == 2:
            fmu.setupExperiment(startTime=self.time)
        self._set_typed(cmd["parameters"])
        self.doing = "entering initialization mode"
        if self.fmi == 3:
            fmu.enterInitializationMode(startTime=self.time)
        else:
            fmu.enterInitializationMode()
        if ins:
            self._put(ins, np.ascontiguousarray(u0[0], dtype=float), only_changed=False)
        self.doing = "initializing"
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
        y0 = np.empty(sum(g.n for _, _, g in outs))
        self._take(outs, y0)
        return y0

    # ------------------------------------------------------------------ stepping

    def run(self, cmd: dict, U):
        """Step ``n`` times; inputs ``U[k]`` held over step k; outputs after each step.

        Returns ``(Y, stop)``: ``Y`` has a row per completed step, plus one row at the stop
        time when the FMU asked to terminate between two communication points."""
        import numpy as np

        if self.stopped is not None:
            raise RuntimeError(
                f"the FMU already stopped at t = {self.stopped.time:g} s ({self.stopped.reason})"
            )
        t0, h, n = float(cmd["t0"]), float(cmd["h"]), int(cmd["n"])
        ins, outs = self._io(cmd)
        Y = np.empty((n, sum(g.n for _, _, g in outs)))
        U = np.ascontiguousarray(U, dtype=np.float64) if ins else None
        k = 0
        try:
            for k in range(n):
                t = t0 + k * h
                self.now = t
                if ins and self._changed(U[k]):
                    self._apply(ins, U[k], t)
                if self.me:
                    self._me_step(t, t + h)
                else:
                    self._cs_step(t, h)
                self._take(outs, Y[k])
        except _Stop as stop:
            self.stopped = stop
            rows = [Y[:k]]
            last = t0 + k * h
            if stop.time > last and not _close(stop.time, last):
                extra = np.empty((1, Y.shape[1]))
                try:
                    self._take(outs, extra[0])
                    rows.append(extra)
                except Exception:  # (a terminated FMU may refuse reads)
                    stop.time = last
            elif _close(stop.time, t0 + (k + 1) * h):
                # stopped exactly at the end of the step: that row is complete
                extra = np.empty((1, Y.shape[1]))
                self._take(outs, extra[0])
                rows.append(extra)
                stop.time = t0 + (k + 1) * h
            else:
                stop.time = max(stop.time, last)
            self.time = stop.time
            return np.concatenate(rows), stop
        self.time = t0 + n * h
        return Y, None

    def _apply(self, ins: list, row, t: float) -> None:
        """Inputs change at ``t``: co-simulation sets them before the step; model exchange
        sets them in event mode (discrete inputs may only change there), runs the event
        iteration and restarts CVode, since the right-hand side jumps."""
        if not self.me:
            self._put(ins, row, only_changed=True)
            return
        self.fmu.enterEventMode()
        self._put(ins, row, only_changed=True)
        self._event_iteration(t, "after an input change")
        self.fmu.enterContinuousTimeMode()
        self.solver.reset(t)
        self.counts["restarts"] += 1

    def _cs_step(self, t: float, h: float) -> None:
        self.doing = "stepping"
        if self.fmi == 3:
            _, terminate, early, last = self.fmu.doStep(t, h)
            if terminate:
                when = last if early and last > t else t + h
                raise _Stop(when, "the FMU asked to terminate (doStep: terminateSimulation)")
            return
        try:
            self.fmu.fmi2DoStep(self.fmu.component, t, h, 1)
        except self._call_error as err:
            from fmpy.fmi2 import fmi2Discard, fmi2LastSuccessfulTime, fmi2Terminated

            if err.status != fmi2Discard or not self.fmu.getBooleanStatus(fmi2Terminated):
                raise
            when = self.fmu.getRealStatus(fmi2LastSuccessfulTime)
            raise _Stop(when, "the FMU asked to terminate (doStep returned fmi2Discard, "
                        "terminated)") from None  # fmt: skip

    def _event_iteration(self, t: float, where: str) -> None:
        """FMI event iteration; remembers the next time event."""
        self.doing = f"handling an event at t = {t:g} s"
        more, count = True, 0
        while more:
            more, terminate, _, _, defined, next_time = self._discrete_states()
            if terminate:
                raise _Stop(t, f"the FMU asked to terminate {where}")
            count += 1
            if count > _MAX_EVENTS_PER_STEP:
                raise RuntimeError(f"the event iteration at t = {t:g} s does not converge")
        self.next_event = next_time if defined else None
        self.counts["events"] += 1

    def _me_step(self, t: float, t_end: float) -> None:
        """Integrate a model-exchange FMU from t to t_end. CVode carries on from where it
        stopped (its history intact) and restarts only after an event: a time event (the
        FMU's next event time), a state event (an event indicator changed sign) or a step
        event (``completedIntegratorStep``)."""
        fmu, solver = self.fmu, self.solver
        events = 0
        self.doing = "integrating"
        while t < t_end and not _close(t, t_end):
            nxt = self.next_event
            if nxt is not None and (nxt <= t or _close(t, nxt)):
                time_event, state_event, step_event = True, False, False
            else:
                target = nxt if nxt is not None and nxt < t_end else t_end
                state_event, _, t = solver.step(t, target)
                if _close(t, t_end):
                    t = t_end
                fmu.setTime(t)
                self.now = t
                step_event, terminate = fmu.completedIntegratorStep()
                if terminate:
                    raise _Stop(t, "the FMU asked to terminate after an integrator step")
                time_event = nxt is not None and (t >= nxt or _close(t, nxt))
            if state_event or step_event or time_event:
                events += 1
                if events > _MAX_EVENTS_PER_STEP:
                    raise RuntimeError(
                        f"more than {_MAX_EVENTS_PER_STEP} events in one communication step "
                        f"at t = {t:g} s (the FMU chatters)"
                    )
                fmu.enterEventMode()
                self._event_iteration(t, "in an event")
                fmu.enterContinuousTimeMode()
                solver.reset(t)
                self.counts["restarts"] += 1
                self.doing = "integrating"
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


def _stop_info(stop) -> dict | None:
    return None if stop is None else {"time": stop.time, "reason": stop.reason}


def _plain(err: BaseException) -> str:
    """The error as a short clause: fmpy's ``fmi2DoStep failed with status 3 (error).``
    becomes ``fmi2DoStep returned error``."""
    function, status = getattr(err, "function", None), getattr(err, "status", None)
    if function and status is not None:
        labels = ["ok", "warning", "discard", "error", "fatal", "pending"]
        label = labels[status] if 0 <= status < len(labels) else f"status {status}"
        return f"{function} returned {label}"
    text = str(err).strip().rstrip(".")
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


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
                try:
                    y0 = session.init(cmd, arrays[0] if arrays else None)
                    stop = None
                except _Stop as err:
                    session.stopped = stop = err
                    y0 = np.empty(sum(g.n for _, _, g in session.io[1]))
                    session._take(session.io[1], y0)
                send_message(sock, {"ok": True, "stop": _stop_info(stop)}, (y0,))
            elif op == "run":
                Y, stop = session.run(cmd, arrays[0] if arrays else None)
                reply = {"ok": True, "time": session.time, "stop": _stop_info(stop),
                         "counts": session.counts}  # fmt: skip
                send_message(sock, reply, (Y,))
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
            trace = traceback.format_exc()
            print(trace, file=sys.stderr, flush=True)
            reply = {"ok": False, "kind": kind, "message": _plain(err), "traceback": trace[-6000:]}
            if session is not None:
                reply.update(time=session.now, doing=session.doing)
            send_message(sock, reply)


if __name__ == "__main__":
    sys.exit(worker_main(sys.argv[1:]))
