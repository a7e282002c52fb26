"""Every glossary variable and every KPI has a plain label."""

from __future__ import annotations

import pytest

from core.control.kpis import KPI_UNITS
from core.variables import GLOSSARY, KPI_PLAIN, PLAIN, label_with_code, plain_label


def test_every_glossary_entry_and_kpi_has_a_plain_label():
    assert set(GLOSSARY) <= set(PLAIN), sorted(set(GLOSSARY) - set(PLAIN))
    assert set(KPI_UNITS) <= set(KPI_PLAIN), sorted(set(KPI_UNITS) - set(KPI_PLAIN))
    # plain means plain: no glossary code (camel case, e.g. weaTDryBul) in a label
    for label in [*PLAIN.values(), *KPI_PLAIN.values()]:
        assert not any(code in label for code in GLOSSARY if code != code.lower()), label


@pytest.mark.parametrize(
    "name, label",
    [
        ("TZon_zone-1", "Zone air temperature (zone 1)"),
        ("PHea_north-office", "Heating power (north office)"),
        ("weaTDryBul", "Outdoor air temperature"),
        ("tdis_tot", "Thermal discomfort"),
        ("mpc/tdis_tot", "Thermal discomfort (MPC)"),
        ("baseline/ener_tot", "Energy use (Baseline)"),
        ("something_else", "something_else"),
        ("TZon", "TZon"),  # a per-zone stem without its zone is not a variable
    ],
)
def test_plain_label(name, label):
    assert plain_label(name) == label


def test_label_with_code_keeps_the_code_beside():
    assert label_with_code("conHea_zone-2") == "Heating signal (zone 2) · conHea_zone-2"
    assert label_with_code("(ignore)") == "(ignore)"
