"""The linear frequency-domain answer for a sea state (MODEL.md section 10.1): RAFT's view of the
platform, beside the time domain's.

The response spectrum of DOF i is |H_i(omega)|^2 S(omega), H = [-omega^2 M + K - i omega (C +
C_d)]^-1 (F(omega) + F_d(omega)): M, K, C the linearised model at the still-water equilibrium
(tlpgen.linear), F the linear wave excitation at rest (Morison inertia and keel pressure,
tlpgen.rao.excitations), and the drag linearised for the sea state stochastically, as RAFT does:
on every line strip j and in each in-plane direction d normal to its member, the drag
(1/2) rho Cd D |v| v per length becomes B_jd v with B_jd = (1/2) rho Cd D w_j sqrt(8/pi) sigma_jd,
sigma_jd the standard deviation of the relative normal velocity there (the Gaussian closure
E[|v| v] = sqrt(8/pi) sigma v). That gives the damping C_d = sum B J J^T and the excitation
F_d = sum B J u_hat (J the strip's generalised-force row, u_hat the wave velocity per m of
amplitude); sigma_jd depends on the response, so the two are iterated to a fixed point.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from .compiled import CompiledModel
from .contract import manifest
from .errors import InputError, check_integer, check_number, shown
from .kinematics import airy_profiles, phasor
from .linear import linearize, modal_damping, natural_modes, undamped_modes
from .params import LoadCase, Platform, check_platform
from .rao import excitations, frequency_grid, hull_terms, impedance
from .sea import SeaState
from .waves import wave_numbers

GAUSSIAN_DRAG = math.sqrt(8 / math.pi)   # E[|v| v] / (sigma v) for a zero-mean Gaussian v
N, MIN_N, MAX_N = 400, 20, 100_000   # the linear answer's frequencies over the cut-offs: default, least, most
GRID_TOL = 0.05   # assumption: the half grid's sigmas may differ by 5 % (the grid's own error, 2nd order, ~1/3 of it)
VARIANCE_TOL = 0.05   # assumption: the grid may hold the sea's variance between the cut-offs to within 5 %


def cutoffs(sea: SeaState) -> tuple:
    """The sea's band, rad/s: its low and high cut-offs (default 0.05 and 3.5; at least 1e-3)."""
    return max(getattr(sea, "low_cutoff", 0.05), 1e-3), getattr(sea, "high_cutoff", 3.5)


def frequencies(sea: SeaState, lin, n: int = N):
    """The integration grid (rad/s): n points over the sea's cut-offs, linearly spaced, refined
    across each damped natural frequency inside them (tlpgen.rao.frequency_grid)."""
    return frequency_grid(lin, *cutoffs(sea), n, spacing="linear")


def check_grid(omegas, sea: SeaState):
    """A given frequency grid checked: at least 20 finite frequencies (rad/s), increasing, over
    the sea's cut-offs (the grid of a design held for another: :func:`frequencies`)."""
    try:
        w = np.asarray(omegas, dtype=float)
    except (TypeError, ValueError):
        raise InputError("omegas: must be frequencies, rad/s (a design's own: spectral(...)['omega'])") from None
    if w.ndim != 1 or w.size < 20 or not np.all(np.isfinite(w)) or not np.all(np.diff(w) > 0) or w[0] <= 0:
        raise InputError("omegas: must be 20 or more finite frequencies > 0 rad/s, increasing (a design's own: "
                         "spectral(...)['omega'])")
    lo, hi = cutoffs(sea)
    if w[0] > lo * (1 + 1e-9) or w[-1] < hi * (1 - 1e-9):
        raise InputError(f"omegas: {w[0]:.4g} to {w[-1]:.4g} rad/s does not cover the sea's cut-offs {lo:.4g} to "
                         f"{hi:.4g} rad/s: part of its energy would be left out")
    return w


def drag_strips(platform: Platform):
    """The line strips at rest (:func:`line_strips` of the platform's body points)."""
    model = CompiledModel(platform)
    names = manifest()["body_fields"]
    body = dict(zip(names, model.lib.call("body_points", model.p).reshape(len(names), -1)))
    return line_strips(body, dict(zip(model.lib.parameter_names, model.p)), platform.draft)


