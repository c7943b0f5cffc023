"""Valve-train multibody model in Exudyn: cam kinematics, chain, contact switching, results."""

from contact.errors import ContactSolverError, ParameterError, SimulationError, ValveTrainError

__all__ = ["ContactSolverError", "ParameterError", "SimulationError", "ValveTrainError"]
