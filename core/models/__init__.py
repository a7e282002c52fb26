"""RC networks as casadi ODEs: templates, simulation, estimation, state estimation, validation."""

from core.models.estimation import EstimationResult, EstimationWarning, estimate
from core.models.kalman import KalmanFilter, filter_states
from core.models.modelica import ModelicaODE, modelica_ode
from core.models.modelica_model import ModelicaModel, modelica_model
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
from core.models.validation import ValidationResult, Verdict, validate, verdict

__all__ = [
    "TEMPLATES",
    "EstimationResult",
    "EstimationWarning",
    "Gain",
    "KalmanFilter",
    "Link",
    "ModelicaModel",
    "ModelicaODE",
    "Network",
    "Node",
    "PowerOutput",
    "RCModel",
    "Template",
    "ValidationResult",
    "Verdict",
    "envelope",
    "estimate",
    "filter_states",
    "lbnl71t",
    "modelica_model",
    "modelica_ode",
    "multizone",
    "one_r_one_c",
    "parameter_table",
    "rk4_substeps",
    "simulate",
    "two_r_two_c",
    "validate",
    "verdict",
]
