"""``inspect_fmu``: what an FMU offers, as plain data the wizard can show (built on fmpy)."""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from core.errors import FMUArchiveError
from core.systems.archive import ArchiveLimits, read_model_description_xml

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
    number_of_event_indicators: int
    platforms: tuple
    """Binary folders found in the archive (``linux64``, ``x86_64-linux``...)."""
    variables: pd.DataFrame = field(repr=False)
    """One row per variable: name, causality, variability, type, unit, start, description,
    value_reference, initial."""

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
        number_of_states=len(md.derivatives),
        number_of_event_indicators=int(md.numberOfEventIndicators or 0),
        platforms=_platforms(path),
        variables=variables,
    )