def line_strips(body: dict, P: dict, lw):
    """The line strips from the generated body points (``body``: their fields by name), the
    model's parameters by name and the wetted length lw (m): x and z about G (m), their in-plane
    normal projections P_xx, P_zz (the member's axis e: 1 - e_x^2 and 1 - e_z^2), and the drag
    per unit velocity's prefactor (1/2) rho Cd D w (N s/m, without sqrt(8/pi) sigma). Arithmetic
    alone, so that complex inputs carry a derivative (tlpgen.spectral_gradients's complex step)."""
    line = slice(0, manifest()["strips"]["n_line"])
    zeta = body["zeta0"][line] + body["zeta_lw"][line] * lw
    weight = body["w0"][line] + body["w_lw"][line] * lw
    ex, ez = body["ax_a"][line], body["ax_c"][line]
    return dict(x=body["xi"][line], z=zeta, pxx=1 - ex ** 2, pzz=1 - ez ** 2,
                b=0.5 * P["rho_w"] * P["Cd"] * body["diameter"][line] * weight, z_G=P["z_G"])


def spectral_response(platform: Platform, sea: SeaState, drag: bool = True, n: int = N, tol: float = 1e-4,
                      max_iter: int = 100, options=None, omegas=None) -> dict:
    """The linear response to ``sea`` (its target spectrum): omega (rad/s), S (m^2 s/rad), H
    (n x 3 per m), the response spectra (m^2 s/rad, rad^2 s/rad), sigma per DOF (m, m, rad), the
    legs' tension sigma (N; tension_rao N/m, through the tensions' tangent at the equilibrium)
    the drag linearisation's iterations and strip damping (Bx, Bz, N s/m), grid_error (the
    quadrature's error estimate, :func:`grid_error`: above GRID_TOL a warning) and variance_share
    (:func:`variance_share`: off 1 by more than VARIANCE_TOL a warning); ``drag=False``:
    the plain linear RAOs. ``options``: the layer and hydrodynamics (default layer B; with
    potential flow the hull's A(omega), B(omega) and X(omega), tlpgen.rao.hull_terms).
    ``omegas``: the integration grid (rad/s; default :func:`frequencies` of n points), given to
    hold it fixed while the design changes (tlpgen.gradients.spectral)."""
    check_platform(platform, "spectral")
    n = check_integer("n", n, MIN_N, MAX_N, "frequencies")
    max_iter = check_integer("max_iter", max_iter, 1, 100_000, "fixed-point iterations of the drag linearisation")
    tol = check_number("tol", tol, "> 0 and < 1", lambda v: 0 < v < 1)
    if not isinstance(drag, (bool, np.bool_)):
        raise InputError(f"spectral: drag = {shown(drag)}: must be True (the drag linearised stochastically) or False")
    if not isinstance(sea, SeaState):
        raise InputError(f"spectral: sea = {shown(sea)}: needs a sea with a spectrum (a JONSWAP, a user spectrum or a "
                         "wave record)")
    sea.check(platform.site)         # its steepness, and its energy between the cut-offs (a record: a wave in it)
    if sea.spectrum(np.ones(1)) is None:
        raise InputError(f"spectral: sea = {sea.describe()}: needs a sea with a spectrum (a JONSWAP, a user spectrum "
                         "or a wave record)")
    system = drag_system(platform, sea, omegas, n, options)
    zero = np.zeros_like(system["strips"]["x"])
    H, Bx, Bz, history = fixed_point(system, zero, zero, drag, tol, max_iter)
    extra = resonance_points(system, Bx, Bz) if omegas is None else []
    if len(extra):                   # the default grid, refined across the resonances as damped at the fixed point
        system = drag_system(platform, sea, np.union1d(system["omega"], extra), n, options)
        H, Bx, Bz, more = fixed_point(system, Bx, Bz, drag, tol, max_iter)
        history += more
    check_damped(system, Bx, Bz, drag)
    S, dw = system["S"], system["dw"]
    out = dict(omega=system["omega"], S=S, H=H, response=np.abs(H) ** 2 * S[:, None], **sigmas(system, H),
               iterations=len(history), drag=drag, Bx=Bx, Bz=Bz, sigma_eta=float(math.sqrt(np.sum(S * dw))),
               linearisation=system["lin"], system=system)
    out["variance_share"] = variance_share(sea, S, dw)
    if abs(out["variance_share"] - 1) > VARIANCE_TOL:
        warnings.warn(f"spectral: the frequency grid holds {out['variance_share']:.3g} of {sea.describe()}'s variance "
                      f"between its cut-offs (sigma_eta {out['sigma_eta']:.4g} m of "
                      f"{out['sigma_eta'] / math.sqrt(out['variance_share']):.4g} m): its spectrum varies faster than "
                      "the grid resolves (a wave record's is its lines); more points (n, --n), or a smooth spectrum",
                      stacklevel=2)
    out["grid_error"], worst = grid_error(system, H, out)
    if out["grid_error"] > GRID_TOL:
        w = system["omega"]
        warnings.warn(f"spectral: the frequency grid ({len(w)} points from {w[0]:.4g} to {w[-1]:.4g} rad/s) does not "
                      f"resolve the response: {worst} summed over every other point differs by {100 * out['grid_error']:.3g} % "
                      f"(more than {100 * GRID_TOL:g} %): a resonance, or the sea's spectrum, narrower than its spacing; "
                      "more points (n, --n)", stacklevel=2)
    return out


