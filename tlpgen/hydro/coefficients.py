"""A hull's potential-flow coefficients in the model's three DOF (surge, heave, pitch), their
reference point, their checks, their files and their interpolation (MODEL.md section 7.2).

Conventions, the same for every source (tlpgen.hydro.bem, tlpgen.hydro.wamit): frequencies
omega in rad/s, increasing; A(omega) added mass (kg, kg m, kg m^2), B(omega) radiation damping
(N s/m, N s, N m s), X(omega) the first-order excitation per m of wave amplitude (N/m, N m/m) as
the complex amplitude of Re(X e^(-i omega t)) for the incident wave eta = Re(e^(i (k x - omega
t))) (Capytaine's; WAMIT's e^(+i omega t) is its conjugate), waves along +x (the surge axis: the
3-DOF model's waves always are; the hull is a vertical cylinder, axisymmetric, so no other
heading is needed), A_inf and A_0 the limits, C the hull's hydrostatic stiffness. Pitch is
positive with the part above the reference point moving to +x, the model's sign. Stored about
the still-water origin (x = 0, z = 0) and moved to any point on the axis (the model's G) by
:meth:`HydroCoefficients.about`, exactly for rigid-body coefficients.
"""
from __future__ import annotations

import hashlib
import io
import zipfile
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError

DOFS = ("surge", "heave", "pitch")
FORMAT = 1                  # the .npz layout's version
SYMMETRY_TOL = 0.02         # A15 against A51 (and B's), relative to sqrt(max |A11| max |A55|): a BEM's are equal to 1e-3
B_NEGATIVE_TOL = 1e-2       # a diagonal B below -this x its largest |B| is refused (a BEM's noise: 0.2 % in heave)
DIMENSION_TOL = 0.02        # C33 may differ this much from rho g pi D^2 / 4 of the platform's column, C55 from rho g (I_wp + V z_B) (of rho g (I_wp + V |z_B|))


