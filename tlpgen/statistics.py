"""Statistics of a run (tlpgen.result.Result): per DOF, of the tensions and their slack episodes,
and Welch spectra, over the statistics window (from the later of 100 s and the end of the wave
ramp). SI units, angles in radians."""
from __future__ import annotations

import math

import numpy as np

from .contract import contract
from .errors import InputError, check_number
from .params import DOF

HARMONIC_PERIODS = 2.0      # periods of the regular wave a harmonic fit needs
STATISTICS_START = 100.0    # s: the paper's statistics start (its time histories settle by then)


def statistics_start(ramp: float) -> float:
    """When a run's statistics start, s: 100 s (the paper) or the end of the wave ramp ``ramp``
    s, whichever is later."""
    return max(STATISTICS_START, float(ramp))


def summary(res, t_cut: float | None = None) -> dict:
    """Per DOF: max, min, mean, std, amplitude (max - min)/2, signed peak (largest |x|), 4 sigma,
    zero-up-crossing period and harmonic (first-harmonic amplitude at the wave frequency, least
    squares); the wave elevation at x = 0; the maximum horizontal acceleration at G and at the
    nacelle (m/s^2); the tensions and their slack episodes (:func:`tension_summary`)."""
    t_cut = res.default_cut() if t_cut is None else float(t_cut)
    sel = res.t >= t_cut
    out = {"t_cut_s": t_cut, "status": "ok" if res.ok else res.message}
    if not np.any(sel):
        out["warning"] = f"no output after t_cut = {t_cut:g} s (the run has {res.t[-1] if len(res.t) else 0:g} s)"
        return out
    t = res.t[sel]
    for i, name in enumerate(DOF):
        x = res.q[sel, i]
        out[name] = dict(max=float(x.max()), min=float(x.min()), mean=float(x.mean()), std=float(x.std()),
                         amplitude=float((x.max() - x.min()) / 2), peak=float(x[np.argmax(np.abs(x))]),
                         harmonic=harmonic_amplitude(t, x, res.omega), significant=4.0 * float(x.std()),
                         tz=zero_upcrossing_period(t, x))
    if not res.has_channels:
        out["channels"] = "states only: no accelerations or tensions"
        return out
    eta = res.wave_elevation[sel]
    out["wave_elevation"] = dict(max=float(eta.max()), min=float(eta.min()), std=float(eta.std()),
                                 significant=4.0 * float(eta.std()), tz=zero_upcrossing_period(t, eta))
    out["max_horizontal_acceleration"] = float(np.max(np.abs(res.qdd[sel, 0])))
    out["max_horizontal_acceleration_nacelle"] = float(np.max(np.abs(res.nacelle_acceleration()[sel])))
    out["tension"] = tension_summary(res, t_cut)
    return out


SNAP_SEARCH = 10.0   # s after re-tautening within which a snap pulse's peak is looked for


def snap_peak(t, x, t_taut: float, t_next: float | None = None):
    """The snap pulse after a leg is taut again at ``t_taut``: the first local maximum of its
    tension x(t) after t_taut (where the tension stops rising), looked for up to the leg's next
    slack start ``t_next`` or SNAP_SEARCH s. Returns (peak N, its time s, rise s, complete: False
    when the search ended with the tension still rising), or None without output there."""
    lo = int(np.searchsorted(t, t_taut, side="left"))
    end = t_taut + SNAP_SEARCH if t_next is None else min(t_next, t_taut + SNAP_SEARCH)
    hi = int(np.searchsorted(t, end, side="right"))
    if hi <= lo:
        return None
    seg = x[lo:hi]
    falls = np.nonzero(np.diff(seg) < 0)[0]
    i = int(falls[0]) if falls.size else len(seg) - 1
    return float(seg[i]), float(t[lo + i]), float(t[lo + i] - t_taut), bool(falls.size)


def slack_episodes(res):
    """Each leg's slack episodes (layer C: tethers slack; model B: tethers pushing), from the
    driver's events: dicts of leg (1 to the contract's n_legs), tethers (their numbers),
    start_s, end_s (None if it lasts to the end), duration_s, and the snap (:func:`snap_peak`):
    snap_peak_N, snap_t_s, snap_rise_s, snap_complete (None without channels or an end). The
    tendons' own dynamics are not modelled (MODEL.md section 3), so the pulse is the tension of
    the platform's motion as the tendon takes load again."""
    names = contract().leg_channels
    per_leg = res.platform.n_tethers // len(names)
    open_, episodes = {}, []
    for t, leg, kind in ([] if res.events is None else res.events):
        if kind > 0:
            open_.setdefault(int(leg), float(t))
        elif int(leg) in open_:
            episodes.append((int(leg), open_.pop(int(leg)), float(t)))
    episodes += [(leg, t0, None) for leg, t0 in open_.items()]
    legs = {k + 1: res.channel(n) for k, n in enumerate(names)} if res.has_channels else {}
    starts = {}
    for leg, t0, _ in episodes:
        starts.setdefault(leg, []).append(t0)
    out = []
    for leg, t0, t1 in sorted(episodes, key=lambda e: e[1]):
        e = dict(leg=leg, tethers=list(range((leg - 1) * per_leg + 1, leg * per_leg + 1)), start_s=t0, end_s=t1,
                 duration_s=(t1 if t1 is not None else float(res.t[-1])) - t0, snap_peak_N=None, snap_t_s=None,
                 snap_rise_s=None, snap_complete=None)
        if t1 is not None and legs:
            later = [s for s in starts[leg] if s > t1]
            peak = snap_peak(res.t, legs[leg], t1, min(later) if later else None)
            if peak is not None:
                e.update(zip(("snap_peak_N", "snap_t_s", "snap_rise_s", "snap_complete"), peak))
        out.append(e)
    return out


