"""``FMUSystem``: simulate an FMU (in the sandbox) over a period, or step it in a closed loop.

Time. FMU time is seconds from an epoch; by default 1 January 00:00 *local standard time* of the
start year (the Modelica Buildings convention), with the time-zone offset taken from the FMU's
``timZon`` parameter [s] when it has one, else ``tz_offset_hours``, else UTC.

Inputs. Each FMU input takes the data column of the same name (glossary names match the FMU's
input names directly) or the column named in ``inputs_map``. Exogenous columns are interpolated
linearly in time onto the communication grid; control columns are held (the last value at or
before each grid point). Every input is then held over its communication step. Data are in
base units (the data contract); a unit declared by the FMU is honoured by converting to it.

Outputs. Returned in base units, on a UTC index: the initial values at ``start`` and the values
at the end of every step, each output at its sample period (a multiple of the step).
"""

from __future__ import annotations

import logging
import math
import weakref
from pathlib import Path

import numpy as np
import pandas as pd

from core import units
from core.errors import DataError, FMUError
from core.exodata._time import utc_timestamp
from core.systems.archive import binary_path, remove_tree, require_binary, safe_extract
from core.systems.inspect import FMUInfo, inspect_fmu, load_model_description
from core.systems.sandbox import SandboxLimits, SandboxWorker, new_scratch