def _transfer(z_from: float, z_to: float) -> np.ndarray:
    """T with q_from = T q_to: a reference point moved from z_from to z_to on the axis
    (x_from = x_to + theta (z_from - z_to), the model's pitch sign); forces move with T^T."""
    return np.array([[1.0, 0.0, z_from - z_to], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class HydroCoefficients:
    """omega (n), A, B (n x 3 x 3), X (n x 3, complex), A_inf, A_0, C (3 x 3), about z_ref (m,
    on the axis); ``source`` says where they come from, ``info`` the mesh, its convergence and
    what the solve cost."""
    omega: np.ndarray
    A: np.ndarray
    B: np.ndarray
    X: np.ndarray
    A_inf: np.ndarray
    A_0: np.ndarray
    C: np.ndarray
    z_ref: float = 0.0
    source: str = ""
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        n = len(self.omega)
        shapes = dict(A=(n, 3, 3), B=(n, 3, 3), X=(n, 3), A_inf=(3, 3), A_0=(3, 3), C=(3, 3))
        for name, shape in shapes.items():
            value = np.asarray(getattr(self, name), complex if name == "X" else float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise InputError(f"hydro coefficients ({self.source}): {name} must be {' x '.join(map(str, shape))} "
                                 f"finite numbers, got shape {value.shape}")
            object.__setattr__(self, name, value)
        om = np.asarray(self.omega, float)
        if n < 2 or not np.all(np.isfinite(om)) or om[0] <= 0 or np.any(np.diff(om) <= 0):
            raise InputError(f"hydro coefficients ({self.source}): need at least 2 finite frequencies > 0, increasing")
        object.__setattr__(self, "omega", om)

    # -- checks -----------------------------------------------------------------------------
    def check(self, platform):
        """Refuse coefficients that cannot be the platform's: a negative radiation damping (past
        numerical noise), asymmetric couplings, a hydrostatic heave stiffness of another waterplane
        or a pitch one of another draft or volume (another body's dimensions, or another ULEN), a frequency range that does not reach the platform's pitch
        and heave resonances."""
        where = f"hydro coefficients ({self.source})"
        for i, dof in enumerate(DOFS):
            worst = float(self.B[:, i, i].min())
            if worst < -B_NEGATIVE_TOL * max(float(np.abs(self.B[:, i, i]).max()), 1e-300):
                raise InputError(f"{where}: the {dof} radiation damping B{'135'[i]}{'135'[i]} is negative ({worst:.4g} at "
                                 f"{self.omega[int(np.argmin(self.B[:, i, i]))]:.4g} rad/s): not a physical hull")
        for name in ("A", "B"):        # radiation coefficients are symmetric (reciprocity): one triangle missing is not
            M = getattr(self, name)
            scale = max(float(np.sqrt(np.abs(M[:, 0, 0]).max() * np.abs(M[:, 2, 2]).max())), 1e-300)
            asym = float(np.abs(M[:, 0, 2] - M[:, 2, 0]).max()) / scale
            if asym > SYMMETRY_TOL:
                raise InputError(f"{where}: {name}15 and {name}51 differ by {100 * asym:.3g} % of the surge-pitch scale "
                                 f"(at most {100 * SYMMETRY_TOL:g} %): radiation coefficients are symmetric; a file "
                                 "with one triangle of the couplings, or of another convention?")
        s = platform.site
        c33 = s.rho_water * s.g * math.pi * platform.diameter ** 2 / 4
        if abs(self.C[1, 1] / c33 - 1) > DIMENSION_TOL:
            raise InputError(f"{where}: its heave hydrostatic stiffness C33 = {self.C[1, 1]:.6g} N/m is not the "
                             f"platform's rho g pi D^2 / 4 = {c33:.6g} N/m (D = {platform.diameter:g} m): the "
                             "coefficients are of another body, or their length unit (WAMIT's ULEN) is not the one given")
        dv = platform.derived       # C55 about the waterline, rho g (I_wp + V z_B): the draft and the volume below it
        c55 = s.rho_water * s.g * (dv.I_wp + dv.V * dv.z_B)
        scale = s.rho_water * s.g * (dv.I_wp + dv.V * abs(dv.z_B))
        if abs(self.C[2, 2] - c55) > DIMENSION_TOL * scale:
            raise InputError(f"{where}: its pitch hydrostatic stiffness C55 = {self.C[2, 2]:.6g} N m/rad is not the "
                             f"platform's rho g (I_wp + V z_B) = {c55:.6g} N m/rad (V = {dv.V:.6g} m^3, z_B = "
                             f"{dv.z_B:.4g} m): the coefficients are of another body (another draft or submerged "
                             "volume), or their length unit (WAMIT's ULEN) is not the one given")

    # -- reference point --------------------------------------------------------------------
    def about(self, z: float) -> "HydroCoefficients":
        """The same coefficients about the point (0, z) of the axis (m): A' = T^T A T, X' = T^T X
        with :func:`_transfer`; C is returned as it is (hydrostatics are the model's own)."""
        T = _transfer(self.z_ref, z)
        move = lambda M: T.T @ M @ T
        return replace(self, A=np.einsum("ji,njk,kl->nil", T, self.A, T), B=np.einsum("ji,njk,kl->nil", T, self.B, T),
                       X=self.X @ T, A_inf=move(self.A_inf), A_0=move(self.A_0), z_ref=float(z))

    # -- interpolation ----------------------------------------------------------------------
    def at(self, omega):
        """(A, B, X) at the frequencies ``omega`` (rad/s; n x 3 x 3, n x 3 x 3, n x 3): linear
        between the solved frequencies; below the first, towards A_0, B = 0 and the long-wave
        excitation (heave: C33 per m, the rest 0); above the last, A_inf and B = X = 0
        (:attr:`band` says where that is); a diagonal damping's noise below 0 taken as 0."""
        w = np.atleast_1d(np.asarray(omega, float))
        om = np.concatenate([[0.0], self.omega])
        A = np.concatenate([self.A_0[None], self.A])
        B = np.concatenate([np.zeros((1, 3, 3)), self.B])
        # the long-wave limit: no surge force or pitch moment, the heave force of the hydrostatics
        X = np.concatenate([np.array([[0.0, self.C[1, 1], 0.0]], complex), self.X])
        inside = w <= self.omega[-1]
        out_A = np.where(inside[:, None, None], _interp(w, om, A), self.A_inf)
        out_B = np.where(inside[:, None, None], _interp(w, om, B), 0.0)
        d = np.arange(3)
        out_B[:, d, d] = np.maximum(out_B[:, d, d], 0.0)     # a BEM's noise below 0 (check() refuses more) is none
        out_X = np.where(inside[:, None], _interp(w, om, X.real) + 1j * _interp(w, om, X.imag), 0.0)
        return out_A, out_B, out_X

    def resolved(self) -> "HydroCoefficients":
        """These coefficients up to the first frequency where the surge or pitch radiation damping
        turns negative past the noise (B_ii < -B_NEGATIVE_TOL max |B_ii|): a BEM mesh's panels too
        coarse for the waves there; the frequencies dropped are said in ``info["dropped"]``.
        Heave's damping, which at those frequencies is physically near 0 (e^(-2 k d) of the
        surface's for a column of draft d), turns negative first, on a wide hull: there it is
        taken as 0 (``info["heave_damping_clipped"]``), not a reason to drop the surge and pitch
        that the mesh still resolves."""
        diag = np.einsum("nii->ni", self.B)
        scale = np.maximum(np.abs(diag).max(axis=0), 1e-300)
        negative = diag < -B_NEGATIVE_TOL * scale
        out, info = self, dict(self.info)
        if negative[:, 1].any():
            B = self.B.copy()
            B[:, 1, 1] = np.maximum(B[:, 1, 1], 0.0)
            info["heave_damping_clipped"] = dict(from_rad_s=float(self.omega[int(np.argmax(negative[:, 1]))]),
                                                 why="heave's radiation damping below the BEM's noise: taken as 0")
            out = replace(out, B=B, info=info)
        bad = np.nonzero(negative[:, 0] | negative[:, 2])[0]
        if not bad.size or bad[0] < 2:
            return out
        k = int(bad[0])
        info = dict(info, dropped=dict(from_rad_s=float(self.omega[k]), count=int(len(self.omega) - k),
                                       why="negative radiation damping: the mesh does not resolve these waves"))
        return replace(out, omega=self.omega[:k], A=self.A[:k], B=out.B[:k], X=self.X[:k], info=info)

    @property
    def band(self):
        """(lo, hi) rad/s: the frequencies solved."""
        return float(self.omega[0]), float(self.omega[-1])

    # -- files -----------------------------------------------------------------------------
    def save(self, path) -> Path:
        """An .npz of the coefficients (written whole: tlpgen.files.atomic_write)."""
        from ..files import atomic_write
        buf = io.BytesIO()
        np.savez(buf, omega=self.omega, A=self.A, B=self.B, X=self.X, A_inf=self.A_inf, A_0=self.A_0, C=self.C,
                 z_ref=self.z_ref, meta=json.dumps(dict(format=FORMAT, source=self.source, info=self.info)))
        return atomic_write(Path(path), buf.getvalue())

    @classmethod
    def load(cls, path, what: str = "hydro coefficients file") -> "HydroCoefficients":
        """Read :meth:`save`'s file (through tlpgen.files: a regular file of sensible size)."""
        from ..files import read_bytes
        try:
            with np.load(io.BytesIO(read_bytes(path, what)), allow_pickle=False) as f:
                meta = json.loads(str(f["meta"]))
                if meta.get("format") != FORMAT:
                    raise InputError(f"{what} {path}: format {meta.get('format')!r}, not {FORMAT}: compute it again")
                return cls(**{k: f[k] for k in ("omega", "A", "B", "X", "A_inf", "A_0", "C")},
                           z_ref=float(f["z_ref"]), source=meta["source"], info=meta["info"])
        except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
            raise InputError(f"{what} {path}: is not a coefficients file tlpgen wrote ({exc})") from None


def _interp(w, om, values):
    """Linear interpolation of values (n x ...) at w over om, entry by entry."""
    flat = values.reshape(len(om), -1)
    return np.stack([np.interp(w, om, flat[:, j]) for j in range(flat.shape[1])], axis=-1).reshape(
        (len(w),) + values.shape[1:])


def hull_key(platform, mesh: str) -> str:
    """What a hull's coefficients depend on, as 16 hex digits: its column's diameter and draft, the
    water's depth and density, gravity, and the mesh (not the masses: the reference point is
    moved to G afterwards, :meth:`HydroCoefficients.about`)."""
    s = platform.site
    key = dict(D=platform.diameter, d=platform.draft, h=s.water_depth, rho=s.rho_water, g=s.g, mesh=mesh)
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
