"""The right-hand side of Eq. 44 as one table of stages, run three ways from the same table.

Each :class:`Stage` applies one piece of :mod:`derivation.pieces` (a flat function, or a point
function over a set of points) or one sea hook (the wave field summed over the components) to
named buffers. The same table is

- emitted as C (:func:`c_source`, ``generated/tlp_model_stages.h``) and called by the driver, whose
  sea hooks are the direct per-component sum or the precomputed grid;
- interpreted numerically (:func:`run` with :class:`derivation.evaluate.Evaluator`), the
  reference every compiled result is checked against;
- interpreted symbolically (:func:`compose`), which gives the whole right-hand side as one graph
  for the symbolic Jacobian and for CasADi's cvodes in the bench.

Per-point buffers are field-major (field k of point i at k n + i), as the C point loops read them.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import contract
from . import model as m


@dataclass(frozen=True)
class Stage:
    """A piece (or a sea hook) applied to buffers. ``over``: the point set of a point function
    ("" for a flat one); ``points``: the buffers its per-point arguments are read from, by name
    (a field of a table, or a per-point value buffer); ``out``: the buffer it writes or adds to."""
    fn: str
    out: str
    over: str = ""
    points: tuple = ()


# The right-hand side, in order (the staging of MODEL.md section 9).
RHS = (
    Stage("ramp", "tr[1]"),
    Stage("pitch_trig", "trig"),
    Stage("probe", "x_c"),
    Stage("sea_surface", "eta_c", over="probe", points=("x_c",)),       # the free surface at the column
    Stage("wetted_length", "l_w"),
    Stage("pose", "pts", over="wet", points=("body",)),
    Stage("sea_elevations", "eta", over="wet", points=("pts",)),        # local elevation (and the phases)
    Stage("stretch", "zs", over="wet", points=("pts", "eta")),
    Stage("sea_field", "kin", over="wet", points=("pts", "zs")),        # u, w, du/dt, dw/dt, p at (x, z')
    Stage("line_loads", "wave", over="line", points=("pts", "kin")),
    Stage("keel_loads", "wave", over="keel", points=("pts", "kin")),
    Stage("wind_loads", "wind", over="tower", points=("tower",)),
    Stage("accelerations", "acc"),
)

# The sea hooks: (per-point arguments, outputs per point). The field reads the phases that the
# elevations computed at the same points (the direct sum computes them once for both).
SEA_HOOKS = {"sea_surface": (("x",), 1), "sea_elevations": (("x",), 1), "sea_field": (("x", "zs"), m.N_KIN)}

# The design parameters a sea hook's value moves with (tangent mode): the field's MacCamy-Fuchs
# factors move with the column's diameter (derivation/tangents.py: field_d's last derivative).
SEA_HOOK_PARAMETERS = {"sea_field": ("D",)}

# The pieces' arguments whose tangent is zero (tangent mode, derivation/tangents.py): the time, the
# start-up ramp, the turbulence and the potential-flow loads do not move with the design.
HELD = frozenset({"t", "tr", "u_turb", "hydro"})

# Buffers of fields per point: their fields and their point set.
TABLES = {"body": (m.BODY_FIELDS, "wet"), "tower": (m.TOWER_FIELDS, "tower"),
          "pts": (m.STRIP_FIELDS, "wet"), "kin": (m.KIN_FIELDS, "wet")}
VALUES = {"eta": "wet", "zs": "wet"}          # one value per point
# The pieces' scalar arguments by name -> the buffer that holds them
ARGS = {"t": "t", "tr": "tr", "q": "q", "qd": "qd", "trig": "trig", "p": "p", "eta_c": "eta_c", "lw": "l_w",
        "u_turb": "u_turb", "wave": "wave", "wind": "wind", "hydro": "hydro"}


def point_range(over, strips):
    """[lo, hi) of a point set in a grid's numbering."""
    return {"wet": (0, strips.n_wet), "line": (0, strips.n_line), "keel": (strips.n_line, strips.n_wet),
            "tower": (0, strips.n_tower + 1), "probe": (0, 1)}[over]


