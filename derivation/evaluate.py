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


class _PitchTrig:
    """The math namespace with cos and sin of the pitch symbol replaced by the given symbols: the
    pieces of a right-hand side take (cos x5, sin x5), computed once per evaluation."""

    def __init__(self, ns, x5, trig):
        self._ns, self._x5, self._trig = ns, x5, trig

    def cos(self, a):
        return self._trig[0] if a is self._x5 else self._ns.cos(a)

    def sin(self, a):
        return self._trig[1] if a is self._x5 else self._ns.sin(a)

    def __getattr__(self, name):
        return getattr(self._ns, name)


def _with_trig(ns, q):
    trig = [ns.symbol("cos_x5"), ns.symbol("sin_x5")]
    return _PitchTrig(ns, q[2], trig), trig


def _field_major(rows):
    """Rows of per-point fields as one flat list, field by field (the C point loops' layout)."""
    return [row[k] for k in range(len(rows[0])) for row in rows]


def model_functions(ns, grid: m.Grid, linear: bool = True):
    """The model's pieces as named functions: name -> ([(argument name, [symbols])], [outputs]).

    One table serves the Python evaluators, the C code generators and the manifest. With
    ``linear``, also the symbolic Jacobians of spec section 10 (slow to build in SymPy)."""
    P = m.Params.symbols(ns)
    p = [getattr(P, k) for k in m.PARAMETER_NAMES]
    t, eta_c, u_turb = (ns.symbol(s) for s in ("t", "eta_c", "u_turb"))
    y = [ns.symbol(f"y{i}") for i in range(6)]
    q, qd = y[:3], y[3:]
    comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
    wave = [ns.symbol(f"wave_load_{i}") for i in range(6)]
    wind = [ns.symbol(f"wind_load_{i}") for i in range(3)]
    Mq = m.mass_matrix(ns, q, eta_c, P)
    nt, trig = _with_trig(ns, q)   # the right-hand side's pieces take cos x5, sin x5
    table = {
        "pitch_trig": ([("q", q)], [ns.cos(q[2]), ns.sin(q[2])]),
        "probe": ([("q", q), ("trig", trig), ("p", p)], [m.surface_probe_x(nt, q, P)]),
        "ramp": ([("t", [t]), ("p", p)], [m.ramp(ns, t, P)]),
        "constants": ([("comp", comp), ("p", p)], m.component_constants(ns, comp, P)),
        # fixed for a run: the wet points in the body frame and the tower's drag points, field by field
        "body_points": ([("p", p)], _field_major(m.body_points(ns, P, grid))),
        "tower_points": ([("p", p)], _field_major(m.tower_points(ns, P, grid))),
        "wetted_length": ([("q", q), ("trig", trig), ("eta_c", [eta_c]), ("p", p)], [m.wetted_length(nt, q, eta_c, P)]),
        # q''(3), then the loads: wave (3), wind (3), wave out of plane (3): TLP_NACC in tlp_b.h
        "accelerations": ([("q", q), ("trig", trig), ("qd", qd), ("eta_c", [eta_c]), ("wave", wave), ("wind", wind),
                           ("p", p)], m.accelerations(nt, q, qd, eta_c, wave, wind, P) + wave[:3] + wind + wave[3:]),
        "restoring": ([("q", q), ("p", p)], m.restoring_b(ns, q, P)),
        "restoring_c": ([("q", q), ("p", p)], m.restoring_c(ns, q, P)),
        "tensions": ([("q", q), ("p", p)], [leg[0] for leg in m.leg_tethers(ns, q, P)]),
        "mass": ([("q", q), ("eta_c", [eta_c]), ("p", p)], [Mq[i][j] for i in range(3) for j in range(3)]),
        "damping": ([("p", p)], m.rayleigh_damping(ns, P)),
        "rest_diagonals": ([("p", p)], [v for part in m.rest_diagonals(ns, P) for v in part]),
    }
    if linear:
        still = m.wave_loads(ns, q, m.wet_strips(ns, q, qd, 0, P, grid), [0] * (m.N_KIN * grid.n_wet), P,
                             grid)  # the body's motion in still water
        f_still = y[3:] + m.accelerations(ns, q, qd, 0, still, m.wind_loads(ns, q, qd, u_turb, P, grid), P)
        table.update({
            # df/dy of the still-water (and steady-wind) right-hand side, row-major 6 x 6
            "jacobian_still": ([("y", y), ("u_turb", [u_turb]), ("p", p)], ns.jacobian(f_still, y)),
            "stiffness_b": ([("q", q), ("p", p)], ns.jacobian(m.restoring_b(ns, q, P), q)),
            "stiffness_c": ([("q", q), ("p", p)], ns.jacobian(m.restoring_c(ns, q, P), q)),
            "tensions_jacobian": ([("q", q), ("p", p)], ns.jacobian([leg[0] for leg in m.leg_tethers(ns, q, P)], q)),
        })
    return table


