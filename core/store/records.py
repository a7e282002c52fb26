"""The run record: everything one study run produces, as plain frames (picklable for Dask)."""

from __future__ import annotations

import dataclasses
import datetime as dt
import subprocess
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd

RUN_STATUSES = ("succeeded", "failed")

TRAINING = "training"
"""Run kind: a model fitted and validated (``mpc-studio train``, the wizard's Model page)."""
OPEN_LOOP = "open loop"
"""Run kind: one optimal plan with a trained model."""
CLOSED_LOOP = "closed loop"
"""Run kind: a whole study, MPC and baseline closed loops (``mpc-studio run``)."""
SWEEP = "sweep"
"""Run kind: one variant of a sweep (a closed-loop study with its ``sweep_id``)."""
RUN_KINDS = (TRAINING, OPEN_LOOP, CLOSED_LOOP, SWEEP)
"""What a run is; the ``kind`` column of the store's ``runs`` table."""


def infer_kind(name: str, sweep_id: int | None = None) -> str:
    """The kind of a run stored before runs had one: a sweep variant when it has a
    ``sweep_id``, training or open loop from the name prefixes the wizard wrote
    (``training: ...``, ``Open loop: ...``), else a closed-loop study."""
    if sweep_id is not None:
        return SWEEP
    lower = (name or "").lower()
    if lower.startswith("training:"):
        return TRAINING
    if lower.startswith("open loop"):
        return OPEN_LOOP
    return CLOSED_LOOP

PARAMETER_COLUMNS = ("Free", "Value", "Minimum", "Maximum", "Covariance", "Unit")
METRIC_COLUMNS = ("output", "metric", "value")
KPI_COLUMNS = ("controller", "kpi", "value", "unit")

#: Units of the BOPTEST KPIs as ``core.control.kpis`` returns them.
KPI_UNITS = {
    "tdis_tot": "K.h/zone",
    "idis_tot": "ppm.h/zone",
    "ener_tot": "kWh/m2",
    "cost_tot": "$/m2",
    "emis_tot": "kg/m2",
    "pele_tot": "kW/m2",
    "pgas_tot": "kW/m2",
    "pdih_tot": "kW/m2",
    "time_rat": "1",
    "time_rat_tot": "1",  # the name of time_rat in runs stored before it was renamed
    "cost_dem": "$/m2",
    "coverage": "1",
}


@dataclasses.dataclass
class RunRecord:
    """One run of a study, ready for :meth:`core.store.Store.save_run`.

    Every frame may be empty. ``timeseries`` maps a series name (``"mpc"``, ``"baseline"``,
    ``"training"``, ``"validation"``...) to a frame with a tz-aware UTC ``DatetimeIndex``,
    glossary column names and base-unit values; NaN cells are not stored.
    """

    name: str
    """Label shown in lists of runs."""
    scenario_json: str
    """The Scenario that was run, as JSON."""
    status: str = "succeeded"
    """``"succeeded"`` or ``"failed"``."""
    project: str = "Default"
    """Name of the project the run belongs to (created if missing)."""
    started_at: dt.datetime | None = None
    """Wall-clock start (UTC)."""
    finished_at: dt.datetime | None = None
    """Wall-clock end (UTC)."""
    code_version: str = ""
    """MPC Studio version and git commit that produced the run; filled on save if empty."""
    solver_stats: dict[str, Any] = dataclasses.field(default_factory=dict)
    """Solver statistics (iterations, times [s], statuses), JSON-serialisable."""
    error: str | None = None
    """For a failed run, the error sentence."""
    parameters: pd.DataFrame | None = None
    """Fitted parameter table: index ``Name``, columns ``Free Value Minimum Maximum Covariance
    Unit`` (base units)."""
    metrics: pd.DataFrame | None = None
    """Validation metrics, long: columns ``output metric value``."""
    kpis: pd.DataFrame | None = None
    """KPIs, long: columns ``controller kpi value unit`` (BOPTEST names and units)."""
    timeseries: dict[str, pd.DataFrame] = dataclasses.field(default_factory=dict)
    """Series name -> wide frame (UTC index, glossary columns, base units)."""
    scenario_id: int | None = None
    """The stored scenario this run came from, if any."""
    sweep_id: int | None = None
    """The sweep this run belongs to, if any."""
    variant: dict[str, Any] | None = None
    """For a sweep variant: ``{field path: value}`` of the settings varied."""
    kind: str | None = None
    """What the run is, one of :data:`RUN_KINDS`; None: :func:`infer_kind` on save (a sweep
    variant is always ``sweep``)."""

    def __post_init__(self) -> None:
        from core.errors import StoreError

        if self.status not in RUN_STATUSES:
            raise StoreError(
                f"run status must be one of {', '.join(RUN_STATUSES)}, found {self.status!r}"
            )
        if self.kind is not None and self.kind not in RUN_KINDS:
            raise StoreError(
                f"run kind must be one of {', '.join(RUN_KINDS)}, found {self.kind!r}"
            )

    def stored_kind(self) -> str:
        """The kind written to the store (a run with a ``sweep_id`` is a sweep variant)."""
        if self.sweep_id is not None:
            return SWEEP
        return self.kind or infer_kind(self.name)


def kpi_frame(kpis_by_controller: dict[str, dict[str, float]]) -> pd.DataFrame:
    """Turn ``{controller: {kpi: value}}`` into the long KPI frame of a :class:`RunRecord`."""
    rows = [
        (controller, kpi, float(value), KPI_UNITS.get(kpi, ""))
        for controller, values in kpis_by_controller.items()
        for kpi, value in values.items()
    ]
    return pd.DataFrame(rows, columns=list(KPI_COLUMNS))


def metric_frame(metrics: pd.DataFrame) -> pd.DataFrame:
    """Turn a wide metrics frame (index output, one column per metric) into the long form."""
    if metrics is None or metrics.empty:
        return pd.DataFrame(columns=list(METRIC_COLUMNS))
    long = metrics.rename_axis("output").reset_index().melt(id_vars="output", var_name="metric")
    long["value"] = pd.to_numeric(long["value"], errors="coerce")
    return long[list(METRIC_COLUMNS)]


@cache
def code_version() -> str:
    """``"<package version>"`` plus ``"+g<commit>"`` when run from a git checkout [-]."""
    try:
        version = metadata.version("mpc-studio")
    except metadata.PackageNotFoundError:
        version = "unknown"
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return version
    commit = out.stdout.strip()
    return f"{version}+g{commit}" if out.returncode == 0 and commit else version
