"""Readers and builders for exogenous data (weather, loads, prices, constraints, parameters)."""

from core.exodata.constraints import (
    KINDS,
    Constraint,
    comfort_band,
    comfort_constraints,
    occupied_mask,
)
from core.exodata.epw import iana_zone, read_epw
from core.exodata.loads import office_loads, office_schedule
from core.exodata.mapping import suggest_mapping
from core.exodata.parameters import read_parameters, write_parameters
from core.exodata.prices import DemandCharge, time_of_use
from core.exodata.readers import (
    read_constraints,
    read_controls,
    read_internal_loads,
    read_other_inputs,
    read_prices,
)
from core.exodata.solar import (
    black_sky_temperature,
    derive_weather,
    irradiance_on_surface,
    sky_emissivity,
    solar_position,
)
from core.exodata.tabular import from_frame, peek_csv, read_csv

__all__ = [
    "KINDS",
    "Constraint",
    "DemandCharge",
    "black_sky_temperature",
    "comfort_band",
    "comfort_constraints",
    "derive_weather",
    "from_frame",
    "iana_zone",
    "irradiance_on_surface",
    "occupied_mask",
    "office_loads",
    "office_schedule",
    "peek_csv",
    "read_constraints",
    "read_controls",
    "read_csv",
    "read_epw",
    "read_internal_loads",
    "read_other_inputs",
    "read_parameters",
    "read_prices",
    "sky_emissivity",
    "solar_position",
    "suggest_mapping",
    "time_of_use",
    "write_parameters",
]
