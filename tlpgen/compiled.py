"""The compiled model of one platform, load case and options: the parameter vector packed in
the manifest's order (every value finite, checked) and the generated functions bound to it."""
from __future__ import annotations

import math

import numpy as np

from .build import load
from .errors import InputError
from .inputs import ModelOptions, parameter_values
from .params import LoadCase, Platform
from .waves import regular_components


def sea_argument(components):
    """The driver's (number of components, flat components), with a dummy row for an empty sea."""
    return len(components), components.ravel() if len(components) else np.zeros(4)


def per_tether(legs, n_tethers: int):
    """Tensions of the n_tethers tethers from their legs' (the last axis: 4 legs, a leg's tethers equal)."""
    return np.repeat(legs, n_tethers // 4, axis=-1)


class CompiledModel:
    """Model B of a platform through a compiled backend ("sympy" or "casadi")."""

    def __init__(self, platform: Platform, case: LoadCase | None = None, options: ModelOptions | None = None,
                 ramp: float = 0.0, backend: str = "sympy"):
        self.platform, self.options = platform, options or ModelOptions()
        self.case = case or LoadCase(wave_height=0.0, wind_speed=0.0)
        self.lib = load(backend)
        values = parameter_values(platform, self.case, self.options, ramp=ramp)
        missing = [n for n in self.lib.parameter_names if n not in values]
        if missing:
            raise InputError(f"parameters {missing} of the generated model have no value: run `make derive`")
        for name, v in values.items():
            if not math.isfinite(v):
                raise InputError(f"parameter {name} = {v!r}: must be finite")
        self.p = np.array([float(values[n]) for n in self.lib.parameter_names])
        self.p[self.index("c11"):self.index("c55") + 1] = self.lib.call("damping", self.p)
        if not np.all(np.isfinite(self.p)):
            raise InputError("the Rayleigh damping (Eq. 21) is not finite: check the damping frequencies")

    def index(self, name):
        return self.lib.parameter_names.index(name)

    def sea(self):
        """The load case's regular wave as a component array (n x 4)."""
        if self.case.wave_height == 0:
            return np.zeros((0, 4))
        return regular_components(self.case, self.platform.site)

    # -- the compiled pieces ----------------------------------------------------------------
    def restoring(self, q):
        """R(q) of model B (Eqs. 1-14): N, N, N m."""
        return self.lib.call("restoring", q, self.p)

    def mass(self, q, eta_c=0.0):
        """M(q) with added mass (Eqs. 15-20), 3 x 3."""
        return self.lib.call("mass", q, [eta_c], self.p).reshape(3, 3)

    def tensions(self, q):
        """Tension of each of the n_t tethers from the exact geometry, N (a leg's tethers are equal)."""
        return per_tether(self.lib.call("tensions", q, self.p), self.platform.n_tethers)

    def rest_diagonals(self):
        """Diagonals of M0 and of the tangent stiffness K0 at rest (Eq. 21's)."""
        d = self.lib.call("rest_diagonals", self.p)
        return d[:3], d[3:]

    def natural_periods(self):
        """Uncoupled natural periods 2 pi sqrt(M0_ii / K0_ii), s (surge, heave, pitch)."""
        M0, K0 = self.rest_diagonals()
        return 2 * math.pi * np.sqrt(M0 / K0)

    def rhs(self, t, y, sea=None, wind=(0.0, np.zeros(1))):
        """f(t, y) (6) and the loads (wave force 3, wind force 3, out-of-plane 3, eta_c)."""
        sea = self.sea() if sea is None else np.ascontiguousarray(sea, float).reshape(-1, 4)
        wind_dt, wind_u = wind
        wind_u = np.ascontiguousarray(wind_u, float)
        y = np.ascontiguousarray(y, float)
        if y.shape != (6,):
            raise ValueError(f"state y must have 6 values, got shape {y.shape}")
        f, loads = np.empty(6), np.empty(13)
        if self.lib.driver["tlp_rhs"](self.p, *sea_argument(sea), len(wind_u), float(wind_dt or 1.0), wind_u,
                                      float(t), y, f, loads):
            raise MemoryError(f"no memory for a sea of {len(sea)} wave components")
        return f, loads


def wave_loads(platform: Platform, sea, t: float, q, qd, backend: str = "sympy", options=None):
    """Compiled wave loads (F_x N, F_z N, M_y N m) at time t (s) and state (q, qd), Eqs. 37-39.

    sea: a LoadCase (its regular wave, no ramp) or components (n x 4: A m, omega rad/s, k 1/m, phase)."""
    is_case = isinstance(sea, LoadCase)
    model = CompiledModel(platform, sea if is_case else None, options, 0.0, backend)
    _, loads = model.rhs(t, np.concatenate([np.ravel(q), np.ravel(qd)]), None if is_case else sea)
    return loads[3:6]


def restoring(platform: Platform, q, backend: str = "sympy"):
    """Compiled model-B restoring force R(q) (N, N, N m), Eqs. 1-14."""
    return CompiledModel(platform, backend=backend).restoring(q)
