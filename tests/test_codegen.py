"""Code generation: generated/ is stamped with the hash of the derivation sources and
reproducible, the stage table's C is what the derivation writes, and a free symbol is refused."""
import json
import subprocess
import sys

import pytest

from derivation import report, stages
from derivation.codegen import STRIPS
from derivation.linearised import all_functions
from derivation.mathns import SymPyMath
from derivation.pieces import point_functions
from derivation.stamp import GENERATED, ROOT, model_hash, report_hash, stamp


def test_manifest_stamp_matches_the_derivation_sources():
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    assert manifest["source_hash"] == model_hash(), "derivation/ changed: run `make derive` and commit"


def test_every_generated_file_carries_its_stamp():
    """The C and the header the model's stamp; DERIVATION.md the report's, which covers the
    model's and the report's own sources (a preset or a sentence of it leaves the C alone)."""
    for path in GENERATED.iterdir():
        if path.suffix in (".c", ".h"):
            assert f"model sources {model_hash()}" in path.read_text().splitlines()[0], path.name
    assert f"report sources {report_hash()}" in (GENERATED / "DERIVATION.md").read_text().splitlines()[0]


def test_a_preset_or_the_report_does_not_change_the_models_stamp():
    from derivation import stamp as st
    names = {p.name for p in st.MODEL_SOURCES}
    assert {"params.py", "inputs.py", "report.py", "printed.py"}.isdisjoint(names)
    assert {p.name for p in st.REPORT_SOURCES} >= {"params.py", "report.py", "printed.py"}


def test_derivation_report_is_reproducible():
    assert report.render(stamp(report_hash(), "report sources")) == (GENERATED / "DERIVATION.md").read_text()


def test_the_drivers_stages_are_the_stage_table():
    ns = SymPyMath()
    text = stages.c_source(all_functions(ns, STRIPS, linear=False), point_functions(ns), f"/* {stamp(model_hash(), 'model sources')} */")
    assert text == (GENERATED / "tlp_model_stages.h").read_text()
    # and the table's order is the driver's: every stage's function appears, once, in order
    calls = [line.strip().split("(")[0] for line in text.splitlines() if line.startswith("    tlp_")]
    assert [c.replace("tlp_model_", "").replace("tlp_", "") for c in calls] == [s.fn for s in stages.RHS]


def test_importing_the_runtime_and_running_does_not_import_sympy_casadi_or_the_derivation():
    code = ("import sys, tlpgen; from tlpgen import Platform, load_case; "
            "tlpgen.simulate(Platform.preset('model1'), load_case(2), duration=20.0); "
            "bad = [m for m in ('sympy', 'casadi', 'derivation') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_generation_refuses_a_free_symbol_that_is_no_argument():
    import casadi as ca
    import sympy as sp
    from derivation.codegen import GenerationError, _casadi_source, _sympy_body
    x, y, stray = sp.symbols("x y stray")
    with pytest.raises(GenerationError, match="stray"):
        _sympy_body("f", [("a", [x])], [x + stray])
    with pytest.raises(GenerationError, match="stray"):
        _sympy_body("f", [("a", [x])], [x * y + stray], points=[("y", y)])
    cx, cy, cstray = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("stray")
    with pytest.raises(GenerationError, match="stray"):
        _casadi_source({"f": ([("a", [cx])], [cx + cstray])}, {}, "/* test */")
    with pytest.raises(GenerationError, match="stray"):
        _casadi_source({}, {"f": ([("a", [cx])], [("y", cy)], [cx * cy + cstray], "each")}, "/* test */")


def test_forward_mode_over_temporaries_is_sympys_derivative():
    """SymPyMath.forward (the tangent pieces' forward mode) against SymPy's derivative of the
    whole expressions at random points: products of many factors, a kept reciprocal, fmax, a
    branch on a per-point value, one on a parameter, and a branch whose two sides become one
    temporary (which must keep its tangent)."""
    import numpy as np
    import sympy as sp
    ns = SymPyMath()
    x, y, z, a = sp.symbols("x y z a")
    dx, dy, dz, da = sp.symbols("dx dy dz da")
    seed = {x: dx, y: dy, z: dz, a: da}
    exprs = [sp.Rational(1, 4) * sp.pi * x * y * z ** 2 * a,
             ns.reciprocal(sp.exp(x * y)) + sp.sqrt(x ** 2 + z ** 2 + 1),
             ns.fmax(x * y, z) * sp.cos(a * x),
             sp.Piecewise((x * sp.sin(y), x > z), (y * z, True)),
             sp.Piecewise((x ** 3, a > 0.5), (x ** 2 * y, True)) + x * y,
             sp.Piecewise((sp.UnevaluatedExpr(x * y), y > 0), (x * y, True))]
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("c_"), order="none")
    out, rows = ns.forward(temps, reduced, {s: [d] for s, d in seed.items()})
    tangents = [row[0] for row in rows]
    rng = np.random.default_rng(5)
    for _ in range(20):
        values = dict(zip([x, y, z, a, dx, dy, dz, da], rng.normal(0, 1, 8)))
        for t, v in out:
            values[t] = float(sp.sympify(v).subs(values))
        for e, d in zip(exprs, tangents):
            want = sum(ns._diff(e.doit(), s) * seed[s] for s in (x, y, z, a))
            assert float(sp.sympify(d).subs(values)) == pytest.approx(float(want.subs(values)), rel=1e-10, abs=1e-12)
