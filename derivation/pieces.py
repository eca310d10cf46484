"""The model's pieces as named functions of named arguments, in either engine.

One table serves the code generators (``codegen``), the numeric evaluators (``evaluate``), the
stage table of the right-hand side (``stages``) and the manifest: a flat function is
``name -> ([(argument, [symbols])], [outputs])``; a point function (a C loop over n points) is
``name -> (scalar arguments, per-point arguments [(name, symbol)], outputs per point, kind)``.
"""
from __future__ import annotations

from . import contract
from . import model as m


class PitchTrig:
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


def with_trig(ns, q):
    """(namespace reading cos x5, sin x5 from symbols, those two symbols)."""
    trig = [ns.symbol("cos_x5"), ns.symbol("sin_x5")]
    return PitchTrig(ns, q[2], trig), trig


def field_major(rows):
    """Rows of per-point fields as one flat list, field by field (the C point loops' layout)."""
    return [row[k] for k in range(len(rows[0])) for row in rows]


def state_symbols(ns):
    """q (3) and qd (3) symbols of the state y."""
    y = [ns.symbol(f"y{i}") for i in range(6)]
    return y[:3], y[3:]


def _in_slots(values: dict, slots):
    """The values of a dict of expressions in the order of a contract slot table; a slot without
    its expression, or an expression without its slot, stops the generation."""
    names = contract.names(slots)
    if set(values) != set(names):
        raise KeyError(f"the contract's slots {sorted(set(names) - set(values))} have no expression, the expressions "
                       f"{sorted(set(values) - set(names))} no slot (derivation/contract.py, derivation/model.py)")
    return [values[n] for n in names]


def flat_functions(ns, strips: m.Strips):
    """The model's flat pieces: name -> ([(argument, [symbols])], [outputs])."""
    P = m.Params.symbols(ns)
    p = [getattr(P, k) for k in m.PARAMETER_NAMES]
    t, eta_c = ns.symbol("t"), ns.symbol("eta_c")
    q, qd = state_symbols(ns)
    comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
    wave = [ns.symbol(f"wave_load_{i}") for i in range(6)]
    wind = [ns.symbol(f"wind_load_{i}") for i in range(3)]
    hydro = [ns.symbol(f"hydro_load_{i}") for i in range(3)]
    u_turb = ns.symbol("u_turb")
    Mq = m.mass_matrix(ns, q, eta_c, P)
    nt, trig = with_trig(ns, q)   # the right-hand side's pieces take cos x5, sin x5
    acc = dict(zip(("qdd_surge", "qdd_heave", "qdd_pitch"), m.accelerations(nt, q, qd, eta_c, wave, wind, hydro, P)))
    acc.update(zip(("wave_fx", "wave_fz", "wave_my", "wave_fy", "wave_mx", "wave_mz"), wave))
    acc.update(zip(("wind_fx", "wind_fz", "wind_my"), wind))
    rest = m.rest_diagonals(ns, P)
    return {
        "pitch_trig": ([("q", q)], [ns.cos(q[2]), ns.sin(q[2])]),
        "probe": ([("q", q), ("trig", trig), ("p", p)], [m.surface_probe_x(nt, q, P)]),
        "ramp": ([("t", [t]), ("p", p)], [m.ramp(ns, t, P)]),
        "constants": ([("comp", comp), ("p", p)], m.component_constants(ns, comp, P)),
        # fixed for a run: the wet points in the body frame and the tower's drag points, field by field
        "body_points": ([("p", p)], field_major(m.body_points(ns, P, strips))),
        "tower_points": ([("p", p)], field_major(m.tower_points(ns, P, strips))),
        "wetted_length": ([("q", q), ("trig", trig), ("eta_c", [eta_c]), ("p", p)], [m.wetted_length(nt, q, eta_c, P)]),
        # q'' and the loads in the contract's slots (derivation/contract.py: ACC_SLOTS)
        "accelerations": ([("q", q), ("trig", trig), ("qd", qd), ("eta_c", [eta_c]), ("wave", wave), ("wind", wind),
                           ("hydro", hydro), ("p", p)], [acc[s] for s in contract.names(contract.ACC_SLOTS)]),
        "restoring": ([("q", q), ("p", p)], m.restoring_b(ns, q, P)),
        "restoring_c": ([("q", q), ("p", p)], m.restoring_c(ns, q, P)),
        "tensions": ([("q", q), ("p", p)], m.leg_tensions(ns, q, P)),
        # the algebraic output channels in the contract's slots (derivation/contract.py: OUTPUT_SLOTS)
        "outputs": ([("q", q), ("qd", qd), ("u_turb", [u_turb]), ("p", p)],
                    _in_slots(m.output_channels(ns, q, qd, u_turb, P), contract.OUTPUT_SLOTS)),
        "slack_margins": ([("q", q), ("p", p)], m.slack_margins(ns, q, P)),
        "mass": ([("q", q), ("eta_c", [eta_c]), ("p", p)], [Mq[i][j] for i in range(3) for j in range(3)]),
        "damping": ([("p", p)], m.rayleigh_damping(ns, P, rest)),
        "rest_diagonals": ([("p", p)], [v for part in rest for v in part]),
    }


