"""C code generation from the one model, twice: SymPy (CSE + C99 printer) and CasADi
(``CodeGenerator``), plus the header and the manifest that the runtime reads.

Both backends export the same flat functions ``tlp_b_<name>(const double *arg..., double *out)``
declared in ``generated/tlp_b.h``; a library is built from one backend's sources and the
hand-written driver (``tlpgen/csrc/driver.c``). Argument groups, their symbol order and sizes
are in ``generated/manifest.json``.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter

from . import model as m
from .evaluate import model_functions
from .mathns import CasadiMath, SymPyMath
from .stamp import GENERATED, stamp, write_if_changed

PREFIX = "tlp_b"
GRID = m.Grid()  # the strip counts compiled in (recorded in the manifest)
HEADER = f"{PREFIX}.h"
FILES = {"sympy": f"{PREFIX}_sympy.c", "casadi": f"{PREFIX}_casadi.c"}


class GenerationError(RuntimeError):
    """The model cannot be generated (e.g. a free symbol that is no argument)."""


class _Printer(C99CodePrinter):
    """C99 with small integer powers as products (gcc folds only pow(x, 2) without fast-math)."""

    def _print_Pow(self, expr):
        b, e = expr.as_base_exp()
        if e.is_Integer and 2 <= abs(int(e)) <= 4:
            prod = "*".join([f"({self._print(b)})"] * abs(int(e)))
            return f"({prod})" if e > 0 else f"(1.0/({prod}))"
        return super()._print_Pow(expr)


def _signature(name, args):
    params = ", ".join(f"const double *{a}" for a, _ in args)
    return f"void {PREFIX}_{name}({params}, double *out)"


def _sympy_function(name, args, outs):
    """One C function from SymPy expressions: locals for the used inputs, CSE temporaries, outputs."""
    arg_symbols = {s for _, syms in args for s in syms}
    free = set().union(*(sp.sympify(e).free_symbols for e in outs)) - arg_symbols
    if free:
        raise GenerationError(f"{name}: free symbols that are no argument: {sorted(map(str, free))}")
    rename, lines = {}, []
    used = set().union(*(sp.sympify(e).free_symbols for e in outs))
    for a, syms in args:
        for i, s in enumerate(syms):
            if s in used:
                rename[s] = sp.Symbol(f"{a}_{i}")
                lines.append(f"    const double {a}_{i} = {a}[{i}];  /* {s} */")
    exprs = [sp.sympify(e).xreplace(rename) for e in outs]
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("c_"), order="none")
    pr = _Printer()
    for sym, val in temps:
        lines.append(f"    const double {sym} = {pr.doprint(val)};")
    for i, e in enumerate(reduced):
        lines.append(f"    out[{i}] = {pr.doprint(e)};")
    return _signature(name, args) + "\n{\n" + "\n".join(lines) + "\n}\n"


def _sympy_source(tables, head):
    body = [head, f'#include <math.h>\n#include "{HEADER}"\n']
    for name, (args, outs) in tables.items():
        body.append(_sympy_function(name, args, outs))
    return "\n".join(body)


def _casadi_source(tables, head):
    """CasADi's generated code for every function, with a flat wrapper each (work on the stack,
    so the functions stay reentrant for parallel runs)."""
    funcs = []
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
    wrappers = [f'#include "{HEADER}"']
    for name, args, f in funcs:
        wrappers.append(
            _signature(name, args) + "\n{\n"
            f"    const casadi_real *arg[{max(f.sz_arg(), 1)}] = {{{', '.join(a for a, _ in args)}}};\n"
            f"    casadi_real *res[{max(f.sz_res(), 1)}] = {{out}};\n"
            f"    casadi_int iw[{max(f.sz_iw(), 1)}];\n"
            f"    casadi_real w[{max(f.sz_w(), 1)}];\n"
            f"    {PREFIX}_casadi_{name}(arg, res, iw, w, 0);\n}}\n")
    return head + "\n" + raw + "\n" + "\n".join(wrappers)


def _header(tables, head):
    lines = [head, f"#ifndef {PREFIX.upper()}_H", f"#define {PREFIX.upper()}_H", "",
             f"#define TLP_NP {len(m.PARAMETER_NAMES)}      /* parameters */",
             f"#define TLP_NWET {GRID.n_wet}     /* wet points (column, spokes, keel) */",
             f"#define TLP_NKIN {m.N_KIN}       /* kinematics per wet point */",
             f"#define TLP_NWAVE {m.N_WAVE}      /* numbers per wave component */",
             "#define TLP_NACC 12     /* q''(3), wave force(3), wind force(3), out-of-plane(3) */",
             "#ifndef M_PI", "#define M_PI 3.14159265358979323846", "#endif", ""]
    for name, (args, outs) in tables.items():
        sizes = ", ".join(f"{a}[{len(s)}]" for a, s in args)
        lines.append(f"/* {name}: ({sizes}) -> out[{len(outs)}] */")
        lines.append(_signature(name, args) + ";")
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def _manifest_entry(args, outs):
    return {"args": [{"name": a, "size": len(s), "symbols": [str(x) for x in s]} for a, s in args],
            "out_size": len(outs)}


def generate(digest, written):
    """Write the header and both backends' C into generated/; return the manifest."""
    head = f"/* {stamp(digest)} */"
    sym = model_functions(SymPyMath(), GRID)
    cas = model_functions(CasadiMath(), GRID)
    texts = {HEADER: _header(sym, head), FILES["sympy"]: _sympy_source(sym, head),
             FILES["casadi"]: _casadi_source(cas, head)}
    for fname, text in texts.items():
        if write_if_changed(GENERATED / fname, text):
            written.append(fname)
    return {
        "source_hash": digest,
        "generator": "python -m derivation (derivation/codegen.py)",
        "versions": {"sympy": sp.__version__, "casadi": ca.__version__, "numpy": np.__version__},
        "prefix": PREFIX,
        "header": HEADER,
        "backends": FILES,
        "grid": {"n_column": GRID.n_column, "n_spoke": GRID.n_spoke, "n_keel": GRID.n_keel,
                 "n_tower": GRID.n_tower, "n_wet": GRID.n_wet},
        "sizes": {"n_kin": m.N_KIN, "n_wave": m.N_WAVE, "n_acc": 12},
        "parameters": [{"name": n, "unit": u, "meaning": d} for n, u, d in m.PARAMETERS],
        "functions": {name: _manifest_entry(args, outs) for name, (args, outs) in sym.items()},
    }
