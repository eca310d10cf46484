"""Linear (Airy) wave numbers and sea-state components (MODEL.md section 6)."""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError


def wave_numbers(omegas, depth, g=9.80665):
    """k (1/m) of each omega (rad/s) from omega^2 = g k tanh(k h): Newton's method on arrays, from
    the larger of the deep- and shallow-water guesses (monotone), to machine precision."""
    om = np.asarray(omegas, float)
    if om.size and not (np.all(np.isfinite(om)) and np.all(om > 0)):
        raise InputError("wave frequencies: must be finite and > 0 rad/s")
    if not depth > 0:
        raise InputError(f"water depth = {depth!r} m: must be > 0")
    k = np.maximum(om ** 2 / g, om / math.sqrt(g * depth))
    for _ in range(100):
        th = np.tanh(k * depth)
        step = (g * k * th - om ** 2) / (g * th + g * k * depth * (1 - th ** 2))
        k = k - step
        if np.all(np.abs(step) <= 1e-15 * k):
            break
    return k


def wave_number(omega, depth, g=9.80665):
    """k (1/m) of one omega (rad/s): :func:`wave_numbers` of it."""
    try:
        ok = float(omega) > 0 and math.isfinite(float(omega))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InputError(f"wave frequency = {omega!r} rad/s: must be > 0")
    return float(wave_numbers([float(omega)], depth, g)[0])


def component(amplitude, omega, site, phase=0.0):
    """One regular wave as the component array [[A (m), omega (rad/s), k (1/m), phase (rad)]]:
    eta = A cos(k x - omega t + phase) (Eq. 22)."""
    return np.array([[float(amplitude), float(omega), wave_number(float(omega), site.water_depth, site.g), float(phase)]])


def maccamy_fuchs(k, radius, cm):
    """MacCamy and Fuchs' inertia force on a fixed vertical cylinder over Morison's with inertia
    coefficient cm, per component (MODEL.md section 7): c = 4 i / (pi (ka)^2 H1'(ka) cm), with the
    time convention Re(. e^(-i omega t)) and H1 the Hankel function of the first kind (outgoing
    waves). c -> 2/cm as ka -> 0 (Morison with cm = 2); |c| falls and its phase turns above ka ~ 0.5."""
    from scipy.special import h1vp
    ka = np.asarray(k, float) * radius
    return 4j / (np.pi * ka ** 2 * h1vp(1, ka) * cm)


def maccamy_fuchs_radius_derivative(k, radius, cm):
    """d c / d radius (1/m) of :func:`maccamy_fuchs`: c (-2/a - k H1''(ka) / H1'(ka))."""
    from scipy.special import h1vp
    ka = np.asarray(k, float) * radius
    return maccamy_fuchs(k, radius, cm) * (-2.0 / radius - np.asarray(k, float) * h1vp(1, ka, 2) / h1vp(1, ka))


def model_components(components, radius=None, cm=None, mcf=False):
    """Wave components (n x 4: A, omega, k, phase) as the compiled model takes them (n x 6), with
    each one's MacCamy-Fuchs factor (c_re, c_im) when ``mcf``, else Morison's (1, 0)."""
    comps = np.ascontiguousarray(components, float).reshape(-1, 4)
    c = maccamy_fuchs(comps[:, 2], radius, cm) if (mcf and len(comps)) else np.ones(len(comps), complex)
    return np.column_stack([comps, c.real, c.imag])


def maccamy_fuchs_diameter_derivatives(components, radius, cm, mcf):
    """Each component's d (c_re, c_im) / dD (n x 2, 1/m) of its MacCamy-Fuchs factor along the
    column's diameter D = 2 radius (:func:`maccamy_fuchs_radius_derivative` / 2), zeros without
    ``mcf``: a run's sensitivities take it (derivation/contract.py: sens_dcomp)."""
    comps = np.asarray(components, float).reshape(-1, 4)
    dc = maccamy_fuchs_radius_derivative(comps[:, 2], radius, cm) / 2 if (mcf and len(comps)) else \
        np.zeros(len(comps), complex)
    return np.ascontiguousarray(np.column_stack([dc.real, dc.imag]))


def regular_components(case, site):
    """A load case's regular wave as the component array (:func:`component`)."""
    return component(case.amplitude, case.omega, site)