def point_functions(ns):
    """The model's per-point pieces, each a loop over n points in C (so that the sea is any
    number of components without regenerating, and the loops vectorise): name -> (scalar
    arguments, per-point arguments, outputs per point, kind). Kind "each" adds output j of
    point i to out[j n + i], "set" writes it there, "sum" adds the sum over the points to out[j].
    ``pose``: the wet points' STRIP_FIELDS at the pose q, q' from their BODY_FIELDS;
    ``phases``: cos and sin of one component's phase at the point's x; ``elevations``: eta of
    one component from its cos (m, Eq. 22; ``surface``: the same from x, for the probe, which
    needs no sin); ``field``: u, w, du/dt, dw/dt, p of one component
    (Eqs. 23-26) from its cos and sin, at the point's depth stretched with the local total
    elevation eta (the phases are computed once for both: 3 transcendentals a point, not 4);
    ``line_loads``, ``keel_loads``: the wave loads of the points (Eqs. 37-39); ``wind_loads``:
    the tower points' drag (Eq. 43)."""
    P = m.Params.symbols(ns)
    p = [getattr(P, k) for k in m.PARAMETER_NAMES]
    t, r, x, z, eta = (ns.symbol(s) for s in ("t", "r", "x", "z", "eta"))
    comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
    aux = [ns.symbol(f"aux_{j}") for j in range(3)]
    cs = [ns.symbol("cos_th"), ns.symbol("sin_th")]
    y = [ns.symbol(f"y{i}") for i in range(6)]
    q, qd, lw, u_turb = y[:3], y[3:], ns.symbol("l_w"), ns.symbol("u_turb")
    nt, trig = _with_trig(ns, q)
    body = [(f, ns.symbol(f)) for f in m.BODY_FIELDS]
    tower = [(f, ns.symbol(f)) for f in m.TOWER_FIELDS]
    strip = [(f, ns.symbol(f)) for f in m.STRIP_FIELDS]
    kin = [(f, ns.symbol(f)) for f in KIN_NAMES]

    def loads(keel):
        s = m.strip_of([v for _, v in strip])
        return ([("q", q), ("p", p)], strip + kin, m.strip_wave_load(ns, q, s, [v for _, v in kin], P, keel), "sum")
    return {
        "phases": ([("comp", comp), ("tr", [t, r])], [("x", x)], list(m.wave_phase(ns, comp, x, t)), "set"),
        "elevations": ([("comp", comp), ("tr", [t, r])], [("cos_th", cs[0])], [m.wave_elevation(ns, comp, cs, r)],
                       "each"),
        "surface": ([("comp", comp), ("tr", [t, r])], [("x", x)],
                    [m.wave_elevation(ns, comp, m.wave_phase(ns, comp, x, t), r)], "each"),
        "field": ([("comp", comp), ("aux", aux), ("tr", [t, r]), ("p", p)],
                  [("z", z), ("eta", eta), ("cos_th", cs[0]), ("sin_th", cs[1])],
                  list(m.wave_kinematics(ns, comp, aux, cs, z, eta, r, P)), "each"),
        "line_loads": loads(keel=False),
        "keel_loads": loads(keel=True),
        "pose": ([("q", q), ("trig", trig), ("qd", qd), ("lw", [lw]), ("p", p)], body,
                 m.strip_fields(m.strip_at(nt, q, qd, lw, [v for _, v in body], P)), "set"),
        "wind_loads": ([("q", q), ("trig", trig), ("qd", qd), ("u_turb", [u_turb]), ("p", p)], tower,
                       m.tower_point_load(nt, q, qd, u_turb, [v for _, v in tower], P), "sum"),
    }


KIN_NAMES = ("ku", "kw", "kax", "kaz", "kp")  # the field's outputs as the loads' point arguments


