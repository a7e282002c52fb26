"""Preload the sample studies into a new store: the winter sample (project ``"Sample study"``)
and the summer sample (project ``"Summer sample study"``, cooling and a demand charge)."""

from __future__ import annotations

import logging

from core.errors import MPCStudioError

log = logging.getLogger(__name__)

SAMPLE_PROJECT = "Sample study"
SUMMER_PROJECT = "Summer sample study"
SAMPLES = {SAMPLE_PROJECT: "sample_study.json", SUMMER_PROJECT: "summer_study.json"}
"""``{project: study file in sample_data/}`` of the studies a new store holds."""


def _preload(store, filename: str, project: str) -> int | None:
    from core.scenario import BUILTIN_FMUS, SAMPLE_DATA, Scenario

    path = SAMPLE_DATA / filename
    try:
        scenario = Scenario.load(path)
        changes = {}
        for name, source in scenario.sources.items():
            if source.path is None or source.path in BUILTIN_FMUS:
                continue
            file = scenario.base_dir / source.path
            digest = store.put_file(file, file.name, kind=source.kind, project=project)
            changes[f"sources.{name}"] = dict(
                source.model_dump(mode="json"), path=None, sha256=digest, original_name=file.name
            )
        stored = scenario.with_changes(changes) if changes else scenario
        return store.save_scenario(stored, project=project)
    except (MPCStudioError, OSError) as err:
        log.warning("the study %s was not preloaded into %s: %s", filename, store.path, err)
        return None


def preload_sample(store) -> int | None:
    """Save the sample Scenarios and their input files into ``store``; return the scenario id of
    the winter sample (project ``"Sample study"``).

    Each file source of ``sample_data/sample_study.json`` (and ``summer_study.json``, saved as
    project ``"Summer sample study"``) is kept in the store and the saved Scenario refers to it
    by SHA-256, so it runs from the store alone (the built-in sample emulators stay built-in).
    A missing or broken sample is logged, not raised: the store opens all the same.
    """
    first = _preload(store, SAMPLES[SAMPLE_PROJECT], SAMPLE_PROJECT)
    _preload(store, SAMPLES[SUMMER_PROJECT], SUMMER_PROJECT)
    return first
