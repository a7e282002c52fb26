"""The run store: one DuckDB file with projects, files, datasets, scenarios and runs."""

from core.store.compare import Comparison, compare
from core.store.connection import ENV_VAR, default_store_path
from core.store.records import (
    CLOSED_LOOP,
    OPEN_LOOP,
    RUN_KINDS,
    SWEEP,
    TRAINING,
    RunRecord,
    code_version,
    kpi_frame,
    metric_frame,
)
from core.store.schema import SCHEMA_VERSION
from core.store.store import DEFAULT_PROJECT, Store, sha256_of
from core.store.transfer import export_run, import_run

__all__ = [
    "CLOSED_LOOP",
    "DEFAULT_PROJECT",
    "ENV_VAR",
    "OPEN_LOOP",
    "RUN_KINDS",
    "SCHEMA_VERSION",
    "SWEEP",
    "TRAINING",
    "Comparison",
    "RunRecord",
    "Store",
    "code_version",
    "compare",
    "default_store_path",
    "export_run",
    "import_run",
    "kpi_frame",
    "metric_frame",
    "sha256_of",
]
