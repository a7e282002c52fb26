"""suggest_mapping on building-automation headers: signals, units and zones read from names.

Each row is a header as BMS exports write them (Niagara, Metasys, Siemens and hand-made exports)
with values in the unit the header implies; the expected answer is what an engineer would map.
"""

from __future__ import annotations

import numpy as np
import pytest

from core.exodata import suggest_mapping
from core.exodata.mapping import _numbers, zones_of

F_VALUES = ["70.2", "71.0", "69.8"]  # zone temperatures in degF
C_VALUES = ["21.5", "22,0", "20.9"]  # in degC, one with a decimal comma
KW_VALUES = ["0", "3.2", "12.5"]
PCT_VALUES = ["0", "45", "100"]


@pytest.mark.parametrize(
    "header, values, expected",
    [
        # zone air temperatures, any zone label
        ("Zone 1 Space Temp (°F)", F_VALUES, ("TZon_zone-1", "degF")),
        ("Zone 2 Space Temp (°F)", F_VALUES, ("TZon_zone-2", "degF")),
        ("North Office Zone Temp", F_VALUES, ("TZon_north-office", "degF")),
        ("South Lab Room Temperature [degC]", C_VALUES, ("TZon_south-lab", "degC")),
        ("Room 101 Temp", C_VALUES, ("TZon_room-101", "degC")),
        ("ZN-3 T", F_VALUES, ("TZon_zone-3", "degF")),
        ("VAV-2-01 ZN-T", F_VALUES, ("TZon_vav-2-01", "degF")),
        ("FloorTwo SpaceTemp", C_VALUES, ("TZon_floor-two", "degC")),
        ("Space Temp degF", F_VALUES, ("TZon_zone-1", "degF")),
        ("Zone A Temp °C", C_VALUES, ("TZon_zone-a", "degC")),
        # outdoor air
        ("OA Temp (°F)", ["30.1", "28.0"], ("weaTDryBul", "degF")),
        ("Outside Air Temperature", ["-3.0", "1.5"], ("weaTDryBul", "degC")),
        ("OAT", ["30.1", "52.0"], ("weaTDryBul", "degF")),
        ("Outdoor RH %", ["45", "60"], ("weaRelHum", "percent")),
        # supply, return and mixed air: recognised, no glossary variable
        ("Supply Air Temp (°F)", ["55.0"], (None, "degF")),
        ("RTU-1 SAT", ["55.0"], (None, None)),
        ("Return Air Temp", ["72.0"], (None, None)),
        ("AHU-1 MA Temp (degF)", ["60.0"], (None, "degF")),
        ("Discharge Air Temperature", ["55.0"], (None, None)),
        # heating and cooling power are not the building's meter
        ("RTU-1 Htg kW", KW_VALUES, ("PHea_rtu-1", "kW")),
        ("Zone 2 Heating Power [kW]", KW_VALUES, ("PHea_zone-2", "kW")),
        ("Heating kW", KW_VALUES, ("PHea_zone-1", "kW")),
        ("Boiler-1 Heat W", ["0", "3200"], ("PHea_boiler-1", "W")),
        ("RTU-2 Clg kW", KW_VALUES, ("PCoo_rtu-2", "kW")),
        ("Cooling Power (kBtu/h)", KW_VALUES, ("PCoo_zone-1", "kBtuh")),
        # the meter
        ("Main Meter kW", ["20", "35"], ("PTot", "kW")),
        ("Whole Building Power (kW)", ["20", "35"], ("PTot", "kW")),
        ("kW", ["20", "35"], ("PTot", "kW")),
        ("Bldg Demand", ["20000", "35000"], ("PTot", "W")),
        ("Gas Meter kW", ["5", "9"], ("PGas", "kW")),
        ("AHU-1 Fan kW", KW_VALUES, (None, "kW")),
        ("Lighting kW", KW_VALUES, (None, "kW")),
        ("Meter kWh", ["100", "104"], (None, "kWh")),
        # set points
        ("Zone 1 Htg Setpoint (°F)", F_VALUES, ("TSet_zone-1", "degF")),
        ("Zone 1 Clg Setpoint (°F)", ["75", "76"], ("TSetCoo_zone-1", "degF")),
        ("Room 101 Heating Set Point", C_VALUES, ("TSet_room-101", "degC")),
        ("ZN-2 STPT", F_VALUES, ("TSet_zone-2", "degF")),
        ("Supply Air Temp Setpoint", ["55"], (None, None)),
        # valves and dampers
        ("VAV-1 Reheat Valve %", PCT_VALUES, ("conHea_vav-1", "percent")),
        ("Zone 2 HW Valve Position", ["0.0", "0.4"], ("conHea_zone-2", "1")),
        ("Zone 2 Htg Vlv (%)", PCT_VALUES, ("conHea_zone-2", "percent")),
        ("FCU-3 Clg Valve %", PCT_VALUES, ("conCoo_fcu-3", "percent")),
        ("OA Damper %", PCT_VALUES, (None, "percent")),
        ("VAV-1 Damper Position (%)", PCT_VALUES, (None, "percent")),
        ("Heating Output %", PCT_VALUES, ("conHea_zone-1", "percent")),
        # statuses, fans, flows, pressures of ducts
        ("RTU-1 Fan Status", ["ON", "OFF", "ON"], (None, None)),
        ("Supply Fan Status", ["1", "0"], (None, None)),
        ("Duct Static Pressure", ["1.2", "1.3"], (None, None)),
        ("VAV-1 Airflow (cfm)", ["400", "380"], (None, "cfm")),
        ("Zone 1 CO2 (ppm)", ["600", "900"], (None, "ppm")),
        ("Zone 1 Occupancy", ["0", "1", "1"], ("occ_zone-1", "1")),
        ("Zone 1 RH (%)", ["35", "40"], ("RHZon_zone-1", "percent")),
    ],
)
def test_bms_header(header, values, expected):
    assert suggest_mapping([header], {header: values})[header] == expected


