"""Fixtures shared by the whole suite."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]


def _hypothesis_profiles() -> None:
    """Property tests: ``quick`` (CI, the default) or ``long`` (by hand, 10,000 examples per
    property): ``MPC_STUDIO_HYPOTHESIS=long pytest -m hypothesis ...``."""
    from hypothesis import HealthCheck, settings

    common = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])
    # CI's quick profile is derandomised (the same examples every run: a failure is a change,
    # never luck); the long one, run by hand, explores anew each time
    settings.register_profile("quick", max_examples=60, derandomize=True, **common)
    settings.register_profile("medium", max_examples=300, derandomize=False, **common)
    settings.register_profile("long", max_examples=10_000, derandomize=False, **common)
    settings.load_profile(os.environ.get("MPC_STUDIO_HYPOTHESIS", "quick"))


_hypothesis_profiles()


def _shared_data_dir() -> Path:
    """The real weather files: ``$MPC_STUDIO_SHARED_DATA`` or ``../shared/data`` beside the repo."""
    env = os.environ.get("MPC_STUDIO_SHARED_DATA")
    return Path(env) if env else REPO_ROOT.parent / "shared" / "data"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def shared_data() -> Path:
    path = _shared_data_dir()
    if not path.is_dir():
        pytest.fail(f"shared data folder not found at {path}; set MPC_STUDIO_SHARED_DATA")
    return path


@pytest.fixture(scope="session")
def chicago_epw(shared_data: Path) -> Path:
    return shared_data / "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw"


@pytest.fixture(scope="session")
def sf_epw(shared_data: Path) -> Path:
    return shared_data / "USA_CA_San.Francisco.Intl.AP.724940_TMY3.epw"


@pytest.fixture(scope="session", autouse=True)
def _data_roots(tmp_path_factory):
    """Studies in the tests read the shared weather, tests/data and pytest's temporary folders:
    the allowed data roots of :mod:`core.datapaths`, as an administrator would list them."""
    from core.datapaths import ENV_ROOTS

    roots = [_shared_data_dir(), REPO_ROOT / "tests" / "data", tmp_path_factory.getbasetemp()]
    saved = os.environ.get(ENV_ROOTS)
    os.environ[ENV_ROOTS] = os.pathsep.join(str(r) for r in roots)
    yield
    if saved is None:
        os.environ.pop(ENV_ROOTS, None)
    else:
        os.environ[ENV_ROOTS] = saved


@pytest.fixture(autouse=True)
def _restore_main_module():
    """Streamlit's AppTest runs page scripts as ``__main__`` and leaves them there.

    A process spawned later (a Dask worker, a sandbox) would then re-run the page script, so each
    test gets back the ``__main__`` it started with.
    """
    saved = sys.modules.get("__main__")
    yield
    if saved is not None:
        sys.modules["__main__"] = saved
