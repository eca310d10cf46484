"""Response amplitude operators (MODEL.md section 10): linear, from the linearised model, and from
regular-wave time histories of the nonlinear model, over the paper's Figure 8 range.

Time convention q(t) = Re(Q e^(-i omega t)) with the wave crest at x = 0 at t = 0: |Q| per m
of wave amplitude (m/m, rad/m, N/m), phase = angle(Q).
"""
from __future__ import annotations

import dataclasses
import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .compiled import CompiledModel
from .contract import contract
from .errors import InputError, check_integer, check_number, shown
from .options import ModelOptions
from .linear import Linearization, damped_modes, linearize, undamped_modes
from .params import LoadCase, Platform, check_platform
from .sea import BREAKING_STEEPNESS
from .waves import component, wave_number
from .files import atomic, figure, save_figure

SIGNIFICANT_OMEGA = 0.66    # rad/s, the paper's significant wave frequency (Section 3.4)
FIGURE8_LENGTHS = (0.3 * 135, 3.0 * 135)   # m: 0.3 to 3 m wave lengths at model scale 1:135


SETTLE_ZETA = 0.01      # the least damping ratio a time-domain RAO run waits out (4 / (zeta omega) s)


def wave_frequencies_from_lengths(lengths, depth, g=9.80665):
    """omega (rad/s) of waves of the given lengths (m): omega^2 = g k tanh(k h), k = 2 pi / L."""
    lengths = _positive("lengths", lengths, "m")
    depth = check_number("depth", depth, "> 0 m", lambda v: v > 0, "m")
    k = 2 * np.pi / lengths
    return np.sqrt(g * k * np.tanh(k * depth))


MIN_OMEGA = 1e-5       # rad/s: the least frequency asked for (a week's period: the static limit's, which the tests
                       # take at 1e-4; at 1e-300 the wave number underflowed into NaN loads)
MIN_AMPLITUDE = 1e-6   # m: the least wave amplitude (below, the loads' differences are rounding: NaN at 1e-300)


def _amplitude(name, value, alternative=""):
    """A wave amplitude the drag's linearisation and the excitations take, m: from MIN_AMPLITUDE
    to 10 m (``alternative``: what else the argument may be, for the message)."""
    return check_number(name, value, f"from {MIN_AMPLITUDE:g} to 10 m{alternative}", lambda v: MIN_AMPLITUDE <= v <= 10,
                        "m")


def _positive(name, values, unit, most=1e6, least=np.finfo(float).tiny):
    """A non-empty 1-D array of finite numbers from ``least`` to ``most``, else one message naming it."""
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError, OverflowError):
        arr = None
    if arr is None or arr.ndim != 1 or not arr.size or not np.all(np.isfinite(arr)) or np.any(arr < least) or \
            np.any(arr > most):
        raise InputError(f"{name} = {shown(values)}: must be one or more finite numbers from {least:g} to {most:g} {unit}")
    return arr


def excitations(platform: Platform, omegas, amplitude: float = 1e-4, backend: str = "sympy",
                options: ModelOptions | None = None) -> np.ndarray:
    """Linear wave excitation F_hat (n x 3: N, N, N m per m of amplitude) on the body at rest at
    each of ``omegas`` (rad/s): the strips' (Morison inertia and keel pressure, drag off, no
    stretching) of the options' layer and hydrodynamics, and with potential flow the hull's
    X(omega); F(t) = Re(F_hat e^(-i omega t)); one compiled model for them all."""
    model = excitation_model(platform, options, backend)
    omegas = _positive("omegas", omegas, "rad/s", 100.0, MIN_OMEGA)
    amplitude = _amplitude("amplitude", amplitude)
    out = []
    for w in omegas:
        sea = component(amplitude, w, platform.site)
        f0 = model.wave_loads(0.0, np.zeros(6), sea)
        f1 = model.wave_loads(0.5 * math.pi / w, np.zeros(6), sea)
        out.append((f0 + 1j * f1) / amplitude)
    out = np.array(out)
    return out + model.hydro.at(omegas)[2] if model.hydro is not None else out


def excitation_model(platform: Platform, options: ModelOptions | None = None, backend: str = "sympy") -> CompiledModel:
    """The model :func:`excitations` evaluates: the platform's with its drag off (Cd 0) and the
    free surface unstretched, in still air."""
    lin_platform = check_platform(platform, "excitations").replace(hydro=dataclasses.replace(platform.hydro, cd=0.0))
    return CompiledModel(lin_platform, LoadCase(wave_height=0.0), (options or ModelOptions()).replace(stretch="none"),
                         0.0, backend)


