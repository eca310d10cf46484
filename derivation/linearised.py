"""The linearisation's pieces (MODEL.md section 10): df/dy of the still-water right-hand side,
composed from the stage table, and the tangent stiffness of the restoring forces and tensions."""
from __future__ import annotations

from types import SimpleNamespace

from . import model as m
from . import stages
from .pieces import flat_functions, state_symbols

# The tethers' own parameters (tether_stiffness's "tp" argument): tethers over 4 legs, EA (N), the
# fairlead-to-anchor distance L (m), the unstretched length L_u (m), the submerged weight w_t
# (N/m), the fairlead radius P_a (m), the reference point's height z_G (m) and its height above
# the fairleads dh (m), the first leg's azimuth (cos, sin), and the reference point's x (m).
TETHER_PARAMETERS = ("n_t", "EA", "L", "L_u", "w_t", "P_a", "z_G", "dh", "cos_beta", "sin_beta", "x_ref")


def jacobian_functions(ns, strips: m.Strips, flat=None):
    """name -> ([(argument, [symbols])], outputs): ``jacobian_still`` (6 x 6, row-major) of the
    still-water right-hand side with steady wind u_turb; ``stiffness_b``, ``stiffness_c``,
    ``tensions_jacobian`` (d/dq of the restoring forces and the legs' tensions); ``tether_stiffness``
    (3 x 3) of the tethers alone for TETHER_PARAMETERS; the design tangents ``*_qp``."""
    q, qd = state_symbols(ns)
    y, u_turb = q + qd, ns.symbol("u_turb")
    still = stages.compose(ns, strips, [], 0.0, y, u_turb, flat)
    p = still["p"]
    P = m.Params(p)
    tp = [ns.symbol(f"tp_{n}") for n in TETHER_PARAMETERS]
    T = SimpleNamespace(**dict(zip(TETHER_PARAMETERS, tp)))
    Q = m.tethers_generalised(ns, q, T, about_x=T.x_ref)
    restoring, eta_c = m.restoring_c(ns, q, P), ns.symbol("eta_c")
    return {
        # the tethers' linearised restoring matrix K = -dQ/dq about any reference point (tlpgen.tethers)
        "tether_stiffness": ([("q", q), ("tp", tp)], ns.jacobian_dag([-v for v in Q], q)),
        "jacobian_still": ([("y", y), ("u_turb", [u_turb]), ("p", p)], ns.jacobian_dag(still["f"], y)),
        "stiffness_b": ([("q", q), ("p", p)], ns.jacobian_dag(m.restoring_b(ns, q, P), q)),
        "stiffness_c": ([("q", q), ("p", p)], ns.jacobian_dag(restoring, q)),
        "tensions_jacobian": ([("q", q), ("p", p)], ns.jacobian_dag(m.leg_tensions(ns, q, P), q)),
        # design tangents (tlpgen.gradients): d/d[q, p] of layer C's restoring forces, of its
        # stiffness (row-major 3 x 3, flattened), of the mass matrix and of the legs' tensions
        "restoring_c_qp": ([("q", q), ("p", p)], ns.jacobian_dag(restoring, q + p)),
        "stiffness_c_qp": ([("q", q), ("p", p)], ns.jacobian_dag(ns.derivatives(restoring, q), q + p)),
        "mass_qp": ([("q", q), ("eta_c", [eta_c]), ("p", p)],
                    ns.jacobian_dag([v for row in m.mass_matrix(ns, q, eta_c, P) for v in row], q + p)),
        "tensions_qp": ([("q", q), ("p", p)], ns.jacobian_dag(m.leg_tensions(ns, q, P), q + p)),
    }


def all_functions(ns, strips: m.Strips, linear: bool = True):
    """Every flat piece, and with ``linear`` the Jacobians (slower to build in SymPy)."""
    out = flat_functions(ns, strips)
    if linear:
        out.update(jacobian_functions(ns, strips, dict(out)))
    return out
