"""Potential-flow hydrodynamics of the hull (MODEL.md section 7.2): its coefficients from
Capytaine (tlpgen.hydro.bem) or from WAMIT files (tlpgen.hydro.wamit), shipped for the presets
and cached for other hulls (tlpgen.hydro.store), and the radiation memory as states
(tlpgen.hydro.radiation)."""
from .coefficients import DOFS, HydroCoefficients  # noqa: F401