def hull_terms(model: CompiledModel, omegas):
    """The hull's frequency-dependent terms beside the linearisation's (whose mass has A_inf):
    (A(omega) - A_inf, B(omega)), n x 3 x 3 each; zeros without potential flow."""
    omegas = np.atleast_1d(np.asarray(omegas, float))
    if model.hydro is None:
        return np.zeros((len(omegas), 3, 3)), np.zeros((len(omegas), 3, 3))
    A, B, _ = model.hydro.at(omegas)
    return A - model.hydro.A_inf, B


def impedance(lin: Linearization, w: float, dA=0.0, B=0.0):
    """-omega^2 (M + dA) + K - i omega (C + B): the linear system's at omega (rad/s)."""
    return -w ** 2 * (lin.M + dA) + lin.K - 1j * w * (lin.C + B)


def tension_gradient(platform: Platform, q) -> np.ndarray:
    """d(forward-leg tension)/dq (N/m, N/m, N/rad) at q, from the generated Jacobian (its rows are
    the legs in the order of the tension channels; leg 1 is the forward leg)."""
    model = CompiledModel(platform)
    legs = contract().leg_channels
    return model.lib.call("tensions_jacobian", q, model.p).reshape(len(legs), 3)[legs.index("tension_leg1")]


def linear_rao(lin: Linearization, platform: Platform, omegas, options: ModelOptions | None = None):
    """H(omega) = [-omega^2 (M + dA) + K - i omega (C + B)]^-1 F_hat(omega), n x 3 (m/m, m/m,
    rad/m; dA, B the hull's with potential flow: :func:`hull_terms`), and the forward-leg
    tension RAO (N/m) through the linearised tension."""
    if not isinstance(lin, Linearization):
        raise InputError(f"lin = {lin!r}: must be a tlpgen.linear.Linearization (tlpgen.linear.linearize)")
    omegas = _positive("omegas", omegas, "rad/s", 100.0, MIN_OMEGA)
    dA, B = hull_terms(CompiledModel(platform, None, options), omegas)
    H = np.array([np.linalg.solve(impedance(lin, w, a, b), f)
                  for w, a, b, f in zip(omegas, dA, B, excitations(platform, omegas, options=options))])
    return H, H @ tension_gradient(platform, lin.y[:3])


def _fixed_point(Z, loads, Q, tol, max_iter, w):
    """Z Q = loads(Q): first the relaxed iteration Q <- Q + (Z^-1 loads(Q) - Q) / 2 (enough where
    the drag's damping is small against |Z|); if it does not converge (at an undamped resonance
    Z^-1 is huge and the iteration diverges), Newton's method on the force balance R(Q) = Z Q -
    loads(Q), its Jacobian by central differences of the loads, each step halved until |R| falls."""
    start = Q
    for _ in range(max_iter):
        new = np.linalg.solve(Z, loads(Q))
        if not np.all(np.isfinite(new)):
            break
        if float(np.max(np.abs(new - Q))) <= tol * float(np.max(np.abs(new))):
            return new
        Q = 0.5 * (Q + new)
    real = lambda Q: np.r_[Q.real, Q.imag]
    cplx = lambda z: z[:3] + 1j * z[3:]
    R = lambda Q: real(Z @ Q - loads(Q))
    Q = start
    r = R(Q)
    for _ in range(max_iter):
        z = real(Q)
        h = 1e-6 * max(float(np.max(np.abs(z))), 1e-3)
        J = np.array([(R(cplx(z + h * e)) - R(cplx(z - h * e))) / (2 * h) for e in np.eye(6)]).T
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        for _ in range(30):                    # halve the step until the residual falls
            trial = cplx(z + step)
            r_trial = R(trial)
            if np.all(np.isfinite(r_trial)) and np.linalg.norm(r_trial) < np.linalg.norm(r):
                break
            step = step / 2
        else:
            break
        done = float(np.max(np.abs(trial - Q))) <= tol * float(np.max(np.abs(trial)))
        Q, r = trial, r_trial
        if done:
            return Q
    raise InputError(f"drag linearisation at omega = {w:.4f} rad/s did not converge ({max_iter} relaxed and "
                     f"{max_iter} Newton iterations): the time-domain RAO (tlpgen rao without --drag-amplitude, "
                     "rao.time_domain_rao) answers there")


