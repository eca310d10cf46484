"""Exact design gradients of the spectral answer (MODEL.md section 10.3): the standard deviations
of surge, heave and pitch (m, m, rad) and of the legs' tensions (N), and the tendons' mean minus
k sigma tension (N), in a sea state, with their derivatives with respect to platform fields.

The answer is :func:`tlpgen.spectral.spectral_response`'s on a fixed frequency grid (the base
design's: the grid's own refinement around the natural frequencies is quadrature, not the
design), with the stochastic drag linearisation's fixed point converged and then polished by
Newton's method. Its pieces are differentiated exactly and chained in forward mode, every field
at once: the linearisation M, K at the equilibrium and its move (tlpgen.gradients.at_rest), the
Rayleigh damping (generated ``damping_p``), the wave excitation per frequency (``wave_loads_jvp``:
one component's loads along a field's tangent; the MacCamy-Fuchs factor's radius derivative from
H1''), the line strips' geometry (``body_points_jvp``), the wave velocities there (their x and z
derivatives, exact), and the tensions' tangent (``tensions_jacobian_jvp``). The fixed point
B = G(B, x) of the strips' drag damping moves by the implicit function theorem, dB = (I -
G_B)^-1 G_x dx, G_B from the same tangent map along each strip's damping.

Left out of the derivative (not of the value): the damping at rest of the drag's regularisation
(|v| as sqrt(v.v + eps^2), eps = 1e-6 m/s, derivation/model.py DRAG_EPS), 3e-6 of the Rayleigh
damping in surge and 3e-7 in pitch (tests/test_spectral_gradients.py bounds it below 1e-5).
Layer C with Morison, MacCamy-Fuchs or potential-flow hydrodynamics; potential flow's A(omega),
B(omega), X(omega) come from a BEM solve CasADi cannot differentiate: their derivatives are central
differences of solves at the perturbed hull (tlpgen.hydro.sensitivity, MODEL.md section 10.5)."""
from __future__ import annotations

import numpy as np

from .compiled import CompiledModel
from .dual import field_scales, value_and_tangent
from .errors import InputError, check_number
from .gradients import (MORISON_C, Seeded, at_rest, check_fields, check_pair, largest, parameter_tangents,
                        relative_entries, richardson, weights)
from .options import ModelOptions
from .params import Platform
from .rao import excitation_model
from .spectral import GAUSSIAN_DRAG, body_velocities, impedances, line_strips, relative_velocities, sigmas, \
    solve, spectral_response, strip_damping, strip_sigmas
from .verdict.measures import tendon_weight
from .waves import maccamy_fuchs_radius_derivative, model_components, wave_numbers

K_SIGMA = 3.0          # the tendons' characteristic low tension: mean - K_SIGMA sigma (assumption: a 3-sigma level)
FIXED_POINT_TOL = 1e-8  # the relaxation's relative change before Newton's polish
NEWTON_STEPS = 4        # at most, after it; each squares the relaxation's error
NEWTON_TOL = 1e-13      # the fixed point's residual |B - G(B)|, relative to max |B|
EXCITATION_AMPLITUDE = 1e-4  # m: tlpgen.rao.excitations's
COMPLEX_STEP = 1e-20    # the strips' complex step: f(x + i h dx) = f + i h df + O(h^2), no subtraction
KEYS = ("sigma", "tension_sigma", "tension_mean", "tension_low")   # the answer's values with a gradient d_<key>


