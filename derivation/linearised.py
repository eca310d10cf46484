"""The linearisation's pieces (MODEL.md section 10): df/dy of the still-water right-hand side,
composed from the stage table, and the tangent stiffness of the restoring forces and tensions."""
from __future__ import annotations

from types import SimpleNamespace

from . import model as m
from . import stages
from .pieces import field_major, flat_functions, state_symbols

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
    # one wave component (N_WAVE values) on the body at q at rest: the stages' wave loads
    comp, t_w = [ns.symbol(f"wc_{i}") for i in range(m.N_WAVE)], ns.symbol("t_w")
    wet = stages.compose(ns, strips, [comp], t_w, [0.0] * 6, 0.0, flat, p)
    dq, dc, dp = ([ns.symbol(f"{k}_{i}") for i in range(n)] for k, n in (("dq", 3), ("dc", m.N_WAVE), ("dp", len(p))))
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
        # and of the spectral answer (tlpgen.spectral_gradients), each along a direction (one field's
        # tangent: their size grows with the graph, not with the parameters): the Rayleigh damping's
        # d/dp, the body points' (field-major, as body_points), one wave component's loads (F_x,
        # F_z, M_y) on the body at rest at time t_w along (dc, dp), and the tensions' d/dq along (dq, dp)
        "damping_p": ([("p", p)], ns.jacobian_dag(m.rayleigh_damping(ns, P), p)),
        "body_points_jvp": ([("p", p), ("dp", dp)], ns.jvp_dag(field_major(m.body_points(ns, P, strips)), p, dp)),
        "wave_loads_jvp": ([("t_w", [t_w]), ("comp", comp), ("p", p), ("dc", dc), ("dp", dp)],
                           ns.jvp_dag(wet["wave"][:3], comp + list(p), dc + dp)),
        "tensions_jacobian_jvp": ([("q", q), ("p", p), ("dq", dq), ("dp", dp)],
                                  ns.jvp_dag(ns.derivatives(m.leg_tensions(ns, q, P), q), list(q) + list(p), dq + dp)),
    }


def all_functions(ns, strips: m.Strips, linear: bool = True):
    """Every flat piece, and with ``linear`` the Jacobians (slower to build in SymPy)."""
    out = flat_functions(ns, strips)
    if linear:
        out.update(jacobian_functions(ns, strips, dict(out)))
    return out
