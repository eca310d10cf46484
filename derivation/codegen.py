"""C code generation from the one model, twice: SymPy (CSE + C99 printer) and CasADi
(``CodeGenerator``), plus the header and the manifest that the runtime reads.

Both backends export the same flat functions ``tlp_model_<name>(const double *arg..., double *out)``
and point loops ``tlp_model_<name>(const double *arg..., long n, const double *x..., double *out)``
(one point's expressions over n points, stored as ``STORE`` says), declared in
``generated/tlp_model.h`` with the contract of ``derivation/contract.py`` (slots, statuses, methods,
the run structs); ``generated/tlp_model_stages.h`` is the right-hand side's stage table as C. A
library is built from one backend's sources and the hand-written driver (``tlpgen/csrc/driver.c``).
Argument groups, their symbol order and sizes, and the contract are in ``generated/manifest.json``.
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter

from . import contract, stages, tangents
from . import model as m
from .linearised import TETHER_PARAMETERS, all_functions
from .mathns import CasadiMath, Dag, SymPyMath, Tangent
from .pieces import point_functions
from .stamp import GENERATED, stamp, write_if_changed

PREFIX = contract.PREFIX
STRIPS = m.Strips()  # the strip counts compiled in (recorded in the manifest)
HEADER = f"{PREFIX}.h"
STAGES = f"{PREFIX}_stages.h"
FILES = {"sympy": f"{PREFIX}_sympy.c", "casadi": f"{PREFIX}_casadi.c"}


# How a point loop stores output j of point i, by kind (pieces.point_functions)
STORE = {"each": "out[{j} * n + i] +=", "set": "out[{j} * n + i] =", "sum": "out[{j}] +="}


class GenerationError(RuntimeError):
    """The model cannot be generated (e.g. a free symbol that is no argument)."""


class _Printer(C99CodePrinter):
    """C99 with small integer powers as products (gcc folds only pow(x, 2) without fast-math), and
    the namespace's fmax, fmin, fabs as C's."""

    def _print_fmax(self, expr):
        return f"fmax({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_fmin(self, expr):
        return f"fmin({self._print(expr.args[0])}, {self._print(expr.args[1])})"

    def _print_fabs(self, expr):
        return f"fabs({self._print(expr.args[0])})"

    def _print_Pow(self, expr):
        b, e = expr.as_base_exp()
        if e.is_Integer and 2 <= abs(int(e)) <= 4:
            prod = "*".join([f"({self._print(b)})"] * abs(int(e)))
            return f"({prod})" if e > 0 else f"(1.0/({prod}))"
        return super()._print_Pow(expr)


def _signature(name, args, points=None):
    params = ", ".join(f"const double *{a}" for a, _ in args)
    if points is not None:
        params += ", long n, " + ", ".join(f"const double *{a}" for a, _ in points)
    return f"void {PREFIX}_{name}({params}, double *out)"


def _sympy_body(name, args, outs, points=(), kind="each"):
    """Locals for the used inputs, CSE temporaries and the output statements of SymPy
    expressions (or of a :class:`Dag`, printed as it is); per-point arguments are read at [i] and
    outputs added to out[j n + i] (kind "each"), written there (kind "set") or summed over the
    points into out[j] (kind "sum")."""
    dag = outs if isinstance(outs, Dag) else None
    tangent = outs.seed if isinstance(outs, Tangent) else None
    temps_in, outs = (dag.temps, dag.outputs) if dag else ([], outs.outputs if tangent else outs)
    arg_symbols = {s for _, syms in args for s in syms} | {s for _, s in points} | {s for s, _ in temps_in}
    used = set().union(*(sp.sympify(e).free_symbols for e in list(outs) + [e for _, e in temps_in]))
    used |= {tangent[s] for s in used if tangent and s in tangent}
    if used - arg_symbols:
        raise GenerationError(f"{name}: free symbols that are no argument: {sorted(map(str, used - arg_symbols))}")
    rename, lines = {}, []
    for a, syms in args:
        for i, s in enumerate(syms):
            if s in used:
                rename[s] = sp.Symbol(f"{a}_{i}")
                lines.append(f"    const double {a}_{i} = {a}[{i}];  /* {s} */")
    invariant = {rename[s] for s in rename}
    for a, s in points:
        rename[s] = sp.Symbol(f"{a}_i")
    exprs = [sp.sympify(e).xreplace(rename) for e in outs]
    if points:
        reads = [f"const double {a}_i = {a}[i];" for a, _ in points]
        seed = {rename[s]: rename[d] for s, d in tangent.items() if s in rename} if tangent else None
        return "\n".join(lines + _unswitched_loop(exprs, invariant, reads, kind, seed=seed))
    if dag:
        temps, reduced = [(t, sp.sympify(e).xreplace(rename)) for t, e in temps_in], exprs
    else:
        temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("c_"), order="none")
    pr = _Printer()
    lines += [f"    const double {sym} = {pr.doprint(val)};" for sym, val in temps]
    lines += [f"    out[{i}] = {pr.doprint(e)};" for i, e in enumerate(reduced)]
    return "\n".join(lines)


def _hoist_calls(exprs, invariant):
    """Replace the largest loop-invariant function calls (cos of the pitch, logs of parameters)
    by temporaries for before the loop: gcc cannot move a call to an external vector-math
    function out of a loop itself."""
    found = {}

    def visit(node):
        if isinstance(node, (sp.Function, sp.Max, sp.Min)) and node.free_symbols <= invariant:
            found.setdefault(node, sp.Symbol(f"h_{len(found)}"))
        else:
            for arg in node.args:
                visit(arg)
    for e in exprs:
        visit(e)
    return [e.xreplace(found) for e in exprs], [(sym, node) for node, sym in found.items()]


def _unswitched_loop(exprs, invariant, reads, kind, indent="    ", seed=None):
    """The point loop, once per branch of each Piecewise whose conditions are loop-invariant
    (a parameter switch): gcc vectorises a loop without such selects, not one with them. With
    ``seed`` ({symbol: tangent symbol}) the loop gives the derivative of exprs along it instead,
    in forward mode over each branch's own temporaries (:meth:`SymPyMath.forward`)."""
    pr = _Printer()
    switches = [node for e in exprs for node in sp.preorder_traversal(e)
                if isinstance(node, sp.Piecewise) and all(c.free_symbols <= invariant for _, c in node.args)]
    if switches:
        conds = [c for _, c in switches[0].args]
        same = [node for node in switches if [c for _, c in node.args] == conds]   # one switch, many selects
        lines = []
        for k, cond in enumerate(conds):
            head = "} else {" if cond == sp.true else (f"if ({pr.doprint(cond)}) {{" if k == 0
                                                       else f"}} else if ({pr.doprint(cond)}) {{")
            branch = {node: node.args[k][0] for node in same}
            lines.append(indent + head)
            lines += _unswitched_loop([x.xreplace(branch) for x in exprs], invariant, reads, kind, indent + "    ", seed)
        return lines + [indent + "}"]
    exprs, hoisted = _hoist_calls(exprs, invariant)
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("c_"), order="none")
    temps = hoisted + temps
    if seed is not None:
        temps, rows = SymPyMath().forward(temps, reduced, {v: [d] for v, d in seed.items()})
        reduced = [row[0] for row in rows]
    fixed, varying, known = [], [], set(invariant)
    for sym, val in temps:   # temporaries of the scalar arguments alone go before the loop
        line = f"const double {sym} = {pr.doprint(val)};"
        if val.free_symbols <= known:
            fixed.append(line)
            known.add(sym)
        else:
            varying.append(line)
    body = reads + varying
    # outputs to write: a "set" loop's all; a "sum" or "each" loop adds into out, and adding 0 is no work
    outputs = [(j, e) for j, e in enumerate(reduced) if kind == "set" or not (e.is_Number and float(e) == 0.0)]
    if kind == "sum":   # summed in registers, then stored once
        sums = {j: f"sum_{j}" for j, _ in outputs}
        if sums:
            fixed.append("double " + ", ".join(f"{s} = 0.0" for s in sums.values()) + ";")
        body += [f"{sums[j]} += {pr.doprint(e)};" for j, e in outputs]
        pragma = f"#pragma omp simd reduction(+:{','.join(sums.values())})" if sums else "#pragma omp simd"
        after = [f"{STORE[kind].format(j=j)} {s};" for j, s in sums.items()]
    else:
        body += [f"{STORE[kind].format(j=j)} {pr.doprint(e)};" for j, e in outputs]
        pragma, after = "#pragma omp simd", []
    inner = indent + "    "
    return ([indent + "{"] + [inner + f for f in fixed] + [inner + pragma, inner + "for (long i = 0; i < n; i++) {"]
            + [inner + "    " + b for b in body] + [inner + "}"] + [inner + a for a in after] + [indent + "}"])


