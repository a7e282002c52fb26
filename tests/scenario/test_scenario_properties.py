"""Property test (hypothesis) of Scenario.from_json: any edit of the sample study, any bytes,
give a Scenario that keeps its invariants, or a ScenarioError; never another exception."""

from __future__ import annotations

import copy
import json
import math

import pandas as pd
from hypothesis import given
from hypothesis import strategies as st

from core.errors import ScenarioError
from core.scenario import SAMPLE_DATA, Scenario
from core.variables import split_zone

SAMPLE = json.loads((SAMPLE_DATA / "sample_study.json").read_text())


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, child in node.items():
            yield from _paths(child, (*prefix, key))
    elif isinstance(node, list):
        for i, child in enumerate(node):
            yield from _paths(child, (*prefix, i))


PATHS = [p for p in _paths(SAMPLE) if p]
SPECIAL = st.sampled_from([
    "15min", "25min", "10min", "0.3s", "300ms", "Infinity", "1e300", "24h", "-1h", "banana",
    "America/Chicago", "A" * 300, "Mars/Base", "../../etc/passwd", "/etc/passwd", "TZon_xyz",
    "TZon_wes", "2026-01-05T00:00", "9999-12-31", "0001-01-01", "2026-01-05T00:00+25:00",
    "builtin:sample_fmu", "csv", "epw", "GTE", "sLTE",
])  # fmt: skip
LEAVES = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12), SPECIAL,
)  # fmt: skip
JSON_VALUES = st.recursive(
    LEAVES,
    lambda inner: st.lists(inner, max_size=3)
    | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=6,
)
EDIT = st.tuples(st.sampled_from(PATHS), st.one_of(JSON_VALUES, st.just("<delete>")))


def _edit(data: dict, path: tuple, value) -> None:
    node = data
    for key in path[:-1]:
        inside = (isinstance(node, dict) and key in node) or (
            isinstance(node, list) and isinstance(key, int) and key < len(node)
        )
        if not inside:
            return
        node = node[key]
    last = path[-1]
    if isinstance(node, dict) or (isinstance(node, list) and isinstance(last, int)
                                  and last < len(node)):  # fmt: skip
        if value == "<delete>":
            if isinstance(node, dict):
                node.pop(last, None)
            else:
                node.pop(last)
        else:
            node[last] = value


def _finite_everywhere(node) -> bool:
    if isinstance(node, float):
        return math.isfinite(node)
    if isinstance(node, dict):
        return all(_finite_everywhere(v) for v in node.values())
    if isinstance(node, list | tuple):
        return all(_finite_everywhere(v) for v in node)
    return True


def check_scenario(s: Scenario) -> None:
    c = s.control
    for seconds in (c.horizon, c.step, s.system.step):
        assert math.isfinite(seconds) and seconds >= 1 and seconds == round(seconds)
    assert c.horizon % c.step == 0
    for period in (c.period, s.estimation.period, s.validation.period):
        # a study being set up may have no period yet (None); one that is set is not empty
        assert period is None or pd.Timestamp(period.start) < pd.Timestamp(period.end)
    zones = set(s.system.zones)
    for name in s.estimation.outputs:
        zone = split_zone(name)[1]
        assert zone is None or zone in zones
    assert set(s.loads.zone_areas) <= zones
    assert _finite_everywhere(s.model_dump())
    again = Scenario.from_json(s.to_json())  # what is saved can be read back
    assert again == s


@given(edits=st.lists(EDIT, min_size=1, max_size=3), as_text=st.booleans())
def test_edited_sample_is_a_valid_scenario_or_a_scenario_error(edits, as_text):
    data = copy.deepcopy(SAMPLE)
    for path, value in edits:
        _edit(data, path, value)
    try:
        s = Scenario.from_json(json.dumps(data) if as_text else data)
    except ScenarioError as err:
        assert str(err)
        return
    check_scenario(s)


@given(raw=st.binary(max_size=200), cut=st.integers(0, 4000))
def test_any_bytes_are_a_scenario_or_a_scenario_error(raw, cut):
    text = json.dumps(SAMPLE).encode()
    for data in (raw, text[:cut] + raw, text[:cut] + raw + text[cut:]):
        try:
            s = Scenario.from_json(data)
        except ScenarioError:
            continue
        check_scenario(s)
