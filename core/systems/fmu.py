"""``FMUSystem``: simulate an FMU (in the sandbox) over a period, or step it in a closed loop.

Time. FMU time is seconds from an epoch; by default 1 January 00:00 *local standard time* of the
start year (the Modelica Buildings convention), with the time-zone offset taken from the FMU's
``timZon`` parameter [s] when it has one, else ``tz_offset_hours``, else UTC.

Inputs. Each FMU input takes the data column of the same name (glossary names match the FMU's
input names directly) or the column named in ``inputs_map``; FMI 3.0 array elements are named
``u[1]``, ``u[2]``... Exogenous columns are interpolated linearly in time onto the communication
grid (discrete inputs are held); control columns are held (the last value at or before each
grid point). Every input is then held over its communication step. Data are in base units (the
data contract); a unit declared by the FMU is honoured by converting to it; values a type cannot
take (a fraction for an Integer, 2 for a Boolean, 300 for an Int8) are a ``DataError``.

Outputs. Returned in base units, on a UTC index: the initial values at ``start`` and the values
at the end of every step, each output at its sample period (a multiple of the step). An FMU
that asks to stop ends the frame at the stop, with a note (``.notes``, ``.stopped``).

Model exchange runs FMI's event loop in the worker: CVode continues across steps and restarts
only at time, state and step events and where an input changes (set in event mode).
"""

from __future__ import annotations

import logging
import math
import weakref
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from core import units
from core.errors import DataError, FMUError
from core.exodata._time import utc_timestamp
from core.systems.archive import binary_path, remove_tree, require_binary, safe_extract
from core.systems.fmitypes import (
    REAL_TYPES,
    check_values,
    describe_value,
    element_names,
    wireable_type,
)
from core.systems.inspect import FMUInfo, check_runnable, inspect_fmu, load_model_description
from core.systems.ongrid import (
    FrameArrays,
    InputPlan,
    Lazy,
    OutputPlan,
    Sampler,
    affine,
    known_base_unit,
    stamp,
)
from core.systems.sandbox import SandboxLimits, SandboxWorker, new_scratch

log = logging.getLogger(__name__)
#: Largest time error accepted when a step count is derived from two instants [s] (instants
#: are whole nanoseconds, FMU time a float).
_STEP_TOL = 1e-6


