"""tlpgen: tension-leg-platform floating wind turbine dynamics (Ebrahimi et al. 2014)."""
from .errors import BuildError, InputError, SimulationError
from .params import LoadCase, Platform, load_case

__all__ = ["Platform", "LoadCase", "load_case", "InputError", "BuildError", "SimulationError"]