def drag_linearised_rao(lin: Linearization, platform: Platform, omegas, amplitude: float, n_samples: int = 32,
                        tol: float = 1e-8, max_iter: int = 200, options: ModelOptions | None = None):
    """RAOs with the Morison drag linearised about a wave amplitude (m), by harmonic balance:
    the body moves as q(t) = Re(Q e^(-i omega t)); the compiled wave loads (relative-velocity
    drag, inertia, keel pressure at the moving body) are sampled over one period; their first
    harmonic F_1 gives Q = [-omega^2 M + K - i omega C]^-1 F_1, iterated to a fixed point.
    Returns (n x 3 complex per m of amplitude, forward-leg tension n complex)."""
    omegas = _positive("omegas", omegas, "rad/s", 100.0, MIN_OMEGA)
    amplitude = _amplitude("amplitude", amplitude)
    n_samples = check_integer("n_samples", n_samples, 8, 4096, "samples per period")
    tol = check_number("tol", tol, "> 0 and < 1 (the fixed point's relative change)", lambda v: 0 < v < 1)
    max_iter = check_integer("max_iter", max_iter, 1, 100_000, "fixed-point iterations")
    model = CompiledModel(platform, LoadCase(wave_height=0.0), options)
    dA, B = hull_terms(model, omegas)
    X = model.hydro.at(omegas)[2] if model.hydro is not None else np.zeros((len(omegas), 3))
    F_lin = excitations(platform, omegas, options=options)
    H = [None] * len(omegas)
    previous = None
    for k in np.argsort(omegas):      # in frequency order: each starts from its neighbour's answer
        w, f_lin, a, b, x = omegas[k], F_lin[k], dA[k], B[k], X[k]
        sea = component(amplitude, w, platform.site)
        Z = impedance(lin, w, a, b)
        t = np.arange(n_samples) / n_samples * 2 * math.pi / w
        phase = np.exp(-1j * w * t)

        def loads(Q):
            """The first harmonic of the loads (N, N, N m) at motion Q: the strips' sampled over a
            period, and the hull's excitation."""
            q, qd = np.real(np.outer(phase, Q)), np.real(np.outer(-1j * w * phase, Q))
            F = np.array([model.wave_loads(ti, np.concatenate([qi, qdi]), sea) for ti, qi, qdi in zip(t, q, qd)])
            return 2 / n_samples * (np.conj(phase) @ F) + x * amplitude

        H[k] = _fixed_point(Z, loads, np.linalg.solve(Z, f_lin) * amplitude if previous is None else previous,
                            tol, max_iter, w) / amplitude
        previous = H[k] * amplitude
    H = np.array(H)
    return H, H @ tension_gradient(platform, lin.y[:3])