def spectral(platform: Platform, sea, fields=(), options: ModelOptions | None = None, k_sigma: float = K_SIGMA,
             omegas=None, n: int = 400, backend: str = "sympy") -> dict:
    """The spectral answer of layer C (Morison, MacCamy-Fuchs or potential flow) in ``sea`` and its derivatives
    along ``fields`` (tlpgen.gradients.FIELDS): sigma (m, m, rad), tension_sigma (N per leg),
    tension_mean (N per leg, the top's at the equilibrium), tension_low (N per leg: the bottom's,
    where design-check judges slack, mean - k_sigma sigma: top mean - w_t L_u - k_sigma sigma, the
    tendon's submerged weight hanging below the fairlead), the natural periods (s), each with
    d_<name> (rows: the quantity, columns: the fields), on the grid
    ``omegas`` (rad/s; default the design's own, :func:`tlpgen.spectral.frequencies` of n points).
    ``backend``: the generated derivatives' and the state at rest's ("sympy" or "casadi")."""
    options = options or MORISON_C
    fields = check_fields(platform, fields, optional=True)
    if not isinstance(options, ModelOptions) or options.layer != "C":
        raise InputError("spectral gradients: layer C (the engineering model), with hydro = morison, mcf or potential")
    k_sigma = check_number("k_sigma", k_sigma, "from 0 to 10 (sigmas below the mean)", lambda v: 0 <= v <= 10)
    first = spectral_response(platform, sea, n=n, tol=FIXED_POINT_TOL, max_iter=1000, options=options, omegas=omegas)
    system = first["system"]
    rest = at_rest(platform, fields, options, backend)
    B = np.concatenate([first["Bx"], first["Bz"]])
    J = len(first["Bx"])
    for _ in range(NEWTON_STEPS + 1):                # B = G(B): Newton on B - G(B) with the tangent map's G_B
        H = solve(system, B[:J], B[J:])
        residual = B - np.concatenate(strip_damping(system, H))
        if np.max(np.abs(residual)) <= NEWTON_TOL * np.max(np.abs(B)):
            break
        B = B - np.linalg.solve(np.eye(2 * J) - _damping_directions(system, H, B)[1], residual)
    else:
        raise InputError(f"spectral gradients: Newton's polish of the drag linearisation left a relative residual of "
                         f"{np.max(np.abs(residual)) / np.max(np.abs(B)):.2g} after {NEWTON_STEPS} steps")
    weight = value_and_tangent(tendon_weight(Seeded.along(platform, fields)), len(fields))
    out = _values(system, H, rest, k_sigma, weight[0])
    out.update(omega=system["omega"], fields=fields, Bx=B[:J], Bz=B[J:], periods=rest["periods"],
               fixed_point_residual=float(np.max(np.abs(residual)) / max(np.max(np.abs(B)), 1e-30)),
               equilibrium=rest["equilibrium"], rest=rest)
    if not fields:
        return out
    d = _field_tangents(platform, system, rest, fields, options, backend)
    dH_x, dB_x = _tangent(system, H, B, d, len(fields))
    dH_B, G_B = _damping_directions(system, H, B)
    dB = np.linalg.solve(np.eye(2 * J) - G_B, dB_x)                   # the implicit function theorem
    dH = dH_x + np.einsum("nea,ek->nka", dH_B, dB)
    out.update(_derivatives(system, H, dH, d["tension_q"], rest, out, k_sigma, weight[1]),
               field_values=rest["field_values"], d_periods=rest["d_periods"])
    return out


def _values(system, H, rest, k_sigma, weight) -> dict:
    s = sigmas(system, H)
    return dict(sigma=s["sigma"], tension_sigma=s["tension_sigma"], tension_rao=s["tension_rao"],
                tension_mean=rest["tension"], tension_low=rest["tension"] - weight - k_sigma * s["tension_sigma"])


def _derivatives(system, H, dH, dg, rest, values, k_sigma, d_weight) -> dict:
    """d sigma (3 x n), d tension_sigma, d tension_mean, d tension_low (legs x n) from dH (n_omega
    x n x 3) and the tension tangent's dg (legs x 3 x n): d sigma = sum Re(conj(X) dX) S dw / sigma
    (0 where sigma is: a response that is not excited stays so to first order)."""
    w = (system["S"] * system["dw"])[:, None]
    per = lambda s: np.where(s > 0, s, np.inf)[:, None]
    d_sigma = np.sum(np.real(H.conj()[:, None, :] * dH) * w[:, :, None], 0).T / per(values["sigma"])
    T = values["tension_rao"]
    dT = np.einsum("nka,la->nlk", dH, system["tension_q"]) + np.einsum("na,lak->nlk", H, dg)
    d_sigma_T = np.sum(np.real(T.conj()[:, :, None] * dT) * w[:, :, None], 0) / per(values["tension_sigma"])
    return dict(d_sigma=d_sigma, d_tension_sigma=d_sigma_T, d_tension_mean=rest["d_tension"],
                d_tension_low=rest["d_tension"] - d_weight - k_sigma * d_sigma_T)