def _common_tail(digest):
    """What both backends export beside the model: the contract's layout check and the hash of
    the derivation sources the library was generated from (the runtime refuses any other)."""
    return (f'\nconst char {PREFIX}_source_hash[] = "{digest}";\n\n' + contract.layout_source() + "\n")


def _sympy_source(tables, loops, head, digest, timings):
    body = [head, f'#include <math.h>\n#include <stddef.h>\n#include "{HEADER}"\n']
    for name, (args, outs) in tables.items():
        t0 = time.perf_counter()
        body.append(_signature(name, args) + "\n{\n" + _sympy_body(name, args, outs) + "\n}\n")
        timings.append((f"sympy {name}", time.perf_counter() - t0))
    for name, (args, points, outs, kind) in loops.items():
        t0 = time.perf_counter()
        body.append(_signature(name, args, points) + "\n{\n" + _sympy_body(name, args, outs, points, kind) + "\n}\n")
        timings.append((f"sympy {name} (point loop)", time.perf_counter() - t0))
    return "\n".join(body) + _common_tail(digest)


def _casadi_source(tables, loops, head, digest=""):
    """CasADi's generated code for every function, with a flat wrapper each (work on the stack,
    so the functions stay reentrant for parallel runs); a point loop calls its one-point
    function at each point."""
    funcs = []
    for name, (args, points, outs, _) in loops.items():
        tables = {**tables, name: (list(args) + [(a, [s]) for a, s in points], outs)}
    for name, (args, outs) in tables.items():
        try:
            # densified: the flat wrapper's out[] is the dense vector, structural zeros included
            f = ca.Function(f"{PREFIX}_casadi_{name}", [ca.vertcat(*s) for _, s in args],
                            [ca.densify(ca.vertcat(*outs))], [a for a, _ in args], ["out"])
        except RuntimeError as exc:
            raise GenerationError(f"{name}: {exc}") from None
        if f.has_free():
            raise GenerationError(f"{name}: free symbols that are no argument: {f.free_sx()}")
        funcs.append((name, args, f))
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{PREFIX}_casadi_raw.c", {"casadi_real": "double", "casadi_int": "long long int"})
        for _, _, f in funcs:
            cg.add(f)
        cg.generate(tmp + "/")
        raw = (Path(tmp) / f"{PREFIX}_casadi_raw.c").read_text()
    wrappers = ['#include <stddef.h>', f'#include "{HEADER}"']
    for name, args, f in funcs:
        work = (f"    casadi_int iw[{max(f.sz_iw(), 1)}];\n"
                f"    casadi_real w[{max(f.sz_w(), 1)}];\n")
        if name not in loops:
            wrappers.append(
                _signature(name, args) + "\n{\n"
                f"    const casadi_real *arg[{max(f.sz_arg(), 1)}] = {{{', '.join(a for a, _ in args)}}};\n"
                f"    casadi_real *res[{max(f.sz_res(), 1)}] = {{out}};\n" + work +
                f"    {PREFIX}_casadi_{name}(arg, res, iw, w, 0);\n}}\n")
            continue
        scalars, points, outs, kind = loops[name]
        n_out = len(outs)
        wrappers.append(
            _signature(name, scalars, points) + "\n{\n" + work +
            f"    casadi_real one[{n_out}];\n"
            f"    casadi_real *res[{max(f.sz_res(), 1)}] = {{one}};\n"
            "    for (long i = 0; i < n; i++) {\n"
            f"        const casadi_real *arg[{max(f.sz_arg(), 1)}] = "
            f"{{{', '.join([a for a, _ in scalars] + [f'{a} + i' for a, _ in points])}}};\n"
            f"        {PREFIX}_casadi_{name}(arg, res, iw, w, 0);\n"
            f"        for (int j = 0; j < {n_out}; j++) {STORE[kind].format(j='j')} one[j];\n"
            "    }\n}\n")
    return head + "\n" + raw + "\n" + "\n".join(wrappers) + _common_tail(digest)


