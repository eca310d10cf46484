"""The one model in two engines, its equilibrium, set-down and the closed forms of MODEL.md."""
import math

import numpy as np
import pytest
import scipy.special

from derivation import model as m
from derivation.evaluate import Evaluator
from tests.conftest import PLATFORMS, pvec, random_setup, random_state
from tlpgen import Platform, load_case
from tlpgen.options import ModelOptions
from tlpgen.params import Hydro
from tlpgen.waves import model_components, regular_components, wave_number


def _close(a, b, rel):
    a, b = np.asarray(a), np.asarray(b)
    return np.max(np.abs(a - b)) <= rel * max(np.max(np.abs(b)), 1e-300)


def test_sympy_and_casadi_agree_at_200_random_states(sympy_model, casadi_model):
    rng = np.random.default_rng(2014)
    for i in range(200):
        pl, case, opts, ramp = random_setup(rng, i)
        p = pvec(pl, case, opts, ramp=ramp, model=casadi_model)
        assert _close(sympy_model.with_damping(p), p, 1e-13)
        comps = model_components(regular_components(case, pl.site))
        comps[0, 3] = rng.uniform(0, 2 * np.pi)
        y, t, u = random_state(rng), rng.uniform(0, 300), rng.uniform(-3, 3)
        ls, lc = sympy_model.loads(t, y, comps, u, p), casadi_model.loads(t, y, comps, u, p)
        for part_s, part_c in zip(ls[:3], lc[:3]):  # q'', wave force, wind force
            assert _close(part_s, part_c, 1e-12)
        # the dropped out-of-plane resultants are sums that cancel (e.g. yaw of opposite spokes):
        # round-off relative to their own size is larger, so they are held to 1e-10
        assert _close(ls[3], lc[3], 1e-10)
        for name in ("restoring", "tensions"):
            assert _close(sympy_model(name, y[:3], p), casadi_model(name, y[:3], p), 1e-12)
        # layer C's net force is the small difference of buoyancy, weight and tensions: relative to F_b
        rc_s, rc_c = sympy_model("restoring_c", y[:3], p), casadi_model("restoring_c", y[:3], p)
        assert np.max(np.abs(rc_s - rc_c)) <= 1e-12 * pl.derived.buoyancy
        assert _close(sympy_model("mass", y[:3], [0.3], p), casadi_model("mass", y[:3], [0.3], p), 1e-12)
        # the staged evaluation (as the compiled driver does it) equals the one-graph composition
        full = casadi_model("composed", [t], y, comps[0], [u], p)
        assert _close(casadi_model.rhs(t, y, comps, u, p), full[:6], 1e-12)
        assert _close(lc[1], full[7:10], 1e-12)


@pytest.mark.parametrize("name", PLATFORMS)
def test_still_water_equilibrium_at_rest(casadi_model, name):
    pl = Platform.preset(name)
    p = pvec(pl, model=casadi_model)
    still = model_components([[0.0, 1.0, 0.01, 0.0]])
    f = casadi_model.rhs(50.0, np.zeros(6), still, 0.0, p)
    assert np.max(np.abs(f)) < 1e-12
    assert np.max(np.abs(casadi_model("restoring_c", np.zeros(3), p))) < 1e-9 * pl.derived.buoyancy
    assert np.allclose(casadi_model("tensions", np.zeros(3), p), pl.derived.T0, rtol=1e-14)


def test_setdown_tends_to_x_squared_over_2L(casadi_model):
    pl = Platform.preset("model1")
    dv = pl.derived
    for ea_scale in (1.0, 1e6):
        stiff = pl.replace(tether_ea=pl.tether_ea * ea_scale)
        p = pvec(stiff, model=casadi_model)
        K33 = casadi_model("restoring", [0, 1, 0], p)[1]
        for x1 in (0.01, 0.1):
            x3 = -casadi_model("restoring", [x1, 0, 0], p)[1] / K33   # R3 = K31 x1 + K33 x3 = 0
            expect = -stiff.n_tethers * (stiff.tether_ea - dv.T0) / (2 * dv.L ** 2 * K33) * x1 ** 2
            assert x3 == pytest.approx(expect, rel=1e-4)
        if ea_scale > 1:  # rigid tethers: the geometric set-down x1^2 / (2 L)
            assert x3 == pytest.approx(-x1 ** 2 / (2 * dv.L), rel=1e-4)


