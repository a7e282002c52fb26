"""The study's system: the FMU emulator (sample or uploaded), its wiring, or measured data.

The rules ("a new FMU resets the wiring", measured data need a kept source) are core's
(:mod:`core.scenario.edit`); :func:`app.study.apply` applies them to the open study and saves it.
"""

from __future__ import annotations

from pathlib import Path

from app import cached
from app.study import apply, scenario, zones
from core.datapaths import source_file
from core.errors import ScenarioError
from core.scenario import edit


def _fmu_source():
    sc = scenario()
    return sc.sources.get(sc.system.source) if sc.system.kind == "fmu" else None


def fmu_is_sample() -> bool:
    from core.scenario import BUILTIN_FMUS

    src = _fmu_source()
    return src is not None and src.path in BUILTIN_FMUS


def _sample_cooling() -> bool:
    from core.scenario import BUILTIN_COOLING_FMU

    src = _fmu_source()
    return src is not None and src.path == BUILTIN_COOLING_FMU


def fmu_sha() -> str | None:
    src = _fmu_source()
    return src.sha256 if src is not None else None


def fmu_key() -> str:
    """A short key of the FMU in use (for widget keys that must reset with the FMU)."""
    sha = fmu_sha()
    return sha[:12] if sha else ("sample-cooling" if _sample_cooling() else "sample")


def fmu_path() -> Path:
    """The FMU of the study on disk (the sample is built on first use)."""
    src = _fmu_source()
    if src is None and scenario().system.source is None:
        raise ScenarioError(
            "Emulator > System: the study has no system yet; pick an FMU (or the sample "
            "emulator) above, or keep measured data on Building data."
        )
    if src is None:
        raise ScenarioError("The study's system is measured data, not an FMU: pick an FMU above.")
    if fmu_is_sample():
        return cached.sample_fmu_path(cooling=_sample_cooling())
    if src.sha256 is not None:
        return cached.fmu_on_disk(src.sha256, src.original_name or "system.fmu")
    return source_file(scenario(), src.path, "sources.fmu.path", cached.store())  # allowed roots


def set_fmu(sha: str, name: str, variable_names=None) -> None:
    """Make a stored FMU the study's emulator (its wiring starts over); a study without zones
    takes those the FMU's ``variable_names`` name."""
    apply(edit.set_fmu, sha, name, variable_names)


def is_measured_system() -> bool:
    return scenario().system.kind == "measured"


def set_measured_system() -> None:
    """Make the measured data kept with the study (source ``measured``) the study's system:
    the model is fitted on them and the closed loops run on the fitted model."""
    apply(edit.use_measured_system)


def set_fmu_sample() -> None:
    apply(edit.set_sample_fmu)


def zones_of_fmu(variable_names) -> list[str]:
    """The zones an FMU's variables name (``TZon_<z>``...): to offer as the study's zones."""
    return edit.zones_from_fmu(variable_names)


def data_columns() -> list[str]:
    """Glossary names the study's data offers to an FMU's inputs (weather, gains, controls)."""
    from core.variables import names

    z = zones()
    return [
        *names("weather"),
        *names("gains", zones=z),
        *names("control", zones=z),
        *names("price"),
    ]


def set_wiring(wiring: dict[str, str], outputs: list[str], step: float, unset: str) -> None:
    """Store FMU input -> data column where the names differ, the outputs and the sample step."""
    # an input the user left at "(start value)" is stored as None: leaving it out would let the
    # run feed it from a same-named column again
    apply(edit.set_wiring, {k: (None if v == unset else v) for k, v in wiring.items()},
          outputs, step)  # fmt: skip
