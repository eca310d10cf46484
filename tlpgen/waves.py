"""Linear (Airy) wave numbers and sea-state components (spec section 6)."""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def wave_number(omega, depth, g=9.80665):
    """k solving the dispersion relation omega^2 = g k tanh(k h) to machine precision, 1/m.

    Newton's method from the deep-water guess; converges in a few steps for every kh."""
    if not (omega > 0 and math.isfinite(omega)):
        raise InputError(f"wave frequency = {omega!r} rad/s: must be > 0")
    if not depth > 0:
        raise InputError(f"water depth = {depth!r} m: must be > 0")
    k = omega ** 2 / g
    k = max(k, omega / math.sqrt(g * depth))  # shallow-water bound keeps Newton monotone
    for _ in range(100):
        th = math.tanh(k * depth)
        f = g * k * th - omega ** 2
        df = g * th + g * k * depth * (1 - th ** 2)
        step = f / df
        k -= step
        if abs(step) <= 1e-15 * k:
            break
    return k


def regular_components(case, site):
    """One regular wave as the component array [[A (m), omega (rad/s), k (1/m), phase (rad)]]."""
    om = case.omega
    return np.array([[case.amplitude, om, wave_number(om, site.water_depth, site.g), 0.0]])