def fixed_point(system: dict, Bx, Bz, drag: bool, tol: float, max_iter: int) -> tuple:
    """The stochastic drag linearisation from the strip damping Bx, Bz (N s/m): B = G(B) by halved
    steps until the largest change is below tol of the largest B. Returns (H, Bx, Bz, the changes)."""
    history = []
    for _ in range(max_iter if drag else 1):
        H = solve(system, Bx, Bz)
        if not drag:
            break
        Bx_new, Bz_new = strip_damping(system, H)
        change = max(np.max(np.abs(Bx_new - Bx)), np.max(np.abs(Bz_new - Bz))) / max(np.max(Bx_new), np.max(Bz_new), 1e-30)
        history.append(change)
        Bx, Bz = 0.5 * (Bx + Bx_new), 0.5 * (Bz + Bz_new)
        if change < tol:
            break
    else:
        raise InputError(f"spectral: the stochastic drag linearisation did not converge in {max_iter} iterations")
    return H, Bx, Bz, history


ZETA_MIN = 1e-6   # of critical: a mode damped less has none but rounding (model1's heave with potential flow, past
                  # its BEM table, 6e-5 from the linearised drag alone)


def resonances(system: dict, Bx, Bz) -> list:
    """(mode, omega rad/s, zeta) of each natural mode inside the grid (tlpgen.linear.natural_modes:
    with potential flow where omega^2 (M + A(omega)) meets K), zeta = phi^T (C + B(omega) + C_d)
    phi / (2 omega phi^T M(omega) phi) with the structural, the hull's radiation and the linearised
    drag damping."""
    lin, w, hydro = system["lin"], system["omega"], system["hydro"]
    Cd = drag_damping(system, Bx, Bz)
    out = []
    for mode in natural_modes(lin, hydro):
        wn = mode["omega"]
        if not w[0] <= wn <= w[-1]:
            continue                  # outside the sea's band: the sea does not drive it
        dA, B = 0.0, 0.0
        if hydro is not None:         # the hull's A(omega) - A_inf and B(omega), one lookup
            A, Bw, _ = hydro.at([wn])
            dA, B = A[0] - hydro.A_inf, Bw[0]
        out.append((mode, wn, modal_damping(mode["shape"], wn, lin.C + B + Cd, lin.M + dA)))
    return out


def resonance_points(system: dict, Bx, Bz) -> np.ndarray:
    """Frequencies (rad/s) to add to a grid whose spacing is wider than half a resonance's
    half-power width 2 zeta omega (:func:`resonances`): 41 across +-20 of those halves, as
    tlpgen.rao.frequency_grid refines with the linearisation's own damping (which, with potential
    flow, has neither the radiation nor the drag)."""
    w, extra = system["omega"], []
    for _, wn, zeta in resonances(system, Bx, Bz):
        z = max(zeta, ZETA_MIN)
        k = int(np.clip(np.searchsorted(w, wn), 1, len(w) - 1))
        if w[k] - w[k - 1] > z * wn:
            dense = wn * (1 + z * np.linspace(-20, 20, 41))
            extra.append(dense[(dense > w[0]) & (dense < w[-1])])
    return np.concatenate(extra) if extra else np.zeros(0)