def point_functions(ns):
    """The model's per-point pieces, each a loop over n points in C (so that the sea is any
    number of components without regenerating, and the loops vectorise): name -> (scalar
    arguments, per-point arguments, outputs per point, kind). Kind "each" adds output j of
    point i to out[j n + i], "set" writes it there, "sum" adds the sum over the points to out[j].
    ``pose``: the wet points' STRIP_FIELDS at the pose q, q' from their BODY_FIELDS;
    ``phases``: cos and sin of one component's phase at the point's x; ``elevations``: eta of
    one component from its cos (m, Eq. 22; ``surface``: the same from x, for points that need no
    sin); ``stretch``: the depth z' at which the profiles are evaluated, from the point's z and the
    local total elevation (Wheeler or the other stretchings); ``field``: u, w, du/dt, dw/dt, p of
    one component (Eqs. 23-26) at z' from its cos and sin (the phases are computed once for the
    elevations and the field: 3 transcendentals a point, not 4); ``line_loads``, ``keel_loads``:
    the wave loads of the points (Eqs. 37-39); ``wind_loads``: the tower points' drag (Eq. 43)."""
    P = m.Params.symbols(ns)
    p = [getattr(P, k) for k in m.PARAMETER_NAMES]
    t, r, x, z, eta, zs = (ns.symbol(s) for s in ("t", "r", "x", "z", "eta", "zs"))
    comp = [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)]
    aux = [ns.symbol(f"aux_{j}") for j in range(3)]
    cs = [ns.symbol("cos_th"), ns.symbol("sin_th")]
    q, qd = state_symbols(ns)
    lw, u_turb = ns.symbol("l_w"), ns.symbol("u_turb")
    nt, trig = with_trig(ns, q)
    body = [(f, ns.symbol(f)) for f in m.BODY_FIELDS]
    tower = [(f, ns.symbol(f)) for f in m.TOWER_FIELDS]
    strip = [(f, ns.symbol(f)) for f in m.STRIP_FIELDS]
    kin = [(f, ns.symbol(f)) for f in m.KIN_FIELDS]

    def loads(keel):
        s = m.strip_of([v for _, v in strip])
        return ([("q", q), ("p", p)], strip + kin, m.strip_wave_load(ns, q, s, [v for _, v in kin], P, keel), "sum")
    return {
        "phases": ([("comp", comp), ("tr", [t, r])], [("x", x)], list(m.wave_phase(ns, comp, x, t)), "set"),
        "elevations": ([("comp", comp), ("tr", [t, r])], [("cos_th", cs[0])], [m.wave_elevation(ns, comp, cs, r)],
                       "each"),
        "surface": ([("comp", comp), ("tr", [t, r])], [("x", x)],
                    [m.wave_elevation(ns, comp, m.wave_phase(ns, comp, x, t), r)], "each"),
        "stretch": ([("p", p)], [("z", z), ("eta", eta)], [m.stretched_z(ns, z, eta, P)], "set"),
        "field": ([("comp", comp), ("aux", aux), ("tr", [t, r]), ("p", p)],
                  [("zs", zs), ("cos_th", cs[0]), ("sin_th", cs[1])],
                  list(m.wave_kinematics(ns, comp, aux, cs, zs, r, P)), "each"),
        "line_loads": loads(keel=False),
        "keel_loads": loads(keel=True),
        "pose": ([("q", q), ("trig", trig), ("qd", qd), ("lw", [lw]), ("p", p)], body,
                 m.strip_fields(m.strip_at(nt, q, qd, lw, [v for _, v in body], P)), "set"),
        "wind_loads": ([("q", q), ("trig", trig), ("qd", qd), ("u_turb", [u_turb]), ("p", p)], tower,
                       m.tower_point_load(nt, q, qd, u_turb, [v for _, v in tower], P), "sum"),
    }
