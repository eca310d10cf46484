"""The potential-flow coefficients' derivatives along platform fields (MODEL.md section 10.5):
central differences of the coefficients a run uses (tlpgen.hydro.store.coefficients, about G),
each side a platform of its own. The hull's BEM solve reads its column's diameter and draft
(tlpgen.hydro.coefficients.hull_key): along those two a side is a Capytaine solve (40-50 s for
model 1's default mesh, cached by the store, so a design's gradient costs 4 solves once); along
the others (the CG's height, the masses) the solve is the same and only the move to G
(HydroCoefficients.about) changes, smoothly: their differences are at a step of KEPT_STEP, with
no solve. The mesh is the design's for both sides (tlpgen.compiled.mesh_for), so that a side does
not change meshes."""
from __future__ import annotations

import dataclasses
import sys

import numpy as np

from ..display import counted
from ..dual import field_scales
from .coefficients import hull_key
from .store import cache_path, coefficients, shipped_path

STEP = 1e-2   # relative step of the differences (assumption, measured: at 1e-2 and 5e-3 model 1's d/dD of its
              # pitch period agreed within 0.3 %; below, the mesh's own re-panelling noise grows as 1/step)
KEPT_STEP = 1e-6  # along a field the hull does not read: the same solve moved to another G (rounding 1e-16 / 1e-6)


def coefficient_tangents(platform, fields, mesh: str, omegas=None, step: float = STEP) -> dict:
    """d/d field of the hull's coefficients about G (per unit of each field): A_inf (n x 3 x 3),
    and with ``omegas`` (rad/s) A(omega) - A_inf, B(omega) (n_omega x n x 3 x 3) and X(omega)
    (n_omega x n x 3, per m of amplitude), as tlpgen.hydro.HydroCoefficients.at gives them."""
    n = len(fields)
    out = dict(A_inf=np.zeros((n, 3, 3)))
    if omegas is not None:
        w = len(omegas)
        out.update(dA=np.zeros((w, n, 3, 3)), B=np.zeros((w, n, 3, 3)), X=np.zeros((w, n, 3), complex))
    for k, f in enumerate(fields):
        x = getattr(platform, f)
        scale = float(field_scales(x))
        moved = dataclasses.replace(platform, **{f: x + step * scale})
        h = (step if hull_key(moved, mesh) != hull_key(platform, mesh) else KEPT_STEP) * scale
        pair = [dataclasses.replace(platform, **{f: x + s * h}) for s in (1, -1)]
        unsolved = [p for p in pair if not (shipped_path(p, mesh).exists() or cache_path(p, mesh).exists())]
        if unsolved and not platform.hydro.wamit:
            print(f"tlpgen: the potential-flow gradient along {f} needs the hull at {f} = "
                  f"{' and '.join(f'{getattr(p, f):.6g}' for p in unsolved)}: {counted(len(unsolved), 'BEM solve')}"
                  f" ({mesh} mesh, about a minute each, once; then cached)",
                  file=sys.stderr, flush=True)
        sides = [coefficients(p, mesh) for p in pair]
        out["A_inf"][k] = (sides[0].A_inf - sides[1].A_inf) / (2 * h)
        if omegas is not None:
            (A1, B1, X1), (A0, B0, X0) = (c.at(omegas) for c in sides)
            out["dA"][:, k] = ((A1 - sides[0].A_inf) - (A0 - sides[1].A_inf)) / (2 * h)
            out["B"][:, k] = (B1 - B0) / (2 * h)
            out["X"][:, k] = (X1 - X0) / (2 * h)
    return out