def check_damped(system: dict, Bx, Bz, drag: bool = True):
    """Refuse a mode inside the grid damped below ZETA_MIN (:func:`resonances`): its linear
    response grows without bound at resonance, and the sigmas would be whatever the grid's points
    next to it give."""
    for mode, _, zeta in resonances(system, Bx, Bz):
        if zeta < ZETA_MIN:
            raise InputError(f"spectral: the {mode['name']} mode ({mode['period_s']:.4g} s) is damped {zeta:.3g} of "
                             f"critical (structural, radiation and drag; below {ZETA_MIN:g}): its linear response "
                             "is unbounded at resonance; give it damping (damping_zeta, --damping-zeta)"
                             + ("" if drag else ", or the drag (without --no-drag)"))


def drag_damping(system: dict, Bx, Bz) -> np.ndarray:
    """The strips' linearised drag damping C_d = sum B J J^T (3 x 3) for the strip damping Bx, Bz."""
    Jx, Jz = system["Jx"], system["Jz"]
    return (Jx.T * Bx) @ Jx + (Jz.T * Bz) @ Jz


def sigmas(system: dict, H) -> dict:
    """sigma per DOF (m, m, rad) of the response H (n x 3 per m), the legs' tension RAO (n x
    legs, N/m) through the tension tangent at the equilibrium, and their sigma (N)."""
    w = (system["S"] * system["dw"])[:, None]
    tension_rao = H @ system["tension_q"].T
    return dict(sigma=np.sqrt(np.sum(np.abs(H) ** 2 * w, 0)), tension_rao=tension_rao,
                tension_sigma=np.sqrt(np.sum(np.abs(tension_rao) ** 2 * w, 0)))


def variance_share(sea: SeaState, S, dw) -> float:
    """The variance the grid's quadrature holds (sum S dw) over the sea's own between its
    cut-offs (tlpgen.sea.SeaState.variance: a wave record's Fourier lines, a spectrum's integral)."""
    target = sea.variance(*cutoffs(sea))
    return float(np.sum(S * dw)) / target if target > 0 else 1.0


def grid_error(system: dict, H, full: dict) -> tuple:
    """The quadrature's error estimate: the largest relative change of the sigmas (per DOF and
    per leg's tension) when the response H (n x 3 per m) is summed over every other point of
    the grid (its ends kept), and what changes most. The grid's own error is about a third of it
    where the response is resolved (second-order weights, np.gradient: the half grid's error four
    times the grid's)."""
    n = len(system["omega"])
    half = np.unique(np.r_[0:n:2, n - 1])
    sub = dict(system, omega=system["omega"][half], S=system["S"][half], dw=np.gradient(system["omega"][half]))
    coarse = sigmas(sub, H[half])
    names = [f"the {d} sigma" for d in ("surge", "heave", "pitch")] + \
            [f"leg {j + 1}'s tension sigma" for j in range(len(full["tension_sigma"]))]
    fine = np.concatenate([full["sigma"], full["tension_sigma"]])
    rough = np.concatenate([coarse["sigma"], coarse["tension_sigma"]])
    change = np.where(fine > 0, np.abs(rough - fine) / np.where(fine > 0, fine, 1.0), 0.0)
    k = int(np.argmax(change))
    return float(change[k]), names[k]


