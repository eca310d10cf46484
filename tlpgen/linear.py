"""Linearisation at an equilibrium and eigen-analysis (MODEL.md section 10).

The state matrix A = df/dy of the still-water (and steady-wind) right-hand side comes three
ways: SymPy's symbolic Jacobian and CasADi's algorithmic one, both generated to C by
``make derive``, and central finite differences of the compiled right-hand side. Frequency-
domain RAOs are in :mod:`tlpgen.rao`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .build import load
from .compiled import CompiledModel, check_state
from .errors import InputError
from .options import ModelOptions, check_options
from .params import DOF, LoadCase, Platform
from .options import STATE_SCALE
JACOBIANS = ("sympy", "casadi", "fd")
# Finite-difference steps per state (m, m, rad, m/s, m/s, rad/s): eps^(1/3) x a size for the
# smooth positions; velocities much smaller, because the drag's |v| v is only C1 at v = 0.
FD_STEP = np.array([6e-6, 6e-6, 6e-7, 1e-9, 1e-9, 1e-10])
NO_SEA = np.zeros((0, 4))


def _still(model):
    return lambda y: model.rhs(0.0, y, NO_SEA, wind=(1.0, np.zeros(1)))[0]


def fd_jacobian(model: CompiledModel, y) -> np.ndarray:
    """Central finite differences of the compiled right-hand side in still water, 6 x 6."""
    f = _still(model)
    J = np.empty((6, 6))
    for j in range(6):
        h = max(FD_STEP[j], 1e-5 * abs(y[j]))
        e = np.zeros(6)
        e[j] = h
        J[:, j] = (f(y + e) - f(y - e)) / (2 * h)
    return J


def generated_jacobian(model: CompiledModel, y, backend: str) -> np.ndarray:
    """df/dy (6 x 6) from the generated symbolic (sympy) or algorithmic (casadi) Jacobian (the
    backends share the parameter vector's order, the manifest's)."""
    return load(backend).call("jacobian_still", y, [0.0], model.p).reshape(6, 6)


def row_relative_difference(a, b):
    """Largest difference of two matrices, each row relative to the row's norm in b."""
    scale = np.linalg.norm(b, axis=1)
    scale[scale == 0] = 1.0
    return float(np.max(np.abs(a - b) / scale[:, None]))


EQUILIBRIUM_TOL = 1e-12  # Newton's last step, relative to the position scales STATE_SCALE[:3]


def equilibrium(platform: Platform, case: LoadCase | None = None, force=(0.0, 0.0, 0.0), backend: str = "sympy",
                options: ModelOptions | None = None, tol: float = EQUILIBRIUM_TOL, max_iter: int = 50) -> np.ndarray:
    """Mean position q (m, m, rad) under steady loads: still water, the case's mean wind (no
    turbulence) and an extra generalised force (N, N, N m); Newton on q'' = M^-1 (F - R) = 0
    with the generated Jacobian."""
    model = CompiledModel(platform, case, options, 0.0, backend)
    try:
        force = np.asarray(force, dtype=float)
    except (TypeError, ValueError, OverflowError):
        force = None
    if force is None or force.shape != (3,) or not np.all(np.isfinite(force)):
        raise InputError(f"force = {force!r}: must be 3 finite numbers (N, N, N m)")
    y = np.zeros(6)
    scale = STATE_SCALE[:3]  # m, m, rad
    for _ in range(max_iter):
        r = _still(model)(y)[3:] + np.linalg.solve(model.mass(y[:3]), force)
        dq = np.linalg.solve(generated_jacobian(model, y, backend)[3:, :3], -r)
        y[:3] += dq
        if np.max(np.abs(dq) / scale) < tol:
            return y[:3]
    raise InputError(f"equilibrium: Newton did not converge in {max_iter} iterations (last step {dq}); "
                     "the steady load may exceed what the tethers hold")


@dataclass
class Linearization:
    """A = df/dy at ``y`` three ways, and the tangent stiffness K, damping C and mass M (3 x 3)
    from the chosen one: A = [[0, I], [-M^-1 K, -M^-1 C]]."""
    y: np.ndarray
    A: dict
    default: str
    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    differences: dict

    def state_matrix(self, which: str | None = None):
        return self.A[which or self.default]