def _header(tables, loops, head):
    lines = [head, f"#ifndef {PREFIX.upper()}_H", f"#define {PREFIX.upper()}_H", "",
             f"#define TLP_NP {len(m.PARAMETER_NAMES)}      /* parameters */",
             f"#define TLP_NWET {STRIPS.n_wet}     /* wet points: line strips (column, spokes), then keel disk */",
             f"#define TLP_NLINE {STRIPS.n_line}    /* line strips */",
             f"#define TLP_NFIELD {len(m.STRIP_FIELDS)}   /* fields of a wet point: {', '.join(m.STRIP_FIELDS)} */",
             f"#define TLP_NBODY {len(m.BODY_FIELDS)}    /* body-frame fields of a wet point: {', '.join(m.BODY_FIELDS)} */",
             f"#define TLP_NTOWER {STRIPS.n_tower + 1}   /* tower drag points (strips, then the hub) */",
             f"#define TLP_NTFIELD {len(m.TOWER_FIELDS)}  /* fields of a tower point: {', '.join(m.TOWER_FIELDS)} */",
             f"#define TLP_NKIN {m.N_KIN}       /* kinematics per wet point: {', '.join(m.KIN_FIELDS)} */",
             f"#define TLP_NWAVE {m.N_WAVE}      /* numbers per wave component */",
             *(f"#define TLP_BODY_{n.upper()} {i}" for i, n in enumerate(m.BODY_FIELDS)),
             *(f"#define TLP_KIN_{n[1:].upper()} {i}" for i, n in enumerate(m.KIN_FIELDS)),
             *contract.header_lines(),
             "#ifndef M_PI", "#define M_PI 3.14159265358979323846", "#endif", "",
             f"extern const char {PREFIX}_source_hash[];   /* the derivation sources' hash (manifest.json) */",
             f"long {PREFIX}_struct_layout(long *out);   /* sizeof and offsetof of the structs' fields */"]
    for name, (args, outs) in tables.items():
        sizes = ", ".join(f"{a}[{len(s)}]" for a, s in args)
        lines.append(f"/* {name}: ({sizes}) -> out[{_n_out(outs)}] */")
        lines.append(_signature(name, args) + ";")
    for name, (args, points, outs, kind) in loops.items():
        sizes = ", ".join(f"{a}[{len(s)}]" for a, s in args)
        lines.append(f"/* {name}: ({sizes}; n points: {', '.join(a for a, _ in points)}) -> "
                     f"{STORE[kind].format(j='j')} output j (of {_n_out(outs)}) of point i{', summed' if kind == 'sum' else ''} */")
        lines.append(_signature(name, args, points) + ";")
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def _n_out(outs):
    return len(outs.outputs if isinstance(outs, (Dag, Tangent)) else outs)