def time_domain_rao(platform: Platform, omegas, amplitude: float = 0.05, workers: int | None = None,
                    progress: bool = False, options: ModelOptions | None = None):
    """RAOs from regular-wave runs of the nonlinear model at small amplitude, in parallel threads.

    Each run ramps the wave over twice the longest natural period, then waits two more such
    periods (and, near a resonance, four decay times 1/(zeta omega_n)) before a window of 40
    wave periods. The steady amplitude is the omega component by least squares on (1, cos, sin
    at omega, and cos, sin at the other damped natural frequencies, so that what is left of the
    free oscillation does not leak into it); ``progress``: a line per run on stderr
    (tlpgen.progress). Returns (n x 3 complex, forward-leg tension n complex)."""
    from .progress import Progress
    from .sim import simulate
    check_platform(platform, "time_domain_rao")
    if workers is not None:
        workers = check_integer("workers", workers, 1, 1024, "or None: the CPUs")
    omegas = _positive("omegas", omegas, "rad/s", 100.0, MIN_OMEGA)
    amplitude = check_number("amplitude", amplitude, ">= 0.001 and <= 10 m", lambda v: 1e-3 <= v <= 10, "m")
    _unbroken(amplitude, omegas.max(), platform.site)
    bar = Progress(len(omegas), "time-domain RAO runs", quiet=not progress)
    lin = linearize(platform, options=options)
    modes = damped_modes(lin.state_matrix(), lin.M)
    T_long = max(m["period_s"] for m in modes + undamped_modes(lin.K, lin.M))   # an overdamped mode: its undamped period

    def one(w):
        T = 2 * math.pi / w
        # a mode near w rings for 4 / (zeta omega_n); one damped less than SETTLE_ZETA (potential flow:
        # its damping, the radiation's and the drag's, is not in the linear modes' Rayleigh ratio) is
        # waited out at SETTLE_ZETA, and the fit takes the rest of its free oscillation out
        settle = 2 * T_long + sum(4 / (max(m["damping_ratio"] or 0.0, SETTLE_ZETA) * m["omega_n"]) for m in modes
                                  if abs(m["omega_d"] - w) < 0.1 * w)
        ramp = 2 * T_long
        sea = component(amplitude, w, platform.site)
        res = simulate(platform, LoadCase(wave_height=2 * amplitude, wave_period=T), None, options,
                       duration=ramp + settle + 40 * T, dt=min(0.05, T / 40), ramp=ramp, sea=sea, rtol=1e-8, atol=1e-10)
        if not res.ok:
            from .errors import SimulationError
            raise SimulationError(f"time-domain RAO at omega = {w:.4f} rad/s: {res.message}", result=res)
        sel = res.t >= ramp + settle
        t = res.t[sel]
        cols = [np.ones_like(t), np.cos(w * t), np.sin(w * t)]
        for m in modes:
            if abs(m["omega_d"] - w) > 0.02 * w:
                cols += [np.cos(m["omega_d"] * t), np.sin(m["omega_d"] * t)]
        coef, *_ = np.linalg.lstsq(np.column_stack(cols), np.column_stack([res.q[sel], res.channel("tension_leg1")[sel]]),
                                   rcond=None)
        bar.step(f"omega {w:.4f} rad/s")
        return (coef[1] + 1j * coef[2]) / amplitude
    with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as ex:
        out = np.array(list(ex.map(one, omegas)))
    bar.close()
    return out[:, :3], out[:, 3]


def _unbroken(amplitude: float, omega: float, site):
    """Refuse a regular wave of ``amplitude`` (m) at ``omega`` (rad/s) past the breaking steepness
    H / wavelength = 1/7 (tlpgen.sea.BREAKING_STEEPNESS), naming the largest amplitude there."""
    k = wave_number(omega, site.water_depth, site.g)
    most = BREAKING_STEEPNESS * math.pi / k                  # A = (1/7) wavelength / 2
    if amplitude > most:
        raise InputError(f"amplitude (--amplitude) = {amplitude:g} m: the time-domain RAO's wave at {omega:.4g} rad/s "
                         f"(wavelength {2 * math.pi / k:.3g} m) is past the breaking steepness 1/7 there: at most "
                         f"{most:.3g} m")


def frequency_grid(lin: Linearization, lo: float, hi: float, n: int = 400, spacing: str = "log"):
    """Frequencies (rad/s) for a curve through |H|: n points from lo to hi (log- or linearly
    spaced) and 41 more across each damped natural frequency inside (+-20 half-power widths),
    where the resonances are narrow."""
    lo = check_number("lo", lo, "> 0 rad/s", lambda v: v > 0, "rad/s")
    hi = check_number("hi", hi, f"> lo ({lo:g} rad/s) and <= 100 rad/s", lambda v: lo < v <= 100, "rad/s")
    n = check_integer("n", n, 2, 100_000, "frequencies")
    if spacing not in ("log", "linear"):
        raise InputError(f"spacing = {shown(spacing)}: must be 'log' or 'linear'")
    w = [np.geomspace(lo, hi, n) if spacing == "log" else np.linspace(lo, hi, n)]
    for m in damped_modes(lin.state_matrix(), lin.M):
        dense = m["omega_d"] * (1 + max(m["damping_ratio"], 1e-3) * np.linspace(-20, 20, 41))
        w.append(dense[(dense > lo) & (dense < hi)])
    return np.unique(np.concatenate(w))