def linearize(platform: Platform, case: LoadCase | None = None, about=None, default: str = "sympy",
              options: ModelOptions | None = None) -> Linearization:
    """Linearise at ``about`` (a 6-state; None: the still-water or mean-wind equilibrium)."""
    if default not in JACOBIANS:
        raise InputError(f"default = {default!r}: must be one of {', '.join(JACOBIANS)}")
    model = CompiledModel(platform, case, options)
    y = np.concatenate([equilibrium(platform, case, options=options), np.zeros(3)]) if about is None \
        else check_state("about", about, platform)
    A = {"sympy": generated_jacobian(model, y, "sympy"), "casadi": generated_jacobian(model, y, "casadi"),
         "fd": fd_jacobian(model, y)}
    diffs = {"sympy_vs_casadi": row_relative_difference(A["casadi"], A["sympy"]),
             "sympy_vs_fd": row_relative_difference(A["fd"], A["sympy"]),
             "casadi_vs_fd": row_relative_difference(A["fd"], A["casadi"])}
    M = model.mass(y[:3])
    Ad = A[default]
    return Linearization(y=y, A=A, default=default, M=M, K=-M @ Ad[3:, :3], C=-M @ Ad[3:, 3:], differences=diffs)


def _dominant(phi, M):
    """Index of the DOF with the largest share of phi^H M phi (kinetic-energy fraction)."""
    share = np.real(np.conj(phi) * (M @ phi))
    return int(np.argmax(share))


def _names(shapes, M):
    """One DOF name per mode (surge, heave, pitch each at most once): the assignment of modes to
    DOFs with the largest sum of kinetic-energy shares, so that two modes dominated by the same
    DOF (coupled modes of an odd platform) are not both called after it; fewer modes than DOFs
    (an overdamped one has no damped pair) take the DOFs they move most."""
    import itertools
    share = np.array([np.abs(np.real(np.conj(p) * (M @ p))) / max(float(np.abs(np.real(np.conj(p) @ M @ p))), 1e-300)
                      for p in shapes])
    best = max(itertools.permutations(range(len(DOF)), len(shapes)),
               key=lambda perm: sum(share[m, d] for m, d in enumerate(perm)))
    return list(best)


def undamped_modes(K, M):
    """Natural periods (s) and mode shapes of K phi = omega^2 M phi, sorted by period, descending."""
    w2, vec = scipy.linalg.eig(K, M)
    w = np.sqrt(np.abs(np.real(w2)))
    order = np.argsort(w)
    modes = []
    for i, dom in zip(order, _names([np.real(vec[:, i]) for i in order], M)):
        phi = np.real(vec[:, i])
        phi = phi / phi[dom]  # unit motion in the DOF it is named after (m or rad)
        modes.append(dict(name=DOF[dom], omega=float(w[i]), period_s=float(2 * math.pi / w[i]),
                          shape=[float(v) for v in phi]))
    return modes


def damped_modes(A, M):
    """Damped natural frequencies and damping ratios from eig(A), one per conjugate pair (an
    overdamped mode, whose eigenvalues are real, has none: it is left out)."""
    lam, vec = np.linalg.eig(A)
    pairs = [i for i in np.argsort(np.abs(lam)) if lam[i].imag > 0]
    names = _names([vec[:3, i] for i in pairs], M) if len(pairs) <= 3 else [_dominant(vec[:3, i], M) for i in pairs]
    out = []
    for i, dom in zip(pairs, names):
        wn = abs(lam[i])
        out.append(dict(name=DOF[dom], omega_n=float(wn), omega_d=float(lam[i].imag),
                        period_s=float(2 * math.pi / lam[i].imag), damping_ratio=float(-lam[i].real / wn)))
    return out


def modal_damping(shape, omega: float, C, M) -> float:
    """A mode's damping ratio phi^T C phi / (2 omega phi^T M phi) (of critical) for its shape phi,
    its natural frequency omega (rad/s), a damping C and a mass M (3 x 3)."""
    phi = np.asarray(shape, float)
    return float(phi @ C @ phi / (2 * omega * (phi @ M @ phi)))


