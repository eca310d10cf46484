"""Linearisation: three Jacobians that agree, eigen-analysis against free decay, RAOs."""
import math

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from derivation import model as m
from derivation import stages
from derivation.evaluate import Evaluator
from tests.conftest import PLATFORMS, pvec
from tlpgen import InputError, Platform, load_case
from tlpgen.compiled import CompiledModel
from tlpgen.options import ModelOptions
from tlpgen.linear import (damped_modes, eigen_analysis, equilibrium, fd_jacobian, generated_jacobian, linearize,
                           row_relative_difference, undamped_modes)
from tlpgen.rao import excitations, linear_rao, time_domain_rao
from tlpgen.waves import regular_components


@pytest.mark.parametrize("name", PLATFORMS)
def test_three_jacobians_agree_at_equilibrium_and_20_random_states(name):
    pl = Platform.preset(name)
    model = CompiledModel(pl, load_case(3))   # mean wind: aerodynamic damping and an offset
    rng = np.random.default_rng(5)
    states = [np.concatenate([equilibrium(pl, load_case(3)), np.zeros(3)])]
    states += [rng.uniform(-1, 1, 6) * [3, 0.2, 0.02, 1, 0.1, 0.01] for _ in range(20)]
    for y in states:
        A_s, A_c = generated_jacobian(model, y, "sympy"), generated_jacobian(model, y, "casadi")
        A_f = fd_jacobian(model, y)
        assert row_relative_difference(A_c, A_s) < 1e-10
        assert row_relative_difference(A_f, A_s) < 1e-6
        assert row_relative_difference(A_f, A_c) < 1e-6


def test_equilibrium_under_mean_wind_balances_the_loads():
    pl, case = Platform.preset("model1"), load_case(3)
    q = equilibrium(pl, case)
    model = CompiledModel(pl, case)
    f, loads = model.rhs(0.0, np.concatenate([q, np.zeros(3)]), np.zeros((0, 4)))
    assert np.max(np.abs(f)) < 1e-12
    assert np.allclose(loads[6:9], model.restoring(q), rtol=1e-9, atol=1e-6)   # wind force = restoring
    assert q[0] > 0 and q[2] > 0                                                   # pushed downwind, tower tilted
    assert np.all(np.abs(equilibrium(pl)) < 1e-12)                                 # no wind: at rest (m, rad)
    with pytest.raises(InputError, match="did not converge"):
        equilibrium(pl, force=(1e12, 0, 0), max_iter=5)


def _periods_by_name(modes, key="period_s"):
    return {m_["name"]: m_[key] for m_ in modes}


@pytest.mark.parametrize("dof,y0", [("surge", [0.1, 0, 0]), ("pitch", [0, 0, 1e-4]), ("heave", [0, 0.01, 0])])
def test_free_decay_of_the_simulated_model_has_the_eigen_period_and_damping(dof, y0):
    """A simulate() decay of the nonlinear model from a small offset in still water (no drag, so
    that the damping is the linear Rayleigh damping alone) against eig(A) of its linearisation:
    the time integration of the compiled model and the Jacobians' eigen-analysis are different paths."""
    from tlpgen import LoadCase, simulate
    from tlpgen.params import Hydro
    pl = Platform.preset("model1").replace(hydro=Hydro(cd=0.0))
    lin = linearize(pl)
    mode = {mm["name"]: mm for mm in damped_modes(lin.state_matrix(), lin.M)}[dof]
    T = mode["period_s"]
    res = simulate(pl, LoadCase(wave_height=0.0), duration=12 * T, dt=T / 200, ramp=0.0,
                   y0=np.concatenate([y0, np.zeros(3)]), rtol=1e-10, atol=1e-12)
    assert res.ok
    t, x = res.t, res.q[:, ("surge", "heave", "pitch").index(dof)]
    # other modes are present where the DOFs couple: fit the mode's own decaying oscillation
    up = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    tz = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    period = np.mean(np.diff(tz))
    assert period == pytest.approx(T, rel=5e-3)
    peaks = [np.max(x[(t >= a) & (t < a + period)]) for a in tz[:-1]]
    delta = np.mean(np.log(np.array(peaks[:-1]) / np.array(peaks[1:])))
    zeta = delta / math.sqrt(4 * math.pi ** 2 + delta ** 2)
    assert zeta == pytest.approx(mode["damping_ratio"], rel=0.02)


def test_reference_periods_of_model1():
    lin = linearize(Platform.preset("model1"))
    per = _periods_by_name(undamped_modes(lin.K, lin.M))
    # MODEL.md section 10: surge about 53 s, pitch about 4.7 s, heave about 2.7 s
    assert per["surge"] == pytest.approx(53, rel=0.02)
    assert per["pitch"] == pytest.approx(4.7, rel=0.03)
    assert per["heave"] == pytest.approx(2.7, rel=0.02)


