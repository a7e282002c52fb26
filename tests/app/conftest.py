"""AppTest helpers: a fresh store file per test, the app's entry script, small test files."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from core import jobs

APP = Path(__file__).resolve().parents[2] / "app" / "main.py"
DATA = Path(__file__).resolve().parents[1] / "data" / "app"


@pytest.fixture
def store_path(tmp_path, monkeypatch) -> Path:
    """A fresh store for one test (the app opens ``$MPC_STUDIO_DB``)."""
    path = tmp_path / "store.duckdb"
    monkeypatch.setenv("MPC_STUDIO_DB", str(path))
    return path


def new_session(reload_of=None):
    """A new browser session of the app, run once: a fresh one, or (``reload_of``, an AppTest)
    the reload of that session's page (same address, hence the same query parameters)."""
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(APP), default_timeout=60)
    if reload_of is not None:
        at.query_params.update(reload_of.query_params)
    at.run()
    return at


@pytest.fixture
def app(store_path):
    """The app on a fresh store, run once on its Start page; background jobs cleaned up."""
    jobs.clear()
    yield new_session()
    jobs.clear(timeout=60)


@pytest.fixture
def blank_study(app, chicago_epw):
    """The app with a new (blank) study whose weather is the Chicago TMY3 EPW."""
    at = app
    at.text_input(key="start.new_name").input("Test study")
    at.button(key="start.new").click().run()
    at.switch_page("views/site.py").run()
    upload(at, "site.epw", chicago_epw)
    assert not at.error, [e.value for e in at.error]
    return at


@pytest.fixture
def study(app, chicago_epw):
    """The app with a new study "Test study" holding the sample's settings (zones, periods,
    emulator, tariff) and the Chicago TMY3 EPW as its weather."""
    from app import state
    from core.scenario import SAMPLE_DATA, Scenario

    at = app
    at.text_input(key="start.new_name").input("Test study")
    at.button(key="start.new").click().run()
    sample = Scenario.load(SAMPLE_DATA / "sample_study.json")
    at.session_state[state.SCENARIO] = sample.with_changes({"name": "Test study"})
    at.switch_page("views/site.py").run()
    upload(at, "site.epw", chicago_epw)
    assert not at.error, [e.value for e in at.error]
    return at


def upload(at, key: str, path: Path, mime: str = "text/plain"):
    at.file_uploader(key=key).set_value((path.name, path.read_bytes(), mime))
    return at.run()


def sha12(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def errors(at) -> list[str]:
    return [e.value for e in at.error]


def texts(at) -> str:
    """Everything written on the page (markdown, captions, alerts), as one string."""
    parts = [m.value for m in at.markdown] + [c.value for c in at.caption]
    for kind in (at.success, at.info, at.warning, at.error):
        parts += [e.value for e in kind]
    return "\n".join(parts)


def figures(at) -> list[dict]:
    """The plotly figures on the page as dicts (``data``, ``layout``)."""
    return [json.loads(el.proto.spec) for el in at.get("plotly_chart")]


def trace(fig: dict, prefix: str) -> list:
    """The y values of the first trace whose name or code (``meta``) starts with ``prefix``
    (typed arrays decoded)."""
    import base64

    import numpy as np

    found = next(
        t
        for t in fig["data"]
        if str(t.get("name", "")).startswith(prefix) or str(t.get("meta", "")).startswith(prefix)
    )
    y = found["y"]
    if isinstance(y, dict) and "bdata" in y:
        return np.frombuffer(base64.b64decode(y["bdata"]), dtype=np.dtype(y["dtype"])).tolist()
    return list(y)


def finish(at, kind: str, timeout: float = 240):
    """Wait for this session's last job of ``kind`` and rerun the page; return the job."""
    from app import state

    job_id = at.session_state[state.JOB_IDS][kind]
    done = jobs.wait(job_id, timeout)
    at.run()
    return done


@pytest.fixture(scope="session")
def h():
    """The helpers above, for tests (conftest modules are not imported by name)."""
    from types import SimpleNamespace

    return SimpleNamespace(
        upload=upload,
        sha12=sha12,
        errors=errors,
        texts=texts,
        figures=figures,
        finish=finish,
        trace=trace,
        new_session=new_session,
        DATA=DATA,
    )
