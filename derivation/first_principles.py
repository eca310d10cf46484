"""Layer C: linearised matrices from first principles, and B's beside them.

``tether_stiffness`` is the public function of the spec: the tethers' linearised restoring
matrix (surge, heave, pitch) about any reference point, for any platform. ``tangent_matrices``
gives the tangent stiffness and mass at rest of layers B and C for the report and the tests.
All derivatives are CasADi's exact algorithmic ones of the model functions in
:mod:`derivation.model`.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import casadi as ca
import numpy as np

from . import model as m
from .evaluate import parameter_vector
from .mathns import CasadiMath


def tether_stiffness(platform=None, about=(0.0, None), *, n_tethers=None, ea=None, length=None,
                     pretension=None, fairlead_radius=None, fairlead_z=None, heading_deg=0.0):
    """Linearised tether restoring matrix K (3 x 3: surge m, heave m, pitch rad -> N, N, N m)
    of the exact tether geometry, for displacements of the reference point ``about`` = (x, z)
    (m, inertial at rest; z None = the platform's system CG) and moments about it.

    Tethers: ``n_tethers`` over 4 legs at azimuths heading + k 90 deg, fairleads at radius
    ``fairlead_radius`` and height ``fairlead_z`` (m), anchors straight below, tension
    T0 + (EA/L)(l - L). Any of the values can be given; the rest come from ``platform``
    (a tlpgen Platform). K is symmetric (the tethers are conservative)."""
    dv = platform.derived if platform is not None else None

    def pick(value, default):
        if value is None:
            if dv is None:
                raise ValueError("tether_stiffness: give a platform or every tether value")
            return default()
        return float(value)

    n_t = pick(n_tethers, lambda: platform.n_tethers)
    EA = pick(ea, lambda: platform.tether_ea)
    L = pick(length, lambda: dv.L)
    T0 = pick(pretension, lambda: dv.T0)
    P_a = pick(fairlead_radius, lambda: dv.P_a)
    z_f = pick(fairlead_z, lambda: -platform.draft)
    x_ref, z_ref = float(about[0]), pick(about[1], lambda: dv.z_G)
    ns = CasadiMath()
    q = ca.SX.sym("q", 3)
    Q = [0, 0, 0]
    for leg in range(4):
        cp, sp = m.leg_direction(SimpleNamespace(cos_beta=math.cos(math.radians(heading_deg)),
                                                 sin_beta=math.sin(math.radians(heading_deg))), leg)
        a, b = P_a * cp - x_ref, P_a * sp
        P = SimpleNamespace(z_G=z_ref, dh=z_ref - z_f, T0=T0, EA=EA, L=L)
        x, y, zz, _, _ = m.body_point(ns, [q[0], q[1], q[2]], (0, 0, 0), P, a, b, z_f - z_ref)
        dx, dy, dz = a - x, b - y, (z_f - L) - zz
        ln = ca.sqrt(dx ** 2 + dy ** 2 + dz ** 2)
        T = T0 + EA / L * (ln - L)
        g = m.generalised([q[0], q[1], q[2]], P, x, zz, n_t / 4 * T * dx / ln, n_t / 4 * T * dz / ln)
        Q = [Q[j] + g[j] for j in range(3)]
    J = ca.Function("J", [q], [-ca.jacobian(ca.vertcat(*Q), q)])
    return np.array(J(np.zeros(3)))


def _casadi_function(build):
    ns = CasadiMath()
    P = m.Params.symbols(ns)
    p = ca.vertcat(*[getattr(P, k) for k in m.PARAMETER_NAMES])
    q = ca.SX.sym("q", 3)
    out = build(ns, [q[0], q[1], q[2]], P)
    return ca.Function("f", [q, p], [out])


def tangent_matrices(values: dict):
    """Tangent stiffness and mass at rest in still water, layers B and C (3 x 3 each)."""
    pv = parameter_vector(values)
    KB = _casadi_function(lambda ns, q, P: ca.jacobian(ca.vertcat(*m.restoring_b(ns, q, P)), ca.vertcat(*q)))
    KC = _casadi_function(lambda ns, q, P: ca.jacobian(ca.vertcat(*m.restoring_c(ns, q, P)), ca.vertcat(*q)))

    def mass(layer):
        return _casadi_function(lambda ns, q, P: ca.vertcat(*[ca.horzcat(*row) for row in
                                                              m.mass_matrix(ns, q, 0, P, layer=layer)]))
    z = np.zeros(3)
    return dict(K_B=np.array(KB(z, pv)), K_C=np.array(KC(z, pv)),
                M_B=np.array(mass("B")(z, pv)), M_C=np.array(mass("C")(z, pv)))