def tension_summary(res, t_cut: float):
    """Tensions over the statistics window (t >= t_cut): max and min of every tether (N), and
    per leg and per tether the slack episodes that start in it, the fraction of the window they
    are slack, and the largest snap (layer C; in model B the episodes are the tethers pushing)."""
    n_legs = len(contract().leg_channels)
    sel = res.t >= t_cut
    t_end, window = float(res.t[-1]), float(res.t[-1]) - t_cut
    ten = res.tension[sel]
    episodes = slack_episodes(res)
    per_leg = res.platform.n_tethers // n_legs
    legs = []
    for leg in range(1, n_legs + 1):
        mine = [e for e in episodes if e["leg"] == leg]
        slack_time = sum(max(0.0, min(e["end_s"] if e["end_s"] is not None else t_end, t_end) - max(e["start_s"], t_cut))
                         for e in mine)
        counted = [e for e in mine if e["start_s"] >= t_cut]
        snaps = [e["snap_peak_N"] for e in counted if e["snap_peak_N"] is not None]
        legs.append(dict(leg=leg, slack_events=len(counted), slack_fraction=slack_time / window if window > 0 else 0.0,
                         max_snap_N=max(snaps) if snaps else None))
    n_events = sum(g["slack_events"] for g in legs)
    out = dict(max=float(ten.max()), min=float(ten.min()), legs=legs, slack_events_legs=n_events,
               slack_events_tethers=n_events * per_leg, slack_fraction=max(g["slack_fraction"] for g in legs),
               episodes=[e for e in episodes if e["start_s"] >= t_cut][:100])
    if res.events_lost:
        out["warning"] = f"{res.events_lost} slack events past the buffer were counted but not kept"
    if res.layer == "B" and out["min"] < 0:
        out["note"] = ("model B's tethers push here (tension < 0: the paper's linear tethers); layer C "
                       "(layer='C', --layer C) models slack tethers and their snap")
    return out


def spectra(res, t_cut: float | None = None, segment: float | None = None) -> dict:
    """Welch spectra over the statistics window, one-sided in omega: omega (rad/s), and S of the
    wave elevation at the reference point (m^2 s/rad; with channels) and of surge, heave
    (m^2 s/rad) and pitch (rad^2 s/rad). segment: the Welch segment, s (None: a quarter of the
    window, at most 600 s), Hann windows overlapping by half."""
    from scipy.signal import welch
    t_cut = res.default_cut() if t_cut is None else float(t_cut)
    sel = res.t >= t_cut
    if np.count_nonzero(sel) < 16:
        raise InputError(f"spectra: too few output rows after t_cut = {t_cut:g} s")
    dt = float(res.t[1] - res.t[0])
    window = float(res.t[sel][-1] - res.t[sel][0])
    if segment is not None:
        segment = check_number("segment", segment, f"> 16 output steps and <= the window ({window:g} s)",
                               lambda v: 16 * dt <= v <= window, "s")
    segment = segment or min(600.0, window / 4)
    nper = max(16, min(int(segment / dt), int(np.count_nonzero(sel))))
    series = {name: res.q[sel, i] for i, name in enumerate(DOF)}
    if res.has_channels:
        series = {"wave_elevation": res.wave_elevation[sel], **series}
    out = {}
    for name, x in series.items():
        f, Sf = welch(x, fs=1.0 / dt, nperseg=nper, detrend="constant")
        out["omega"], out[name] = 2 * np.pi * f, Sf / (2 * np.pi)
    return out


def zero_upcrossing_period(t, x):
    """The mean zero-up-crossing period of x - mean(x), s (None: fewer than two up-crossings)."""
    y = np.asarray(x) - np.mean(x)
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if len(up) < 2:
        return None
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])   # linear interpolation to the crossing
    return float((tc[-1] - tc[0]) / (len(tc) - 1))


def harmonic_amplitude(t, x, omega):
    """Amplitude of the omega component of x(t) by least squares on (1, cos, sin), same units as x
    (None without a regular wave's omega, or over less than HARMONIC_PERIODS of its periods, where
    the fit is no amplitude)."""
    if omega <= 0 or len(t) < 4 or (t[-1] - t[0]) * omega / (2 * math.pi) < HARMONIC_PERIODS:
        return None
    A = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(math.hypot(coef[1], coef[2]))