class FMUSystem:
    """An FMU emulator run in a sandboxed worker process.

    Parameters
    ----------
    path: the ``.fmu`` file (FMI 2.0 or 3.0, Co-Simulation and/or Model Exchange, binary for
        this platform). Inputs and outputs of every numeric type (FMI 2.0 Real, Integer,
        Enumeration, Boolean; FMI 3.0 Float32/64, Int8..UInt64, Enumeration, Boolean), FMI 3.0
        arrays element by element (``name[1]``...). Clocks and Scheduled Execution are refused.
    inputs_map: ``{fmu_input: data_column}`` where names differ; ``None`` as a column leaves
        that input at its start value.
    outputs: FMU variables to return (default: every output that can be recorded). A list of
        names, or a mapping ``{name: sample_period_s}`` (``None`` = every step).
    outputs_map: ``{fmu_variable: column}`` to rename outputs in the result.
    parameters: ``{name: value}`` set before initialization; a number is in the unit the FMU
        declares (see ``inspect_fmu``), a ``(value, unit)`` pair is converted to it.
    epoch: the instant FMU time 0 stands for (tz-aware, or naive = local standard time);
        default 1 January 00:00 local standard time of the start year.
    tz_offset_hours: local standard time minus UTC [h] for the default epoch, when the FMU has
        no ``timZon`` parameter.
    interface: ``"cs"`` (co-simulation) or ``"me"`` (model exchange with CVode); default CS
        if offered.
    limits: sandbox limits.
    step: communication step [s] for ``reset``/``advance`` (``simulate`` takes its own).
    missing_inputs: ``"error"`` (default) or ``"start"`` to leave unmapped inputs at their
        start values.
    rtol: relative tolerance of CVode for model exchange [1].
    """

    # the closed loop may hand advance a FrameArrays of its whole exogenous frame
    samples_frame_arrays = True

    def __init__(
        self,
        path,
        inputs_map: dict | None = None,
        outputs=None,
        parameters: dict | None = None,
        epoch=None,
        tz_offset_hours: float | None = None,
        interface: str | None = None,
        limits: SandboxLimits | None = None,
        *,
        outputs_map: dict | None = None,
        step: float = 600.0,
        missing_inputs: str = "error",
        rtol: float = 1e-6,
    ) -> None:
        self.path = Path(path)
        limits = limits or SandboxLimits()
        self.limits = limits
        self.info: FMUInfo = inspect_fmu(self.path, limits.archive)
        self.label = self.path.name
        self.fmi = int(self.info.fmi_version.split(".")[0]) if self.info.fmi_version else 0
        if self.fmi not in (2, 3):
            raise FMUError(
                f"{self.label}: simulation supports FMI 2.0 and 3.0 (found FMI "
                f"{self.info.fmi_version}); inspect_fmu can still read it"
            )
        check_runnable(self.info)
        if interface is None:
            interface = "cs" if self.info.co_simulation else "me"
        if interface not in ("cs", "me") or interface not in self.info.model_identifiers:
            offered = ", ".join(self.info.model_identifiers) or "none"
            raise FMUError(
                f"{self.label}: interface {interface!r} not available (expected one of: {offered})"
            )
        self.interface = interface
        self.model_identifier = self.info.model_identifiers[interface]
        import fmpy

        platform = fmpy.platform_tuple if self.fmi == 3 else fmpy.platform
        self._binary = require_binary(
            self.path,
            [binary_path(platform, self.model_identifier, fmpy.sharedLibraryExtension)],
        )
        md = load_model_description(self.path, limits.archive)
        self._nx = int(md.numberOfContinuousStates or 0)
        self._nz = int(md.numberOfEventIndicators or 0)
        self._vars = self.info.variables.set_index("name", drop=False)
        self._elements = self._element_table()
        self.inputs_map = dict(inputs_map or {})
        self.outputs_map = dict(outputs_map or {})
        self.parameters = dict(parameters or {})
        self.step = float(step)
        self.rtol = float(rtol)
        if missing_inputs not in ("error", "start"):
            raise FMUError(f"missing_inputs must be 'error' or 'start', found {missing_inputs!r}")
        self.missing_inputs = missing_inputs
        for name in self.inputs_map:
            if name not in self._elements or name not in self.info.wireable_inputs:
                self._var(name)
                raise FMUError(
                    f"{self.label}: {name!r} cannot be wired from data (expected one of the "
                    f"inputs {', '.join(self.info.wireable_inputs[:8]) or 'none'})"
                )
        for name in self.parameters:
            self._var(name)
        self._outputs = self._resolve_outputs(outputs)
        self._out_plan: OutputPlan | None = None
        self._in_plan: dict = {}
        self.epoch_setting = epoch
        self.warnings: list[str] = []
        """Plain sentences about settings that were overridden or ignored."""
        self.notes: list[str] = []
        """Plain sentences about the last run (an FMU that asked to stop, and when)."""
        self.stopped: dict | None = None
        """``{"time": UTC instant, "reason": sentence}`` once the FMU asked to terminate."""
        self.tz_offset_hours = self._tz_offset(tz_offset_hours)
        self._scratch = new_scratch()
        self._scratch_finalizer = weakref.finalize(self, remove_tree, self._scratch)
        self._unzipdir = None
        self._worker: SandboxWorker | None = None
        self._t = None  # current FMU time [s] or None before initialization
        self._pending = None  # (start, x_init, step) waiting for the first advance
        self.epoch: pd.Timestamp | None = None
        self.stats = {"events": 0, "restarts": 0}
        """Model exchange: event iterations and CVode restarts of the last run."""

    # ------------------------------------------------------------------ configuration helpers

    def _var(self, name: str) -> pd.Series:
        if name not in self._vars.index:
            raise FMUError(
                f"{self.label}: no variable named {name!r} (the FMU has "
                f"{len(self._vars)} variables; see inspect_fmu)"
            )
        return self._vars.loc[name]

    def _element_table(self) -> dict:
        """``{element name: (variable name, position in the array)}`` of every variable that
        can be wired or recorded (a scalar is its own element 0)."""
        table = {}
        v = self.info.variables
        rows = v[v["type"].map(wireable_type)]
        for name in rows["name"]:
            if name in self.info.clocked:
                continue
            for k, element in enumerate(element_names(name, self.info.shapes.get(name, ()))):
                table[element] = (name, k)
        return table

    def _resolve_outputs(self, outputs) -> list[tuple[str, str, float | None]]:
        if outputs is None:
            outputs = self.info.wireable_outputs
        items = outputs.items() if isinstance(outputs, dict) else [(n, None) for n in outputs]
        resolved = []
        for name, period in items:
            if name in self.info.shapes and name not in self._elements:
                names = element_names(name, self.info.shapes[name])  # a whole array
            else:
                names = [name]
            for element in names:
                if element not in self._elements:
                    base = self._var(element)
                    raise FMUError(
                        f"{self.label}: output {element!r} has type {base['type']}, which is "
                        "listed but never recorded (expected one of: "
                        + ", ".join(self.info.wireable_outputs[:8])
                        + ")"
                    )
                resolved.append((element, self.outputs_map.get(element, element), period))
        return resolved

    def _tz_offset(self, tz_offset_hours: float | None) -> float:
        """Offset of the FMU's clock [h]: its ``timZon`` parameter (as set, else its start
        value) when it has one, so FMU time and the FMU's own solar clock agree."""
        fmu_value = None
        if "timZon" in self.parameters:
            fmu_value = float(self._param_value("timZon", self.parameters["timZon"])) / 3600.0
        elif "timZon" in self._vars.index and self._vars.loc["timZon", "start"] is not None:
            fmu_value = float(self._vars.loc["timZon", "start"]) / 3600.0
        if fmu_value is None:
            return float(tz_offset_hours or 0.0)
        if tz_offset_hours is not None and abs(float(tz_offset_hours) - fmu_value) > 1e-9:
            self.warnings.append(
                f"{self.label}: tz_offset_hours={tz_offset_hours:g} ignored; the FMU's timZon "
                f"parameter says {fmu_value:g} h (set parameters={{'timZon': seconds}} to change it)"
            )
            log.warning(self.warnings[-1])
        return fmu_value

    def _param_value(self, name: str, value):
        v = self._var(name)
        if isinstance(value, tuple):
            number, unit = value
            target = v["unit"] or units.base_unit(unit)
            return float(units.convert(float(number), unit, target))
        return value

    def _epoch_for(self, start: pd.Timestamp) -> pd.Timestamp:
        offset = pd.Timedelta(hours=self.tz_offset_hours)
        if self.epoch_setting is None:
            local_year = (start + offset).year
            return pd.Timestamp(local_year, 1, 1, tz="UTC") - offset
        e = pd.Timestamp(self.epoch_setting)
        return (e.tz_localize("UTC") - offset) if e.tzinfo is None else e.tz_convert("UTC")

    def _clock(self, t: float) -> pd.Timestamp:
        return self.epoch + pd.Timedelta(seconds=t)

    # ------------------------------------------------------------------ worker

    def _ensure_worker(self) -> SandboxWorker:
        if self._worker is None or not self._worker.alive:
            if self._unzipdir is None:
                self._unzipdir = safe_extract(self.path, self._scratch / "fmu", self.limits.archive)
            self._worker = SandboxWorker(self._scratch, self.limits, self.label)
            self._worker.clock = self._clock
            self._sent_io = set()  # wirings the new worker knows
        return self._worker

    def _typed(self, name: str, value) -> list:
        v = self._var(name)
        kind = v["type"]
        if v["causality"] == "structuralParameter" or name in self.info.shapes:
            raise FMUError(
                f"{self.label}: cannot set {name!r}: structural parameters and arrays are "
                "fixed at their start values"
            )
        if kind in ("Binary", "Clock"):
            raise FMUError(f"{self.label}: cannot set {name!r} of type {kind}")
        value = self._param_value(name, value)
        if kind == "String":
            return [kind, int(v["value_reference"]), str(value)]
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise FMUError(
                f"{self.label}: {name!r} ({kind}) must be a number, found {value!r}"
            ) from None
        bad = check_values(np.array([number]), kind, self.fmi)
        if bad is not None:
            raise FMUError(
                f"{self.label}: {name!r} ({kind}) cannot take {describe_value(number)} "
                f"(expected {bad[1]})"
            )
        return [kind, int(v["value_reference"]), number if kind in REAL_TYPES else int(number)]

    def _plan_inputs(self, exo_cols, ctl_cols) -> InputPlan:
        """The wiring for data with these columns (computed once per column layout)."""
        key = (tuple(exo_cols), tuple(ctl_cols))
        plan = self._in_plan.get(key)
        if plan is not None:
            return plan
        exo_set, ctl_set = set(exo_cols), set(ctl_cols)
        groups: dict = {}
        missing = []
        columns = []  # (element, column, source, kind, unit, discrete)
        for name in self.info.inputs:
            v = self._vars.loc[name]
            if not wireable_type(v["type"]) or name in self.info.clocked:
                continue
            elements = element_names(name, self.info.shapes.get(name, ()))
            wired = []
            for element in elements:
                col = self.inputs_map.get(element, element)
                if col is None:
                    wired.append(None)
                elif col in ctl_set:
                    wired.append((col, "ctl"))
                elif col in exo_set:
                    wired.append((col, "exo"))
                else:
                    missing.append(col)
                    wired.append(None)
            if all(w is None for w in wired):
                continue
            if any(w is None for w in wired):
                absent = [e for e, w in zip(elements, wired, strict=True) if w is None]
                raise DataError(
                    f"{self.label}: array input {name!r} is wired in part; every element must "
                    "come from a column (the FMU takes the whole array at once)",
                    expected=f"columns for {', '.join(elements)}",
                    found=f"none for {', '.join(absent)}",
                )
            kind = v["type"]
            discrete = kind not in REAL_TYPES or v["variability"] != "continuous"
            groups.setdefault((kind, discrete), []).append((name, elements, wired, v))
        if missing and self.missing_inputs == "error":
            raise DataError(
                f"{self.label}: no data for FMU inputs {', '.join(missing)}",
                expected="a column of that name in exogenous or controls, or an inputs_map entry",
                found=f"columns {sorted(exo_set | ctl_set)}",
            )
        worker_groups = []
        for (kind, discrete), members in groups.items():
            names, vrs = [], []
            for _name, elements, wired, v in members:
                vrs.append(int(v["value_reference"]))
                names.extend(elements)
                for element, (col, src) in zip(elements, wired, strict=True):
                    columns.append((element, col, src, kind, v["unit"], discrete))
            worker_groups.append(
                {"kind": kind, "vrs": vrs, "n": len(names), "discrete": discrete, "names": names}
            )
        scale, offset, checked = [], [], []
        for j, (_element, col, _src, kind, fmu_unit, _d) in enumerate(columns):
            data_unit = known_base_unit(col) or (units.base_unit(fmu_unit) if fmu_unit else "")
            a, b = affine(data_unit, fmu_unit) if kind in REAL_TYPES else (1.0, 0.0)
            scale.append(a)
            offset.append(b)
            if kind not in ("Real", "Float64"):
                checked.append((j, kind))
        exo_idx = [j for j, c in enumerate(columns) if c[2] == "exo"]
        ctl_idx = [j for j, c in enumerate(columns) if c[2] == "ctl"]
        exo_pos = {c: k for k, c in enumerate(exo_cols)}
        ctl_pos = {c: k for k, c in enumerate(ctl_cols)}
        exo_sampler = Sampler(
            [columns[j][1] for j in exo_idx],
            np.array([columns[j][5] for j in exo_idx], dtype=bool),  # discrete: held
            "exogenous data",
        )
        exo_sampler.positions = np.array([exo_pos[c] for c in exo_sampler.columns], dtype=int)
        ctl_sampler = Sampler(
            [columns[j][1] for j in ctl_idx], np.ones(len(ctl_idx), dtype=bool), "controls"
        )
        ctl_sampler.positions = np.array([ctl_pos[c] for c in ctl_sampler.columns], dtype=int)
        plan = InputPlan(
            groups=worker_groups,
            names=[c[0] for c in columns],
            kinds=[c[3] for c in columns],
            exo=exo_sampler,
            ctl=ctl_sampler,
            exo_cols=np.array(exo_idx, dtype=int),
            ctl_cols=np.array(ctl_idx, dtype=int),
            scale=np.array(scale),
            offset=np.array(offset),
            checked=checked,
        )
        plan.io = len(self._in_plan) + 1
        self._in_plan[key] = plan
        return plan

    def _plan_outputs(self) -> OutputPlan:
        if self._out_plan is not None:
            return self._out_plan
        groups: dict = {}
        for element, _col, _p in self._outputs:
            name, _ = self._elements[element]
            groups.setdefault(self._vars.loc[name, "type"], {})[name] = None
        offset_of, worker_groups, k = {}, [], 0
        for kind, names in groups.items():
            vrs, elems = [], []
            for name in names:
                vrs.append(int(self._vars.loc[name, "value_reference"]))
                for j, e in enumerate(element_names(name, self.info.shapes.get(name, ()))):
                    offset_of[(name, j)] = k
                    elems.append(e)
                    k += 1
            worker_groups.append({"kind": kind, "vrs": vrs, "n": len(elems), "names": elems})
        select, scale, offset = [], [], []
        for element, _col, _p in self._outputs:
            name, j = self._elements[element]
            select.append(offset_of[(name, j)])
            fmu_unit = self._vars.loc[name, "unit"]
            a, b = (1.0, 0.0)
            if fmu_unit:
                a, b = affine(fmu_unit, units.base_unit(fmu_unit))
            scale.append(a)
            offset.append(b)
        self._out_plan = OutputPlan(
            groups=worker_groups,
            select=np.array(select, dtype=int),
            columns=[col for _, col, _ in self._outputs],
            scale=np.array(scale),
            offset=np.array(offset),
            periods=[p for _, _, p in self._outputs],
            labels=pd.Index([col for _, col, _ in self._outputs]),
        )
        return self._out_plan

    # ------------------------------------------------------------------ public interface

    def reset(self, start, x_init: dict | None = None, step: float | None = None) -> None:
        """Start a new run at ``start`` (tz-aware); the FMU is initialized at the first advance.

        ``x_init``: ``{name: value}`` of start values (an FMU variable settable before
        initialization, or a glossary output ``X`` for which the FMU has a parameter
        ``X_start``, like the sample emulator's ``TZon_<zone>_start``) [FMU unit].
        """
        start = utc_timestamp(start, "start")
        init = {}
        for name, value in (x_init or {}).items():
            key = f"{name}_start" if f"{name}_start" in self._vars.index else name
            self._var(key)
            init[key] = value
        self._pending = (start, init, float(step or self.step))
        for _, _, period in self._outputs:
            _check_period(period, self._pending[2])
        self._t = None
        self.epoch = self._epoch_for(start)
        self._start = start
        self._h = self._pending[2]
        self._h_ns = round(self._h * 1e9)
        self._epoch_ns = self.epoch.value
        self._start_s = (start - self.epoch).total_seconds()
        self.notes = []
        self.stopped = None
        self.stats = {"events": 0, "restarts": 0}
        self._plan_outputs()

    @property
    def time(self) -> pd.Timestamp | None:
        """The instant up to which the system has been simulated (UTC)."""
        if self._t is None:
            return self._pending[0] if self._pending else None
        return self.epoch + pd.Timedelta(seconds=self._t)

    def _input_matrix(self, plan: InputPlan, n: int, now_ns: int, exogenous, controls):
        """Inputs on the grid of this advance, in FMU units, type-checked [n x inputs]."""
        U = np.empty((n, len(plan.names)))
        if not plan.names:
            return U
        tg = now_ns + self._h_ns * np.arange(n, dtype=np.int64)
        if len(plan.exo_cols):
            U[:, plan.exo_cols] = plan.exo(exogenous, tg)
        if len(plan.ctl_cols):
            if isinstance(controls, Mapping):  # values held over the whole advance
                U[:, plan.ctl_cols] = np.array([controls[c] for c in plan.ctl.columns], float)
            else:
                U[:, plan.ctl_cols] = plan.ctl(controls, tg)
        U *= plan.scale
        U += plan.offset
        checks = plan.checked
        if not np.isfinite(U).all():
            checks = [(int(np.argmax(~np.isfinite(U).all(axis=0))), "Float64"), *checks]
        for j, kind in checks:
            bad = check_values(U[:, j], kind, self.fmi)
            if bad is not None:
                k, expected = bad
                columns = [None] * len(plan.names)
                for pos, col in zip(plan.exo_cols, plan.exo.columns, strict=True):
                    columns[pos] = col
                for pos, col in zip(plan.ctl_cols, plan.ctl.columns, strict=True):
                    columns[pos] = col
                raise DataError(
                    f"{self.label}: input {plan.names[j]!r} ({plan.kinds[j]}) cannot take the "
                    f"value at {stamp(tg[k])}",
                    column=columns[j],
                    expected=expected,
                    found=describe_value(float(U[k, j])),
                )
        return U

    def advance(
        self, until, exogenous: pd.DataFrame | None = None, controls: pd.DataFrame | None = None
    ) -> pd.DataFrame:
        """Simulate from the current time to ``until`` and return the outputs of that interval.

        The first call after ``reset`` also returns the initial outputs at ``start``. When the
        FMU asks to stop, the rows up to the stop come back (the last one at the stop time),
        ``.stopped`` and ``.notes`` say when and why, and the next call raises. exogenous: a
        frame (interpolated onto the communication grid), or a
        :class:`core.systems.ongrid.FrameArrays` of one, read once for the steps of a run;
        controls: a frame (held: the last row at or before each communication point), or
        ``{column: value}`` held over the whole interval.
        """
        return self._frame(*self._advance(until, exogenous, controls))

    def advance_values(self, until, exogenous=None, controls=None):
        """:meth:`advance` without the frame: ``(times, values, columns)``, times as int64 UTC
        nanoseconds, values (rows x columns) in base units, columns a pandas Index (the frame's
        index, values and columns), for a loop that keeps its record in arrays."""
        t, Y = self._advance(until, exogenous, controls)
        return self._rows(t, Y)

    def _advance(self, until, exogenous, controls):
        if self._pending is None and self._t is None:
            raise FMUError(f"{self.label}: call reset(start) before advance(until)")
        if self.stopped is not None:
            raise FMUError(
                f"{self.label}: the FMU stopped at {self.stopped['time']} "
                f"({self.stopped['reason']}); call reset(start) to start a new run"
            )
        until_ns = utc_timestamp(until, "until").value
        h = self._h
        t_now = self._start_s if self._t is None else self._t
        now_ns = self._epoch_ns + round(t_now * 1e9)
        n_float = (until_ns - now_ns) / (h * 1e9)
        n = round(n_float)
        if n < 1 or abs(n - n_float) * h > _STEP_TOL:
            raise DataError(
                f"{self.label}: advance must move forward by whole communication steps of {h:g} s",
                expected=f"a time after {stamp(now_ns)} by a multiple of {h:g} s",
                found=str(until),
            )
        if exogenous is None:
            exo_cols = ()
        elif isinstance(exogenous, FrameArrays):
            exo_cols = exogenous.names
        else:
            exo_cols = tuple(exogenous.columns.tolist())
        if controls is None:
            ctl_cols = ()
        elif isinstance(controls, Mapping):
            ctl_cols = tuple(controls)
        else:
            ctl_cols = tuple(controls.columns.tolist())
        plan = self._plan_inputs(exo_cols, ctl_cols)
        U = self._input_matrix(plan, n, now_ns, exogenous, controls)
        out = self._out_plan
        n_out = sum(g["n"] for g in out.groups)
        worker = self._worker
        if self._t is not None and (worker is None or not worker.alive):
            raise FMUError(
                f"{self.label}: the sandbox worker has stopped (after an earlier error or close); "
                "call reset(start) to start a new run"
            )
        first = None
        if self._t is None:
            worker, first = self._initialize(plan, U[:1], out)
            if self.stopped is not None:
                return np.array([self._t]), first[None, :]
        cmd = {"op": "run", "t0": self._t, "h": h, "n": n, "io": plan.io}
        if plan.io not in self._sent_io:
            cmd.update(inputs=plan.groups, outputs=out.groups)
            self._sent_io.add(plan.io)
        reply, arrays = worker.request(
            cmd,
            (U,) if plan.groups else (),
            what=Lazy(lambda: f"simulating from {stamp(now_ns)} to {stamp(until_ns)}"),
            max_reply_bytes=(n + 1) * n_out * 8 + 4096,
        )  # fmt: skip
        Y = arrays[0] if arrays else np.empty((0, n_out))
        stop = reply.get("stop")
        rows = n if stop is None else len(Y)
        if Y.shape != (rows, n_out) or rows > n + 1:
            raise FMUError(
                f"{self.label}: the worker returned {Y.shape} values, expected {(n, n_out)}"
            )
        t_new = self._t + h * np.arange(1, rows + 1)
        for key in self.stats:
            self.stats[key] = int(reply.get("counts", {}).get(key, 0))
        if stop is not None:
            if rows:
                t_new[-1] = float(stop["time"])
            self._stop(float(stop["time"]), str(stop["reason"]))
        self._t = self._t + n * h if stop is None else float(stop["time"])
        if first is not None:
            t_new = np.concatenate([[t_now], t_new])
            Y = np.vstack([first[None, :], Y])
        return t_new, Y

    def _stop(self, t: float, reason: str) -> None:
        when = self._clock(t)
        self.stopped = {"time": when, "reason": reason}
        self.notes.append(
            f"{self.label}: the simulation ends at {when} (FMU time {t:g} s) because {reason}; "
            "the results stop there"
        )
        log.info(self.notes[-1])

    def _initialize(self, plan: InputPlan, u0, out: OutputPlan):
        start, x_init, _ = self._pending
        worker = self._ensure_worker()
        worker.request(
            {
                "op": "load",
                "interface": self.interface,
                "fmi": self.fmi,
                "guid": self.info.guid,
                "unzipdir": str(self._unzipdir),
                "model_identifier": self.model_identifier,
                "instance_name": self.info.model_name,
                "nx": self._nx,
                "nz": self._nz,
                "rtol": self.rtol,
            },
            what="loading the FMU",
        )
        settings = {**self.parameters, **x_init}
        params = [self._typed(name, value) for name, value in settings.items()]
        t0 = self._start_s
        self._sent_io = {plan.io}
        reply, arrays = worker.request(
            {"op": "init", "t0": t0, "parameters": params, "io": plan.io,
             "inputs": plan.groups, "outputs": out.groups},
            (u0,) if plan.groups else (),
            what=f"initializing the FMU at {start}",
        )  # fmt: skip
        self._t = t0
        self._pending = None
        if reply.get("stop"):
            self._stop(t0, str(reply["stop"]["reason"]))
        return worker, arrays[0][0]

    def _rows(self, t: np.ndarray, Y: np.ndarray):
        """``(ns, values, labels)`` of the outputs at FMU times ``t`` (rows whose every output
        is off its sample period left out)."""
        out = self._out_plan
        ns = self._epoch_ns + np.round(np.asarray(t) * 1e9).astype(np.int64)
        values = Y[:, out.select] * out.scale + out.offset if len(Y) else Y[:, out.select]
        if any(p is not None for p in out.periods):
            t_rel = np.asarray(t) - self._start_s
            for j, period in enumerate(out.periods):
                if period is not None:
                    keep = np.isclose(np.mod(t_rel + 1e-6, period), 0.0, atol=1e-3)
                    values[~keep, j] = np.nan
            some = ~np.isnan(values).all(axis=1)
            ns, values = ns[some], values[some]
        return ns, values, out.labels

    def _frame(self, t: np.ndarray, Y: np.ndarray) -> pd.DataFrame:
        ns, values, labels = self._rows(t, Y)
        index = pd.DatetimeIndex(ns.view("M8[ns]"), name="time").tz_localize("UTC")
        frame = pd.DataFrame(values, index=index, columns=labels, copy=False)
        if self.notes:
            frame.attrs["notes"] = list(self.notes)
        return frame

    def simulate(
        self,
        start,
        end,
        exogenous: pd.DataFrame | None = None,
        controls: pd.DataFrame | None = None,
        step: float = 600.0,
        x_init: dict | None = None,
    ) -> pd.DataFrame:
        """Simulate from ``start`` to ``end`` (tz-aware) in steps of ``step`` [s].

        Returns the outputs at ``start`` and at every step (or at their sample periods) in base
        units on a UTC index. Starts a new run (as ``reset``). An FMU that asks to stop ends
        the frame at the stop (see ``advance``).
        """
        self.reset(start, x_init=x_init, step=step)
        return self.advance(end, exogenous, controls)

    def close(self) -> None:
        """Stop the worker process and delete the scratch folder."""
        if self._worker is not None:
            self._worker.close()
            self._worker = None
        self._scratch_finalizer()

    def __enter__(self) -> FMUSystem:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"FMUSystem({self.label!r}, interface={self.interface!r}, step={self.step:g})"


def _check_period(period, step) -> None:
    if period is not None and not math.isclose(period / step, round(period / step)):
        raise DataError(
            "an output sample period must be a multiple of the step",
            expected=f"a multiple of {step:g} s",
            found=f"{period:g} s",
        )
