"""A run says what it is in its ``kind`` column (training, open loop, closed loop, sweep)."""

from __future__ import annotations

import pytest

from core.errors import StoreError
from core.store import CLOSED_LOOP, OPEN_LOOP, RUN_KINDS, SWEEP, TRAINING, RunRecord, Store


def _record(name: str, kind: str | None = None, **kw) -> RunRecord:
    return RunRecord(name=name, scenario_json="{}", kind=kind, **kw)


def test_kind_is_stored_listed_and_loaded(tmp_path):
    with Store(tmp_path / "s.duckdb", preload_sample=False) as st:
        ids = {
            kind: st.save_run(_record(f"a {kind} run", kind))
            for kind in (TRAINING, OPEN_LOOP, CLOSED_LOOP)
        }
        sweep = st.create_sweep("s", "{}", {"control.horizon": [1]})
        ids[SWEEP] = st.save_run(_record("variant", CLOSED_LOOP, sweep_id=sweep))
        runs = st.runs().set_index("run_id")
        assert {k: runs.at[i, "kind"] for k, i in ids.items()} == {k: k for k in RUN_KINDS}
        assert st.load_run(ids[TRAINING]).kind == TRAINING
        assert st.run_info(ids[OPEN_LOOP])["kind"] == OPEN_LOOP
        # a name no longer decides: a training named like a study is still a training
        other = st.save_run(_record("training: looks like one", CLOSED_LOOP))
        assert st.run_info(other)["kind"] == CLOSED_LOOP


def test_an_unknown_kind_is_refused():
    with pytest.raises(StoreError, match="run kind must be one of training, open loop"):
        _record("x", "warm-up")
