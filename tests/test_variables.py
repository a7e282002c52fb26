"""The glossary: names, units and zone suffixes."""

from __future__ import annotations

import pytest

from core.errors import DataError
from core.units import base_unit
from core.variables import GLOSSARY, base_unit_of, is_known, lookup, names, split_zone

WEATHER = ["weaTDryBul", "weaTDewPoi", "weaRelHum", "weaPAtm", "weaHGloHor", "weaHDirNor",
           "weaHDifHor", "weaHHorIR", "weaWinSpe", "weaWinDir", "weaNTot", "weaNOpa", "weaCelHei",
           "weaTBlaSky", "weaSolZen", "weaSolAlt"]  # fmt: skip


@pytest.mark.parametrize("name", WEATHER)
def test_modelica_weather_names_present(name):
    assert GLOSSARY[name].kind == "weather"


def test_every_entry_has_a_consistent_base_unit():
    for v in GLOSSARY.values():
        assert base_unit(v.quantity) == v.unit, v.name
        assert v.description


def test_zone_suffix():
    assert split_zone("TZon_wes") == ("TZon", "wes")
    assert split_zone("weaTDryBul") == ("weaTDryBul", None)
    v = lookup("PHea_eas")
    assert v.unit == "W" and v.zone == "eas" and "eas" in v.label
    assert base_unit_of("TZon_hal") == "K"
    assert is_known("conHea_wes") and not is_known("TZon") and not is_known("foo_bar")


def test_unknown_name_is_a_clear_error():
    with pytest.raises(DataError, match="unknown variable 'TZone_wes'"):
        lookup("TZone_wes")
    with pytest.raises(DataError, match="need a zone"):
        lookup("TZon")


def test_names_expand_zones():
    zone_names = names("zone", zones=("wes", "eas"))
    assert "TZon_wes" in zone_names and "TMas_eas" in zone_names
