"""Design gradients at rest (tlpgen.gradients, MODEL.md section 10.2): the dual numbers against
closed forms, the generated design tangents of both backends against each other and against
finite differences of the generated functions they differentiate, and the whole chain (the
parameter map, the implicit equilibrium, the eigenvalues) against Richardson-extrapolated
central differences of new platforms, on every field of every preset."""
import math

import numpy as np
import pytest

from tlpgen import InputError, Platform
from tlpgen import gradients as G
from tlpgen.build import load
from tlpgen.compiled import CompiledModel
from tlpgen.dual import Dual, sqrt
from tlpgen.linear import equilibrium
from tlpgen.options import ModelOptions
from tlpgen.params import pretension_of, unstretched_length

PRESETS = ("model1", "model2", "model3", "mit_nrel_tlp")


def test_dual_numbers_carry_the_derivatives_of_arithmetic_and_sqrt():
    x = Dual(2.0, [1.0, 0.0])
    y = Dual(3.0, [0.0, 1.0])
    f = (x * y - 1 / x + y / x) ** 3 + sqrt(x * y) - 4.0
    def value(a, b):
        return (a * b - 1 / a + b / a) ** 3 + math.sqrt(a * b) - 4.0
    h = 1e-6
    assert f.value == pytest.approx(value(2.0, 3.0), rel=1e-15)
    assert f.tangent[0] == pytest.approx((value(2 + h, 3) - value(2 - h, 3)) / (2 * h), rel=1e-8)
    assert f.tangent[1] == pytest.approx((value(2, 3 + h) - value(2, 3 - h)) / (2 * h), rel=1e-8)
    with pytest.raises(TypeError):      # a function outside the arithmetic refuses it, never drops the tangent
        math.sqrt(x)


def test_unstretched_length_tangent_is_the_inverse_of_the_pretension_derivative():
    # L_u(T0) inverts T0(L_u) = EA/L_u (L - L_u) + w L_u / 2: dL_u/dT0 = 1 / (dT0/dL_u) = 1 / (-EA L / L_u^2 + w/2)
    ea, span, w, t0 = 1.5e9, 102.11, 1010.5, 3.8e6
    lu = unstretched_length(Dual(t0, [1.0]), ea, span, w)
    assert pretension_of(lu.value, ea, span, w) == pytest.approx(t0, rel=1e-12)
    assert lu.tangent[0] == pytest.approx(1 / (-ea * span / lu.value ** 2 + w / 2), rel=1e-12)


@pytest.mark.parametrize("name", PRESETS)
def test_generated_design_tangents_agree_and_match_differences_of_the_functions_they_differentiate(name):
    pl = Platform.preset(name)
    model = CompiledModel(pl, None, G.MORISON_C)
    n_p = len(model.p)
    rng = np.random.default_rng(3)
    base = {"restoring_c_qp": ("restoring_c", False), "stiffness_c_qp": ("stiffness_c", False),
            "mass_qp": ("mass", True), "tensions_qp": ("tensions", False)}
    states = [np.zeros(3)] + [rng.uniform(-1, 1, 3) * [2.0, 0.1, 0.01] for _ in range(12)]
    # taut legs: a slack leg of a massless tendon (model 2's, w_t = 0) has a kink along w_t there,
    # whose two sides the backends' selects take differently
    states = [q for q in states if np.all(load("sympy").call("tensions", q, model.p) > 0)][:4]
    assert len(states) == 4
    # the columns a gradient reads: q, and the parameters a field moves (not, e.g., the heading's
    # sin_beta, at 0 a kink of the legs' tensions)
    moved = np.flatnonzero(np.any(G.parameter_tangents(model, [f for f in G.FIELDS if getattr(pl, f)]) != 0, axis=1))
    columns = np.concatenate([np.arange(3), 3 + moved])
    assert len(moved) >= 10
    for q in states:
        for tangent, (value, has_eta) in base.items():
            def f(qq, pp):
                args = (qq, [0.0], pp) if has_eta else (qq, pp)
                return load("sympy").call(value, *args)
            args = (q, [0.0], model.p) if has_eta else (q, model.p)
            J = {b: load(b).call(tangent, *args).reshape(-1, 3 + n_p) for b in ("sympy", "casadi")}
            scale = np.maximum(np.abs(J["sympy"]).max(axis=1, keepdims=True), 1e-300)
            assert np.max(np.abs(J["sympy"] - J["casadi"]) / scale) < 1e-10, tangent
            x = np.concatenate([q, model.p])
            for j in columns:
                h = 1e-6 * max(abs(x[j]), 1e-2)
                e = np.zeros_like(x)
                e[j] = h
                fd = (f((x + e)[:3], (x + e)[3:]) - f((x - e)[:3], (x - e)[3:])) / (2 * h)
                ok = np.abs(J["sympy"][:, j] - fd) <= 1e-6 * scale[:, 0] + 1e-7 * np.abs(fd)
                assert ok.all(), (tangent, j, J["sympy"][:, j], fd)


@pytest.mark.parametrize("hydro", ["morison", "mcf"])
@pytest.mark.parametrize("name", PRESETS)
def test_design_gradients_match_central_differences_on_every_field(name, hydro):
    pl = Platform.preset(name)
    options = ModelOptions(layer="C", hydro=hydro)
    fields = [f for f in G.FIELDS if getattr(pl, f)]          # given, and not 0 (a difference would leave its range)
    exact = G.at_rest(pl, fields, options)
    fd = G.finite_differences(pl, fields, options)
    assert G.relative_error(exact, fd) < 1e-6
    casadi = G.at_rest(pl, fields, options, backend="casadi")
    assert G.relative_error(casadi, exact) < 1e-9
    # the values are the ones the rest of the tool computes
    assert np.allclose(exact["equilibrium"], equilibrium(pl, None, options=options), rtol=0, atol=1e-12)


def test_design_gradients_see_what_a_field_changes():
    # a stiffer tendon shortens the heave period and leaves a balanced platform where it is
    pl = Platform.preset("model1")
    g = G.at_rest(pl, ["tether_ea", "diameter"])
    assert g["d_periods"]["heave"][0] < 0
    assert np.allclose(g["d_equilibrium"][:, 0], 0.0, atol=1e-20)
    # model 1's pretension comes from the static balance: a wider column carries more of it
    assert g["d_tension"][0, 1] > 0


def test_gradients_refuse_what_they_cannot_differentiate():
    pl = Platform.preset("mit_nrel_tlp")
    with pytest.raises(InputError, match="step = 0.2: must be > 0 and <= 0.01"):
        G.finite_differences(pl, ["draft"], step=0.2)
    with pytest.raises(InputError, match="layer C"):
        G.at_rest(pl, ["diameter"], ModelOptions(layer="B"))
    with pytest.raises(InputError, match="turbine.hub_height.*one of"):
        G.at_rest(pl, ["turbine.hub_height"])
    with pytest.raises(InputError, match="pretension is null"):
        G.at_rest(pl, ["pretension"])               # its tendons are given by their length
    with pytest.raises(InputError, match="each field once"):
        G.at_rest(pl, ["draft", "draft"])