def _manifest_entry(args, outs):
    return {"args": [{"name": a, "size": len(s), "symbols": [str(x) for x in s]} for a, s in args],
            "out_size": _n_out(outs)}


def _with_tangents(ns):
    """The flat pieces and the point loops of one engine, the right-hand side's tangent pieces
    (derivation/tangents.py) among them."""
    flat, loops = all_functions(ns, STRIPS), point_functions(ns)
    flat.update(tangents.flat_tangents(ns, flat))
    loops.update(tangents.point_tangents(ns))
    return flat, loops


def generate(digest, written, timings):
    """Write the header, the stage table and both backends' C into generated/; return the
    manifest. ``timings`` receives (what, seconds) of each step."""
    head = f"/* {stamp(digest, 'model sources')} */"
    t0 = time.perf_counter()
    sym, sym_loops = _with_tangents(SymPyMath())
    timings.append(("sympy model, Jacobians and tangents", time.perf_counter() - t0))
    t0 = time.perf_counter()
    cas, cas_loops = _with_tangents(CasadiMath())
    timings.append(("casadi model, Jacobians and tangents", time.perf_counter() - t0))
    base_loops = point_functions(SymPyMath())
    texts = {HEADER: _header(sym, sym_loops, head),
             STAGES: stages.c_source(sym, base_loops, head),
             FILES["sympy"]: _sympy_source(sym, sym_loops, head, digest, timings)}
    t0 = time.perf_counter()
    texts[FILES["casadi"]] = _casadi_source(cas, cas_loops, head, digest)
    timings.append(("casadi code generation", time.perf_counter() - t0))
    for fname, text in texts.items():
        if write_if_changed(GENERATED / fname, text):
            written.append(fname)
    return {
        "source_hash": digest,
        "generator": "python -m derivation (derivation/codegen.py)",
        "versions": {"sympy": sp.__version__, "casadi": ca.__version__, "numpy": np.__version__},
        "prefix": PREFIX,
        "header": HEADER,
        "stages": STAGES,
        "backends": FILES,
        "strips": {"n_column": STRIPS.n_column, "n_spoke": STRIPS.n_spoke, "n_keel": STRIPS.n_keel,
                 "n_tower": STRIPS.n_tower, "n_wet": STRIPS.n_wet, "n_line": STRIPS.n_line},
        "strip_fields": list(m.STRIP_FIELDS), "body_fields": list(m.BODY_FIELDS), "tower_fields": list(m.TOWER_FIELDS),
        "kin_fields": list(m.KIN_FIELDS),
        "sizes": {"n_kin": m.N_KIN, "n_wave": m.N_WAVE},
        "contract": contract.manifest_entry(),
        "parameters": [{"name": n, "unit": u, "meaning": d} for n, u, d in m.PARAMETERS],
        "tether_parameters": list(TETHER_PARAMETERS),
        "sea_parameters": tangents.sea_parameters(SymPyMath()),
        "functions": {name: _manifest_entry(args, outs) for name, (args, outs) in sym.items()},
        "point_functions": {name: {**_manifest_entry(args, outs), "points": [a for a, _ in points], "kind": kind}
                            for name, (args, points, outs, kind) in sym_loops.items()},
    }
