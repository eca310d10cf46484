"""The generated C against the lambdified SymPy reference, the closed forms, and the build."""
import math
import threading

import numpy as np
import pytest
import scipy.special

import tlpgen
from tests.conftest import random_setup, random_state
from tlpgen import InputError, Platform, load_case
from tlpgen.compiled import CompiledModel
from tlpgen.options import ModelOptions
from tlpgen.params import Hydro, LoadCase
from tlpgen.waves import model_components, regular_components, wave_number


@pytest.mark.parametrize("backend", ["sympy", "casadi"])
def test_compiled_rhs_equals_lambdified_at_200_random_states(sympy_model, backend):
    rng = np.random.default_rng(7)
    for i in range(200):
        pl, case, opts, ramp = random_setup(rng, i)
        cm = CompiledModel(pl, case, opts, ramp=ramp, backend=backend)
        assert np.allclose(sympy_model.with_damping(cm.p), cm.p, rtol=1e-13, atol=0)
        sea = np.vstack([regular_components(case, pl.site), [[0.3, 1.1, 1.1 ** 2 / 9.80665, 0.4]]])
        y, t, u = random_state(rng), rng.uniform(0, 300), rng.uniform(-3, 3)
        f, loads = cm.rhs(t, y, sea, wind=(1.0, np.full(2, u)))
        ref = sympy_model.rhs(t, y, model_components(sea), u, cm.p)
        ref_loads = sympy_model.loads(t, y, model_components(sea), u, cm.p)
        assert np.max(np.abs(f - ref)) <= 1e-12 * np.max(np.abs(ref))
        for got, want in zip((loads[3:6], loads[6:9]), ref_loads[1:3]):
            assert np.max(np.abs(got - want)) <= 1e-12 * max(np.max(np.abs(want)), 1e-300)
        q = y[:3]
        assert np.max(np.abs(cm.restoring(q) - sympy_model("restoring", q, cm.p))) <= 1e-12 * np.abs(cm.restoring(q)).max()
        M = cm.mass(q, 0.4).ravel()
        assert np.max(np.abs(M - sympy_model("mass", q, [0.4], cm.p))) <= 1e-12 * np.abs(M).max()