def _source_of(name, points):
    """Which of a stage's point buffers holds per-point argument ``name``: (buffer, field or None)."""
    for buf in points:
        if buf in TABLES and name in TABLES[buf][0]:
            return buf, name
        if buf in VALUES and buf == name:
            return buf, None
        if buf == "x_c" and name == "x":
            return buf, None
    if len(points) == 1 and points[0] in VALUES:
        return points[0], None
    raise KeyError(f"no buffer among {points} holds the per-point argument {name!r}")


class Signatures:
    """The argument names of every piece and hook (flat: scalars; point: scalars, per-point)."""

    def __init__(self, flat, points):
        self.flat = {k: [a for a, _ in args] for k, (args, _) in flat.items()}
        self.points = {k: ([a for a, _ in args], [a for a, _ in pts], kind) for k, (args, pts, _, kind) in points.items()}
        self.points.update({k: (["tr"], list(pts), "each") for k, (pts, _) in SEA_HOOKS.items()})


def run(stages, ctx, t, y, u_turb, body, tower, strips, hydro=(0.0, 0.0, 0.0)):
    """Interpret the stages with a context ``ctx`` (numeric or symbolic) that provides
    ``call(fn, args)``, ``loop(fn, scalars, columns)`` and ``sea(fn, scalars, columns)``, and
    ``p`` and ``signatures``; ``hydro`` the potential-flow loads (the driver's). Returns the buffers
    (``acc``, ``eta_c``, ``pts``, ``kin``, ...). Tables are dicts field -> column; sums and
    "each" outputs add to what the buffer holds."""
    env = {"t": [t], "tr": [t, None], "q": list(y[:3]), "qd": list(y[3:6]), "p": ctx.p, "u_turb": [u_turb],
           "body": body, "tower": tower, "hydro": list(hydro)}
    sig = ctx.signatures
    for st in stages:
        if not st.over:
            out = ctx.call(st.fn, [env[ARGS[a]] for a in sig.flat[st.fn]])
            _store(env, st.out, out)
            continue
        scalars, per_point, kind = sig.points[st.fn]
        lo, hi = point_range(st.over, strips)
        cols = []
        for name in per_point:
            buf, field = _source_of(name, st.points)
            col = env[buf][field] if field else env[buf]
            cols.append(col[lo:hi])
        args = [env[ARGS[a]] for a in scalars]
        out = ctx.sea(st.fn, args, cols) if st.fn in SEA_HOOKS else ctx.loop(st.fn, args, cols)
        _store(env, st.out, out, kind=kind, fields=TABLES.get(st.out, (None,))[0])
    return env


def _store(env, name, out, kind="set", fields=None):
    if name == "tr[1]":
        env["tr"] = [env["tr"][0], out[0]]
        return
    if fields is not None:            # a table: one column per field
        value = dict(zip(fields, out))
    elif name in VALUES:
        value = out[0]
    elif name == "eta_c":             # the probe's one point
        value = [out[0][0]]
    else:
        value = list(out)
    if kind == "sum" and name in env:
        value = [a + b for a, b in zip(env[name], value)]
    env[name] = value


def sea_sum(ctx, fn, scalars, cols, comps, aux):
    """The direct sea hooks: the wave field summed over the components (``aux``: each
    component's depth constants). ``sea_elevations`` keeps the phases for ``sea_field``."""
    tr, n = scalars[0], len(cols[0])

    def total(parts, width):
        out = None
        for part in parts:
            out = list(part) if out is None else [_add(o, c) for o, c in zip(out, part)]
        return out if out is not None else [[0] * n for _ in range(width)]
    if fn == "sea_surface":
        return total((ctx.loop("surface", [c, tr], cols) for c in comps), 1)
    if fn == "sea_elevations":
        ctx.phases = [ctx.loop("phases", [c, tr], cols) for c in comps]
        return total((ctx.loop("elevations", [c, tr], [ph[0]]) for c, ph in zip(comps, ctx.phases)), 1)
    return total((ctx.loop("field", [c, a, tr, ctx.p], [cols[1], ph[0], ph[1]])
                  for c, a, ph in zip(comps, aux, ctx.phases)), m.N_KIN)


