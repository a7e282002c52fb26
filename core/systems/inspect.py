"""``inspect_fmu``: what an FMU offers, as plain data the wizard can show (built on fmpy)."""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from core.errors import FMUArchiveError, FMUError
from core.systems.archive import ArchiveLimits, read_model_description_xml
from core.systems.fmitypes import element_names, wireable_type

VARIABLE_COLUMNS = (
    "name",
    "causality",
    "variability",
    "type",
    "unit",
    "start",
    "description",
    "value_reference",
    "initial",
    "dimensions",
)


@dataclass(frozen=True)
class FMUInfo:
    """What an FMU declares in its ``modelDescription.xml``."""

    path: Path
    """The FMU file."""
    fmi_version: str
    """``"2.0"`` or ``"3.0"`` (or ``"1.0"``)."""
    model_name: str
    guid: str
    description: str
    generation_tool: str
    model_exchange: bool
    """The FMU offers Model Exchange."""
    co_simulation: bool
    """The FMU offers Co-Simulation."""
    model_identifiers: dict
    """``{"me": id, "cs": id}`` for the interfaces offered."""
    default_experiment: dict
    """``start``, ``stop``, ``step`` [s] and ``tolerance`` [1] (None where not given)."""
    number_of_states: int
    """Continuous states, counting every element of an array state (FMI 3.0)."""
    number_of_event_indicators: int
    platforms: tuple
    """Binary folders found in the archive (``linux64``, ``x86_64-linux``...)."""
    variables: pd.DataFrame = field(repr=False)
    """One row per variable: name, causality, variability, type, unit, start, description,
    value_reference, initial, dimensions (``""`` for a scalar, ``"3"`` or ``"2 x 2"`` for an
    FMI 3.0 array)."""
    shapes: dict = field(default_factory=dict, repr=False)
    """``{name: shape}`` of the FMI 3.0 array variables (scalars are absent)."""
    unsupported: tuple = ()
    """Sentences on what this FMU needs that MPC Studio cannot run (clocks, Scheduled
    Execution...); empty when it can be simulated. ``check_runnable`` raises the first."""
    clocked: tuple = ()
    """Names of the clocks and of the variables they tick (never wired)."""

    def names(self, causality: str) -> list[str]:
        """Names of the variables of one causality (``input``, ``output``, ``parameter``...)."""
        v = self.variables
        return v.loc[v["causality"] == causality, "name"].tolist()

    @property
    def inputs(self) -> list[str]:
        return self.names("input")

    @property
    def outputs(self) -> list[str]:
        return self.names("output")

    @property
    def parameters(self) -> list[str]:
        return self.names("parameter")

    def _wireable(self, causality: str) -> list[str]:
        v = self.variables
        rows = v[(v["causality"] == causality) & v["type"].map(wireable_type)]
        out = []
        for name in rows["name"]:
            if name not in self.clocked:
                out.extend(element_names(name, self.shapes.get(name, ())))
        return out

    @property
    def wireable_inputs(self) -> list[str]:
        """Inputs that can be fed from a data column (array inputs element by element)."""
        return self._wireable("input")

    @property
    def wireable_outputs(self) -> list[str]:
        """Outputs that can be recorded (no strings, binaries or clocks; arrays by element)."""
        return self._wireable("output")


def check_runnable(info: FMUInfo) -> None:
    """Raise :class:`FMUError` with a sentence when the FMU needs what MPC Studio cannot run."""
    if info.unsupported:
        raise FMUError(f"{info.path.name}: {info.unsupported[0]}")


def _unsupported(md, clocked: list[str]) -> list[str]:
    reasons = []
    if clocks := [v.name for v in md.modelVariables if v.type == "Clock"]:
        reasons.append(
            f"this FMU uses clocks ({', '.join(clocks[:5])}), which MPC Studio does not run "
            "(expected an FMU without clocks, run by model exchange or co-simulation)"
        )
    if md.modelExchange is None and md.coSimulation is None:
        what = "Scheduled Execution only" if md.scheduledExecution is not None else "no interface"
        reasons.append(
            f"this FMU offers {what}, which MPC Studio does not run (expected "
            "model exchange or co-simulation)"
        )
    return reasons


def _dimensions(shape: tuple) -> str:
    return " x ".join(str(n) for n in shape)