def test_an_irregular_sea_of_300_components_equals_the_lambdified_sum(sympy_model):
    """The per-component workspace (phases of every component at every point) at an irregular sea's size."""
    rng = np.random.default_rng(11)
    pl, case = Platform.preset("model2"), load_case(1)
    cm = CompiledModel(pl, case, ramp=0.0)
    om = np.linspace(0.3, 2.0, 300)
    k = [wave_number(w, pl.site.water_depth, pl.site.g) for w in om]
    sea = np.column_stack([rng.uniform(0.0, 0.05, 300), om, k, rng.uniform(0, 2 * np.pi, 300)])
    for _ in range(3):
        y, t = random_state(rng), rng.uniform(0, 300)
        f, _ = cm.rhs(t, y, sea)
        ref = sympy_model.rhs(t, y, model_components(sea), 0.0, cm.p)
        assert np.max(np.abs(f - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_compiled_wave_loads_equal_the_closed_forms():
    pl = Platform.preset("model1").replace(hydro=Hydro(cd=0.0, spoke_diameter=1e-9))
    case = load_case(2)
    A, om, k, _ = regular_components(case, pl.site)[0]
    h, d, R = pl.site.water_depth, pl.draft, pl.diameter / 2
    opts = ModelOptions(stretch="none")
    Fx = tlpgen.wave_loads(pl, case, 0.75 * case.wave_period, np.zeros(3), np.zeros(3), options=opts)[0]
    assert Fx == pytest.approx(pl.hydro.cm * pl.site.rho_water * pl.derived.A_c * A * om ** 2
                               * (math.sinh(k * h) - math.sinh(k * (h - d))) / (k * math.sinh(k * h)), rel=1e-10)
    Fz = tlpgen.wave_loads(pl, case, 0.0, np.zeros(3), np.zeros(3), options=opts, backend="casadi")[1]
    p_keel = pl.site.rho_water * pl.site.g * A * math.cosh(k * (h - d)) / math.cosh(k * h)
    assert Fz == pytest.approx(p_keel * 2 * math.pi * R * scipy.special.j1(k * R) / k, rel=1e-10)
    # at rest buoyancy, weight and pretension cancel: to rounding of the weight (N, N, N m)
    assert np.all(np.abs(tlpgen.restoring(pl, np.zeros(3))) <= 1e-15 * pl.mass * pl.site.g * np.array([1, 1, pl.draft]))


def test_dopri5_equals_solve_ivp_dop853_over_600_s():
    from scipy.integrate import solve_ivp
    pl, case = Platform.preset("model1"), load_case(2)
    res = tlpgen.simulate(pl, case, duration=600.0, dt=0.25, ramp=100.0, rtol=1e-9, atol=1e-11)
    cm = CompiledModel(pl, case, ramp=100.0)
    sea = cm.sea()
    ref = solve_ivp(lambda t, y: cm.rhs(t, y, sea)[0], (0, 600), np.zeros(6), method="DOP853", rtol=1e-11,
                    atol=1e-13, t_eval=res.t)
    assert ref.success and res.ok
    assert np.max(np.abs(res.q[:, 0] - ref.y[0])) < 1e-6
    # and the default tolerances stay within a millimetre of it
    loose = tlpgen.simulate(pl, case, duration=600.0, dt=0.25, ramp=100.0)
    assert np.max(np.abs(loose.q[:, 0] - ref.y[0])) < 1e-3


def test_states_only_run_keeps_the_same_states_without_the_channels(tmp_path):
    pl, case = Platform.preset("model1"), load_case(2)
    full = tlpgen.simulate(pl, case, duration=200.0, ramp=50.0)
    states = tlpgen.simulate(pl, case, duration=200.0, ramp=50.0, channels=False)
    assert np.array_equal(full.y, states.y)                  # the same steps: the channels are outputs only
    assert full.stats["n_rhs"] - states.stats["n_rhs"] == len(full.t)
    assert "max_horizontal_acceleration" not in states.summary() and "channels" in states.summary()
    assert states.summary()["surge"] == full.summary()["surge"]
    with pytest.raises(InputError, match="states only"):
        states.qdd
    header = states.write(tmp_path / "s", ["csv"])[0].read_text().splitlines()[0]
    assert header.split(",") == ["Time", "PtfmSurge", "PtfmHeave", "PtfmPitch", "PtfmTVxi", "PtfmTVzi", "PtfmRVyi"]



def test_rk4_is_fourth_order():
    pl, case = Platform.preset("model1"), load_case(2)
    kw = dict(duration=60.0, dt=0.2, ramp=20.0)
    ref = tlpgen.simulate(pl, case, rtol=1e-12, atol=1e-14, **kw)
    err = [np.max(np.abs(tlpgen.simulate(pl, case, method="rk4", rk4_substeps=n, **kw).y - ref.y))
           for n in (2, 4)]
    assert 13 < err[0] / err[1] < 19


@pytest.mark.parametrize("kwargs,words", [
    (dict(duration=-1.0), "duration"),
    (dict(dt=0.3), "tenth of the shortest natural period"),
    (dict(dt=0.0), "dt"),
    (dict(method="euler"), "method"),
    (dict(backend="fortran"), "backend"),
    (dict(y0=[0, 0, 0]), "y0"),
    (dict(y0=[np.nan] * 6), "y0"),
    (dict(wind=(0.1, [np.inf])), "wind"),
    (dict(sea=[[1.0, 20.0, 40.0, 0.0]]), "wave"),
])
def test_bad_simulation_input_is_refused_before_the_c_side(kwargs, words):
    with pytest.raises(InputError, match=words):
        tlpgen.simulate(Platform.preset("model1"), load_case(1), **{"duration": 10.0, **kwargs})



def test_runaway_run_stops_with_time_and_state():
    res = tlpgen.simulate(Platform.preset("model1"), load_case(1), duration=20.0, dt=0.05, method="rk4",
                          y0=[0, 0, 0, 0, 0, 100.0])     # 100 rad/s: the largest rate a state may have
    assert not res.ok and "t = " in res.message and "state" in res.message
    assert 0 < len(res.t) < 401 and np.all(np.isfinite(res.y))
    with pytest.raises(tlpgen.SimulationError) as err:
        res.check()
    assert err.value.result is res and err.value.t == res.t[-1]


def test_parallel_threads_give_the_sequential_results():
    pl = Platform.preset("model1")
    cases = [LoadCase(wave_height=2.0, wave_period=T) for T in (7.0, 9.0, 11.0, 13.0)]
    seq = [tlpgen.simulate(pl, c, duration=100.0, dt=0.1, ramp=20.0).y for c in cases]
    par = [None] * len(cases)

    def run(i):
        par[i] = tlpgen.simulate(pl, cases[i], duration=100.0, dt=0.1, ramp=20.0).y
    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(cases))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for a, b in zip(seq, par):
        assert np.array_equal(a, b)




@pytest.mark.parametrize("case_number", [2, 3])
def test_hand_vectorised_numpy_rhs_equals_the_generated_c(case_number):
    from tlpgen.build import manifest
    from tlpgen.studies.numpy_rhs import NumpyRHS
    case = load_case(case_number)
    cm = CompiledModel(Platform.preset("model1"), case, ramp=30.0)
    damping = cm.p[[cm.index("c11"), cm.index("c33"), cm.index("c55")]]
    ref = NumpyRHS(cm.platform, case, cm.sea(), damping, manifest()["strips"], ramp=30.0)
    rng = np.random.default_rng(case_number)
    for _ in range(50):
        y, t = random_state(rng), rng.uniform(0, 60)
        f = cm.rhs(t, y)[0]
        assert np.max(np.abs(f - ref(t, y))) <= 1e-12 * np.max(np.abs(f))


def test_slack_events_at_the_tightest_event_tolerance_are_located_and_the_run_ends():
    """event_tol's least (1e-12 s) through slack events (model 1, layer C, load case 2): the driver's
    bisection stops at the tolerance or where the step holds no other double (a tolerance below a
    step's rounding once spun there, deaf to Ctrl-C); the events agree with the default's to its
    tolerance."""
    options = ModelOptions(layer="C", hydro="morison")
    kw = dict(duration=150.0, dt=0.1, options=options)
    tight = tlpgen.simulate(Platform.preset("model1"), load_case(2), event_tol=1e-12, **kw)
    loose = tlpgen.simulate(Platform.preset("model1"), load_case(2), **kw)
    assert tight.ok and len(tight.events) == len(loose.events) > 0
    assert np.array_equal(tight.events[:, 1:], loose.events[:, 1:])             # the same legs, the same ways
    assert np.max(np.abs(tight.events[:, 0] - loose.events[:, 0])) <= 2e-6