log = logging.getLogger(__name__)
#: FMI 2.0 and 3.0 type names a parameter or start value may have.
_SETTABLE_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration", "Float64", "Float32")
_SETTABLE_TYPES += tuple(f"{u}Int{b}" for u in ("", "U") for b in (8, 16, 32, 64))
#: The value group of an output type per FMI version (the worker reads Real, then Integer,
#: then Boolean values).
_OUTPUT_GROUPS = {
    2: {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"},
    3: {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean"},
}
#: Type names of real-valued inputs (the values wired from data).
_REAL_TYPES = ("Real", "Float64")


def _known_base_unit(name: str) -> str | None:
    from core.variables import base_unit_of, is_known

    return base_unit_of(name) if is_known(name) else None


def _columns_on_grid(
    frame: pd.DataFrame | None, columns: list[str], grid: pd.DatetimeIndex, hold: bool, what: str
) -> dict[str, np.ndarray]:
    """Values of ``columns`` of ``frame`` at ``grid``: linear interpolation or held values."""
    out = {}
    if frame is None or not columns:
        return out
    if not isinstance(frame.index, pd.DatetimeIndex) or frame.index.tz is None:
        raise DataError(
            f"{what} must have a time-zone aware DatetimeIndex (the data contract)",
            expected="a UTC DatetimeIndex",
            found=type(frame.index).__name__,
        )
    idx = frame.index.tz_convert("UTC").as_unit("ns")
    t = idx.asi8.astype(np.int64)
    tg = grid.as_unit("ns").asi8.astype(np.int64)
    for col in columns:
        s = frame[col].to_numpy(dtype=float)
        ok = ~np.isnan(s)
        ts, s = t[ok], s[ok]
        if len(s) == 0 or ts[0] > tg[0] or (not hold and ts[-1] < tg[-1]):
            have = f"{idx[ok][0]} .. {idx[ok][-1]}" if len(s) else "no values"
            raise DataError(
                f"{what} does not cover the simulated period",
                column=col,
                expected=f"values from {grid[0]} to {grid[-1]}",
                found=have,
            )
        lo = max(int(np.searchsorted(ts, tg[0], side="right")) - 1, 0)
        hi = int(np.searchsorted(ts, tg[-1], side="left")) + 1
        gaps = np.diff(ts[lo:hi])
        if len(ts) > 2 and len(gaps):
            spacing = float(np.median(np.diff(ts)))
            worst = int(np.argmax(gaps))
            if gaps[worst] > 2.0 * spacing + 1:
                where = pd.Timestamp(int(ts[lo + worst]), tz="UTC")
                raise DataError(
                    f"{what} has a gap inside the simulated period",
                    column=col,
                    expected=f"a value every {pd.Timedelta(int(spacing), unit='ns')}",
                    found=f"no value for {pd.Timedelta(int(gaps[worst]), unit='ns')} after {where}",
                )
        if hold:
            out[col] = s[np.searchsorted(ts, tg, side="right") - 1]
        else:
            out[col] = np.interp(tg.astype(float), ts.astype(float), s)
    return out


class FMUSystem:
    """An FMU emulator run in a sandboxed worker process.

    Parameters
    ----------
    path: the ``.fmu`` file (FMI 2.0 or 3.0, Co-Simulation and/or Model Exchange, binary for
        this platform). FMI 3.0 inputs and outputs are Float64 (outputs may also be Int32 or
        Boolean); arrays, clocks and Scheduled Execution are not supported.
    inputs_map: ``{fmu_input: data_column}`` where names differ; ``None`` as a column leaves
        that input at its start value.
    outputs: FMU variables to return (default: all outputs). A list of names, or a mapping
        ``{name: sample_period_s}`` (``None`` = every step).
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
        self.inputs_map = dict(inputs_map or {})
        self.outputs_map = dict(outputs_map or {})
        self.parameters = dict(parameters or {})
        self.step = float(step)
        self.rtol = float(rtol)
        if missing_inputs not in ("error", "start"):
            raise FMUError(f"missing_inputs must be 'error' or 'start', found {missing_inputs!r}")
        self.missing_inputs = missing_inputs
        for name in [*self.inputs_map, *self.parameters]:
            self._var(name)
        self._outputs = self._resolve_outputs(outputs)
        self.epoch_setting = epoch
        self.warnings: list[str] = []
        """Plain sentences about settings that were overridden or ignored."""
        self.tz_offset_hours = self._tz_offset(tz_offset_hours)
        self._scratch = new_scratch()
        self._scratch_finalizer = weakref.finalize(self, remove_tree, self._scratch)
        self._unzipdir = None
        self._worker: SandboxWorker | None = None
        self._t = None  # current FMU time [s] or None before initialization
        self._pending = None  # (start, x_init, step) waiting for the first advance
        self.epoch: pd.Timestamp | None = None

    # ------------------------------------------------------------------ configuration helpers

    def _var(self, name: str) -> pd.Series:
        if name not in self._vars.index:
            raise FMUError(
                f"{self.label}: no variable named {name!r} (the FMU has "
                f"{len(self._vars)} variables; see inspect_fmu)"
            )
        return self._vars.loc[name]

    def _resolve_outputs(self, outputs) -> list[tuple[str, str, float | None]]:
        if outputs is None:
            outputs = self.info.outputs
        items = outputs.items() if isinstance(outputs, dict) else [(n, None) for n in outputs]
        resolved = []
        for name, period in items:
            v = self._var(name)
            if v["type"] not in _OUTPUT_GROUPS[self.fmi]:
                raise FMUError(
                    f"{self.label}: output {name!r} has type {v['type']}; expected one of "
                    + ", ".join(_OUTPUT_GROUPS[self.fmi])
                )
            resolved.append((name, self.outputs_map.get(name, name), period))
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

    # ------------------------------------------------------------------ worker

    def _ensure_worker(self) -> SandboxWorker:
        if self._worker is None or not self._worker.alive:
            if self._unzipdir is None:
                self._unzipdir = safe_extract(self.path, self._scratch / "fmu", self.limits.archive)
            self._worker = SandboxWorker(self._scratch, self.limits, self.label)
        return self._worker

    def _typed(self, name: str, value) -> list:
        v = self._var(name)
        if v["type"] not in _SETTABLE_TYPES:
            raise FMUError(f"{self.label}: cannot set {name!r} of type {v['type']}")
        value = self._param_value(name, value)
        if v["type"] in ("Real", "Float64", "Float32"):
            value = float(value)
        return [v["type"], int(v["value_reference"]), value]

    def _input_wiring(self, exo_cols, ctl_cols) -> list[tuple[str, str, str, str]]:
        """(fmu input, column, source 'exo'|'ctl', fmu unit) for every input that is wired."""
        wiring, missing = [], []
        for name in self.info.inputs:
            v = self._vars.loc[name]
            if v["type"] not in _REAL_TYPES:
                continue
            col = self.inputs_map.get(name, name)
            if col is None:
                continue
            if col in ctl_cols:
                wiring.append((name, col, "ctl", v["unit"]))
            elif col in exo_cols:
                wiring.append((name, col, "exo", v["unit"]))
            else:
                missing.append(col)
        if missing and self.missing_inputs == "error":
            raise DataError(
                f"{self.label}: no data for FMU inputs {', '.join(missing)}",
                expected="a column of that name in exogenous or controls, or an inputs_map entry",
                found=f"columns {sorted(set(exo_cols) | set(ctl_cols))}",
            )
        return wiring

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

    @property
    def time(self) -> pd.Timestamp | None:
        """The instant up to which the system has been simulated (UTC)."""
        if self._t is None:
            return self._pending[0] if self._pending else None
        return self.epoch + pd.Timedelta(seconds=self._t)

    def advance(
        self, until, exogenous: pd.DataFrame | None = None, controls: pd.DataFrame | None = None
    ) -> pd.DataFrame:
        """Simulate from the current time to ``until`` and return the outputs of that interval.

        The first call after ``reset`` also returns the initial outputs at ``start``.
        """
        if self._pending is None and self._t is None:
            raise FMUError(f"{self.label}: call reset(start) before advance(until)")
        until = utc_timestamp(until, "until")
        now = self.time
        h = self._h
        n_float = (until - now).total_seconds() / h
        n = round(n_float)
        if n < 1 or abs(n - n_float) > 1e-9:
            raise DataError(
                f"{self.label}: advance must move forward by whole communication steps of {h:g} s",
                expected=f"a time after {now} by a multiple of {h:g} s",
                found=str(until),
            )
        exo_cols = list(exogenous.columns) if exogenous is not None else []
        ctl_cols = list(controls.columns) if controls is not None else []
        wiring = self._input_wiring(exo_cols, ctl_cols)
        grid = pd.date_range(now, periods=n, freq=pd.Timedelta(seconds=h))
        values = _columns_on_grid(
            exogenous,
            [c for _, c, s, _ in wiring if s == "exo"],
            grid,
            hold=False,
            what="exogenous data",
        )
        values.update(
            _columns_on_grid(
                controls,
                [c for _, c, s, _ in wiring if s == "ctl"],
                grid,
                hold=True,
                what="controls",
            )
        )
        U = np.empty((n, len(wiring)))
        for j, (_name, col, _, fmu_unit) in enumerate(wiring):
            data_unit = _known_base_unit(col) or (units.base_unit(fmu_unit) if fmu_unit else "")
            x = values[col]
            if fmu_unit and data_unit and data_unit != fmu_unit:
                x = np.asarray(units.convert(x, data_unit, fmu_unit), dtype=float)
            U[:, j] = x
        in_vrs = [int(self._vars.loc[name, "value_reference"]) for name, *_ in wiring]
        out = {"Real": [], "Integer": [], "Boolean": []}
        order = []
        for name, _, _ in self._outputs:
            v = self._vars.loc[name]
            group = _OUTPUT_GROUPS[self.fmi][v["type"]]
            out[group].append(int(v["value_reference"]))
            order.append((group, name))
        # the worker returns Real, then Integer, then Boolean columns
        cols = [n for kind in ("Real", "Integer", "Boolean") for (k, n) in order if k == kind]
        rows, times = [], []
        worker = self._worker
        if self._t is not None and (worker is None or not worker.alive):
            raise FMUError(
                f"{self.label}: the sandbox worker has stopped (after an earlier error or close); "
                "call reset(start) to start a new run"
            )
        if self._t is None:
            worker = self._initialize(in_vrs, U[:1], out)
            y0 = self._y0
            rows.append(y0)
            times.append(self._t)
        _, arrays = worker.request(
            {"op": "run", "t0": self._t, "h": h, "n": n, "input_vrs": in_vrs, "outputs": out},
            (U,),
            what=f"simulating from {now} to {until}",
            max_reply_bytes=n * len(cols) * 8 + 1024,
        )
        Y = arrays[0] if arrays else np.empty((0, len(cols)))
        if Y.shape != (n, len(cols)):
            raise FMUError(
                f"{self.label}: the worker returned {Y.shape} values, expected {(n, len(cols))}"
            )
        t_new = self._t + h * np.arange(1, n + 1)
        rows.extend(Y)
        times.extend(t_new)
        self._t = self._t + n * h
        return self._frame(np.array(times), np.array(rows).reshape(len(times), len(cols)), cols)

    def _initialize(self, in_vrs, u0, out) -> SandboxWorker:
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
        t0 = (start - self.epoch).total_seconds()
        _, arrays = worker.request(
            {"op": "init", "t0": t0, "parameters": params, "input_vrs": in_vrs, "outputs": out},
            (u0,) if in_vrs else (),
            what=f"initializing the FMU at {start}",
        )
        self._y0 = arrays[0][0]
        self._t = t0
        self._pending = None
        return worker

    def _frame(self, t: np.ndarray, Y: np.ndarray, cols: list[str]) -> pd.DataFrame:
        index = pd.DatetimeIndex(self.epoch + pd.to_timedelta(t, unit="s"), name="time")
        data = {}
        periods = {name: (col, period) for name, col, period in self._outputs}
        t_rel = t - (self._start - self.epoch).total_seconds()
        for j, name in enumerate(cols):
            col, period = periods[name]
            fmu_unit = self._vars.loc[name, "unit"]
            y = Y[:, j].astype(float)
            if fmu_unit:
                y, _ = units.to_base(y, fmu_unit)
                y = np.asarray(y, dtype=float)
            if period is not None:
                keep = np.isclose(np.mod(t_rel + 1e-6, period), 0.0, atol=1e-3)
                y = np.where(keep, y, np.nan)
            data[col] = y
        frame = pd.DataFrame(data, index=index)
        frame = frame[[col for _, col, _ in self._outputs]]
        return frame.dropna(how="all")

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
        units on a UTC index. Starts a new run (as ``reset``).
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