def _unit(var) -> str:
    unit = getattr(var, "unit", None)
    if not unit and getattr(var, "declaredType", None) is not None:
        unit = getattr(var.declaredType, "unit", None)
    return unit or ""


def _start(var):
    start = var.start
    if start is None:
        return None
    kind = var.type
    try:
        if kind in ("Real", "Float64", "Float32"):
            return float(start)
        if kind.startswith(("Int", "UInt")) or kind == "Enumeration":
            return int(start)
        if kind == "Boolean":
            return str(start).strip().lower() in ("true", "1")
    except (TypeError, ValueError):
        return start
    return start


def _platforms(path: Path) -> tuple:
    with zipfile.ZipFile(path) as zf:
        names = [i.filename.replace("\\", "/") for i in zf.infolist()]
    found = {n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2}
    return tuple(sorted(p for p in found if p))


def load_model_description(path, limits: ArchiveLimits | None = None):
    """Check the archive and return fmpy's ``ModelDescription`` (schema-validated)."""
    limits = limits or ArchiveLimits()
    from fmpy import read_model_description
    from fmpy.model_description import ValidationError

    path = Path(path)
    xml = read_model_description_xml(path, limits)
    try:
        return read_model_description(io.BytesIO(_as_zip(xml)), validate=True)
    except ValidationError as err:
        problems = "; ".join(str(p) for p in err.problems[:5])
        raise FMUArchiveError(
            f"{path.name}: modelDescription.xml does not follow the FMI schema ({problems})"
        ) from err
    except Exception as err:  # fmpy raises plain Exceptions for unsupported content
        raise FMUArchiveError(
            f"{path.name}: modelDescription.xml cannot be read (expected FMI 2.0 or 3.0, "
            f"found: {err})"
        ) from err


def _as_zip(xml: bytes) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("modelDescription.xml", xml)
    return buf.getvalue()


def inspect_fmu(path, limits: ArchiveLimits | None = None) -> FMUInfo:
    """Read an FMU's model description without running any of its code.

    Parameters
    ----------
    path: the ``.fmu`` file (FMI 2.0 or 3.0).
    limits: archive caps (see :class:`ArchiveLimits`).

    Raises :class:`FMUArchiveError` for an unsafe archive or an unreadable description.
    """
    path = Path(path)
    md = load_model_description(path, limits)
    rows = [
        {
            "name": v.name,
            "causality": v.causality,
            "variability": v.variability,
            "type": v.type,
            "unit": _unit(v),
            "start": _start(v),
            "description": v.description or "",
            "value_reference": v.valueReference,
            "initial": v.initial or "",
        }
        for v in md.modelVariables
    ]
    shapes = {v.name: tuple(v.shape) for v in md.modelVariables if getattr(v, "shape", None)}
    for row in rows:
        row["dimensions"] = _dimensions(shapes.get(row["name"], ()))
    clocked = [
        v.name for v in md.modelVariables if v.type == "Clock" or getattr(v, "clocks", None)
    ]
    variables = pd.DataFrame(rows, columns=list(VARIABLE_COLUMNS))
    de = md.defaultExperiment
    default = {
        "start": float(de.startTime) if de and de.startTime is not None else None,
        "stop": float(de.stopTime) if de and de.stopTime is not None else None,
        "step": float(de.stepSize) if de and de.stepSize is not None else None,
        "tolerance": float(de.tolerance) if de and de.tolerance is not None else None,
    }
    ids = {}
    if md.modelExchange is not None:
        ids["me"] = md.modelExchange.modelIdentifier
    if md.coSimulation is not None:
        ids["cs"] = md.coSimulation.modelIdentifier
    return FMUInfo(
        path=path,
        fmi_version=md.fmiVersion,
        model_name=md.modelName,
        guid=md.guid or getattr(md, "instantiationToken", None) or "",
        description=md.description or "",
        generation_tool=md.generationTool or "",
        model_exchange=md.modelExchange is not None,
        co_simulation=md.coSimulation is not None,
        model_identifiers=ids,
        default_experiment=default,
        number_of_states=int(md.numberOfContinuousStates or 0),
        number_of_event_indicators=int(md.numberOfEventIndicators or 0),
        platforms=_platforms(path),
        variables=variables,
        shapes=shapes,
        unsupported=tuple(_unsupported(md, clocked)),
        clocked=tuple(clocked),
    )