def _add(a, b):
    """Columns added: symbolic lists element by element, NumPy arrays at once."""
    return [x + y for x, y in zip(a, b)] if isinstance(a, list) else a + b


class _Symbolic:
    """A context that applies the pieces to symbolic arguments: SymPy by substitution, CasADi by
    calling the pieces as Functions (which inlines their graphs)."""

    def __init__(self, ns, strips, comps, flat=None, p=None):
        from . import pieces
        self.ns, self.strips = ns, strips
        self.flat = flat if flat is not None else pieces.flat_functions(ns, strips)
        self.points = pieces.point_functions(ns)
        self.signatures = Signatures(self.flat, self.points)
        if p is None:
            P = m.Params.symbols(ns)
            p = [getattr(P, k) for k in m.PARAMETER_NAMES]
        self.p = list(p)
        self._functions = {}
        self.comps = [list(c) for c in comps]
        self.aux = [self.call("constants", [c, self.p]) for c in self.comps]

    def _apply(self, key, spec, outs, values):
        if self.ns.name == "sympy":
            sp = self.ns.sp
            mapping = {s: v for (_, syms), vals in zip(spec, values) for s, v in zip(syms, vals)}
            return [sp.sympify(o).xreplace(mapping) for o in outs]
        ca = self.ns.ca
        if key not in self._functions:
            self._functions[key] = ca.Function(key, [ca.vertcat(*syms) for _, syms in spec], [ca.vertcat(*outs)])
        res = self._functions[key](*[ca.vertcat(*vals) for vals in values])
        return [res[i] for i in range(len(outs))]

    def call(self, fn, args):
        spec, outs = self.flat[fn]
        return self._apply(fn, spec, outs, args)

    def loop(self, fn, scalars, cols):
        spec, pts, outs, kind = self.points[fn]
        spec = list(spec) + [(a, [s]) for a, s in pts]
        per = [self._apply(fn, spec, outs, list(scalars) + [[c[i]] for c in cols]) for i in range(len(cols[0]))]
        if kind == "sum":
            return [sum(row[j] for row in per) for j in range(len(outs))]
        return [[row[j] for row in per] for j in range(len(outs))]

    def sea(self, fn, scalars, cols):
        return sea_sum(self, fn, scalars, cols, self.comps, self.aux)


def compose(ns, strips, comps, t, y, u_turb, flat=None, p=None):
    """The whole right-hand side as one symbolic graph, by interpreting the stages, for a sea of
    ``comps`` (lists of N_WAVE values or symbols; none: still water): a dict of ``f`` (q', q''),
    ``eta_c``, ``acc`` (TLP_NACC), ``wave`` (the wave loads, the stages' buffer) and ``p``, the
    parameter symbols they are written in (``p``: those to use, default new ones). ``flat``: the
    flat pieces (:func:`derivation.pieces.flat_functions`) if already built."""
    ctx = _Symbolic(ns, strips, comps, flat, p)
    body = dict(zip(m.BODY_FIELDS, _columns(ctx.call("body_points", [ctx.p]), strips.n_wet)))
    tower = dict(zip(m.TOWER_FIELDS, _columns(ctx.call("tower_points", [ctx.p]), strips.n_tower + 1)))
    env = run(RHS, ctx, t, y, u_turb, body, tower, strips)
    return {"f": list(y[3:]) + list(env["acc"][:3]), "eta_c": env["eta_c"][0], "acc": env["acc"],
            "wave": env["wave"], "p": ctx.p}