def _field_tangents(platform, system, rest, fields, options, backend) -> dict:
    """The tangents (along each field, leading axis) of what the fixed point reads: dM, dK, dC (n
    x 3 x 3), dF (n_omega x n x 3), the strips' dx, dz (about G), dzg (depth), dpxx, dpzz, db (n x
    strips), their wave velocities du, dw (n_omega x n x strips) and the tension tangent's dg."""
    n = len(fields)
    model = CompiledModel(platform, None, options, 0.0, backend)
    lib, p = model.lib, model.p
    P = parameter_tangents(model, fields)
    dC = np.zeros((n, 3, 3))
    dC[:, [0, 1, 2], [0, 1, 2]] = P[[model.index(name) for name in ("c11", "c33", "c55")]].T
    # the legs' tension tangent g = dT/dq at the equilibrium, and its move
    q = rest["equilibrium"]
    dg = np.stack([lib.call("tensions_jacobian_jvp", q, p, rest["d_equilibrium"][:, k], P[:, k]).reshape(-1, 3)
                   for k in range(n)], axis=2)
    out = dict(dM=np.moveaxis(rest["d_mass"], 2, 0), dK=np.moveaxis(rest["d_stiffness"], 2, 0), dC=dC,
               dF=_excitation_tangents(platform, system["omega"], fields, options, backend), tension_q=dg,
               **_strip_tangents(platform, system, fields, backend))
    if model.hydro is not None:      # the hull's A(omega) - A_inf, B(omega), X(omega): differences of BEM solves
        from .hydro.sensitivity import coefficient_tangents
        hull = coefficient_tangents(platform, fields, model.mesh, system["omega"])
        out.update(dA_w=hull["dA"], dB_w=hull["B"])
        out["dF"] = out["dF"] + hull["X"]
    return out


def _excitation_tangents(platform, omegas, fields, options, backend) -> np.ndarray:
    """dF/d field (n_omega x n x 3, per m of amplitude) of tlpgen.rao.excitations: the two phases
    of one component's loads at rest differentiated along each field's (comp, p) tangent (the
    generated ``wave_loads_jvp``), the MacCamy-Fuchs factor's along the radius."""
    model = excitation_model(platform, options, backend)
    lib, p, A = model.lib, model.p, EXCITATION_AMPLITUDE
    P = parameter_tangents(model, fields)
    radius, cm, mcf = platform.diameter / 2, platform.hydro.cm, model.options.mcf
    n_w, n = len(omegas), len(fields)
    k = wave_numbers(omegas, platform.site.water_depth, platform.site.g)
    comps = model_components(np.column_stack([np.full(n_w, A), omegas, k, np.zeros(n_w)]), radius, cm, mcf)
    dcomps = np.zeros((n_w, n, 6))
    if mcf and "diameter" in fields:
        c = maccamy_fuchs_radius_derivative(k, radius, cm) / 2                     # per m of diameter
        dcomps[:, fields.index("diameter"), 4], dcomps[:, fields.index("diameter"), 5] = c.real, c.imag
    # rows: each frequency, the two phases (t = 0 and a quarter period), each field
    t = np.stack([np.zeros(n_w), 0.5 * np.pi / omegas], 1)
    rows = lambda a: np.broadcast_to(a, (n_w, 2, n) + a.shape[3:]).reshape(n_w * 2 * n, -1)
    out = lib.call_rows("wave_loads_jvp", rows(t[:, :, None, None]), rows(comps[:, None, None, :]), p,
                        rows(dcomps[:, None]), rows(P.T[None, None])).reshape(n_w, 2, n, 3)
    return (out[:, 0] + 1j * out[:, 1]) / A


