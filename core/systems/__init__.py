"""What is controlled: FMU emulation in a sandboxed worker, measured-data replay, excitation."""

from core.systems.archive import ArchiveLimits
from core.systems.excitation import excitation, mls
from core.systems.fmu import FMUSystem
from core.systems.inspect import FMUInfo, check_runnable, inspect_fmu
from core.systems.measured import MeasuredSystem
from core.systems.sample import build_fmu, sample_fmu_path
from core.systems.sandbox import SandboxLimits

__all__ = [
    "ArchiveLimits",
    "FMUInfo",
    "FMUSystem",
    "MeasuredSystem",
    "SandboxLimits",
    "build_fmu",
    "check_runnable",
    "excitation",
    "inspect_fmu",
    "mls",
    "sample_fmu_path",
]