def drag_system(platform: Platform, sea: SeaState, omegas=None, n: int = N, options=None) -> dict:
    """What the drag linearisation's fixed point reads, at the still-water equilibrium: the
    linearisation (lin), the grid omega (rad/s) with its spectrum S and weights dw, the
    excitation F (n x 3 per m), the hull's dA, B (n x 3 x 3), the line strips (drag_strips), the
    wave velocities per m of amplitude there u_hat, w_hat (n x strips, m/s), their rows Jx, Jz
    (strips x 3: a force along x or z -> (F_x, F_z, M_y)) and the legs' tension tangent
    tension_q (legs x 3, N/m, N/rad)."""
    lin = linearize(platform, options=options)
    omegas = frequencies(sea, lin, n) if omegas is None else check_grid(omegas, sea)
    S = np.asarray(sea.spectrum(omegas), float)
    if not np.any(S > 0):
        raise InputError(f"spectral: {sea.describe()}: its spectrum is zero at every frequency of the grid "
                         f"({len(omegas)} from {omegas[0]:.4g} to {omegas[-1]:.4g} rad/s; a spectrum narrower than "
                         "their spacing falls between them)")
    model = CompiledModel(platform, None, options)
    dA, B_hull = hull_terms(model, omegas)
    st = drag_strips(platform)
    k = wave_numbers(omegas, platform.site.water_depth, platform.site.g)
    zg = st["z"] + st["z_G"]                                    # strip depth z (m, SWL 0)
    profiles = airy_profiles(k, np.minimum(zg, 0.0), platform.site.water_depth)
    phase = np.exp(1j * np.outer(k, st["x"]))
    unit = np.column_stack([np.ones_like(omegas), omegas, k, np.zeros_like(omegas), np.ones_like(omegas),
                            np.zeros_like(omegas)])        # a component of unit amplitude at each omega

    def hat(name):
        """Re(hat e^(-i w t)) of a field per m of amplitude at the strips (tlpgen.airy's, the model's),
        and its derivatives along the strip's x and z (m^-1)."""
        prof, G = phasor(name, unit, 0.0)
        value, d_z = G[:, None] * profiles[prof][0] * phase, G[:, None] * profiles[prof][1] * phase
        return value, 1j * k[:, None] * value, np.where(zg <= 0.0, d_z, 0.0)
    (u_hat, u_x, u_z), (w_hat, w_x, w_z) = hat("ku"), hat("kw")
    one, nil = np.ones_like(st["x"]), np.zeros_like(st["x"])
    legs = model.lib.call("tensions_jacobian", lin.y[:3], model.p).reshape(-1, 3)
    return dict(lin=lin, omega=omegas, S=S, dw=np.gradient(omegas), F=excitations(platform, omegas, options=options),
                dA=dA, B_hull=B_hull, hydro=model.hydro, strips=st, u_hat=u_hat, w_hat=w_hat, u_x=u_x, u_z=u_z, w_x=w_x, w_z=w_z,
                Jx=np.stack([one, nil, st["z"]], 1), Jz=np.stack([nil, one, -st["x"]], 1), tension_q=legs)


def impedances(system: dict, Bx, Bz) -> np.ndarray:
    """Z(omega) (n x 3 x 3) with the strips' linearised drag damping (:func:`drag_damping`)."""
    return impedance(system["lin"], system["omega"][:, None, None], system["dA"],
                     system["B_hull"] + drag_damping(system, Bx, Bz))


def solve(system: dict, Bx, Bz) -> np.ndarray:
    """H (n x 3 per m) = Z^-1 (F + F_d) for the strip damping Bx, Bz (N s/m each strip):
    F_d = sum B J u_hat, the drag's excitation."""
    st = system["strips"]
    Fd = (system["u_hat"] * (Bx * st["pxx"])) @ system["Jx"] + (system["w_hat"] * (Bz * st["pzz"])) @ system["Jz"]
    return np.linalg.solve(impedances(system, Bx, Bz), (system["F"] + Fd)[..., None])[..., 0]


def body_velocities(system: dict, H):
    """The body's velocity per m of amplitude at the line strips (n x strips, m/s): along x and z."""
    st, w = system["strips"], system["omega"][:, None]
    return -1j * w * (H[:, [0]] + H[:, [2]] * st["z"]), -1j * w * (H[:, [1]] - H[:, [2]] * st["x"])


def relative_velocities(system: dict, H):
    """The relative normal velocities per m of amplitude at the line strips (n x strips, m/s):
    the wave's minus the body's, each projected normal to its member (P_xx, P_zz)."""
    st = system["strips"]
    vx, vz = body_velocities(system, H)
    return st["pxx"] * (system["u_hat"] - vx), st["pzz"] * (system["w_hat"] - vz)


