"""Valve-train multibody model in Exudyn: cam kinematics, chain, contact switching, results."""

from contact.errors import ContactSolverError, ParameterError, SimulationError, ValveTrainError

from .results import Results, load_results
from .simulation import simulate

__all__ = ["ContactSolverError", "ParameterError", "Results", "SimulationError", "ValveTrainError", "load_results",
           "simulate"]