def test_linearisation_under_a_wave_converges_with_the_strip_grid():
    """In still water the strips carry no load, so only a linearisation under waves (drag on the
    relative velocity, the kinematics at the strips) can show the grid; one point is far off."""
    pl, case = Platform.preset("model1"), load_case(2)
    comp = list(regular_components(case, pl.site)[0]) + [1.0, 0.0]   # Morison's inertia
    y0, t = np.array([1.0, -0.05, 0.01, 0.8, 0.02, 0.004]), 3.0

    def eigenvalues(grid):
        ev = Evaluator("casadi", grid)
        y = ca.SX.sym("y", 6)
        out = stages.compose(ev.ns, grid, [comp], t, [y[i] for i in range(6)], 0.0)
        A = ca.Function("A", [y, ca.vertcat(*out["p"])], [ca.jacobian(ca.vertcat(*out["f"]), y)])
        lam = np.linalg.eigvals(np.array(A(y0, pvec(pl, case, model=ev))))
        return lam[np.argsort(lam.imag)]
    ref = eigenvalues(m.Strips(64, 32, 32, 8))
    err = {n: np.max(np.abs(eigenvalues(g) - ref) / np.abs(ref)) for n, g in (("one", m.Strips(1, 1, 1, 8)),
                                                                               ("compiled", m.Strips()))}
    assert err["compiled"] < 1e-9 and err["one"] > 1e-3


@pytest.mark.parametrize("name", PLATFORMS)
def test_layers_b_and_c_heave_periods_differ_by_their_mass_and_stiffness_ratios(name):
    # heave is uncoupled in both layers: T = 2 pi sqrt(M33 / K33)
    pl = Platform.preset(name)
    heave = {mm["name"]: mm for mm in eigen_analysis(pl)["modes"]}["heave"]
    b, c = CompiledModel(pl), CompiledModel(pl, options=ModelOptions(layer="C", hydro="morison"))
    mb, mc = b.mass(np.zeros(3))[1, 1], c.mass(np.zeros(3))[1, 1]
    kb = b.lib.call("stiffness_b", np.zeros(3), b.p).reshape(3, 3)[1, 1]
    kc = c.lib.call("stiffness_c", np.zeros(3), c.p).reshape(3, 3)[1, 1]
    assert heave["period_s"] / heave["period_s_layer_c"] == pytest.approx(math.sqrt(mb / mc * kc / kb), rel=1e-9)


def test_linear_rao_at_zero_frequency_is_the_static_response():
    pl = Platform.preset("model1")
    lin = linearize(pl)
    err = []
    for w in (1e-3, 1e-4):
        H, _ = linear_rao(lin, pl, [w])
        static = np.linalg.solve(lin.K, excitations(pl, [w])[0])
        err.append(np.max(np.abs(H[0] - static) / np.abs(static)))
    # the inertia and damping terms vanish like omega: H -> K^-1 F_hat
    assert err[1] < 1e-4 and 5 < err[0] / err[1] < 20
    # the static heave load per m of amplitude is the keel pressure rho g cosh k(h-d)/cosh kh x area -> rho g A_c
    assert excitations(pl, [1e-4])[0][1].real == pytest.approx(pl.site.rho_water * pl.site.g * pl.derived.A_c, rel=1e-3)


def test_time_domain_rao_equals_linear_away_from_resonance():
    pl = Platform.preset("model1")
    lin = linearize(pl)
    omegas = np.array([0.45, 0.66, 0.9])
    H, HT = linear_rao(lin, pl, omegas)
    Htd, HTtd = time_domain_rao(pl, omegas, amplitude=0.02)
    for i in (0, 2):   # surge and pitch (heave is tiny here, below the nonlinear remainder)
        assert np.allclose(np.abs(Htd[:, i]), np.abs(H[:, i]), rtol=0.02)
    assert np.allclose(np.abs(HTtd), np.abs(HT), rtol=0.02)


def test_drag_linearised_rao_tends_to_the_linear_one_and_damps_resonance():
    from tlpgen.rao import drag_linearised_rao
    pl = Platform.preset("model1")
    lin = linearize(pl)
    w_res = undamped_modes(lin.K, lin.M)[0]["omega"]          # surge resonance
    H, _ = linear_rao(lin, pl, [0.66, w_res])
    small, _ = drag_linearised_rao(lin, pl, [0.66, w_res], 1e-4)
    mid, _ = drag_linearised_rao(lin, pl, [0.66, w_res], 1e-3)
    assert np.allclose(np.abs(small[0]), np.abs(H[0]), rtol=1e-4)          # off resonance: drag negligible
    deficit = [1 - abs(x[1, 0]) / abs(H[1, 0]) for x in (small, mid)]
    # equivalent drag damping grows with the velocity amplitude, so with the wave amplitude
    assert 0 < deficit[0] < deficit[1] and 5 < deficit[1] / deficit[0] < 15