def natural_modes(lin: Linearization, hydro=None, tol: float = 1e-8, max_iter: int = 100) -> list:
    """The natural modes of a linearisation whose hull has frequency-dependent coefficients
    (``hydro``, tlpgen.hydro.HydroCoefficients about G; its mass has A_inf): each mode's omega
    where omega^2 (M - A_inf + A(omega)) meets K, by a fixed point from the undamped mode of M,
    and its damping ratio with B(omega) there: phi^T (C + B) phi / (2 omega phi^T M(omega) phi).
    Without ``hydro``: :func:`undamped_modes` with the damping of C. Sorted by period, longest first."""
    out = []
    for mode in undamped_modes(lin.K, lin.M):
        w, M = mode["omega"], lin.M
        for _ in range(max_iter):
            if hydro is None:
                break
            A, B, _ = hydro.at([w])
            M = lin.M - hydro.A_inf + A[0]
            match = [m for m in undamped_modes(lin.K, M) if m["name"] == mode["name"]]
            if not match:
                break
            w_new, mode = match[0]["omega"], match[0]
            done = abs(w_new - w) <= tol * w
            w = w_new
            if done:
                break
        Bw = hydro.at([w])[1][0] if hydro is not None else 0.0
        out.append(dict(name=mode["name"], omega=float(w), period_s=float(2 * math.pi / w), shape=mode["shape"],
                        damping_ratio=modal_damping(mode["shape"], w, lin.C + Bw, M),
                        radiation_damping_ratio=modal_damping(mode["shape"], w, Bw, M) if hydro is not None else 0.0))
    return out


def eigen_analysis(platform: Platform, case: LoadCase | None = None, options: ModelOptions | None = None) -> dict:
    """Modes of layer B (undamped periods, shapes, damped periods, damping ratios), layer C's
    undamped periods beside them (at layer C's own equilibrium), and the three Jacobians'
    agreement; with ``options`` of layer C, that layer's modes with its hydrodynamics (with
    potential flow the periods where omega^2 (M + A(omega)) meets K and the radiation damping
    there: :func:`natural_modes`)."""
    check_options(options)
    if options is not None and options.layer == "C":
        return _eigen_c(platform, case, options)
    lin = linearize(platform, case, options=options)
    und = undamped_modes(lin.K, lin.M)
    damp = {m["name"]: m for m in damped_modes(lin.state_matrix(), lin.M)}
    c_periods, q_c = _morison_c_periods(platform, case)
    modes = []
    for m in und:
        d = damp.get(m["name"])             # an overdamped mode (no damped pair): its modal ratio, as layer C gives it
        zeta = d["damping_ratio"] if d else modal_damping(m["shape"], m["omega"], lin.C, lin.M)
        modes.append(dict(name=m["name"], period_s=m["period_s"], damped_period_s=d["period_s"] if d else None,
                          damping_ratio=zeta, shape=m["shape"], period_s_layer_c=c_periods.get(m["name"])))
    return {"platform": platform.name, "equilibrium": [float(v) for v in lin.y[:3]],
            "equilibrium_layer_c": [float(v) for v in q_c], "modes": modes,
            "jacobian_max_rel_diff": {k: lin.differences[k] for k in ("sympy_vs_casadi", "sympy_vs_fd")},
            "jacobian_default": lin.default}


def _morison_c_periods(platform, case):
    """Layer C's undamped periods with the strips' hydrodynamics (exact tethers, the keel's heave
    added mass) at its own equilibrium, by mode name, s; and that equilibrium."""
    layer_c = ModelOptions(layer="C", hydro="morison")
    model_c = CompiledModel(platform, case, layer_c)
    q_c = equilibrium(platform, case, options=layer_c)
    K_C = model_c.lib.call("stiffness_c", q_c, model_c.p).reshape(3, 3)
    return {m["name"]: m["period_s"] for m in undamped_modes(K_C, model_c.mass(q_c))}, q_c


def _eigen_c(platform, case, options) -> dict:
    """:func:`eigen_analysis` of layer C with its hydrodynamics (options.hydro_model), layer C's
    Morison periods beside them."""
    lin = linearize(platform, case, options=options)
    hydro = CompiledModel(platform, case, options).hydro
    morison = _morison_c_periods(platform, case)[0]
    modes = [dict(name=m["name"], period_s=m["period_s"], damping_ratio=m["damping_ratio"],
        damped_period_s=m["period_s"] / math.sqrt(1 - m["damping_ratio"] ** 2) if m["damping_ratio"] < 1 else None,
        radiation_damping_ratio=m["radiation_damping_ratio"], shape=m["shape"],
        period_s_layer_c=morison.get(m["name"])) for m in natural_modes(lin, hydro)]
    return {"platform": platform.name, "layer": "C", "hydro": options.hydro_model,
            "hydro_source": hydro.source if hydro is not None else None,
            "equilibrium": [float(v) for v in lin.y[:3]], "equilibrium_layer_c": [float(v) for v in lin.y[:3]],
            "modes": modes,
            "jacobian_max_rel_diff": {k: lin.differences[k] for k in ("sympy_vs_casadi", "sympy_vs_fd")},
            "jacobian_default": lin.default}
