"""The Scenario (a whole study, as JSON), its editing functions, and ``run`` (run it end to end
into the store).

One direction: :mod:`~core.scenario.schema` (the settings) -> :mod:`~core.scenario.edit` (every
change the wizard, the CLI or a notebook makes) -> :mod:`~core.scenario.inputs` and
:mod:`~core.scenario.measured` (settings and files to frames) -> :mod:`~core.scenario.stages`
(experiment, fit, closed loops) -> :mod:`~core.scenario.records` (run records) ->
:mod:`~core.scenario.runner` (``execute``, ``train``, ``run``, ``run_training``).
"""

from core.scenario.runner import execute, resolve_inputs, run, run_training, train
from core.scenario.schema import (
    BUILTIN_COOLING_FMU,
    BUILTIN_FMUS,
    BUILTIN_SAMPLE_FMU,
    MAX_ZONES,
    SAMPLE_DATA,
    SCHEMA_VERSION,
    DataSource,
    Period,
    Scenario,
    scenario_error,
)

__all__ = [
    "BUILTIN_COOLING_FMU",
    "BUILTIN_FMUS",
    "BUILTIN_SAMPLE_FMU",
    "MAX_ZONES",
    "SAMPLE_DATA",
    "SCHEMA_VERSION",
    "DataSource",
    "Period",
    "Scenario",
    "execute",
    "resolve_inputs",
    "run",
    "run_training",
    "scenario_error",
    "train",
]