def rao_table(platform: Platform, n: int = 30, amplitude: float = 0.05, time_domain: bool = True, progress: bool = False,
              drag_amplitude: float | None = None, n_dense: int = 400, options: ModelOptions | None = None):
    """Linear and time-domain RAOs at n frequencies over Figure 8's wave lengths plus the
    natural frequencies (and, with ``drag_amplitude``, RAOs with the drag linearised about that
    wave amplitude), and the linear RAOs on a dense grid (:func:`frequency_grid`, for the
    curve), of the options' layer and hydrodynamics (default layer B). Returns a dict of arrays."""
    n = check_integer("n", n, 2, 2000, "frequencies")
    n_dense = check_integer("n_dense", n_dense, 2, 100_000, "frequencies of the curve")
    if drag_amplitude is not None:      # before the work, in this argument's name
        drag_amplitude = _amplitude("drag_amplitude", drag_amplitude, " (or None)")
    lin = linearize(platform, options=options)
    from .linear import natural_modes
    nat = [m["omega"] for m in natural_modes(lin, CompiledModel(platform, None, options).hydro)]
    lengths = np.geomspace(*FIGURE8_LENGTHS, n)
    omegas = np.sort(np.concatenate([wave_frequencies_from_lengths(lengths, platform.site.water_depth), nat]))
    H, HT = linear_rao(lin, platform, omegas, options)
    dense = frequency_grid(lin, omegas[0], omegas[-1], n_dense)
    Hd, HTd = linear_rao(lin, platform, dense, options)
    table = {"omega": omegas, "linear": H, "linear_tension": HT, "natural_omegas": np.array(nat),
             "dense_omega": dense, "linear_dense": Hd, "linear_dense_tension": HTd}
    if drag_amplitude is not None:
        table["drag_linearised"], table["drag_linearised_tension"] = drag_linearised_rao(
            lin, platform, omegas, drag_amplitude, options=options)
    if time_domain:
        table["time_domain"], table["time_domain_tension"] = time_domain_rao(platform, omegas, amplitude,
                                                                             progress=progress, options=options)
    return table


def write_csv(table, path, dense: bool = False):
    """One row per frequency: magnitudes (m/m, deg/m, kN/m) and phases (deg), linear and
    time-domain; ``dense``: the linear RAOs on the dense grid."""
    omega = table["dense_omega"] if dense else table["omega"]
    names = ["omega_rad_s", "period_s"]
    cols = [omega, 2 * np.pi / omega]
    for src in (("linear_dense",) if dense else ("linear", "drag_linearised", "time_domain")):
        if src not in table:
            continue
        H, HT = table[src], table[f"{src}_tension"]
        for i, (dof, scale, unit) in enumerate((("surge", 1, "m_per_m"), ("heave", 1, "m_per_m"),
                                                ("pitch", 180 / np.pi, "deg_per_m"))):
            names += [f"{src}_{dof}_{unit}", f"{src}_{dof}_phase_deg"]
            cols += [np.abs(H[:, i]) * scale, np.degrees(np.angle(H[:, i]))]
        names += [f"{src}_tension_kN_per_m", f"{src}_tension_phase_deg"]
        cols += [np.abs(HT) / 1e3, np.degrees(np.angle(HT))]
    with atomic(path) as fh:
        fh.write((",".join(names) + "\n").encode())
        np.savetxt(fh, np.column_stack(cols), fmt="%.8e", delimiter=",")
    return path


def plot(table, path, title):
    """PNG of |RAO| of surge, heave, pitch and forward-leg tension: linear curve, time-domain marks."""
    w, wd = table["omega"], table["dense_omega"]
    fig, axes = figure(2, 2, figsize=(10, 7), sharex=True)
    specs = [("surge (m/m)", 0, 1), ("heave (m/m)", 1, 1), ("pitch (deg/m)", 2, 180 / np.pi), ("tension (kN/m)", None, 1e-3)]
    for ax, (label, i, scale) in zip(axes.ravel(), specs):
        lin = table["linear_dense"][:, i] if i is not None else table["linear_dense_tension"]
        ax.semilogy(wd, np.abs(lin) * scale, "-", lw=1, label=f"linear ({len(wd)} frequencies)")
        if "drag_linearised" in table:
            dl = table["drag_linearised"][:, i] if i is not None else table["drag_linearised_tension"]
            ax.semilogy(w, np.abs(dl) * scale, "x", ms=4, label="drag linearised (at these frequencies)")
        if "time_domain" in table:
            td = table["time_domain"][:, i] if i is not None else table["time_domain_tension"]
            ax.semilogy(w, np.abs(td) * scale, "o", ms=3, label="time domain")
        ax.axvline(SIGNIFICANT_OMEGA, color="k", ls=":", lw=1)
        for wn in table["natural_omegas"]:
            ax.axvline(wn, color="grey", ls="--", lw=0.6)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
    axes[0, 0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("wave frequency (rad/s)")
    fig.suptitle(f"{title}\n(dotted: 0.66 rad/s, the paper's significant frequency; dashed: natural frequencies)",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    return path
