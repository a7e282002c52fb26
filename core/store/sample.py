"""Preload the sample study into a new store (project ``"Sample study"``)."""

from __future__ import annotations

import logging

from core.errors import MPCStudioError

log = logging.getLogger(__name__)

SAMPLE_PROJECT = "Sample study"


def preload_sample(store) -> int | None:
    """Save the sample Scenario and its input files into ``store``; return the scenario id.

    Each file source of ``sample_data/sample_study.json`` is kept in the store and the saved
    Scenario refers to it by SHA-256, so it runs from the store alone (the built-in sample
    emulator stays built-in). A missing or broken sample is logged, not raised: the store opens
    all the same.
    """
    from core.scenario import BUILTIN_SAMPLE_FMU, SAMPLE_DATA, Scenario

    path = SAMPLE_DATA / "sample_study.json"
    try:
        scenario = Scenario.load(path)
        changes = {}
        for name, source in scenario.sources.items():
            if source.path is None or source.path == BUILTIN_SAMPLE_FMU:
                continue
            file = scenario.base_dir / source.path
            digest = store.put_file(file, file.name, kind=source.kind, project=SAMPLE_PROJECT)
            changes[f"sources.{name}"] = dict(
                source.model_dump(mode="json"), path=None, sha256=digest, original_name=file.name
            )
        stored = scenario.with_changes(changes) if changes else scenario
        return store.save_scenario(stored, project=SAMPLE_PROJECT)
    except (MPCStudioError, OSError) as err:
        log.warning("the sample study was not preloaded into %s: %s", store.path, err)
        return None
