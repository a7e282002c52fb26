"""Property test (hypothesis) of import: any damage to an exported run gives a stored run that
keeps the contract, or a core.errors error; never another exception, never a NaN for a value
that was not empty, never a file read outside the export folder."""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from core.datapaths import check_name
from core.errors import MPCStudioError
from core.store import RunRecord, Store, kpi_frame


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    base = tmp_path_factory.mktemp("prop")
    index = pd.date_range("2026-01-12", periods=12, freq="1h", tz="UTC")
    record = RunRecord(
        name="template",
        scenario_json='{"name": "x"}',
        kpis=kpi_frame({"mpc": {"cost_tot": 1.5, "tdis_tot": 0.25}}),
        metrics=pd.DataFrame({"output": ["TZon_a"], "metric": ["RMSE"], "value": [0.3]}),
        parameters=pd.DataFrame(
            {"Free": [True], "Value": [1e6], "Minimum": [1e5], "Maximum": [1e7],
             "Covariance": [np.nan], "Unit": ["J/K"]},
            index=pd.Index(["C_a"], name="Name"),
        ),
        timeseries={"mpc": pd.DataFrame({"PTot": np.arange(12.0)}, index=index)},
    )
    store = Store(base / "s.duckdb", preload_sample=False)
    rid = store.save_run(record)
    template = store.export_run(rid, base / "template")
    yield store, template, base
    store.close()


TOKENS = st.one_of(
    st.sampled_from(["", "abc", "nan", "inf", "-inf", "1,5", "1e400", "True", "0", '"', "None"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet=st.characters(exclude_characters="\n\r,\""), max_size=8),
)
JSON_LEAF = st.one_of(st.none(), st.booleans(), st.integers(-(10**20), 10**20), st.floats(),
                      st.text(max_size=12),
                      st.sampled_from(["../../x", "/etc/passwd", "mpc", "a/b", ".."]))  # fmt: skip
JSON_VALUE = st.recursive(JSON_LEAF, lambda i: st.lists(i, max_size=3)
                          | st.dictionaries(st.text(max_size=5), i, max_size=3),
                          max_leaves=5)  # fmt: skip
RUN_KEYS = ["series", "name", "project", "status", "solver_stats", "variant", "started_at",
            "finished_at", "format_version", "error", "code_version"]  # fmt: skip
OPS = st.lists(
    st.one_of(
        st.tuples(st.just("info"), st.sampled_from(RUN_KEYS), JSON_VALUE),
        st.tuples(st.just("series"), st.lists(st.one_of(st.text(max_size=10), JSON_LEAF),
                                              max_size=3)),
        st.tuples(st.just("cell"), st.sampled_from(["kpis.csv", "metrics.csv", "parameters.csv",
                                                    "timeseries/mpc.csv"]),
                  st.integers(0, 3), st.integers(0, 6), TOKENS),
        st.tuples(st.just("bytes"), st.sampled_from(["run.json", "scenario.json", "kpis.csv",
                                                     "timeseries/mpc.parquet"]),
                  st.binary(max_size=64), st.integers(0, 2000)),
        st.tuples(st.just("drop"), st.sampled_from(["timeseries/mpc.parquet", "kpis.csv"])),
    ),
    min_size=1,
    max_size=3,
)


def _mutate(folder: Path, ops) -> set[tuple[str, int]]:
    """Apply ``ops``; return the (file, row) of KPI cells set empty (those may be NaN)."""
    emptied = set()
    for op in ops:
        kind = op[0]
        if kind in ("info", "series"):
            try:
                info = json.loads((folder / "run.json").read_text())
            except (ValueError, UnicodeDecodeError):
                continue
            if not isinstance(info, dict):
                continue
            if kind == "info":
                info[op[1]] = op[2]
            else:
                info["series"] = op[1]
            (folder / "run.json").write_text(json.dumps(info))
        elif kind == "cell":
            _, name, row, col, token = op
            path = folder / name
            if not path.exists():
                continue
            lines = path.read_text(errors="replace").splitlines()
            if row + 1 >= len(lines):
                continue
            fields = lines[row + 1].split(",")
            if col >= len(fields):
                continue
            fields[col] = token
            lines[row + 1] = ",".join(fields)
            path.write_text("\n".join(lines) + "\n")
            if token.strip() in ("", "nan", "None"):
                emptied.add((name, row))
        elif kind == "bytes":
            _, name, data, at = op
            path = folder / name
            if path.exists():
                old = path.read_bytes()
                path.write_bytes(old[:at] + data)
        elif kind == "drop":
            (folder / op[1]).unlink(missing_ok=True)
    return emptied


@given(ops=OPS)
def test_import_of_a_damaged_export(setup, ops):
    store, template, base = setup
    folder = Path(tempfile.mkdtemp(dir=base)) / "run"
    shutil.copytree(template, folder)
    emptied = _mutate(folder, ops)
    try:
        rid = store.import_run(folder, roots=[folder])
    except MPCStudioError as err:
        assert str(err)
        return
    finally:
        assert not (base / "x").exists() and not (folder.parent.parent / "x").exists()
    record = store.load_run(rid)
    for series in record.timeseries:
        check_name(series)
    for frame in record.timeseries.values():
        assert isinstance(frame.index, pd.DatetimeIndex) and str(frame.index.tz) == "UTC"
    kpis = store.kpis(rid)
    for i, value in enumerate(kpis["value"]):
        assert isinstance(value, float)
        if np.isnan(value):
            assert ("kpis.csv", i) in emptied, kpis
    info = store.run_info(rid)
    assert info["status"] in ("succeeded", "failed")
