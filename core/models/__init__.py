"""RC networks as casadi ODEs: templates, simulation, estimation, state estimation, validation."""

from core.models.network import Gain, Link, Network, Node, PowerOutput
from core.models.rcmodel import RCModel, parameter_table, rk4_substeps, simulate
from core.models.templates import (
    TEMPLATES,
    Template,
    envelope,
    lbnl71t,
    multizone,
    one_r_one_c,
    two_r_two_c,
)

__all__ = [
    "TEMPLATES",
    "Gain",
    "Link",
    "Network",
    "Node",
    "PowerOutput",
    "RCModel",
    "Template",
    "envelope",
    "lbnl71t",
    "multizone",
    "one_r_one_c",
    "parameter_table",
    "rk4_substeps",
    "simulate",
    "two_r_two_c",
]
