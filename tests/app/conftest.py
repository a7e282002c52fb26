"""AppTest helpers: a fresh store file per test and the app's entry script."""

from __future__ import annotations

from pathlib import Path

import pytest

APP = Path(__file__).resolve().parents[2] / "app" / "main.py"


@pytest.fixture
def store_path(tmp_path, monkeypatch) -> Path:
    """A fresh store for one test (the app opens ``$MPC_STUDIO_DB``)."""
    path = tmp_path / "store.duckdb"
    monkeypatch.setenv("MPC_STUDIO_DB", str(path))
    return path


@pytest.fixture
def app(store_path):
    """The app, run once on its Start page, on a fresh store."""
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(APP), default_timeout=60)
    at.run()
    return at