def _strip_tangents(platform, system, fields, backend) -> dict:
    """The line strips' tangents along each field (tlpgen.spectral.line_strips by a complex step
    of COMPLEX_STEP along the generated body points' derivative and the parameters' tangent: the
    strips' own arithmetic, exact to rounding) and their wave velocities'."""
    from .contract import manifest
    model = CompiledModel(platform, None, None, 0.0, backend)
    names = manifest()["body_fields"]
    P = parameter_tangents(model, fields)
    body = dict(zip(names, model.lib.call("body_points", model.p).reshape(len(names), -1)))
    prm = dict(zip(model.lib.parameter_names, model.p))
    out = {k: [] for k in ("dx", "dz", "dzg", "dpxx", "dpzz", "db")}
    for j, f in enumerate(fields):
        d_body = dict(zip(names, model.lib.call("body_points_jvp", model.p, P[:, j]).reshape(len(names), -1)))
        moved = line_strips({k: v + 1j * COMPLEX_STEP * d_body[k] for k, v in body.items()},
                            {k: v + 1j * COMPLEX_STEP * P[i, j] for i, (k, v) in enumerate(prm.items())},
                            platform.draft + 1j * COMPLEX_STEP * (f == "draft"))
        d = {k: np.imag(v) / COMPLEX_STEP for k, v in moved.items()}
        for key, value in (("dx", d["x"]), ("dz", d["z"]), ("dzg", d["z"] + d["z_G"]), ("dpxx", d["pxx"]),
                           ("dpzz", d["pzz"]), ("db", d["b"])):
            out[key].append(value)
    out = {k: np.array(v) for k, v in out.items()}
    s = system
    out["du"] = s["u_x"][:, None, :] * out["dx"] + s["u_z"][:, None, :] * out["dzg"]
    out["dw"] = s["w_x"][:, None, :] * out["dx"] + s["w_z"][:, None, :] * out["dzg"]
    return out


def _damping_directions(system, H, B):
    """(dH, G_B) along each strip's damping (2 strips directions: Bx then Bz): dH (n_omega x 2J x
    3) and G_B (2J x 2J), d G(B) / d B with the design fixed."""
    J = len(B) // 2
    dB = np.eye(2 * J)
    dH, dG = _tangent(system, H, B, dict(dBx=dB[:, :J], dBz=dB[:, J:]), 2 * J)
    return dH, dG


