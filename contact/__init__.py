"""Lubricated line contact: EHL, rheology, elasticity, asperities, friction, subsurface stress, heat.

Pure numerics (numpy/scipy); this package never imports Exudyn.
"""

from .errors import ContactSolverError, ParameterError, SimulationError, ValveTrainError

__all__ = ["ContactSolverError", "ParameterError", "SimulationError", "ValveTrainError"]
