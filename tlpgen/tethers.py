"""The tethers' linearised restoring matrix about any reference point (MODEL.md section 3.2), for
any platform or tether set, from the generated C (the derivation's ``tether_stiffness``: exact
derivatives of layer C's tethers), so that it can be held against other tools' matrices
(HydroDyn's UserLine, MoorPy's) without the derivation's SymPy or CasADi."""
from __future__ import annotations

import math

import numpy as np

from .build import load
from .contract import contract, manifest
from .errors import InputError, check_number, shown


def tether_stiffness(platform=None, about=(0.0, None), at=(0.0, 0.0, 0.0), *, n_tethers=None, ea=None,
                     length=None, unstretched_length=None, pretension=None, weight=None, fairlead_radius=None,
                     fairlead_z=None, heading_deg=0.0) -> np.ndarray:
    """Linearised tether restoring matrix K = -dQ/dq (3 x 3: surge m, heave m, pitch rad -> N, N,
    N m) of layer C's tethers (exact geometry, EA/L_u over the unstretched length, no compression,
    the tendon's weight at the fairlead: MODEL.md section 3.2), for displacements ``at`` of the
    reference point ``about`` = (x, z) (m, inertial at rest; z None: the platform's system CG)
    and moments about it.

    Tethers: ``n_tethers`` over 4 legs at azimuths heading + k 90 deg, fairleads at radius
    ``fairlead_radius`` and height ``fairlead_z`` (m), anchors ``length`` (m) straight below, axial
    stiffness ``ea`` (N), unstretched length ``unstretched_length`` (m) or, instead, the top
    tension at rest ``pretension`` (N), submerged weight ``weight`` (N/m). Any value may be given;
    the rest come from ``platform`` (a tlpgen Platform). K is symmetric at rest (the tethers are
    conservative)."""
    from .params import Platform, unstretched_length as from_pretension
    if platform is not None and not isinstance(platform, Platform):
        raise InputError(f"tether_stiffness: platform = {platform!r}: must be a tlpgen.Platform or None")
    dv = platform.derived if platform is not None else None

    def pick(name, value, default, allowed="a finite number", ok=lambda v: True):
        if value is None:
            if dv is None:
                raise InputError(f"tether_stiffness: {name}: give a platform or every tether value")
            return float(default())
        return check_number(f"tether_stiffness: {name}", value, allowed, ok)
    positive = dict(allowed="a finite number > 0", ok=lambda v: v > 0)

    n_t = pick("n_tethers", n_tethers, lambda: platform.n_tethers, "a whole multiple of 4 (four legs), > 0",
               lambda v: v > 0 and v % 4 == 0)
    EA = pick("ea", ea, lambda: platform.tether_ea, **positive)
    L = pick("length", length, lambda: dv.L, **positive)
    w = pick("weight", weight, lambda: platform.tendon_weight, "a finite number >= 0", lambda v: v >= 0)
    if unstretched_length is None and pretension is not None:
        unstretched_length = from_pretension(pick("pretension", pretension, None, **positive), EA, L, w)
    L_u = pick("unstretched_length", unstretched_length, lambda: dv.L_u, f"> 0 and < length ({L:g} m)",
               lambda v: 0 < v < L)
    z_f = pick("fairlead_z", fairlead_z, lambda: -platform.draft)
    if not isinstance(about, (tuple, list)) or len(about) != 2:
        raise InputError(f"tether_stiffness: about = {about!r}: must be (x m, z m or None)")
    try:
        q = np.array(at, dtype=float)
    except (TypeError, ValueError, OverflowError):
        q = None
    pitch = contract().limits["RUNAWAY_PITCH"]      # as tlpgen.compiled.check_pose's
    if q is None or q.shape != (3,) or not np.all(np.isfinite(q)) or not (abs(q[0]) <= L and abs(q[1]) <= L and
                                                                         abs(q[2]) < pitch):
        raise InputError(f"tether_stiffness: at = {shown(at)}: must be 3 finite numbers (surge m, heave m, pitch rad), "
                         f"the displacements within the tendons' length ({L:g} m), the pitch within {pitch:g} rad")
    within = dict(allowed=f"a number within the tendons' length ({L:g} m) of the origin", ok=lambda v: abs(v) <= L)
    x_ref, z_ref = pick("about[0]", about[0], lambda: 0.0, **within), pick("about[1]", about[1], lambda: dv.z_G, **within)
    beta = math.radians(pick("heading_deg", heading_deg, lambda: 0.0))
    values = dict(n_t=n_t, EA=EA, L=L, L_u=L_u, w_t=w, P_a=pick("fairlead_radius", fairlead_radius, lambda: dv.P_a),
                  z_G=z_ref, dh=z_ref - z_f, cos_beta=math.cos(beta), sin_beta=math.sin(beta), x_ref=x_ref)
    tp = [values[n] for n in manifest()["tether_parameters"]]
    return load("sympy").call("tether_stiffness", q, tp).reshape(3, 3)
