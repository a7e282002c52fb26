"""The CLI's failure paths (issue 13): a store under a file, untyped errors in ``run``."""

from __future__ import annotations

import json

import pytest

from core.cli import main
from core.scenario import SAMPLE_DATA
from core.store import Store


def test_db_under_a_file_is_one_sentence(tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    study = SAMPLE_DATA / "sample_study.json"
    assert main(["run", str(study), "--db", str(tmp_path / "afile" / "s.duckdb")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: cannot create store") and "is a file, not a folder" in err
    assert "Traceback" not in err and err.count("\n") == 1


@pytest.fixture
def empty_db(tmp_path):
    path = tmp_path / "s.duckdb"
    Store(path, preload_sample=False).close()
    return path


def _orphans(db) -> int:
    with Store(db, read_only=True) as store:
        return int(store.query(
            "SELECT count(*) AS n FROM scenarios WHERE scenario_id NOT IN "
            "(SELECT scenario_id FROM runs WHERE scenario_id IS NOT NULL)"
        )["n"][0])  # fmt: skip


@pytest.mark.parametrize(
    "error",
    [TypeError("unsupported operand"), ZeroDivisionError("division by zero"),
     ValueError("line one\nroot:x:0:0:root:/root:/bin/bash"), KeyError("x" * 500)],
    ids=["TypeError", "ZeroDivisionError", "multi-line", "long"],
)  # fmt: skip
def test_an_untyped_error_is_a_failed_run_without_orphans(empty_db, capsys, monkeypatch, error):
    import core.scenario.runner as runner

    def broken(*_args, **_kw):
        raise error

    monkeypatch.setattr(runner, "resolve_inputs", broken)
    study = SAMPLE_DATA / "sample_study.json"
    assert main(["run", str(study), "--db", str(empty_db), "--quiet"]) == 3
    out, err = capsys.readouterr()
    assert out.startswith("run 1 failed: ")
    assert f"error: unexpected {type(error).__name__}" in err and "Traceback" not in err
    with Store(empty_db, read_only=True) as store:
        runs = store.runs()
        assert list(runs["status"]) == ["failed"]
        info = store.run_info(1)
        assert info["error"].startswith(f"unexpected {type(error).__name__}: ")
        assert len(info["error"]) < 300 and "root:" not in info["error"]  # first line only
    assert _orphans(empty_db) == 0
    # --json gives the same record
    assert main(["run", str(study), "--db", str(empty_db), "--quiet", "--json"]) == 3
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "failed" and summary["run_id"] == 2
    assert _orphans(empty_db) == 0


def test_the_python_api_records_an_untyped_error_too(empty_db, monkeypatch):
    """``core.scenario.run`` (what the app's jobs call) stores a bug as a failed run with the
    same one-line sentence as the CLI, then raises it again; nothing is left orphaned."""
    import core.scenario.runner as runner
    from core.scenario import Scenario, run

    def broken(*_args, **_kw):
        raise ZeroDivisionError("division by zero\nsecond line")

    monkeypatch.setattr(runner, "resolve_inputs", broken)
    scenario = Scenario.load(SAMPLE_DATA / "sample_study.json")
    with Store(empty_db) as store:
        for raising in (True, False):  # a bug is raised whatever raise_on_failure says
            with pytest.raises(ZeroDivisionError) as info:
                run(scenario, store, raise_on_failure=raising)
            run_id = getattr(info.value, runner.RECORDED_RUN)
            got = store.run_info(run_id)
            assert got["status"] == "failed"
            assert got["error"] == (
                "unexpected ZeroDivisionError: division by zero (a bug; run with --debug for "
                "the traceback)"
            )
        assert list(store.runs()["status"]) == ["failed", "failed"]
    assert _orphans(empty_db) == 0


def test_a_typed_failure_is_still_exit_1_and_recorded(empty_db, capsys, monkeypatch):
    import core.scenario.runner as runner
    from core.errors import DataError

    def bad(*_args, **_kw):
        raise DataError("bad cell", file="w.epw", line=9)

    monkeypatch.setattr(runner, "resolve_inputs", bad)
    assert main(["run", str(SAMPLE_DATA / "sample_study.json"), "--db", str(empty_db), "--quiet"]) == 1
    assert "w.epw, line 9: bad cell" in capsys.readouterr().err
    assert _orphans(empty_db) == 0
