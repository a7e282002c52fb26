"""The run store: one DuckDB file with projects, files, datasets, scenarios and runs.

``Store`` is a thin class over the functions in :mod:`core.store.runs`,
:mod:`core.store.timeseries`, :mod:`core.store.transfer` and :mod:`core.store.compare`. It is
safe to share between threads of one process: each thread gets its own DuckDB cursor and writes
are serialised by a lock, each in one transaction. Only one process can open a file at a time; a
second one gets :class:`~core.errors.StoreInUseError`.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import duckdb
import pandas as pd

from core.errors import StoreCorruptError, StoreError
from core.store import runs as _runs
from core.store import timeseries as _ts
from core.store.connection import (
    DAMAGE_ADVICE,
    default_store_path,
    first_line,
    is_damage,
    naive_utc,
    open_store,
    utcnow,
)
from core.store.records import RunRecord
from core.store.schema import SCHEMA_VERSION

log = logging.getLogger(__name__)

DEFAULT_PROJECT = "Default"


def sha256_of(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def _read_bytes(data: bytes | str | Path | IO[bytes]) -> tuple[bytes, str | None]:
    if isinstance(data, bytes | bytearray | memoryview):
        return bytes(data), None
    if isinstance(data, str | Path):
        path = Path(data)
        try:
            return path.read_bytes(), path.name
        except OSError as err:
            raise StoreError(f"cannot read file {path}: {err.strerror}") from None
    if hasattr(data, "read"):
        content = data.read()
        if isinstance(content, str):
            content = content.encode()
        return bytes(content), getattr(data, "name", None)
    raise StoreError(f"expected bytes, a path or a binary file object, found {type(data).__name__}")


def check_record(record: RunRecord) -> None:
    """Refuse a run record whose series names are unsafe or whose values are not numbers
    (the series' own columns are checked as they are written)."""
    from core.datapaths import check_name
    from core.errors import PathError

    for series in record.timeseries:
        try:
            check_name(series, "series name")
        except PathError as err:
            raise StoreError(f"run record: {err}") from None
    tables = (
        ("kpis", record.kpis, ("value",)),
        ("metrics", record.metrics, ("value",)),
        ("parameters", record.parameters, ("Value", "Minimum", "Maximum", "Covariance")),
    )
    for what, frame, columns in tables:
        if frame is None or frame.empty:
            continue
        for col in columns:
            if col not in frame.columns or pd.api.types.is_numeric_dtype(frame[col]):
                continue
            values = frame[col]
            numbers = pd.to_numeric(values, errors="coerce")
            bad = numbers.isna() & values.notna() & (values.astype(str).str.strip() != "")
            if bad.any():
                i = int(bad.to_numpy().nonzero()[0][0])
                raise StoreError(
                    f"run record {what}: row {i + 1}, column {col!r}: expected a number, "
                    f"found {str(values.iloc[i])[:40]!r}"
                )


class Store:
    """The MPC Studio store.

    Parameters
    ----------
    path : str or Path, optional
        The DuckDB file; default ``$MPC_STUDIO_DB`` or ``~/.mpc_studio/store.duckdb``. Created
        (with its folder) on first use.
    read_only : bool
        Open without write access.
    preload_sample : bool
        When the file is new, save the sample study (its Scenario and input files) as project
        ``"Sample study"``.
    """

    def __init__(
        self,
        path: str | Path | None = None,
        *,
        read_only: bool = False,
        preload_sample: bool = True,
    ) -> None:
        self.path = Path(path).expanduser().resolve() if path else default_store_path().resolve()
        self.read_only = read_only
        self._con, self.created = open_store(self.path, read_only=read_only)
        self._local = threading.local()
        self._cursors: list[tuple[threading.Thread, duckdb.DuckDBPyConnection]] = []
        self._lock = threading.RLock()
        self._closed = False
        if self.created and preload_sample:
            from core.store.sample import preload_sample as _preload

            try:
                _preload(self)
            except BaseException:
                self.close()
                raise

    # -- plumbing ---------------------------------------------------------------------------

    def _cursor(self) -> duckdb.DuckDBPyConnection:
        if self._closed:
            raise StoreError(f"store {self.path} is closed")
        cur = getattr(self._local, "cursor", None)
        if cur is None:
            with self._lock:
                # close the cursors of threads that have ended (Streamlit starts a thread per
                # rerun), so a long-lived app does not pile up connections
                for thread, old in [c for c in self._cursors if not c[0].is_alive()]:
                    with contextlib.suppress(duckdb.Error):
                        old.close()
                    self._cursors.remove((thread, old))
                cur = self._con.cursor()
                self._cursors.append((threading.current_thread(), cur))
            self._local.cursor = cur
        return cur

    def _error(self, err: duckdb.Error, doing: str = "") -> StoreError:
        text = first_line(str(err))
        if is_damage(err):
            return StoreCorruptError(
                f"store {self.path} is damaged ({text}). {DAMAGE_ADVICE}."
            )
        return StoreError(f"store {self.path}: {doing}{text}")

    @contextlib.contextmanager
    def _read(self) -> Iterator[duckdb.DuckDBPyConnection]:
        try:
            yield self._cursor()
        except duckdb.Error as err:
            raise self._error(err) from None

    @contextlib.contextmanager
    def transaction(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """A write transaction on this thread's cursor: all or nothing."""
        if self.read_only:
            raise StoreError(f"store {self.path} is open read-only")
        with self._lock:
            cur = self._cursor()
            cur.execute("BEGIN TRANSACTION")
            try:
                yield cur
            except BaseException as err:
                with contextlib.suppress(duckdb.Error):
                    cur.execute("ROLLBACK")
                if isinstance(err, duckdb.Error):
                    raise self._error(err, "write failed: ") from None
                raise
            try:
                cur.execute("COMMIT")
            except duckdb.Error as err:
                raise self._error(err, "commit failed: ") from None

    def close(self) -> None:
        """Close every cursor and the file (releases the lock for other processes)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            for _, cur in self._cursors:
                with contextlib.suppress(duckdb.Error):
                    cur.close()
            self._con.close()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Store({str(self.path)!r})"

    @property
    def schema_version(self) -> int:
        """The schema version of the open file (always :data:`SCHEMA_VERSION` once open)."""
        with self._read() as cur:
            return int(
                cur.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0]
            )

    def _listing(self, sql: str, order: str, project: str | None) -> pd.DataFrame:
        """``sql`` (which joins ``projects p``), only ``project``'s rows if given, in ``order``."""
        params = []
        if project is not None:
            sql += " WHERE p.name = ?"
            params.append(project)
        with self._read() as cur:
            return cur.execute(f"{sql} ORDER BY {order}", params).df()

    def _of_run(self, read, run_id: int):
        """``read(cursor, run_id)`` after checking that the run exists."""
        with self._read() as cur:
            if not cur.execute("SELECT 1 FROM runs WHERE run_id = ?", [run_id]).fetchone():
                raise StoreError(f"no run with id {run_id} in the store")
            return read(cur, run_id)

    def query(self, sql: str, params: list | None = None) -> pd.DataFrame:
        """Run a read-only SQL query and return a frame (for notebooks and power users).

        Only ``SELECT`` statements (and ``WITH ... SELECT``): writes go through the methods that
        keep a run whole, never through here.
        """
        try:
            statements = duckdb.extract_statements(sql)
        except duckdb.Error as err:
            raise StoreError(f"Store.query: the SQL does not parse: {err}") from None
        if len(statements) != 1 or statements[0].type != duckdb.StatementType.SELECT:
            raise StoreError(
                f"Store.query runs one read-only SELECT statement, found: {sql.strip()[:80]!r}"
            )
        with self._read() as cur:
            return cur.execute(sql, params or []).df()

    # -- projects -----------------------------------------------------------------------------

    def _project_id(self, cur, name: str, create: bool, description: str = "") -> int:
        row = cur.execute("SELECT project_id FROM projects WHERE name = ?", [name]).fetchone()
        if row:
            return row[0]
        if not create:
            raise StoreError(f"no project named {name!r} in the store")
        pid = cur.execute("SELECT nextval('project_seq')").fetchone()[0]
        cur.execute("INSERT INTO projects VALUES (?, ?, ?, ?)", [pid, name, description, utcnow()])
        return pid

    def create_project(self, name: str, description: str = "") -> int:
        """Create (or find) project ``name``; return its id."""
        with self.transaction() as cur:
            return self._project_id(cur, name, create=True, description=description)

    def projects(self) -> pd.DataFrame:
        """``project_id name description created_at`` of every project."""
        with self._read() as cur:
            return cur.execute("SELECT * FROM projects ORDER BY project_id").df()

    # -- files --------------------------------------------------------------------------------

    def put_file(
        self,
        data: bytes | str | Path | IO[bytes],
        original_name: str | None = None,
        kind: str = "other",
        project: str = DEFAULT_PROJECT,
    ) -> str:
        """Keep a file's bytes; return its SHA-256 (the same bytes are kept once).

        ``data`` is bytes, a path or a binary file object (a Streamlit upload works as is).
        ``kind`` says what it is: ``epw``, ``csv``, ``fmu``, ``parameters``, ``scenario``...
        """
        content, name = _read_bytes(data)
        name = original_name or name or "unnamed"
        digest = sha256_of(content)
        with self.transaction() as cur:
            pid = self._project_id(cur, project, create=True)
            if not cur.execute("SELECT 1 FROM files WHERE sha256 = ?", [digest]).fetchone():
                cur.execute(
                    "INSERT INTO files VALUES (?, ?, ?, ?)",
                    [digest, len(content), content, utcnow()],
                )
            known = cur.execute(
                "SELECT 1 FROM project_files WHERE project_id = ? AND sha256 = ? "
                "AND original_name = ?",
                [pid, digest, name],
            ).fetchone()
            if not known:
                cur.execute(
                    "INSERT INTO project_files VALUES (?, ?, ?, ?, ?)",
                    [pid, digest, name, kind, utcnow()],
                )
        return digest

    def get_file(self, sha256: str) -> bytes:
        """The bytes of a stored file."""
        with self._read() as cur:
            row = cur.execute("SELECT content FROM files WHERE sha256 = ?", [sha256]).fetchone()
        if row is None:
            raise StoreError(f"no file with sha256 {sha256} in store {self.path}")
        return bytes(row[0])

    def has_file(self, sha256: str) -> bool:
        """Whether a file with this SHA-256 is stored."""
        with self._read() as cur:
            return bool(cur.execute("SELECT 1 FROM files WHERE sha256 = ?", [sha256]).fetchone())

    def files(self, project: str | None = None) -> pd.DataFrame:
        """``sha256 original_name kind size project added_at`` of the stored files."""
        return self._listing(
            "SELECT pf.sha256, pf.original_name, pf.kind, f.size, p.name AS project, pf.added_at "
            "FROM project_files pf JOIN files f USING (sha256) JOIN projects p USING (project_id)",
            "pf.added_at",
            project,
        )

    # -- datasets -----------------------------------------------------------------------------

    def save_dataset(
        self,
        name: str,
        frame: pd.DataFrame,
        *,
        project: str = DEFAULT_PROJECT,
        kind: str = "csv",
        file_sha256: str | None = None,
        column_map: dict | None = None,
        metadata: dict | None = None,
    ) -> int:
        """Keep a parsed and mapped dataset (UTC index, glossary columns, base units).

        ``column_map`` and ``metadata`` are what the reader used and returned (kept as JSON).
        """
        with self.transaction() as cur:
            pid = self._project_id(cur, project, create=True)
            did = cur.execute("SELECT nextval('dataset_seq')").fetchone()[0]
            index = frame.index
            has_times = isinstance(index, pd.DatetimeIndex) and len(index) > 0
            cur.execute(
                "INSERT INTO datasets VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [
                    did,
                    pid,
                    name,
                    kind,
                    file_sha256,
                    _runs._json(column_map),
                    _runs._json(metadata),
                    len(frame),
                    naive_utc(index.min().to_pydatetime()) if has_times else None,
                    naive_utc(index.max().to_pydatetime()) if has_times else None,
                    utcnow(),
                ],
            )
            _ts.write_series(cur, "data", frame, dataset_id=did)
        return did

    def load_dataset(self, dataset_id: int) -> pd.DataFrame:
        """A stored dataset as a frame (UTC index, glossary columns, base units)."""
        with self._read() as cur:
            if not cur.execute(
                "SELECT 1 FROM datasets WHERE dataset_id = ?", [dataset_id]
            ).fetchone():
                raise StoreError(f"no dataset with id {dataset_id} in the store")
            return _ts.read_series(cur, "data", dataset_id=dataset_id)

    def dataset_info(self, dataset_id: int) -> dict[str, Any]:
        """The ``datasets`` row of one dataset (``column_map`` and ``metadata`` parsed)."""
        with self._read() as cur:
            frame = cur.execute("SELECT * FROM datasets WHERE dataset_id = ?", [dataset_id]).df()
        if frame.empty:
            raise StoreError(f"no dataset with id {dataset_id} in the store")
        info = frame.iloc[0].to_dict()
        for key in ("column_map", "metadata"):
            info[key] = json.loads(info[key]) if isinstance(info[key], str) else None
        return info

    def datasets(self, project: str | None = None) -> pd.DataFrame:
        """One row per dataset (without the data)."""
        return self._listing(
            "SELECT d.*, p.name AS project FROM datasets d JOIN projects p USING (project_id)",
            "dataset_id",
            project,
        )

    # -- scenarios ----------------------------------------------------------------------------

    def save_scenario(
        self, scenario: Any, *, project: str = DEFAULT_PROJECT, name: str | None = None
    ) -> int:
        """Keep a Scenario (a :class:`core.scenario.Scenario`, its JSON text or a dict)."""
        from core.scenario import Scenario

        if not isinstance(scenario, Scenario):
            scenario = Scenario.from_json(scenario)
        with self.transaction() as cur:
            pid = self._project_id(cur, project, create=True)
            sid = cur.execute("SELECT nextval('scenario_seq')").fetchone()[0]
            cur.execute(
                "INSERT INTO scenarios VALUES (?, ?, ?, ?, ?, ?)",
                [
                    sid,
                    pid,
                    name or scenario.name,
                    scenario.schema_version,
                    scenario.to_json(),
                    utcnow(),
                ],
            )
        return sid

    def load_scenario(self, scenario_id: int):
        """A stored Scenario (:class:`core.scenario.Scenario`)."""
        from core.scenario import Scenario

        with self._read() as cur:
            row = cur.execute(
                "SELECT json FROM scenarios WHERE scenario_id = ?", [scenario_id]
            ).fetchone()
        if row is None:
            raise StoreError(f"no scenario with id {scenario_id} in the store")
        return Scenario.from_json(row[0])

    def scenarios(self, project: str | None = None) -> pd.DataFrame:
        """``scenario_id project name schema_version created_at`` of the stored scenarios."""
        return self._listing(
            "SELECT s.scenario_id, p.name AS project, s.name, s.schema_version, s.created_at "
            "FROM scenarios s JOIN projects p USING (project_id)",
            "scenario_id",
            project,
        )

    # -- runs ---------------------------------------------------------------------------------

    def save_run(self, record: RunRecord) -> int:
        """Write a whole run in one transaction (it appears whole or not at all); return its id.

        Series names must be safe file names (:func:`core.datapaths.check_name`: they become
        ``timeseries/<series>.parquet`` on export); KPI, metric and parameter values must be
        numbers (or empty): a value like ``"abc"`` is a :class:`StoreError`, never NaN.
        """
        check_record(record)
        with self.transaction() as cur:
            pid = self._project_id(cur, record.project, create=True)
            return _runs.insert_run(cur, record, pid)

    def delete_run(self, run_id: int) -> None:
        """Remove a run and its results."""
        self.run_info(run_id)
        with self.transaction() as cur:
            _runs.delete_run(cur, run_id)

    def runs(self, project: str | None = None, sweep_id: int | None = None) -> pd.DataFrame:
        """One row per run (``run_id project name status started_at finished_at sweep_id
        variant code_version error``)."""
        with self._read() as cur:
            return _runs.list_runs(cur, project=project, sweep_id=sweep_id)

    def run_info(self, run_id: int) -> dict[str, Any]:
        """Everything about a run but its results: status, times, scenario JSON, solver stats."""
        with self._read() as cur:
            return _runs.run_info(cur, run_id)

    def load_run(self, run_id: int) -> RunRecord:
        """A stored run as a :class:`RunRecord`."""
        with self._read() as cur:
            return _runs.load_record(cur, run_id)

    def kpis(self, run_id: int) -> pd.DataFrame:
        """KPIs of a run (``controller kpi value unit``)."""
        return self._of_run(_runs.read_kpis, run_id)

    def metrics(self, run_id: int) -> pd.DataFrame:
        """Validation metrics of a run (``output metric value``)."""
        return self._of_run(_runs.read_metrics, run_id)

    def parameters(self, run_id: int) -> pd.DataFrame:
        """Fitted parameter table of a run (index ``Name``)."""
        return self._of_run(_runs.read_parameters, run_id)

    def series_names(self, run_id: int) -> list[str]:
        """Names of a run's time series (``mpc``, ``baseline``, ``validation``...)."""
        return self._of_run(lambda cur, rid: _ts.series_names(cur, run_id=rid), run_id)

    def variables(self, run_id: int, series: str) -> pd.DataFrame:
        """``variable n_points t_start t_end`` of one series of a run."""
        return self._of_run(lambda cur, rid: _ts.series_variables(cur, series, run_id=rid), run_id)

    def timeseries(
        self,
        run_id: int,
        series: str,
        variables: list[str] | None = None,
        start=None,
        end=None,
    ) -> pd.DataFrame:
        """One series of a run as a wide frame (UTC index, glossary columns, base units).

        ``start`` is inclusive and ``end`` exclusive (tz-aware, or naive meaning UTC).
        """

        def read(cur, rid: int) -> pd.DataFrame:
            names = _ts.series_names(cur, run_id=rid)
            if series not in names:
                raise StoreError(
                    f"run {rid} has no series {series!r} (it has {', '.join(names) or 'none'})"
                )
            return _ts.read_series(
                cur, series, run_id=rid, variables=variables, start=start, end=end
            )

        return self._of_run(read, run_id)

    def create_sweep(
        self, name: str, base_scenario_json: str, vary: dict, project: str = DEFAULT_PROJECT
    ) -> int:
        """Record a sweep (its base Scenario and the fields varied); return its id."""
        with self.transaction() as cur:
            pid = self._project_id(cur, project, create=True)
            sid = cur.execute("SELECT nextval('sweep_seq')").fetchone()[0]
            cur.execute(
                "INSERT INTO sweeps VALUES (?, ?, ?, ?, ?, ?)",
                [sid, pid, name, base_scenario_json, _runs._json(vary), utcnow()],
            )
        return sid

    def sweeps(self) -> pd.DataFrame:
        """One row per sweep with its run counts by status."""
        with self._read() as cur:
            return cur.execute(
                "SELECT s.sweep_id, s.name, s.vary, s.created_at, "
                "count(r.run_id) AS runs, count_if(r.status = 'failed') AS failed "
                "FROM sweeps s LEFT JOIN runs r USING (sweep_id) "
                "GROUP BY ALL ORDER BY s.sweep_id"
            ).df()

    # -- export, import, compare ------------------------------------------------------------

    def export_run(self, run_id: int, directory: str | Path) -> Path:
        """Write a run to ``directory`` (see :func:`core.store.transfer.export_run`)."""
        from core.store.transfer import export_run

        return export_run(self, run_id, directory)

    def import_run(
        self, directory: str | Path, project: str | None = None, *, roots=None
    ) -> int:
        """Read a run exported by :meth:`export_run` into this store; return its new id
        (``roots``: see :func:`core.store.transfer.import_run`)."""
        from core.store.transfer import import_run

        return import_run(self, directory, project=project, roots=roots)

    def compare(self, run_ids: list[int]):
        """Runs side by side (see :func:`core.store.compare.compare`)."""
        from core.store.compare import compare

        return compare(self, run_ids)


__all__ = ["DEFAULT_PROJECT", "SCHEMA_VERSION", "Store", "check_record", "sha256_of"]