class Evaluator:
    """Evaluators of the model pieces for one engine and one grid, staged as the compiled
    driver is: surface probe -> free surface -> wet points -> wave field at each point (a sum
    over components) -> the points' wave loads, the tower's wind loads -> accelerations.
    ``composed`` (CasADi only) is the whole right-hand side as one graph, which checks the staging."""

    def __init__(self, name: str, grid: m.Grid = m.Grid(), linear: bool = False):
        self.ns = ns = engine(name)
        self.grid = grid
        self.functions = {k: ([a for _, a in args], outs)
                          for k, (args, outs) in model_functions(ns, grid, linear=linear).items()}
        self.functions.update({k: ([a for _, a in args] + [[s for _, s in pts]], outs)
                               for k, (args, pts, outs, _) in point_functions(ns).items()})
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
            return lambda *a: np.array(np.broadcast_arrays(*fn(*[np.asarray(x, float) for x in a])), dtype=float)
        ca = self.ns.ca
        fn = ca.Function("f", [ca.vertcat(*a) for a in args], [ca.vertcat(*outs)])
        return lambda *a: np.array(fn(*[np.asarray(x, float) for x in a])).ravel()

    def __call__(self, name, *args):
        if name not in self._compiled:  # compiled on first use
            self._compiled[name] = self._compile(*self.functions[name])
        return self._compiled[name](*args)

    def at_points(self, name, *args, points):
        """A point function at each row of ``points`` (n x per-point arguments): n x outputs
        (one broadcast call for SymPy's NumPy functions, a call per point for CasADi's)."""
        points = np.atleast_2d(points)
        if self.ns.name == "sympy":
            return self(name, *args, points.T).T
        return np.array([self(name, *args, row) for row in points])

    def with_damping(self, pvec: np.ndarray) -> np.ndarray:
        """The parameter vector with c11, c33, c55 filled from Eq. 21."""
        out = np.array(pvec, float)
        idx = [m.PARAMETER_NAMES.index(k) for k in ("c11", "c33", "c55")]
        out[idx] = self("damping", out)
        return out

    # -- the staged right-hand side, as the compiled driver evaluates it -------------------------
    def sea_state(self, t, y, comps, p):
        """Free surface at the column, the wet points (n_wet x STRIP_FIELDS) and the kinematics
        there (n_wet x u, w, du/dt, dw/dt, p)."""
        q, qd = y[:3], y[3:]
        tr, trig = [t, self("ramp", [t], p)[0]], self("pitch_trig", q)

        x_c = np.atleast_1d(self("probe", q, trig, p))
        eta_c = sum(self.at_points("surface", c, tr, points=x_c[:, None])[0, 0] for c in comps)
        body = self("body_points", p).reshape(len(m.BODY_FIELDS), -1).T
        pts = self.at_points("pose", q, trig, qd, self("wetted_length", q, trig, [eta_c], p), p, points=body)
        cs = [self.at_points("phases", c, tr, points=pts[:, :1]) for c in comps]  # per component, n x (cos, sin)
        eta = sum((self.at_points("elevations", c, tr, points=ph[:, :1])[:, 0] for c, ph in zip(comps, cs)),
                  np.zeros(len(pts)))
        kin = sum((self.at_points("field", c, self("constants", c, p), tr, p, points=np.column_stack([pts[:, 1], eta, ph]))
                   for c, ph in zip(comps, cs)), np.zeros((len(pts), m.N_KIN)))
        return eta_c, trig, pts, kin

    def loads(self, t, y, comps, u_turb, p):
        """(q'' (3), wave force (3), wind force (3), out-of-plane wave loads (3)) at (t, y)."""
        eta_c, trig, pts, kin = self.sea_state(t, y, comps, p)
        rows, n = np.column_stack([pts, kin]), self.grid.n_line
        wave = (self.at_points("line_loads", y[:3], p, points=rows[:n]).sum(axis=0)
                + self.at_points("keel_loads", y[:3], p, points=rows[n:]).sum(axis=0))
        tower = self("tower_points", p).reshape(len(m.TOWER_FIELDS), -1).T
        wind = self.at_points("wind_loads", y[:3], trig, y[3:], [u_turb], p, points=tower).sum(axis=0)
        out = self("accelerations", y[:3], trig, y[3:], [eta_c], wave, wind, p)
        return out[0:3], out[3:6], out[6:9], out[9:12]

    def rhs(self, t, y, comps, u_turb, p):
        """f(t, y) = (q', q'') of Eq. 44."""
        return np.concatenate([np.asarray(y[3:], float), self.loads(t, y, comps, u_turb, p)[0]])
