"""The right-hand side's tangent pieces: the forward sensitivities of a run (MODEL.md section 10.4).

A run's sensitivity s = dy/dp along a design direction obeys s' = f_y s + f_p dp. The driver
computes f_y s + f_p dp with the stages of :data:`derivation.stages.RHS` in tangent mode, from
the same pieces:

- every piece a stage applies has a ``<piece>_jvp``: its outputs' directional derivative along
  tangents of its arguments (``dot_<argument>``), by forward mode over the piece's own
  expressions: CasADi's, or SymPy's over one temporary per operation
  (:meth:`derivation.mathns.SymPyMath.forward`; a point loop's after the printer has split it at
  its parameter switches, so a :class:`derivation.mathns.Tangent` until then), whose size is a
  small multiple of the piece's where differentiating whole trees and eliminating common
  subexpressions after made line_loads' tangent take 8 times its piece's time (perf). The time, the start-up
  ramp, the turbulence and the potential-flow loads have none: they do not move with the design
  (:data:`derivation.stages.HELD`);
- the sea hooks with their spatial derivatives at the wet points, summed over the components
  like the hooks themselves (the direct sum), each one component's value and then its
  derivatives, in one loop that shares their transcendentals: ``surface_dx`` (eta, d eta / dx
  from x), ``elevations_dx`` (the same from the phases' cos and sin, which the elevations
  compute) and ``field_d`` (kin, d kin / dx, d kin / dz', d kin / dD). The phase theta = k x -
  omega t + phi moves with x at the rate k, so d cos theta / dx = -k sin theta and d sin theta /
  dx = k cos theta. d kin / dD is the MacCamy-Fuchs factors' (c_re, c_im of each component, the
  column's diameter D in them; MODEL.md section 7): the component's ``dcomp``, d (c_re, c_im) / dD
  (0 without mcf), seeds them. They do not depend on the direction, so the driver computes them
  once per right-hand side, whatever the number of directions.

The sea's own parameters (the water depth, density, gravity and the ramp's duration) are read
by the hooks, whose derivatives here are along x and z' only: :func:`sea_parameters` lists them
(the manifest's ``sea_parameters``), and the runtime refuses a direction that moves one.
"""
from __future__ import annotations

from . import model as m
from . import stages
from .mathns import Tangent
from .pieces import point_functions
from .stages import HELD

PREFIX = "dot_"


def _seeds(ns, args, prefix=PREFIX):
    """[(name, symbols)] -> ([(dot_name, tangent symbols)], {symbol: tangent symbol}) of the args that move."""
    dots, seed = [], {}
    for name, syms in args:
        if name in HELD:
            continue
        d = [ns.symbol(prefix + str(s)) for s in syms]
        dots.append((prefix + name, d))
        seed.update(zip(syms, d))
    return dots, seed


def _along(ns, outs, seed, dag):
    """sum_j d outs / d v_j seed[v_j]: a :class:`derivation.mathns.Dag` (``dag``; CasADi's are
    graphs) or plain expressions (the sea hooks' derivatives, whose CSE is their loop's)."""
    if ns.name == "casadi" or dag:
        return ns.jvp_dag(list(outs), list(seed), list(seed.values()))
    sp = ns.sp
    out = []
    for e in outs:
        e = sp.sympify(e)
        out.append(sp.Add(*[ns._diff(e, s) * seed[s] for s in e.free_symbols if s in seed]))
    return out


def stage_pieces():
    """The pieces (flat, point) the right-hand side's stages apply, sea hooks and the ramp aside."""
    flat = [st.fn for st in stages.RHS if not st.over and st.fn != "ramp"]
    point = [st.fn for st in stages.RHS if st.over and st.fn not in stages.SEA_HOOKS]
    return flat, point


def flat_tangents(ns, flat):
    """name_jvp -> ([(argument, symbols)] + [(dot_argument, tangents)], outputs) of each flat
    piece the stages apply; also ``tower_points_jvp`` (the run's fixed tower points along dp)."""
    out = {}
    names, _ = stage_pieces()
    for name in names + ["tower_points"]:
        args, outs = flat[name]
        dots, seed = _seeds(ns, args)
        out[f"{name}_jvp"] = (list(args) + dots, _along(ns, outs, seed, dag=True))
    return out


def point_tangents(ns):
    """name_jvp -> (scalars + their tangents, per-point arguments + theirs, outputs, kind) of each
    point piece the stages apply, and the sea hooks' spatial derivatives of the direct sum."""
    loops = point_functions(ns)
    _, names = stage_pieces()
    out = {}
    for name in names:
        scalars, pts, outs, kind = loops[name]
        dots, seed = _seeds(ns, scalars)
        dpts = [(PREFIX + a, ns.symbol(PREFIX + str(s))) for a, s in pts]
        seed.update({s: d for (_, s), (_, d) in zip(pts, dpts)})
        along = Tangent(list(outs), seed) if ns.name == "sympy" else _along(ns, outs, seed, dag=True)
        out[f"{name}_jvp"] = (list(scalars) + dots, list(pts) + dpts, along, kind)
    out.update(_sea_derivatives(ns, loops))
    return out


def _sea_derivatives(ns, loops):
    comp = loops["phases"][0][0][1]
    k = comp[2]
    x = loops["surface"][1][0][1]
    scal_s, _, (surface,), _ = loops["surface"]
    scal_e, _, (elevation,), _ = loops["elevations"]
    scal_f, pts_f, kin, _ = loops["field"]
    zs, cos_th, sin_th = (s for _, s in pts_f)
    moved = {cos_th: -k * sin_th, sin_th: k * cos_th}      # d (cos, sin) theta / dx
    dfactor = [ns.symbol("dc_re"), ns.symbol("dc_im")]       # d (c_re, c_im) / dD of the component
    along_d = dict(zip(comp[4:6], dfactor))
    return {
        "surface_dx": (scal_s, [("x", x)], [surface] + list(ns.derivatives([surface], [x])), "each"),
        "elevations_dx": (scal_e, [("cos_th", cos_th), ("sin_th", sin_th)],
                          [elevation] + list(_along(ns, [elevation], moved, False)), "each"),
        "field_d": (list(scal_f) + [("dcomp", dfactor)], pts_f,
                    list(kin) + list(_along(ns, kin, moved, False)) + list(ns.derivatives(kin, [zs]))
                    + list(_along(ns, kin, along_d, False)), "each"),
    }


def sea_parameters(ns) -> list:
    """The parameters the sea hooks and the ramp read (their tangents are not followed)."""
    loops = point_functions(ns)
    used = set()
    for name in ("phases", "elevations", "surface", "field"):
        scalars, pts, outs, _ = loops[name]
        for e in outs:
            used |= ns.sp.sympify(e).free_symbols
    P = m.Params.symbols(ns)
    consts = m.component_constants(ns, [ns.symbol(f"wave_{j}") for j in range(m.N_WAVE)], P)
    for e in list(consts) + [m.ramp(ns, ns.symbol("t"), P)]:
        used |= ns.sp.sympify(e).free_symbols
    return [n for n in m.PARAMETER_NAMES if getattr(P, n) in used]
