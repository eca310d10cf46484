"""Turbulent longitudinal wind at hub height (Eq. 42): IEC 61400-1 Kaimal spectrum, random phases.

u'(t) is added uniformly over height to the log profile of Eq. 41 (MODEL.md section 8); the profile
itself is in the generated model.
"""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError, as_given
from .files import figure, save_figure

MIN_TURBULENT_SPEED = 0.1   # m/s: the mean a turbulent wind needs (Kaimal's length over it)
SAMPLE_BYTES = 96     # bytes a turbulence sample takes while it is drawn (its spectrum, phases, transform)


def kaimal_length(hub_height):
    """IEC 61400-1 longitudinal integral length L_u = 8.1 Lambda_1, Lambda_1 = 0.7 z (z <= 60 m) or 42 m."""
    return 8.1 * (0.7 * hub_height if hub_height <= 60 else 42.0)


def kaimal_spectrum(f, mean_speed, sigma, hub_height):
    """One-sided Kaimal spectrum S_u(f) = 4 sigma^2 (L/V) / (1 + 6 f L/V)^(5/3), (m/s)^2/Hz."""
    r = kaimal_length(hub_height) / mean_speed
    return 4 * sigma ** 2 * r / (1 + 6 * np.asarray(f) * r) ** (5 / 3)


def turbulence(mean_speed, intensity, duration, hub_height=90.0, dt=0.25, seed=1):
    """u'(t) at t = 0, dt, ..., with zero mean and standard deviation intensity x mean_speed.

    Frequencies j / T (T = n dt >= duration, n even) up to the Nyquist 1/(2 dt) (2 Hz by
    default); amplitudes sqrt(2 S(f_j) df), uniform random phases from ``seed``. The band
    resolved misses the spectrum's tails (about 5 % of the variance for 1 h at 23 m/s), so the
    amplitudes are scaled to give the requested sigma exactly. Returns (dt, samples)."""
    if not mean_speed >= MIN_TURBULENT_SPEED:
        raise InputError(f"wind_speed = {as_given(mean_speed)} m/s: must be >= {MIN_TURBULENT_SPEED:g} m/s for turbulence "
                         "(Kaimal's spectrum is of a wind that blows)")
    if not (0 <= intensity < 1):
        raise InputError(f"turbulence_intensity = {as_given(intensity)}: must be >= 0 and < 1")
    samples = duration / dt
    from .budget import Need, check_memory
    check_memory(Need(f"a turbulent wind record of {duration:g} s at {dt:g} s ({samples:.3g} samples)",
                      samples * SAMPLE_BYTES, "shorten the run"))
    n = 2 * int(math.ceil(samples / 2)) + 2
    sigma = intensity * mean_speed
    if sigma == 0:
        return dt, np.zeros(n)
    f = np.fft.rfftfreq(n, dt)[1:]
    amp = np.sqrt(2 * kaimal_spectrum(f, mean_speed, 1.0, hub_height) / (n * dt))    # per unit sigma
    amp *= sigma / math.sqrt(np.sum(amp ** 2) / 2)
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, f.size)
    spec = np.zeros(n // 2 + 1, complex)
    spec[1:] = amp * np.exp(1j * phase) * n / 2
    return dt, np.fft.irfft(spec, n)


def from_csv(path):
    """A user's hub wind series: CSV of time (s) and speed (m/s), header lines allowed. Returns
    (mean m/s, (dt s, fluctuation m/s)) resampled linearly to the series' smallest step."""
    from pathlib import Path
    from .files import read_text
    path = Path(path)
    rows = [line.split(",")[:2] for line in read_text(path, "wind file").splitlines() if line.strip()]
    data = []
    for i, r in enumerate(rows):
        try:
            data.append((float(r[0]), float(r[1])))
        except (ValueError, IndexError):
            if data:
                raise InputError(f"wind file {path}, line {i + 1}: expected 'time,speed' numbers") from None
    if len(data) < 2:
        raise InputError(f"wind file {path}: needs at least two rows of 'time,speed'")
    t, v = np.array(data).T
    if (not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0) or t[0] != 0 or not np.all(np.isfinite(v))
            or np.any(np.abs(v) > 150)):
        raise InputError(f"wind file {path}: time must be finite, start at 0 and increase; speeds finite, at most "
                         "150 m/s either way (a strong gust may reverse the flow)")
    dt = float(np.min(np.diff(t)))
    from .budget import Need, check_memory
    check_memory(Need(f"wind file {path}: resampled to its smallest step {dt:g} s over {t[-1]:g} s "
                      f"({t[-1] / dt:.3g} samples)", t[-1] / dt * 24, "give the series at one even step"))
    grid = np.arange(0.0, t[-1] + 0.5 * dt, dt)
    u = np.interp(grid, t, v)
    mean = float(np.mean(u))
    return mean, (dt, u - mean)


def plot_series(dt, u, mean_speed, intensity, path, hub_height=90.0):
    """PNG: the series against its mean (the paper's Figure 4) and its spectrum against Kaimal's."""
    from scipy.signal import welch
    t = np.arange(u.size) * dt
    f, S = welch(u, fs=1 / dt, nperseg=min(u.size, 4096))
    fig, (a1, a2) = figure(2, 1, figsize=(9, 7))
    a1.plot(t, mean_speed + u, lw=0.5)
    a1.axhline(mean_speed, color="k", lw=1)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("hub wind speed (m/s)")
    if intensity > 0:             # a steady wind has no spectrum to show on log axes
        a2.loglog(f[1:], S[1:], label="generated (Welch)")
        a2.loglog(f[1:], kaimal_spectrum(f[1:], mean_speed, intensity * mean_speed, hub_height),
                  label="Kaimal (IEC 61400-1)")
        a2.legend()
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("PSD ((m/s)^2/Hz)")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    return path
