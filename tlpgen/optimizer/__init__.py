"""`tlpgen optimize FILE`: a TLP sized by scipy's SLSQP with the exact design gradients at rest
(tlpgen.gradients), its optimum then judged in the time domain by a sweep's design check."""
from .solve import check_gradients, optimize
from .spec import load, parse

__all__ = ["check_gradients", "load", "optimize", "parse"]
