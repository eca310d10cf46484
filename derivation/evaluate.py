"""Numeric evaluation of the symbolic model in either engine (the reference for every check).

``Evaluator("sympy")`` lambdifies the SymPy graph with NumPy; ``Evaluator("casadi")`` wraps
the SX graph in ``casadi.Function``. Both are built from the same functions of
:mod:`derivation.model`; they take flat float arrays in the manifest's orders.
"""
from __future__ import annotations

import numpy as np

from . import model as m
from .mathns import engine


def parameter_vector(values: dict) -> np.ndarray:
    """Pack a name -> value mapping (tlpgen.inputs.parameter_values) in the model's order."""
    return np.array([float(values[n]) for n in m.PARAMETER_NAMES])


def model_functions(ns, grid: m.Grid, linear: bool = True):
    """The model's pieces as named functions: name -> ([(argument name, [symbols])], [outputs]).

    One table serves the Python evaluators, the C code generators and the manifest. With
    ``linear``, also the symbolic Jacobians of spec section 10 (slow to build in SymPy)."""
    P = m.Params.symbols(ns)
    p = [getattr(P, k) for k in m.PARAMETER_NAMES]
    t, x, z, eta_l, eta_c, u_turb, r = (ns.symbol(s) for s in ("t", "x", "z", "eta_l", "eta_c", "u_turb", "r"))
    y = [ns.symbol(f"y{i}") for i in range(6)]
    q, qd = y[:3], y[3:]
    comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
    aux = [ns.symbol(f"aux_{j}") for j in range(3)]
    cs = [ns.symbol("cos_theta"), ns.symbol("sin_theta")]
    kin = [ns.symbol(f"kin{i}") for i in range(m.N_KIN * grid.n_wet)]
    qdd, Fw, Fa, oop = m.accelerations(ns, q, qd, eta_c, kin, u_turb, P, grid)
    Mq = m.mass_matrix(ns, q, eta_c, P)
    table = {
        "probe": ([("q", q), ("p", p)], [m.surface_probe_x(ns, q, P)]),
        "ramp": ([("t", [t]), ("p", p)], [m.ramp(ns, t, P)]),
        "constants": ([("comp", comp), ("p", p)], m.component_constants(ns, comp, P)),
        "phase": ([("comp", comp), ("xt", [x, t])], list(m.wave_phase(ns, comp, x, t))),
        "elevation": ([("comp", comp), ("cs", cs), ("r", [r])], [m.wave_elevation(ns, comp, cs, r)]),
        "kinematics": ([("comp", comp), ("aux", aux), ("cs", cs), ("zer", [z, eta_l, r]), ("p", p)],
                       list(m.wave_kinematics(ns, comp, aux, cs, z, eta_l, r, P))),
        "points": ([("q", q), ("qd", qd), ("eta_c", [eta_c]), ("p", p)], m.wet_points(ns, q, qd, eta_c, P, grid)),
        "accelerations": ([("q", q), ("qd", qd), ("eta_c", [eta_c]), ("kin", kin), ("u_turb", [u_turb]), ("p", p)],
                          qdd + Fw + Fa + oop),
        "restoring": ([("q", q), ("p", p)], m.restoring_b(ns, q, P)),
        "restoring_c": ([("q", q), ("p", p)], m.restoring_c(ns, q, P)),
        "tensions": ([("q", q), ("p", p)], [leg[0] for leg in m.leg_tethers(ns, q, P)]),
        "mass": ([("q", q), ("eta_c", [eta_c]), ("p", p)], [Mq[i][j] for i in range(3) for j in range(3)]),
        "wind_loads": ([("y", y), ("u_turb", [u_turb]), ("p", p)], m.wind_loads(ns, q, qd, u_turb, P, grid)),
        "damping": ([("p", p)], m.rayleigh_damping(ns, P)),
        "rest_diagonals": ([("p", p)], [v for part in m.rest_diagonals(ns, P) for v in part]),
    }
    if linear:
        f_still = y[3:] + m.accelerations(ns, q, qd, 0, [0] * (m.N_KIN * grid.n_wet), u_turb, P, grid)[0]
        table.update({
            # df/dy of the still-water (and steady-wind) right-hand side, row-major 6 x 6
            "jacobian_still": ([("y", y), ("u_turb", [u_turb]), ("p", p)], ns.jacobian(f_still, y)),
            "stiffness_b": ([("q", q), ("p", p)], ns.jacobian(m.restoring_b(ns, q, P), q)),
            "stiffness_c": ([("q", q), ("p", p)], ns.jacobian(m.restoring_c(ns, q, P), q)),
            "tensions_jacobian": ([("q", q), ("p", p)], ns.jacobian([leg[0] for leg in m.leg_tethers(ns, q, P)], q)),
        })
    return table