def _columns(flat, n):
    """A field-major flat list as a list of columns of n points."""
    return [flat[k * n:(k + 1) * n] for k in range(len(flat) // n)]


# -- C ---------------------------------------------------------------------------------------
def _c_buffer(name):
    """A buffer's C expression as a pointer."""
    return {"t": "&t", "q": "y", "qd": "y + 3", "eta_c": "&eta_c", "l_w": "&l_w", "u_turb": "&u_turb",
            "x_c": "&x_c", "tr[1]": "tr + 1"}.get(name, name)


def _c_size(over):
    return {"wet": "TLP_NWET", "tower": "TLP_NTOWER"}[over]


def _c_dot(name):
    """A buffer's tangent as a C pointer (tangent mode: ``dot_`` before its name)."""
    return {"q": "dot_y", "qd": "dot_y + 3", "eta_c": "&dot_eta_c", "l_w": "&dot_l_w", "x_c": "&dot_x_c",
            "acc": "dot_acc"}.get(name, "dot_" + name)


def c_source(flat, points, head):
    """generated/tlp_model_stages.h: the stages as one C function the driver calls, and the
    prototypes of the driver's sea hooks. With ``n_dir`` directions the same function also gives
    the right-hand side's tangents along them (derivation/tangents.py: each stage's ``_jvp``
    piece; a sea hook given d_out, not NULL, also writes there its value and then its spatial
    derivatives, computed once); the arguments in HELD have no tangent."""
    sig = Signatures(flat, points)
    lo_c = {"wet": ("0", "TLP_NWET"), "line": ("0", "TLP_NLINE"), "keel": ("TLP_NLINE", "TLP_NWET"),
            "tower": ("0", "TLP_NTOWER"), "probe": ("0", "1")}
    accumulated = set()
    for st in RHS:
        if st.over and (st.fn in SEA_HOOKS or sig.points[st.fn][2] != "set"):
            accumulated.add(st.out)
    init = lambda b: " = {0.0}" if b in accumulated else ""
    lines = [head, "/* The right-hand side's stages, in the order of derivation/stages.py (RHS). */",
             "#ifndef TLP_B_STAGES_H", "#define TLP_B_STAGES_H", ""]
    for hook, (pts, _) in SEA_HOOKS.items():
        lines.append(f"static void tlp_{hook}(void *sea, const double *tr, long n, "
                     + ", ".join(f"const double *{a}" for a in pts) + ", double *out, double *d_out);")
    lines += ["", "/* acc (TLP_NACC) receives q'' and the loads (hydro: the potential-flow loads, 3); eta_c_out (may be "
              "NULL) the free surface at the column. With n_dir > 0, dacc (n_dir x TLP_NACC) receives their",
              " * derivatives along n_dir directions: dp (n_dir x TLP_NP), dbody (n_dir x TLP_NBODY TLP_NWET), "
              "dtower (n_dir x TLP_NTFIELD TLP_NTOWER), dy (n_dir x 6) (the time, ramp, turbulence and",
              " * potential-flow loads held). */",
              "static void tlp_model_rhs_stages(const double *p, const double *body, const double *tower, void *sea, "
              "double t, const double *y, double u_turb, const double *hydro, double *acc, double *eta_c_out, "
              "long n_dir, const double *dp, const double *dbody, const double *dtower, const double *dy, double *dacc)",
              "{",
              "    double tr[2] = {t, 0.0}, trig[2], x_c = 0.0, eta_c = 0.0, l_w = 0.0;",
              f"    double pts[TLP_NFIELD * TLP_NWET]{init('pts')}, eta[TLP_NWET]{init('eta')}, "
              f"zs[TLP_NWET]{init('zs')}, kin[TLP_NKIN * TLP_NWET]{init('kin')};",
              "    double wave[6] = {0.0}, wind[3] = {0.0};",
              "    double d_eta_c[2], d_eta[2 * TLP_NWET], d_kin[4 * TLP_NKIN * TLP_NWET];"
              "   /* the sea hooks' values, then their d/dx (and d/dz', d/dD) */"]
    tangent = []

    def point_columns(st, dot):
        scalars, per_point, kind = sig.points[st.fn]
        lo, hi = lo_c[st.over]
        if kind != "sum" and lo != "0":
            raise ValueError(f"stage {st.fn}: a per-point output over a part of the points needs its own stride")
        cols = []
        for name in per_point:
            buf, field = _source_of(name, st.points)
            if field is not None:
                fields, over = TABLES[buf]
                base = f"{'dot_' if dot else ''}{buf} + {fields.index(field)} * {_c_size(over)}"
            else:
                base = _c_dot(buf) if dot else _c_buffer(buf)
            cols.append(base if lo == "0" else f"{base} + {lo}")
        return cols, (hi if lo == "0" else f"{hi} - {lo}")

    for st in RHS:
        if not st.over:
            args = [_c_buffer(ARGS[a]) for a in sig.flat[st.fn]]
            lines.append(f"    {contract.PREFIX}_{st.fn}({', '.join(args + [_c_buffer(st.out)])});")
            if st.fn != "ramp":
                dots = [_c_dot(ARGS[a]) for a in sig.flat[st.fn] if a not in HELD]
                tangent.append(f"{contract.PREFIX}_{st.fn}_jvp({', '.join(args + dots + [_c_dot(st.out)])});")
            continue
        scalars = sig.points[st.fn][0]
        cols, n = point_columns(st, False)
        if st.fn in SEA_HOOKS:
            lines.append(f"    tlp_{st.fn}(sea, tr, {n}, {', '.join(cols)}, {_c_buffer(st.out)}, n_dir ? d_{st.out} : NULL);")
            dcols, _ = point_columns(st, True)
            width = SEA_HOOKS[st.fn][1]
            moving = [f"({c})[i]" for c in dcols] + [f"dot_p[{m.PARAMETER_NAMES.index(name)}]  /* {name} */"
                                                    for name in SEA_HOOK_PARAMETERS.get(st.fn, ())]
            terms = " + ".join(f"d_{st.out}[({(a + 1) * width} + f) * ({n}) + i] * {c}" for a, c in enumerate(moving))
            tangent.append(f"for (long f = 0; f < {width}; f++) for (long i = 0; i < {n}; i++) "
                           f"({_c_dot(st.out)})[f * ({n}) + i] = {terms};")
            continue
        args = [_c_buffer(ARGS[a]) for a in scalars]
        lines.append(f"    {contract.PREFIX}_{st.fn}({', '.join(args)}, {n}, {', '.join(cols)}, {_c_buffer(st.out)});")
        dots = [_c_dot(ARGS[a]) for a in scalars if a not in HELD]
        dcols, _ = point_columns(st, True)
        tangent.append(f"{contract.PREFIX}_{st.fn}_jvp({', '.join(args + dots)}, {n}, {', '.join(cols + dcols)}, "
                       f"{_c_dot(st.out)});")
    lines += ["    if (eta_c_out) *eta_c_out = eta_c;",
              "    for (long k = 0; k < n_dir; k++) {",
              "        const double *dot_p = dp + k * TLP_NP, *dot_body = dbody + k * TLP_NBODY * TLP_NWET, "
              "*dot_tower = dtower + k * TLP_NTFIELD * TLP_NTOWER, *dot_y = dy + 6 * k;",
              "        double *dot_acc = dacc + k * TLP_NACC, dot_trig[2], dot_x_c = 0.0, dot_eta_c = 0.0, dot_l_w = 0.0;",
              f"        double dot_pts[TLP_NFIELD * TLP_NWET]{init('pts')}, dot_eta[TLP_NWET], dot_zs[TLP_NWET], "
              "dot_kin[TLP_NKIN * TLP_NWET];",
              "        double dot_wave[6] = {0.0}, dot_wind[3] = {0.0};"]
    lines += [f"        {line}" for line in tangent]
    lines += ["    }", "}", "", "#endif", ""]
    return "\n".join(lines)
