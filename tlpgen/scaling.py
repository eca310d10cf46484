"""Froude scaling (Eqs. 45-52): prototype <-> model with length ratio lambda = L_p / L_m and the
density ratio of the basin water to sea water.

A quantity of dimension L^a M^b T^c scales as lambda^(a + 3b + c/2) (rho_p/rho_m)^b: time and
velocity as sqrt(lambda) (Eqs. 47, 51), mass as lambda^3 (Eq. 48, times the density ratio),
force as lambda^3 rho_p/rho_m (Eq. 49), acceleration as 1 (Eq. 50), EA/L as lambda^2 (Eq. 52),
EA as a force.
"""
from __future__ import annotations

import dataclasses
import re

import numpy as np

from typing import TYPE_CHECKING

from .errors import InputError, check_number

if TYPE_CHECKING:
    from .params import LoadCase, Platform

# Kinds of quantity the project handles: (length, mass, time) exponents
KINDS = {
    "length": (1, 0, 0), "time": (0, 0, 1), "frequency": (0, 0, -1), "velocity": (1, 0, -1),
    "acceleration": (1, 0, -2), "mass": (0, 1, 0), "force": (1, 1, -2), "moment": (2, 1, -2),
    "pressure": (-1, 1, -2), "inertia": (2, 1, 0), "axial_stiffness": (1, 1, -2), "stiffness": (0, 1, -2),
    "rotational_stiffness": (2, 1, -2), "damping": (0, 1, -1), "rotational_damping": (2, 1, -1),
    "wind_speed": (1, 0, -1), "density": (-3, 1, 0), "area": (2, 0, 0), "angle": (0, 0, 0),
    "angular_velocity": (0, 0, -1), "angular_acceleration": (0, 0, -2),
}
# SI unit strings of tlpgen's parameters -> dimensions
_BASE = {"m": (1, 0, 0), "kg": (0, 1, 0), "s": (0, 0, 1), "N": (1, 1, -2), "deg": (0, 0, 0), "rad": (0, 0, 0),
         "-": (0, 0, 0), "Pa": (-1, 1, -2)}

LAMBDA_MAX = 1e4   # assumption: the largest length ratio (a 1:10000 model of a 100 m platform is 1 cm)


def unit_dimensions(unit: str):
    """(length, mass, time) exponents of a unit string such as 'kg m^2', 'm/s^2', 'N', 'kg/m^3'."""
    dims = np.zeros(3)
    num, _, den = unit.partition("/")
    for part, sign in ((num, 1), (den, -1)):
        for tok in part.split():
            m = re.fullmatch(r"([A-Za-z-]+)(?:\^(-?\d+))?", tok)
            if not m or m.group(1) not in _BASE:
                raise InputError(f"unit {unit!r}: cannot scale {tok!r}")
            dims += sign * int(m.group(2) or 1) * np.array(_BASE[m.group(1)])
    return tuple(int(v) for v in dims)


def factor(dims, lam: float, density_ratio: float = 1.0) -> float:
    """Prototype / model ratio of a quantity of dimensions (a, b, c): lam^(a + 3b + c/2) * ratio^b,
    density_ratio = rho_prototype / rho_model."""
    a, b, c = dims
    return lam ** (a + 3 * b + c / 2) * density_ratio ** b


def kind_factor(kind: str, lam: float, density_ratio: float = 1.0) -> float:
    """The factor of a named kind of quantity (see KINDS)."""
    try:
        return factor(KINDS[kind], lam, density_ratio)
    except KeyError:
        raise InputError(f"kind {kind!r}: must be one of {', '.join(KINDS)}") from None


def _scaled_values(obj, lam, ratio, skip=()):
    """Every scalable field of a parameter dataclass at the other scale, by name."""
    changes = {}
    for f in dataclasses.fields(obj):
        if "unit" not in f.metadata or f.name in skip:
            continue
        value = getattr(obj, f.name)
        if f.metadata.get("integer") or value is None:   # counts, and optional fields left to be derived
            continue
        dims = unit_dimensions(f.metadata["unit"])
        changes[f.name] = value / factor(dims, lam, ratio)
    return changes


def scale_platform(platform: Platform, lam: float, rho_water: float | None = None) -> Platform:
    """The platform at model scale 1/lam (lam > 1) or back (lam < 1), in water of density
    rho_water (default: the same). Densities follow the water: air scales by the same ratio."""
    lam = check_number("lambda", lam, f">= {1 / LAMBDA_MAX:g} and <= {LAMBDA_MAX:g} (prototype length / model length)",
                       lambda v: 1 / LAMBDA_MAX <= v <= LAMBDA_MAX)
    rho_m = platform.site.rho_water if rho_water is None else check_number(
        "rho", rho_water, ">= 500 and <= 2000 kg/m^3 (a basin's water)", lambda v: 500 <= v <= 2000, "kg/m^3")
    ratio = platform.site.rho_water / rho_m
    site = dataclasses.replace(platform.site, rho_water=rho_m, rho_air=platform.site.rho_air / ratio,
                               **_scaled_values(platform.site, lam, ratio, skip=("rho_water", "rho_air", "g")))
    return dataclasses.replace(platform, name=f"{platform.name}@1:{lam:g}", site=site,
                               turbine=dataclasses.replace(platform.turbine,
                                                           **_scaled_values(platform.turbine, lam, ratio)),
                               hydro=dataclasses.replace(platform.hydro, **_scaled_values(platform.hydro, lam, ratio)),
                               **_scaled_values(platform, lam, ratio))


def scale_case(case: LoadCase, lam: float) -> LoadCase:
    """A load case at model scale 1/lam: heights and roughness as lengths, period and wind as sqrt(lam)."""
    return dataclasses.replace(case, **_scaled_values(case, lam, 1.0, skip=("heading", "turbulence_intensity")))


def scale_result_back(res, lam: float, density_ratio: float = 1.0, platform=None, case=None):
    """A model-scale Result at prototype scale (a new Result; ``platform`` and ``case`` name the
    prototype's, default the model's platform and its case scaled back). density_ratio =
    rho_prototype / rho_model. Each channel scales by its kind (derivation/contract.py)."""
    from .contract import contract
    L, T = lam, lam ** 0.5
    ys = np.array([L, L, 1.0, L / T, L / T, 1 / T])
    slots = contract().channels
    chan = res.chan * np.array([kind_factor(slots.kinds[n], lam, density_ratio) for n in slots.names])
    st = res.settings
    settings = st.replace(ramp=st.ramp * T, duration=st.duration * T, dt=st.dt * T, event_tol=st.event_tol * T,
                          grid_dt=st.grid_dt * T if st.grid_dt is not None else None,
                          grid_reach=st.grid_reach * L if st.grid_reach is not None else None)
    return dataclasses.replace(res, t=res.t * T, y=res.y * ys, chan=chan, settings=settings, omega=res.omega / T,
                               platform=platform or res.platform, case=case or scale_case(res.case, 1.0 / lam))
