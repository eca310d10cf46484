"""The radiation memory as states (MODEL.md section 7.2).

Cummins' equation gives the radiation force F = -A_inf q'' - int_0^t K(t - s) q'(s) ds, whose
kernel's Laplace transform is, on the imaginary axis, K(i omega) = B(omega) + i omega (A(omega) -
A_inf). Each entry K_ij that matters (surge, pitch and their coupling; heave where its damping
is not negligible) is fitted by vector fitting (Gustavsen and Semlyen 1999: poles relocated to
stable ones, real or in conjugate pairs) as a strictly proper rational function with K(0) = 0
(no static memory force, as Perez and Fossen's FDI fits), the fewest states that reproduce A and
B within FIT_TOL. The fits are stacked into one state space z' = Ar z + Br q', F = -Cr z, whose
states the driver integrates with the body's (derivation/contract.py: rad_a, rad_b, rad_c).

No package on PyPI does this with the K(0) = 0 constraint (scikit-rf's vector fitting, the
nearest, leaves a spurious damping at zero frequency, at the TLP's surge resonance), so it is
written here, in numpy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

FIT_TOL = 0.02          # the largest error of the fitted A and B, relative to the entry's largest |A| and |B|: the target
FIT_LIMIT = 0.08        # a best fit past FIT_TOL is used with a warning up to this, refused beyond (model 2's heave: 5.7 %,
                        # its damping near 0 at the top of the band where the BEM's noise was taken as 0)
MAX_STATES = 12         # per entry
MIN_FREQUENCIES = 12    # a fit needs the damping's peak resolved
NEGLIGIBLE = 0.05       # a heave entry whose damping peaks below this share of surge's may be left out
ENTRIES = ((0, 0), (0, 2), (2, 0), (2, 2), (1, 1))   # surge, surge-pitch, pitch-surge, pitch, heave
DOF_NAMES = ("surge", "heave", "pitch")


def _basis(s, poles):
    """The real-coefficient basis of a pole set at the points s: 1/(s - a) per real pole,
    1/(s - a) + 1/(s - a*) and i/(s - a) - i/(s - a*) per conjugate pair (a with Im a > 0)."""
    cols = []
    for a in poles:
        if a.imag == 0:
            cols.append(1.0 / (s - a.real))
        else:
            cols += [1.0 / (s - a) + 1.0 / (s - np.conj(a)), 1j / (s - a) - 1j / (s - np.conj(a))]
    return np.array(cols).T


def _stack(M):
    """Real and imaginary parts stacked, so that real unknowns solve the complex equations."""
    return np.vstack([M.real, M.imag])


def _initial_poles(w, n):
    """n starting poles: lightly damped pairs spread over the frequencies (and a real one if n is odd)."""
    beta = np.geomspace(max(w.min(), 1e-3), w.max(), n // 2) if n // 2 else np.array([])
    poles = [complex(-b / 50, b) for b in beta]
    if n % 2:
        poles.append(complex(-np.sqrt(w.min() * w.max()), 0.0))
    return poles


def _block(poles):
    """The real state matrix and input of a pole set (a pair as [[a, b], [-b, a]], input (2, 0))."""
    m = sum(1 if a.imag == 0 else 2 for a in poles)
    A, b, i = np.zeros((m, m)), np.zeros(m), 0
    for a in poles:
        if a.imag == 0:
            A[i, i], b[i] = a.real, 1.0
            i += 1
        else:
            A[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
            b[i] = 2.0
            i += 2
    return A, b


def _relocate(s, f, poles, wts):
    """One pole relocation: the zeros of the weighting function sigma (sigma f and sigma fitted
    on the poles), reflected into the left half-plane, one of each conjugate pair."""
    Phi = _basis(s, poles)
    m = Phi.shape[1]
    M = np.hstack([Phi, -f[:, None] * Phi]) * wts[:, None]
    x, *_ = np.linalg.lstsq(_stack(M), np.r_[(f * wts).real, (f * wts).imag], rcond=None)
    A, b = _block(poles)
    z = np.linalg.eigvals(A - np.outer(b, x[m:]))
    z = np.where(z.real > 0, -z.real + 1j * z.imag, z)
    z = np.where(np.abs(z.real) < 1e-8, -1e-8 + 1j * z.imag, z)
    new, used = [], np.zeros(len(z), bool)
    for k in np.argsort(-z.imag):
        if used[k]:
            continue
        used[k] = True
        if abs(z[k].imag) < 1e-10 * max(1.0, abs(z[k])):
            new.append(complex(z[k].real, 0.0))
        else:
            j = int(np.argmin(np.where(used, np.inf, np.abs(z - np.conj(z[k])))))
            used[j] = True
            new.append(complex(z[k].real, abs(z[k].imag)))
    return new


def vector_fit(w, K, n, iterations: int = 40, passive: bool = False):
    """(Ar, br, cr) with K(i w) ~ cr (i w I - Ar)^-1 br, n states, stable, K(0) = 0; with
    ``passive``, the residues the least-squares ones closest to them with Re K >= 0 on
    :func:`passivity_grid` (the poles fixed, Re K is linear in the residues: a small quadratic
    programme, scipy's SLSQP), where the unconstrained ones dip below 0."""
    s, K = 1j * np.asarray(w, float), np.asarray(K, complex)
    wts = np.ones(len(s)) / np.abs(K).max()
    poles = _initial_poles(np.asarray(w, float), n)
    for _ in range(iterations):
        poles = _relocate(s, K, poles, wts)
    Phi = _basis(s, poles) * wts[:, None]
    zero = _basis(np.array([0j]), poles).real * 1e3 * wts.max()          # K(0) = 0, heavily weighted
    M, rhs = np.vstack([_stack(Phi), zero]), np.r_[(K * wts).real, (K * wts).imag, 0.0]
    x, *_ = np.linalg.lstsq(M, rhs, rcond=None)
    if passive:
        x = _passive_residues(M, rhs, x, _basis(1j * passivity_grid(w), poles).real * wts.max())
    A, b = _block(poles)
    return A, b, x


PASSIVE_MARGIN = 1e-9     # Re K held at least this x max |K| above 0 on the grid (the solver's rounding)


def _passive_residues(M, rhs, x0, G):
    """The residues minimising |M x - rhs|^2 subject to G x >= PASSIVE_MARGIN (G: Re of the
    basis on the grid, scaled as M), from the unconstrained x0; x0 if it already holds or the
    programme fails (the fit is then refused as not passive)."""
    if (G @ x0).min() >= PASSIVE_MARGIN:
        return x0
    from scipy.optimize import minimize
    d = np.maximum(np.abs(x0), 1e-12 * max(np.abs(x0).max(), 1e-300))      # variables scaled to O(1)
    Md, Gd = M * d, G * d
    r = lambda y: Md @ y - rhs
    res = minimize(lambda y: float(r(y) @ r(y)), np.ones_like(x0) * np.sign(x0 + (x0 == 0)),
                   jac=lambda y: 2 * Md.T @ r(y), method="SLSQP", options=dict(maxiter=500, ftol=1e-14),
                   constraints=[dict(type="ineq", fun=lambda y: Gd @ y - PASSIVE_MARGIN, jac=lambda y: Gd)])
    x = res.x * d
    return x if (G @ x).min() >= 0.0 else x0


def response(Ar, br, cr, w):
    """K(i w) of a fit, at the frequencies w."""
    n = len(br)
    return np.array([cr @ np.linalg.solve(1j * wi * np.eye(n) - Ar, br) for wi in np.atleast_1d(w)])


@dataclass
class RadiationModel:
    """The stacked state space: z' = Ar z + Br q' (q' the 3 rates), F = -Cr z (N, N, N m); the
    DOF whose rate drives each state (its scale is that DOF's position's); the fits (per entry:
    its DOFs, states, errors of A and B) and the entries left out, with why."""
    Ar: np.ndarray
    Br: np.ndarray
    Cr: np.ndarray
    state_dof: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    fits: list = field(default_factory=list)
    left_out: list = field(default_factory=list)

    @property
    def n_states(self):
        return len(self.Ar)

    def K(self, w):
        """The fitted K(i w), n x 3 x 3."""
        n = self.n_states
        return np.array([self.Cr @ np.linalg.solve(1j * wi * np.eye(n) - self.Ar, self.Br) for wi in np.atleast_1d(w)])

    def describe(self) -> str:
        kept = ", ".join(f"{f['entry']} {f['states']} states (A {100 * f['error_A']:.2g} %, B {100 * f['error_B']:.2g} %)"
                         for f in self.fits)
        return f"radiation memory: {self.n_states} states: {kept}" + (
            f"; left out: {'; '.join(self.left_out)}" if self.left_out else "")


def fit(coefficients, tol: float = FIT_TOL, max_states: int = MAX_STATES) -> RadiationModel:
    """The radiation state space of coefficients (tlpgen.hydro.HydroCoefficients, about G): each
    entry of ENTRIES with the fewest states (even numbers: conjugate pairs), stable and, for a
    diagonal entry, passive (:func:`_passive`), whose A and B are within ``tol`` of the data (else the best, with a warning, up to FIT_LIMIT); heave left out
    where its damping is negligible and no fit holds."""
    w, A, B, A_inf = coefficients.omega, coefficients.A, coefficients.B, coefficients.A_inf
    if len(w) < MIN_FREQUENCIES:
        raise InputError(f"radiation memory: {coefficients.source} has {len(w)} frequencies; fitting it needs at "
                         f"least {MIN_FREQUENCIES} over the band where B is not 0")
    blocks, fits, left = [], [], []
    scale_B11 = float(np.abs(B[:, 0, 0]).max())
    cache = {}
    for i, j in ENTRIES:
        label = f"K{'135'[i]}{'135'[j]}"
        key = (min(i, j), max(i, j))
        if key not in cache:
            # a diagonal damping's numerical noise below 0 (a BEM's top frequencies) taken as 0, as
            # HydroCoefficients.at does: a passive fit cannot follow it, and no hull has it
            b = np.maximum(B[:, i, j], 0.0) if i == j else B[:, i, j]
            K = b + 1j * w * (A[:, i, j] - A_inf[i, j])
            best = None
            for n in range(2, max_states + 1, 2):
                try:
                    Ar, br, cr = vector_fit(w, K, n, passive=i == j)
                except np.linalg.LinAlgError as exc:       # coefficients no hull has (1e300, zero-width bands)
                    raise InputError(f"radiation memory: {coefficients.source}: {label} cannot be fitted ({exc}): check "
                                     "the coefficients' values and frequencies") from None
                Kf = response(Ar, br, cr, w)
                eB = float(np.max(np.abs(Kf.real - b)) / max(np.abs(b).max(), 1e-300))
                eA = float(np.max(np.abs(A_inf[i, j] + Kf.imag / w - A[:, i, j])) / max(np.abs(A[:, i, j]).max(), 1e-300))
                stable = bool(np.all(np.linalg.eigvals(Ar).real < 0)) and (i != j or _passive(Ar, br, cr, w))
                if stable and (best is None or max(eA, eB) < max(best[3], best[4])):
                    best = (Ar, br, cr, eA, eB, n)
                if stable and max(eA, eB) <= tol:
                    break
            cache[key] = best
        Ar, br, cr, eA, eB, n = cache[key]
        if max(eA, eB) > tol:
            if i == j == 1 and float(np.abs(B[:, 1, 1]).max()) < NEGLIGIBLE * scale_B11:
                left.append(f"{label}: heave's radiation damping peaks at {100 * np.abs(B[:, 1, 1]).max() / scale_B11:.2g} "
                            f"% of surge's and fits no better than {100 * max(eA, eB):.2g} % (its added mass A_inf "
                            "is kept)")
                continue
            if max(eA, eB) > max(FIT_LIMIT, tol):
                raise InputError(f"radiation memory: {label} fits its A and B no better than {100 * max(eA, eB):.3g} % "
                                 f"with {max_states} states (at most {100 * FIT_LIMIT:g} %): check the coefficients' "
                                 "frequencies")
            import warnings
            warnings.warn(f"radiation memory: {label} fits its A and B within {100 * max(eA, eB):.3g} % with {n} states, "
                          f"past the {100 * tol:g} % aimed at (at most {100 * FIT_LIMIT:g} % is used)", stacklevel=2)
        blocks.append((i, j, Ar, br, cr))
        fits.append(dict(entry=label, states=n, error_A=eA, error_B=eB))
    m = sum(len(b[2]) for b in blocks)
    Ar, Br, Cr, dof = np.zeros((m, m)), np.zeros((m, 3)), np.zeros((3, m)), np.zeros(m, int)
    k = 0
    for i, j, A_b, b_b, c_b in blocks:
        n = len(b_b)
        Ar[k:k + n, k:k + n], Br[k:k + n, j], Cr[i, k:k + n], dof[k:k + n] = A_b, b_b, c_b, j
        k += n
    return RadiationModel(Ar, Br, Cr, dof, fits, left)


def passivity_grid(w) -> np.ndarray:
    """Where a diagonal fit must take energy out: 600 frequencies from a twentieth of the lowest
    solved to twice the highest (a fit that dips below 0 between or below the data, near a TLP's
    surge resonance at 0.1 rad/s, feeds the mode)."""
    return np.geomspace(w[0] / 20, 2 * w[-1], 600)


def _passive(Ar, br, cr, w) -> bool:
    """A diagonal kernel's fit takes energy out at every frequency: Re K(omega) >= 0 on
    :func:`passivity_grid`."""
    return bool(np.min(response(Ar, br, cr, passivity_grid(w)).real) >= 0.0)


_fits = {}


def fitted(coefficients) -> RadiationModel:
    """:func:`fit` of coefficients, once per process for the same coefficients."""
    key = hash((coefficients.omega.tobytes(), coefficients.A.tobytes(), coefficients.B.tobytes(),
                coefficients.A_inf.tobytes()))
    if key not in _fits:
        _fits[key] = fit(coefficients)
    return _fits[key]
