"""Design gradients of the spectral answer (tlpgen.spectral_gradients, MODEL.md section 10.3):
the generated tangents of both backends against each other and against differences of the
generated functions they differentiate, the whole chain (the parameter map, the equilibrium, M,
K, C, the wave excitation, the strips, the drag linearisation's fixed point) against
Richardson-extrapolated central differences of new platforms on every field, and the values
against tlpgen.spectral's own."""
import numpy as np
import pytest

from tlpgen import InputError, Platform
from tlpgen import gradients as G
from tlpgen import spectral_gradients as SG
from tlpgen.build import load
from tlpgen.compiled import CompiledModel
from tlpgen.options import ModelOptions
from tlpgen.sea import Jonswap
from tlpgen.spectral import spectral_response

SEA = Jonswap(hs=6.6, tp=9.5)          # the paper's load case 2 height and period, as a JONSWAP


def _fields(pl):
    return [f for f in G.FIELDS if getattr(pl, f)]      # given, and not 0


@pytest.mark.parametrize("name", ["model1", "mit_nrel_tlp"])
def test_the_generated_spectral_tangents_agree_and_match_differences_of_their_functions(name):
    pl = Platform.preset(name)
    model = CompiledModel(pl, None, G.MORISON_C)
    p, q = model.p, np.array([0.3, -0.02, 0.004])
    rng = np.random.default_rng(5)
    dp = rng.normal(size=len(p)) * np.abs(p) * 1e-2          # a direction that moves every parameter
    for i in ("c11", "c33", "c55", "sin_beta", "cos_beta"):   # filled after the map; the heading's a kink
        dp[model.index(i)] = 0.0
    dq = np.array([1e-2, 1e-3, 1e-4])
    h = 1e-4

    def central(f, *xs_and_ds):
        hi = f(*[x + h * d for x, d in xs_and_ds])
        lo = f(*[x - h * d for x, d in xs_and_ds])
        return (hi - lo) / (2 * h)
    checks = {
        "body_points_jvp": ((p, dp), lambda P: load("sympy").call("body_points", P)),
        "tensions_jacobian_jvp": ((q, p, dq, dp), lambda Q, P: load("sympy").call("tensions_jacobian", Q, P)),
    }
    for fn, (args, value) in checks.items():
        J = {b: load(b).call(fn, *args) for b in ("sympy", "casadi")}
        scale = max(np.abs(J["sympy"]).max(), 1e-300)
        assert np.max(np.abs(J["sympy"] - J["casadi"])) < 1e-10 * scale, fn
        n = len(args) // 2
        fd = central(value, *zip(args[:n], args[n:]))
        assert np.max(np.abs(J["sympy"] - fd)) < 1e-6 * scale, fn
    D = {b: load(b).call("damping_p", p).reshape(3, -1) @ dp for b in ("sympy", "casadi")}
    assert np.allclose(D["sympy"], D["casadi"], rtol=1e-10, atol=0)
    assert np.allclose(D["sympy"], central(lambda P: load("sympy").call("damping", P), (p, dp)), rtol=1e-6, atol=0)
    # the wave loads' tangent: both backends, one component of unit amplitude, along comp and p
    comp, dc = np.array([1.0, 0.9, 0.9 ** 2 / 9.80665, 0.3, 0.8, -0.2]), np.array([0, 0, 0, 0, 1e-2, 1e-2])
    W = {b: load(b).call("wave_loads_jvp", [1.7], comp, p, dc, dp) for b in ("sympy", "casadi")}
    assert np.max(np.abs(W["sympy"] - W["casadi"])) < 1e-10 * np.abs(W["sympy"]).max()


@pytest.mark.parametrize("name, hydro", [("model1", "morison"), ("mit_nrel_tlp", "mcf")])
def test_spectral_gradients_match_central_differences_on_every_field(name, hydro):
    pl = Platform.preset(name)
    options = ModelOptions(layer="C", hydro=hydro)
    fields = _fields(pl)
    exact = SG.spectral(pl, SEA, fields, options)
    fd = SG.finite_differences(pl, SEA, fields, exact["omega"], options)
    assert SG.relative_error(exact, fd) < 1e-6
    casadi = SG.spectral(pl, SEA, fields, options, omegas=exact["omega"], backend="casadi")
    assert SG.relative_error(casadi, exact) < 1e-9
    # what a field changes: a wider column of a platform balanced by its pretension carries more
    # of it, so the mean tension rises with the diameter
    assert exact["d_tension_mean"][0, fields.index("diameter")] > 0


def test_the_values_are_the_spectral_answers_and_its_linearisation_the_gradients():
    """The polished fixed point is spectral_response's (tightly converged), and the linearisation
    it is taken about has the mass, stiffness and damping the gradients differentiate: K of layer
    C's restoring forces at the equilibrium, C the Rayleigh damping and, left out of its
    derivative, the drag's regularisation at zero velocity (|v| as sqrt(v.v + eps^2), eps 1e-6
    m/s: under 1e-5 of the Rayleigh damping)."""
    pl = Platform.preset("model1")
    g = SG.spectral(pl, SEA, ["diameter"])
    ref = spectral_response(pl, SEA, tol=1e-12, max_iter=5000, options=G.MORISON_C, omegas=g["omega"])
    assert np.allclose(g["sigma"], ref["sigma"], rtol=1e-9, atol=0)
    assert np.allclose(g["tension_sigma"], ref["tension_sigma"], rtol=1e-9, atol=0)
    assert g["fixed_point_residual"] < 1e-12
    lin = ref["linearisation"]
    rest = G.at_rest(pl, (), G.MORISON_C)
    model = CompiledModel(pl, None, G.MORISON_C)
    assert np.allclose(lin.M, g["rest"]["mass"], rtol=1e-12, atol=0)
    assert np.allclose(lin.K, g["rest"]["stiffness"], rtol=1e-7, atol=1e-7 * np.abs(lin.K).max())
    rayleigh = load("sympy").call("damping", model.p)
    assert np.all(np.abs(lin.C - np.diag(rayleigh)) <= 1e-5 * np.sqrt(np.outer(rayleigh, rayleigh)))
    assert np.allclose(g["tension_mean"], rest["tension"], rtol=1e-12)
    # the low tension is the bottom's: the top's less the tendon's submerged weight w L_u
    weight = pl.tendon_weight * pl.derived.L_u
    assert np.allclose(g["tension_low"], g["tension_mean"] - weight - SG.K_SIGMA * g["tension_sigma"])


def test_spectral_gradients_refuse_what_they_cannot_differentiate():
    pl = Platform.preset("mit_nrel_tlp")
    with pytest.raises(InputError, match="layer C"):
        SG.spectral(pl, SEA, ["diameter"], ModelOptions(layer="B"))
    with pytest.raises(InputError, match="one of"):
        SG.spectral(pl, SEA, ["turbine.hub_height"])
    grid = SG.spectral(pl, SEA)["omega"]
    for bad, message in ((grid[::-1], "increasing"), (grid[:5], "20 or more"), (np.stack([grid, grid]), "increasing"),
                         (["a"] * 30, "must be frequencies"), (grid[grid > 0.5], "does not cover the sea's cut-offs")):
        with pytest.raises(InputError, match=message):
            SG.spectral(pl, SEA, omegas=bad)
    for k in (float("nan"), -1.0, "3"):
        with pytest.raises(InputError, match="k_sigma"):
            SG.spectral(pl, SEA, k_sigma=k)
    with pytest.raises(InputError, match="must be a tlpgen.Platform"):
        SG.spectral(None, SEA)