def test_dispersion_relation_solved_to_1e12():
    for T in (3.0, 9.5, 20.0, 60.0):
        om = 2 * math.pi / T
        for h in (1.1, 150.0, 3000.0):
            k = wave_number(om, h)
            assert abs(9.80665 * k * math.tanh(k * h) - om ** 2) <= 1e-12 * om ** 2
    assert wave_number(2 * math.pi / 9.5, 150.0) == pytest.approx(0.0446060, abs=5e-8)  # MODEL.md section 6


def _held_column(casadi_model, name="model1"):
    pl = Platform.preset(name).replace(hydro=Hydro(cd=0.0, spoke_diameter=1e-9))
    case = load_case(2)
    p = pvec(pl, case, ModelOptions(stretch="none"), model=casadi_model)
    return pl, case, p, model_components(regular_components(case, pl.site))


def test_morison_inertia_on_held_column_closed_form(casadi_model):
    pl, case, p, comps = _held_column(casadi_model)
    A, om, k = comps[0][:3]
    h, d = pl.site.water_depth, pl.draft
    t_peak = 0.75 * case.wave_period  # theta = -omega t = pi/2 (mod 2 pi): du/dt at its peak, eta = 0
    _, Fw, _, _ = casadi_model.loads(t_peak, np.zeros(6), comps, 0.0, p)
    expect = (pl.hydro.cm * pl.site.rho_water * pl.derived.A_c * A * om ** 2
              * (math.sinh(k * h) - math.sinh(k * (h - d))) / (k * math.sinh(k * h)))
    assert Fw[0] == pytest.approx(expect, rel=1e-10)


def test_keel_pressure_closed_form(casadi_model):
    pl, case, p, comps = _held_column(casadi_model)
    A, om, k = comps[0][:3]
    h, d, R = pl.site.water_depth, pl.draft, pl.diameter / 2
    _, Fw, _, _ = casadi_model.loads(0.0, np.zeros(6), comps, 0.0, p)
    p_keel = pl.site.rho_water * pl.site.g * A * math.cosh(k * (h - d)) / math.cosh(k * h)
    assert Fw[1] == pytest.approx(p_keel * 2 * math.pi * R * scipy.special.j1(k * R) / k, rel=1e-10)


def test_wave_loads_converge_spectrally_with_strip_count():
    pl = Platform.preset("model1")
    case = load_case(2)
    comps = model_components(regular_components(case, pl.site))
    y = np.array([2.0, -0.1, 0.02, 0.5, 0.05, 0.01])
    loads = {}
    for n in (2, 4, 8, 16, 64):
        ev = Evaluator("casadi", m.Strips(n_column=n, n_spoke=n, n_keel=n))
        loads[n] = ev.loads(3.0, y, comps, 0.0, pvec(pl, case, model=ev))[1]
    err = {n: np.max(np.abs(loads[n] - loads[64])) / np.max(np.abs(loads[64])) for n in (2, 4, 8, 16)}
    # Gauss-Legendre on analytic integrands: the error falls faster than any power of n
    assert err[4] < err[2] / 10 and err[8] < err[4] / 100 and err[16] < 1e-12
    order = math.log(err[2] / err[8]) / math.log(4)
    assert order > 4, f"observed algebraic order {order:.1f}"


def test_compiled_grid_keeps_the_wave_load_quadrature_error_below_1e_6():
    from tlpgen.studies.bench import quadrature_error
    err, where = quadrature_error(cases=(2,), n_states=8)   # make bench: all three load cases, 20 states
    assert err < 1e-6, f"quadrature error {err:.1e} at {where}"


def test_added_mass_closed_forms_are_the_strip_integrals():
    import sympy as sp
    from derivation.mathns import SymPyMath
    ns = SymPyMath()
    P = m.Params.symbols(ns)
    zeta, top = sp.symbols("zeta top")
    Mq = m.mass_matrix(ns, [0, 0, 0], 0, P)
    ma = P.rho_w * (P.Cm - 1) * P.A_c
    at_rest = {P.stretch: 0, P.freeze_lw: 0, P.eq17_keel: 0, P.eq18_printed: 0, P.pf: 0}   # the strips (no potential flow)
    top_rest = -P.z_G
    assert sp.simplify(Mq[0][2].subs(at_rest) - sp.integrate(ma * zeta, (zeta, -P.dh, top_rest))) == 0
    assert sp.simplify(Mq[2][2].subs(at_rest) - P.I55 - sp.integrate(ma * zeta ** 2, (zeta, -P.dh, top_rest))) == 0
    assert sp.simplify(Mq[0][0].subs(at_rest) - P.M - sp.integrate(ma, (zeta, -P.dh, top_rest))) == 0
