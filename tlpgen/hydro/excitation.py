"""The hull's first-order wave excitation in the time domain (MODEL.md section 7.2): per wave
component A X(omega) e^(i phase), the force Re(A X e^(i (phase - omega t))) at the reference
point x = 0 (HydroDyn's: the excitation is not moved with the body's slow surge), summed by
the driver for a few components, or, for an irregular sea on the bins of its record, sampled
once over the record by an inverse FFT and interpolated by the driver as a quintic B-spline in
time: three numbers per sample, where the kinematics grid needs a box of them per wet point.
"""
from __future__ import annotations

import math

import numpy as np


def per_component(hydro, comps) -> np.ndarray:
    """n x 6: each component's X per m of amplitude at its frequency, (Re, Im) of surge, heave,
    pitch (the run's ``exc``; tlpgen.hydro.HydroCoefficients.at)."""
    if not len(comps):
        return np.zeros((0, 6))
    X = hydro.at(comps[:, 1])[2]
    return np.stack([X.real, X.imag], axis=-1).reshape(len(comps), 6)


def history(hydro, comps, record: float, dt: float):
    """(coefficients (n_t + 5) x 3, n_t, the step s) of the excitation's quintic B-spline over the
    periodic record of ``record`` s sampled at about ``dt`` s (the run's exc_coef, exc_n_t,
    exc_dt): the components must lie on the record's bins (tlpgen.kinematics.frequency_bins)."""
    from ..kinematics import frequency_bins, quintic_factor
    bins = frequency_bins(comps, record)
    n_t = int(math.ceil(record / dt - 1e-9))
    n_t += n_t % 2
    n_t = max(n_t, 2 * int(bins.max()) + 2)
    step = record / n_t
    Z = comps[:, [0]] * hydro.at(comps[:, 1])[2] * np.exp(1j * comps[:, [3]])      # n x 3: A X e^(i phase)
    spectrum = np.zeros((n_t // 2 + 1, 3), complex)
    # F(t_m) = Re sum Z e^(-i omega t_m) is irfft's of conj(Z) n_t / 2, divided by the spline's response
    spectrum[bins] = np.conj(Z) * (n_t / 2) / quintic_factor(comps[:, 1] * step)[:, None]
    coef = np.empty((n_t + 5, 3))
    coef[2:n_t + 2] = np.fft.irfft(spectrum, n=n_t, axis=0)
    coef[:2], coef[n_t + 2:] = coef[n_t:n_t + 2], coef[2:5]
    return coef, n_t, step