def strip_sigmas(system: dict, H):
    """The standard deviations of the relative normal velocities at the line strips (m/s, along
    x and z) that the response H gives."""
    weight = (system["S"] * system["dw"])[:, None]
    return tuple(np.sqrt(np.sum(np.abs(e) ** 2 * weight, 0)) for e in relative_velocities(system, H))


def strip_damping(system: dict, H):
    """The damping per strip (Bx, Bz, N s/m) that the response H gives: B = (1/2) rho Cd D w
    sqrt(8/pi) sigma, sigma the standard deviation of the relative normal velocity."""
    b = system["strips"]["b"] * GAUSSIAN_DRAG
    return tuple(b * s for s in strip_sigmas(system, H))


def wave_band(sea: SeaState, lin_result: dict):
    """The wave-frequency band (rad/s) the comparison uses (``lin_result``: spectral_response's):
    the sea's cut-offs, from above 1.5 times the surge (undamped) natural frequency, so that the slow drift
    at the surge resonance (driven by the time domain's second-order forces, which linear theory
    lacks) is left out of it."""
    lin = lin_result["linearisation"]
    surge = [m["omega"] for m in undamped_modes(lin.K, lin.M) if m["name"] == "surge"][0]   # (an overdamped one too)
    return max(cutoffs(sea)[0], 1.5 * surge), getattr(sea, "high_cutoff", float(lin_result["omega"][-1]))


def band_sigma(omega, spectrum, band):
    """sqrt of the integral of a one-sided spectrum (rows: omega) over band = (lo, hi)."""
    omega = np.asarray(omega)
    sel = (omega >= band[0]) & (omega <= band[1])
    dw = np.gradient(omega)
    return np.sqrt(np.sum(np.asarray(spectrum)[sel] * dw[sel, None] if np.ndim(spectrum) > 1 else
                          np.asarray(spectrum)[sel] * dw[sel], axis=0))


MIN_COMPARE_DURATION = 300.0   # s: the statistics start after about 100 s, the spectra need many wave periods after
COMPARE_DURATION = (f"0 (no time-domain run) or >= {MIN_COMPARE_DURATION:g} s (the statistics start after about 100 s "
                    "and the spectra need a window of many wave periods)")


def compare(platform: Platform, sea: SeaState, duration: float = 3600.0, drag: bool = True, options=None,
            n: int = N) -> dict:
    """sigma per DOF of the linear answer (its grid of n frequencies, :func:`spectral_response`)
    and of a seeded time-domain run of ``duration`` s (0: none), of the options' layer and
    hydrodynamics: over all frequencies and over the wave band (:func:`wave_band`)."""
    from .sim import simulate
    duration = check_number("duration", duration, COMPARE_DURATION, lambda v: v == 0 or v >= MIN_COMPARE_DURATION, "s")
    lin = spectral_response(platform, sea, drag=drag, options=options, n=n)
    band = wave_band(sea, lin)
    if not band[0] < band[1]:
        raise InputError(f"spectral: {platform.name}'s surge resonance puts the wave band's start at {band[0]:.4g} "
                         f"rad/s (1.5 times its frequency), above the sea's high cut-off {band[1]:g} rad/s: this "
                         "platform's surge is not a slow drift (check its tendons)")
    out = dict(linear=lin, band=band, sigma_linear=lin["sigma"], sigma_linear_band=band_sigma(lin["omega"], lin["response"], band))
    if duration > 0:
        res = simulate(platform, LoadCase(wave_height=0.0, sea=sea), None, options, duration=duration).check()
        sp = res.spectra()
        s = res.summary()
        out.update(result=res, sigma_time=np.array([s[n]["std"] for n in ("surge", "heave", "pitch")]),
                   sigma_time_band=np.array([band_sigma(sp["omega"], sp[n], band) for n in ("surge", "heave", "pitch")]),
                   sigma_eta_time=s["wave_elevation"]["std"], t_cut=s["t_cut_s"])
    return out