def _tangent(system, H, B, d, D: int) -> tuple:
    """The tangent map of one relaxation step at (H, B) along D directions (the tangents in
    ``d``: dM, dK, dC (D x 3 x 3), the hull's dA_w, dB_w (n_omega x D x 3 x 3, potential flow),
    dF (n_omega x D x 3), the strips' dx, dz, dzg, dpxx, dpzz, db
    (D x J) and their wave velocities' du, dw (n_omega x D x J), dBx, dBz (D x J); a missing one
    is 0 and costs nothing): dH (n_omega x D x 3) and d G(B) (2J x D), G(B) the strips' damping
    (tlpgen.spectral.strip_damping)."""
    st, w = system["strips"], system["omega"]
    J = len(st["x"])
    Bx, Bz = B[:J], B[J:]
    u, wv, Jx, Jz = system["u_hat"], system["w_hat"], system["Jx"], system["Jz"]
    ein = lambda spec, *ops: np.einsum(spec, *ops, optimize=True)
    dCd = np.zeros((D, 3, 3))
    dFd = np.zeros((len(w), D, 3), complex)
    for B_, dB_, J_, p_, dp_, v_, dv_, dJ_ in ((Bx, d.get("dBx"), Jx, st["pxx"], d.get("dpxx"), u, d.get("du"),
                                               _row(d.get("dz"), 1.0)),
                                              (Bz, d.get("dBz"), Jz, st["pzz"], d.get("dpzz"), wv, d.get("dw"),
                                               _row(d.get("dx"), -1.0))):
        # C_d = sum B J J^T and F_d = sum B P v J (J's moment arm moves with the strip)
        if dB_ is not None:
            dCd += ein("dj,ja,jb->dab", dB_, J_, J_)
            dFd += ein("dj,nj,ja->nda", dB_ * p_, v_, J_)
        if dJ_ is not None:
            arm = ein("j,dja,jb->dab", B_, dJ_, J_)
            dCd += arm + arm.transpose(0, 2, 1)
            dFd += ein("j,nj,dja->nda", B_ * p_, v_, dJ_)
        if dp_ is not None:
            dFd += ein("dj,nj,ja->nda", B_ * dp_, v_, J_)
        if dv_ is not None:
            dFd += ein("j,ndj,ja->nda", B_ * p_, dv_, J_)
    zero3 = np.zeros((D, 3, 3))
    dZ = (-w[:, None, None, None] ** 2 * (d.get("dM", zero3) + d.get("dA_w", 0.0)) + d.get("dK", zero3)
          - 1j * w[:, None, None, None] * (d.get("dC", zero3) + dCd + d.get("dB_w", 0.0)))
    rhs = d.get("dF", 0.0) + dFd - ein("ndab,nb->nda", dZ, H)
    dH = np.linalg.solve(impedances(system, Bx, Bz)[:, None], rhs[..., None])[..., 0]
    # the strips' relative normal velocities e = P (v_wave - v_body) and their sigma's tangent
    weight = system["S"] * system["dw"]
    b = st["b"] * GAUSSIAN_DRAG
    out = []
    (ex, ez), (vx, vz) = relative_velocities(system, H), body_velocities(system, H)
    sx, sz = strip_sigmas(system, H)
    for e, s, vb, p_, dp_, v_, dv_, axis, arm, darm, sign in (
            (ex, sx, vx, st["pxx"], d.get("dpxx"), u, d.get("du"), 0, st["z"], d.get("dz"), 1.0),
            (ez, sz, vz, st["pzz"], d.get("dpzz"), wv, d.get("dw"), 1, st["x"], d.get("dx"), -1.0)):
        dvb = -1j * w[:, None, None] * (dH[:, :, [axis]] + sign * dH[:, :, [2]] * arm)     # the body's velocity
        if darm is not None:
            dvb = dvb - 1j * w[:, None, None] * sign * H[:, None, [2]] * darm
        de = -p_ * dvb
        if dv_ is not None:
            de = de + p_ * dv_
        if dp_ is not None:
            de = de + dp_ * (v_ - vb)[:, None]
        ds = ein("nj,ndj,n->dj", e.conj(), de, weight).real / np.where(s > 0, s, 1.0)
        dG = b * ds
        if d.get("db") is not None:
            dG = dG + d["db"] * GAUSSIAN_DRAG * s
        out.append(dG)
    return dH, np.concatenate(out, axis=1).T


def _row(arm, sign):
    """The tangent of a strip's row J (D x J x 3) from its moment arm's (D x J), or None."""
    if arm is None:
        return None
    out = np.zeros(arm.shape + (3,))
    out[..., 2] = sign * arm
    return out


def finite_differences(platform: Platform, sea, fields, omegas, options: ModelOptions | None = None,
                       step: float = 1e-4, k_sigma: float = K_SIGMA, scales=None) -> dict:
    """Central differences of :func:`spectral`'s values along each field on the grid ``omegas``,
    Richardson-extrapolated (tlpgen.gradients.richardson). The step is smaller than the at-rest
    one's 1e-3: a tendon length's 1e-3 (0.15 m for the MIT/NREL TLP) is a third of the tendons'
    stretch, and the differences of the tension sigma were then 2e-4 off; at 1e-4, 2e-8 (the fixed
    point's 1e-13 residual leaves the differences 1e-9 of noise)."""
    def values(p):
        v = spectral(p, sea, (), options, k_sigma, omegas)
        return {k: v[k] for k in KEYS}
    fields = check_fields(platform, fields)          # once: a generator is read once
    return {f"d_{k}": v for k, v in richardson(platform, fields, values, step, scales).items()} | {"fields": fields}


def relative_error(exact: dict, fd: dict) -> float:
    """The largest difference of two spectral gradients, each quantity's relative to its largest
    change per unit relative change of a field, x df/dx, or to NEGLIGIBLE of its value."""
    return largest(relative_errors(exact, fd))


def relative_errors(exact: dict, fd: dict) -> np.ndarray:
    """:func:`relative_error`'s differences one by one, a quantity's along each field."""
    check_pair("spectral_gradients", exact, (fd,), [f"d_{k}" for k in KEYS])
    return relative_entries([row for k in KEYS for row in zip(exact[f"d_{k}"], fd[f"d_{k}"], exact[k])], *weights(exact))
