"""The Scenario (a whole study, as JSON) and ``run`` (run it end to end into the store)."""

from core.scenario.runner import execute, resolve_inputs, run
from core.scenario.schema import (
    BUILTIN_SAMPLE_FMU,
    SAMPLE_DATA,
    SCHEMA_VERSION,
    DataSource,
    Period,
    Scenario,
    scenario_error,
)

__all__ = [
    "BUILTIN_SAMPLE_FMU",
    "SAMPLE_DATA",
    "SCHEMA_VERSION",
    "DataSource",
    "Period",
    "Scenario",
    "execute",
    "resolve_inputs",
    "run",
    "scenario_error",
]