def test_two_zone_export_pairs_equipment_with_zones_by_number():
    columns = [
        "Timestamp",
        "Zone 1 Space Temp (°F)",
        "Zone 2 Space Temp (°F)",
        "RTU-1 Htg kW",
        "RTU-2 Htg kW",
        "OA Temp (°F)",
        "Main Meter kW",
        "RTU-1 Fan Status",
    ]
    sample = {c: ["1,5", "2,5"] for c in columns}
    sample["Zone 1 Space Temp (°F)"] = sample["Zone 2 Space Temp (°F)"] = ["68,2", "70,1"]
    sample["RTU-1 Fan Status"] = ["ON", "OFF"]
    got = suggest_mapping(columns, sample)
    assert got == {
        "Timestamp": (None, None),
        "Zone 1 Space Temp (°F)": ("TZon_zone-1", "degF"),
        "Zone 2 Space Temp (°F)": ("TZon_zone-2", "degF"),
        "RTU-1 Htg kW": ("PHea_zone-1", "kW"),
        "RTU-2 Htg kW": ("PHea_zone-2", "kW"),
        "OA Temp (°F)": ("weaTDryBul", "degF"),
        "Main Meter kW": ("PTot", "kW"),
        "RTU-1 Fan Status": (None, None),
    }
    assert zones_of(got) == ["zone-1", "zone-2"]


def test_named_zones_take_their_heaters_in_order_and_one_zone_takes_all():
    columns = ["North Office Temp (F)", "South Lab Temp (F)", "AHU-1 Htg kW", "AHU-2 Htg kW"]
    got = suggest_mapping(columns, {c: ["70", "71"] for c in columns})
    # the labels have no number in common: zones and heaters pair in the order of the columns
    assert got["North Office Temp (F)"] == ("TZon_north-office", "degF")
    assert got["AHU-1 Htg kW"] == ("PHea_north-office", "kW")
    assert got["AHU-2 Htg kW"] == ("PHea_south-lab", "kW")
    one = ["Date", "Lab Space Temp (degC)", "RTU Htg kW", "Htg Valve %"]
    got = suggest_mapping(one, {c: ["21", "40"] for c in one})
    assert got["Lab Space Temp (degC)"] == ("TZon_lab", "degC")
    assert got["RTU Htg kW"] == ("PHea_lab", "kW")
    assert got["Htg Valve %"] == ("conHea_lab", "percent")
    assert zones_of(got) == ["lab"]


def test_a_variable_goes_to_its_first_column_only():
    columns = ["Zone 1 Temp", "Zone 1 Space Temperature", "kW", "Power (kW)"]
    got = suggest_mapping(columns, {c: ["20", "21"] for c in columns})
    assert got["Zone 1 Temp"][0] == "TZon_zone-1"
    assert got["Zone 1 Space Temperature"] == (None, "degC")
    assert got["kW"] == ("PTot", "kW")
    assert got["Power (kW)"] == (None, "kW")


@pytest.mark.parametrize(
    "cells, numbers",
    [
        (["1.2E3", "2e-1", "-3.5E+2"], [1200.0, 0.2, -350.0]),
        (["55 °F", "56 °F"], [55.0, 56.0]),
        (["21,5", "1.2E3"], [21.5, 1200.0]),
        (["-", "n/a", "7"], [7.0]),
    ],
)
def test_numbers_in_cells(cells, numbers):
    np.testing.assert_allclose(_numbers(cells), numbers)


def test_scientific_cells_are_numbers_not_units():
    got = suggest_mapping(["Zone 1 Heating Power"], {"Zone 1 Heating Power": ["1.2E3", "2.4E3"]})
    # the cells are watts written in E notation: 1200 W, not "1.2 E3"
    assert got["Zone 1 Heating Power"] == ("PHea_zone-1", "W")


def test_weather_headers_are_still_weather():
    columns = ["TemperatureF", "Dew PointF", "Humidity", "Sea Level PressureIn", "Wind SpeedMPH"]
    got = suggest_mapping(columns, {c: ["50", "51"] for c in columns})
    assert got == {
        "TemperatureF": ("weaTDryBul", "degF"),
        "Dew PointF": ("weaTDewPoi", "degF"),
        "Humidity": ("weaRelHum", "percent"),
        "Sea Level PressureIn": ("weaPAtm", "inHg"),
        "Wind SpeedMPH": ("weaWinSpe", "mph"),
    }