class Evaluator:
    """Evaluators of the model pieces for one engine and one grid, staged as the compiled
    driver is: surface probe -> free surface -> wet points -> wave field at each point (a sum
    over components) -> accelerations. ``composed`` (CasADi only) is the whole right-hand side
    as one graph, which checks the staging."""

    def __init__(self, name: str, grid: m.Grid = m.Grid(), linear: bool = False):
        self.ns = ns = engine(name)
        self.grid = grid
        self.functions = {k: ([a for _, a in args], outs)
                          for k, (args, outs) in model_functions(ns, grid, linear=linear).items()}
        if ns.name == "casadi":
            P = m.Params.symbols(ns)
            t, u_turb = ns.symbol("t"), ns.symbol("u_turb")
            y = [ns.symbol(f"y{i}") for i in range(6)]
            comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
            f, eta_out, Fw_c, _ = m.regular_rhs(ns, t, y, P, [comp], u_turb, grid)
            p = [getattr(P, k) for k in m.PARAMETER_NAMES]
            self.functions["composed"] = ([[t], y, comp, [u_turb], p], f + [eta_out] + Fw_c)
        self._compiled = {}

    def _compile(self, args, outs):
        if self.ns.name == "sympy":
            import sympy as sp
            fn = sp.lambdify(args, outs, modules="numpy", cse=True)
            return lambda *a: np.array(fn(*[np.asarray(x, float) for x in a]), dtype=float)
        ca = self.ns.ca
        fn = ca.Function("f", [ca.vertcat(*a) for a in args], [ca.vertcat(*outs)])
        return lambda *a: np.array(fn(*[np.asarray(x, float) for x in a])).ravel()

    def __call__(self, name, *args):
        if name not in self._compiled:  # compiled on first use
            self._compiled[name] = self._compile(*self.functions[name])
        return self._compiled[name](*args)

    def with_damping(self, pvec: np.ndarray) -> np.ndarray:
        """The parameter vector with c11, c33, c55 filled from Eq. 21."""
        out = np.array(pvec, float)
        idx = [m.PARAMETER_NAMES.index(k) for k in ("c11", "c33", "c55")]
        out[idx] = self("damping", out)
        return out

    # -- the staged sea state, as the compiled driver evaluates it ---------------------------
    def sea_state(self, t, y, comps, p):
        """Free surface at the column and the kinematics (u, w, du/dt, dw/dt, p) at every wet point."""
        q, qd = y[:3], y[3:]
        r = self("ramp", [t], p)
        aux = [self("constants", c, p) for c in comps]

        def phases(x):
            cs = [self("phase", c, [x, t]) for c in comps]
            return cs, sum(self("elevation", c, s, r)[0] for c, s in zip(comps, cs))
        eta_c = phases(self("probe", q, p)[0])[1]
        pts = self("points", q, qd, [eta_c], p).reshape(-1, 2)
        kin = []
        for x, z in pts:
            cs, eta = phases(x)
            kin.append(sum(self("kinematics", c, a, s, [z, eta, r[0]], p) for c, a, s in zip(comps, aux, cs)))
        return eta_c, np.concatenate(kin)

    def loads(self, t, y, comps, u_turb, p):
        """(q'' (3), wave force (3), wind force (3), out-of-plane wave loads (3)) at (t, y)."""
        eta_c, kin = self.sea_state(t, y, comps, p)
        out = self("accelerations", y[:3], y[3:], [eta_c], kin, [u_turb], p)
        return out[0:3], out[3:6], out[6:9], out[9:12]

    def rhs(self, t, y, comps, u_turb, p):
        """f(t, y) = (q', q'') of Eq. 44."""
        return np.concatenate([np.asarray(y[3:], float), self.loads(t, y, comps, u_turb, p)[0]])