def test_drag_linearised_rao_at_an_undamped_resonance_matches_the_time_domain():
    """Layer C with potential flow has no damping at the surge resonance but the radiation's and
    the drag's: the linear RAO is thousands of m/m, the harmonic balance must converge there
    (a relaxed iteration diverges: Newton on the force balance) and agree with the nonlinear
    run's RAO. Measured: 65.0 against 64.4 m/m (model 1, 0.05 m); held at 5 %."""
    from tlpgen.options import ModelOptions
    from tlpgen.rao import drag_linearised_rao, time_domain_rao
    pl, o = Platform.preset("model1"), ModelOptions(layer="C")
    lin = linearize(pl, options=o)
    scan = np.linspace(0.08, 0.2, 241)                        # the surge resonance, with A(omega)
    w_res = float(scan[np.argmax(np.abs(linear_rao(lin, pl, scan, options=o)[0][:, 0]))])
    H, _ = linear_rao(lin, pl, [w_res], options=o)
    drag, _ = drag_linearised_rao(lin, pl, [w_res], 0.05, options=o)
    td, _ = time_domain_rao(pl, [w_res], amplitude=0.05, options=o)
    assert abs(H[0, 0]) > 1000 and abs(drag[0, 0]) < 0.05 * abs(H[0, 0])
    assert abs(drag[0, 0]) == pytest.approx(abs(td[0, 0]), rel=0.05)


def test_layer_b_modes_take_the_model_options():
    """Rayleigh damping aimed at 10 % at the uncoupled surge and heave natural frequencies gives
    10 % there (Eq. 21, closed form; surge's mode is coupled to pitch by 0.1 %), and the printed
    Eq. 17 moves heave's period, in layer B as in layer C."""
    pl = Platform.preset("model1")
    modes = {m["name"]: m for m in eigen_analysis(pl, options=ModelOptions(damping_zeta=(0.1, 0.1)))["modes"]}
    assert modes["surge"]["damping_ratio"] == pytest.approx(0.1, rel=1e-2)
    assert modes["heave"]["damping_ratio"] == pytest.approx(0.1, rel=1e-6)
    plain = {m["name"]: m for m in eigen_analysis(pl)["modes"]}
    printed = {m["name"]: m for m in eigen_analysis(pl, options=ModelOptions(printed=("eq17",)))["modes"]}
    assert abs(printed["heave"]["period_s"] / plain["heave"]["period_s"] - 1) > 0.1


def test_an_overdamped_mode_leaves_the_others_their_names():
    """Rayleigh alpha 1/s overdamps surge (zeta = alpha / (2 omega) = 4.2 at 53 s): the two damped
    pairs left are pitch and heave, each named after the undamped mode it is, and the band, the
    eigen table and the time-domain RAOs go on without it."""
    pl = Platform.preset("model1")
    options = ModelOptions(rayleigh_alpha=1.0)
    lin = linearize(pl, options=options)
    damped = damped_modes(lin.state_matrix(), lin.M)
    undamped = {m["name"]: m["omega"] for m in undamped_modes(lin.K, lin.M)}
    assert sorted(m["name"] for m in damped) == ["heave", "pitch"]
    for m in damped:      # |lambda| of a damped pair is its undamped frequency, to the coupling's order
        assert m["omega_n"] == pytest.approx(undamped[m["name"]], rel=0.05)
    surge = {m["name"]: m for m in eigen_analysis(pl, options=options)["modes"]}["surge"]
    assert surge["damped_period_s"] is None and surge["damping_ratio"] == pytest.approx(1.0 / (2 * undamped["surge"]),
                                                                                          rel=0.01)   # alpha / (2 omega)
    layer_c = {m["name"]: m for m in eigen_analysis(pl, options=ModelOptions(layer="C", hydro="morison",
                                                                           rayleigh_alpha=1.0))["modes"]}
    assert layer_c["surge"]["damping_ratio"] > 1 and layer_c["surge"]["damped_period_s"] is None
    H, _ = time_domain_rao(pl, [0.9], options=ModelOptions(rayleigh_alpha=100.0, rayleigh_beta=100.0))
    assert np.all(np.isfinite(H))
