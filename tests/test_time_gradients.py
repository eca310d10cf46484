"""Time-domain design gradients (tlpgen.time_gradients, MODEL.md section 10.4): the forward
sensitivities the C driver integrates against central differences of whole runs, on every design
field, in a regular and a JONSWAP sea, tethers taut, near slack and through slack events; the
right-hand side's tangent against differences of one step; the two backends against each other."""
import dataclasses

import numpy as np
import pytest

from tlpgen.compiled import CompiledModel
from tlpgen.errors import InputError
from tlpgen.gradients import FIELDS, MORISON_C
from tlpgen.options import ModelOptions
from tlpgen.params import Platform, load_case
from tlpgen.kinematics import GridSpec
from tlpgen.sea import Jonswap
from tlpgen.sim import simulate
from tlpgen import time_gradients as tg

MODEL1 = Platform.preset("model1")
# the runs here are short on purpose (60 s windows: 6 or 7 wave peaks where the statistic averages 10)
pytestmark = pytest.mark.filterwarnings("ignore:n_peaks = 10")
RK4 = dict(duration=80.0, dt=0.1, method="rk4", rk4_substeps=2, ramp=20.0)


def fields_of(platform):
    return tuple(f for f in FIELDS if getattr(platform, f))     # given, and not 0 (a weight of 0 has no step below)


def wave(height):
    """Load case 2's period (9.5 s) at another height: 2 m taut, 5 m near slack, 6.6 m (the
    paper's) through slack events on model 1."""
    return dataclasses.replace(load_case(2), wave_height=height)


def check_against_differences(platform, case, tol, **kw):
    fields = fields_of(platform)
    exact = tg.time_domain(platform, case, fields, **kw)
    fd = tg.finite_differences(platform, case, fields, t_start=exact["t_start"], ks_rho=exact["ks_rho"], **kw)
    err = tg.relative_error(exact, fd)
    assert err < tol, err
    return exact


def test_one_step_tangent_matches_differences_taut_and_slack():
    """One RK4 step from a taut and from a slack pose (leg 3's tendon slack): the sensitivity along
    each state and each field's direction against central differences of the step (the tangent
    of the right-hand side, f_y s + f_p dp, through the slack switch)."""
    kw = dict(duration=0.1, dt=0.1, method="rk4", rk4_substeps=1, ramp=0.0, kinematics="direct", options=MORISON_C)
    case = load_case(2)
    model = CompiledModel(MODEL1, case, MORISON_C)
    fields = fields_of(MODEL1)
    dp, x = tg.directions(model, fields)
    values = [getattr(MODEL1, f) for f in fields]
    for y0 in ([3.0, 0.3, 0.03, 0.2, 0.05, 0.003], [-3.0, 0.1, -0.03, 0.2, 0.05, 0.003]):
        y0 = np.array(y0)
        assert (model.lib.call("slack_margins", y0[:3], model.p) < 0).any() == (y0[0] < 0)
        dirs = (np.vstack([np.zeros((6, len(model.p))), dp]), np.vstack([np.eye(6), np.zeros((len(fields), 6))]))
        for a in range(0, len(dirs[0]), 8):
            r = simulate(MODEL1, case, y0=y0, tangents=(dirs[0][a:a + 8], dirs[1][a:a + 8]), **kw)
            for j, k in enumerate(range(a, min(a + 8, len(dirs[0])))):
                if k < 6:
                    h = 1e-6
                    hi, lo = (simulate(MODEL1, case, y0=y0 + s * h * np.eye(6)[k], **kw).y[-1] for s in (1, -1))
                else:
                    f, v, scale = fields[k - 6], values[k - 6], x[k - 6]
                    h = 1e-4 * scale       # the parameter map's rounding: 1e-13 of a state, so not smaller
                    hi, lo = (simulate(dataclasses.replace(MODEL1, **{f: v + s * h}), case, y0=y0, **kw).y[-1]
                              for s in (1, -1))
                    h /= scale                               # the directions are per relative change
                fd = (hi - lo) / (2 * h)
                assert np.max(np.abs(r.sens[-1, j] - fd)) <= 1e-6 * np.max(np.abs(fd)), (k, r.sens[-1, j], fd)


def test_regular_wave_taut_every_field():
    """Model 1 in a 2 m, 9.5 s wave (taut throughout), RK4: every statistic's gradient along every
    field within 1e-5 of Richardson central differences of whole runs (the target is 1e-4)."""
    res = check_against_differences(MODEL1, wave(2.0), 1e-5, **RK4)
    assert len(res["result"].events) == 0


def test_regular_wave_near_slack_every_field():
    """5 m: no slack event, the bottom tension's minimum within a sixth of its mean."""
    res = check_against_differences(MODEL1, wave(5.0), 1e-4, **RK4)
    top = np.stack([res["result"].channel(f"tension_leg{k}") for k in range(1, 5)], 1)
    assert len(res["result"].events) == 0 and top.min() < top.mean() / 6, (top.min(), top.mean())


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_jonswap_every_field(method):
    """A JONSWAP sea (hs 1 m, tp 9.5 s, 55 components; at hs 2 m model 1's tendons go slack 42 times
    in 100 s), summed directly, RK4 and Dormand-Prince with its error control on the sensitivities
    too: within 1e-4 of central differences (those of dopri5 carry its adaptive steps' noise,
    about rtol / step; the grid's are below)."""
    kw = dict(method="rk4", rk4_substeps=2) if method == "rk4" else dict(rtol=1e-10)
    res = check_against_differences(MODEL1, load_case(2), 1e-4, sea=Jonswap(hs=1.0, tp=9.5, tmax=100.0),
                                    duration=100.0, dt=0.1, ramp=20.0, kinematics="direct", **kw)
    assert len(res["result"].events) == 0


def test_mit_nrel_tlp_from_its_equilibrium():
    """The MIT/NREL TLP starts at layer C's equilibrium (its tendons as built), whose move along
    each field is the sensitivities' start d y0 (the implicit function theorem)."""
    tlp = Platform.preset("mit_nrel_tlp")
    check_against_differences(tlp, load_case(2), 1e-4, duration=60.0, dt=0.1, method="rk4", rk4_substeps=2,
                              ramp=15.0)


def test_through_slack_events():
    """6.6 m on model 1: tendons go slack and taut again (events). The run's dependence on a field
    has kinks wherever a step's stage changes a tendon's slack state, so differences at the
    usual step average over them (a percent off); at a relative step of 1e-7, which no stage's
    switch falls inside, they agree with the sensitivities, which are the run's derivative; the
    gradients warn that they hold only over such changes."""
    case = wave(6.6)
    with pytest.warns(UserWarning, match=r"\d+ slack events: the gradients are the run's derivatives"):
        exact = tg.time_domain(MODEL1, case, ("draft", "tether_ea"), **RK4)
    assert len(exact["result"].events) > 0
    x = exact["field_scales"]
    for k, f in enumerate(("draft", "tether_ea")):
        h = 1e-7 * x[k]
        hi, lo = (tg.time_domain(dataclasses.replace(MODEL1, **{f: x[k] + s * h}), case, (), t_start=exact["t_start"],
                                 ks_rho=exact["ks_rho"], **RK4) for s in (1, -1))
        for key in ("surge_mean", "surge_std", "heave_std", "pitch_std", "tension_ks_min"):
            fd = (hi[key] - lo[key]) / (2 * h)
            assert abs(exact[f"d_{key}"][k] - fd) <= 1e-4 * abs(fd) + 1e-12 * abs(exact[key]) / x[k], (f, key)


MCF = ModelOptions(layer="C", hydro="mcf")


@pytest.mark.parametrize("sea", ["regular", "jonswap"])
def test_maccamy_fuchs_every_field(sea, monkeypatch):
    """hydro = mcf: each component's MacCamy-Fuchs factor moves with the column's diameter; the
    field's derivative along D carries it (d c / dD per component). Within 1e-5 of differences on
    every field in a 2 m regular wave and a JONSWAP (Hs 1 m); with that derivative dropped the
    gradient along the diameter is wrong by more than 1e-3, so the term is what is checked."""
    kw = dict(RK4, options=MCF, kinematics="direct",
              **({} if sea == "regular" else dict(sea=Jonswap(hs=1.0, tp=9.5, tmax=80.0))))
    case = wave(2.0) if sea == "regular" else load_case(2)
    res = check_against_differences(MODEL1, case, 1e-5, **kw)
    assert len(res["result"].events) == 0
    import tlpgen.compiled
    monkeypatch.setattr(tlpgen.compiled, "maccamy_fuchs_diameter_derivatives",
                        lambda comps, radius, cm, mcf: np.zeros((len(comps), 2)))
    held = tg.time_domain(MODEL1, case, ("diameter",), t_start=res["t_start"], ks_rho=res["ks_rho"], **kw)
    fd = tg.finite_differences(MODEL1, case, ("diameter",), t_start=res["t_start"], ks_rho=res["ks_rho"], **kw)
    assert tg.relative_error(held, fd) > 1e-3


def _random_states(rng, n):
    return [(rng.uniform(100, 3600), np.concatenate([rng.normal(0, [4, 0.2, 0.02]), rng.normal(0, [1, 0.2, 0.01])]))
            for _ in range(n)]


@pytest.mark.parametrize("hydro", ["morison", "mcf"])
def test_the_grids_spatial_derivatives(hydro):
    """The right-hand side's tangent along each state (f_y's columns) at random times and states
    in a JONSWAP of Hs 6.6 m: its sea part (the tangent less the still water's, where the wave
    field's spatial derivatives enter) by the direct sum within 1e-7 of central differences, and
    by the kinematics grid (its B-splines' derivatives in x and in depth, through the depth's
    grading) within 1e-3 of central differences of the grid's right-hand side (seen 3e-4: its
    float rounding at a step of 1e-3) and within 3e-3 of the direct sum's (seen 1.1e-3 with
    Morison, 1.3e-4 with MacCamy-Fuchs: the grid's own accuracy), all relative to that part's
    largest value per acceleration."""
    from tlpgen import kinematics as K
    from tlpgen.waves import model_components
    sea = Jonswap(hs=6.6, tp=9.5, seed=1)
    comps4 = sea.components(MODEL1.site, 3600.0)
    model = CompiledModel(MODEL1, load_case(2), ModelOptions(layer="C", hydro=hydro))
    grid = K.build(model, model_components(comps4, MODEL1.diameter / 2, MODEL1.hydro.cm, hydro == "mcf"),
                   sea.record_length(3600.0), sea.dt)
    S, dp, calm = np.eye(6), np.zeros((6, len(model.p))), np.zeros((0, 4))
    rows = []
    for t, y in _random_states(np.random.default_rng(4), 6):
        still = model.rhs_tangents(t, y, S, dp, calm)[1][:, 3:]
        direct = model.rhs_tangents(t, y, S, dp, comps4)[1][:, 3:] - still
        gridded = model.rhs_tangents(t, y, S, dp, comps4, grid=grid)[1][:, 3:] - still
        for k in range(6):
            h = 1e-3 * (0.01 if k in (2, 5) else 1.0)
            e = h * np.eye(6)[k]
            fd = [(model.rhs(t, y + e, comps4, grid=g)[0] - model.rhs(t, y - e, comps4, grid=g)[0])[3:] / (2 * h)
                  - still[k] for g in (None, grid)]
            rows.append((direct[k], gridded[k], *fd))
    direct, gridded, fd_direct, fd_grid = (np.array(r) for r in zip(*rows))
    scale = np.abs(direct).max(0)
    assert np.all(np.abs(direct - fd_direct).max(0) <= 1e-7 * scale)
    assert np.all(np.abs(gridded - fd_grid).max(0) <= 1e-3 * scale)
    assert np.all(np.abs(gridded - direct).max(0) <= 3e-3 * scale)
    # every wet point far outside a grid of 2 m reach: the direct sum's values and derivatives
    small = K.build(model, model_components(comps4, MODEL1.diameter / 2, MODEL1.hydro.cm, hydro == "mcf"),
                    sea.record_length(3600.0), sea.dt, K.GridSpec(reach=2.0))
    y = np.array([100.0, 0.1, 0.01, 0.5, 0.1, 0.01])
    np.testing.assert_allclose(model.rhs_tangents(500.0, y, S, dp, comps4, grid=small)[1],
                               model.rhs_tangents(500.0, y, S, dp, comps4)[1], rtol=1e-12, atol=1e-12)


def test_a_run_on_the_grid_has_the_direct_sums_gradient():
    """A JONSWAP run (Hs 1 m, 100 s) on the kinematics grid: every field's gradient within 1e-3 of
    the direct sum's (seen 2.3e-4; those are checked against differences above), and the diameter
    with MacCamy-Fuchs refused there (the grid holds no derivative of its factors)."""
    kw = dict(RK4, duration=100.0, sea=Jonswap(hs=1.0, tp=9.5, tmax=100.0))
    fields = fields_of(MODEL1)
    direct = tg.time_domain(MODEL1, load_case(2), fields, kinematics="direct", **kw)
    gridded = tg.time_domain(MODEL1, load_case(2), fields, kinematics="grid", t_start=direct["t_start"],
                             ks_rho=direct["ks_rho"], **kw)
    assert gridded["result"].kinematics["mode"] == "grid"
    assert tg.relative_error(gridded, direct) < 1e-3
    finer = tg.time_domain(MODEL1, load_case(2), fields, kinematics="grid", grid=GridSpec(dt=0.25),
                           t_start=direct["t_start"], ks_rho=direct["ks_rho"], **kw)     # a grid of its own resolution
    assert "0.25 s" in finer["result"].kinematics["description"] and tg.relative_error(finer, direct) < 1e-3
    with pytest.raises(InputError, match="kinematics = 'direct' for a direction that moves the diameter"):
        tg.time_domain(MODEL1, load_case(2), ("diameter",), kinematics="grid", options=MCF, **kw)
    tg.time_domain(MODEL1, load_case(2), ("tether_ea",), kinematics="grid", options=MCF, **kw)


@pytest.mark.parametrize("kinematics", ["direct", "grid"])
def test_the_error_control_holds_the_sensitivities_to_the_target(kinematics):
    """Dormand-Prince at the default tolerances (rtol 1e-6; one weighted RMS over the state and the
    sensitivities, at least the state's own): every field's gradient within the target, 1e-4, of a
    run at rtol 1e-10 (seen 5.5e-6 summed directly, 8e-6 on the grid), and the state as close to it
    as a run without sensitivities is (the directions cannot loosen the state's control)."""
    kw = dict(sea=Jonswap(hs=1.0, tp=9.5, tmax=100.0), duration=100.0, dt=0.1, ramp=20.0, kinematics=kinematics)
    fields = fields_of(MODEL1)
    tight = tg.time_domain(MODEL1, load_case(2), fields, rtol=1e-10, **kw)
    loose = tg.time_domain(MODEL1, load_case(2), fields, t_start=tight["t_start"], ks_rho=tight["ks_rho"], **kw)
    assert tg.relative_error(loose, tight) < 1e-4
    plain = simulate(MODEL1, load_case(2), options=MORISON_C, **kw)
    scale = np.abs(tight["result"].y).max(axis=0)
    error = np.abs(loose["result"].y - tight["result"].y).max(axis=0) / scale
    assert np.all(error <= 2 * np.abs(plain.y - tight["result"].y).max(axis=0) / scale + 1e-9), error


def test_weak_directions_do_not_loosen_the_states_error_control():
    """16 directions whose sensitivities are 1e-12 of a field's (errors far below their tolerance):
    the state is as close to a run at rtol 1e-11 as a run without them is (its error is held to its
    own RMS as well as to the RMS over the state and the sensitivities, which such directions dilute:
    4.6 times the plain run's error before, MIT/NREL TLP)."""
    tlp, case = Platform.preset("mit_nrel_tlp"), load_case(2)
    kw = dict(sea=Jonswap(hs=1.5, tp=9.5, tmax=300.0), duration=300.0, dt=0.1, ramp=20.0, kinematics="direct",
              options=MORISON_C)
    dp, _ = tg.directions(CompiledModel(tlp, case, MORISON_C), ("tether_ea",))
    ref, plain = simulate(tlp, case, rtol=1e-11, **kw), simulate(tlp, case, **kw)
    weak = simulate(tlp, case, tangents=(np.repeat(dp * 1e-12, 16, axis=0), np.zeros((16, 6))), **kw)
    scale = np.abs(ref.y).max(axis=0)
    error = lambda r: np.max(np.abs(r.y - ref.y).max(axis=0) / scale)
    assert error(weak) <= 1.1 * error(plain), (error(weak), error(plain))


def test_rhs_tangents_refuse_bad_input_in_one_line():
    """Shapes, non-finite numbers, a grid without its sea, potential flow and MacCamy-Fuchs's
    diameter on a grid: one InputError each, never NaN tangents or a numpy traceback."""
    from tlpgen import kinematics as K
    from tlpgen.waves import model_components
    sea = Jonswap(hs=2.0, tp=9.5, seed=1)
    comps4 = sea.components(MODEL1.site, 600.0)
    model = CompiledModel(MODEL1, load_case(2), MCF)
    grid = K.build(model, model_components(comps4, MODEL1.diameter / 2, MODEL1.hydro.cm, True),
                   sea.record_length(600.0), sea.dt)
    y, S, dp = np.zeros(6), np.eye(6)[:1], np.zeros((1, len(model.p)))
    moving_d = dp.copy()
    moving_d[0, model.index("D")] = 1.0
    for args, kw, words in [
            ((0.0, y[:3], S, dp), {}, r"y = .*got shape \(3,\)"),
            ((0.0, np.r_[y, 0.0], S, dp), {}, r"y = .*got shape \(7,\)"),
            ((np.array([0.0, 1.0]), y, S, dp), {}, "t"), ((None, y, S, dp), {}, "t"),
            ((0.0, y + np.nan, S, dp), {}, "y = .*nan.*must be"), ((0.0, y, S + np.inf, dp), {}, "s = .*inf.*must be"),
            ((0.0, y, S, dp + np.inf), {}, "dp = .*inf.*must be"), ((0.0, y, np.eye(6)[:2], dp), {}, "s must be 1 x 6"),
            ((0.0, y, S, np.zeros((1, 3))), {}, "dp of 1 to"), ((0.0, y, S, dp, sea), {}, "sea = "),
            ((0.0, y, S, dp), dict(grid=grid), "grid is of a sea of"),
            ((0.0, y, S, moving_d, comps4), dict(grid=grid), "kinematics = 'direct' for a direction that moves")]:
        with pytest.raises(InputError, match=words):
            model.rhs_tangents(*args, **kw)
    model.rhs_tangents(0.0, y, S, moving_d, comps4)                  # summed directly: followed
    model.radiation = object()                # as a potential-flow model has (without its BEM solve here)
    with pytest.raises(InputError, match="no potential flow"):
        model.rhs_tangents(0.0, y, S, dp)
    with pytest.raises(InputError, match="the check runs a sea state"):
        tg.check(MODEL1, None, ("diameter",))


def test_the_check_of_a_stiff_design_steps_finer_than_its_run_and_passes():
    """Model 1 with tendons of 1e10 N: its heave period (0.74 s) wants a step under the check run's
    0.1 s (a run at 0.1 s is refused); the check takes a tenth of it, says so, and its gradient
    agrees with the differences there (a regular wave of 2 m, 9.5 s: taut)."""
    from tlpgen.sea import Regular
    stiff = dataclasses.replace(MODEL1, tether_ea=1e10)
    error, what, referenced = tg.check(stiff, Regular(height=2.0, period=9.5), ("tether_ea", "draft"))
    assert "RK4 at dt 0.073 s (a tenth of the shortest natural period, 0.738 s)" in what, what
    assert referenced and error <= tg.CHECK_TOL, (error, what)


def test_backends_agree():
    case = wave(2.0)
    a, b = (tg.time_domain(MODEL1, case, ("diameter", "tether_ea"), backend=be, **RK4) for be in ("sympy", "casadi"))
    for k in tg.KEYS:
        assert np.allclose(a[f"d_{k}"], b[f"d_{k}"], rtol=1e-9, atol=1e-12 * np.max(np.abs(a[f"d_{k}"]))), k


@pytest.mark.parametrize("kwargs, words", [
    (dict(options=ModelOptions(layer="C", hydro="potential")), "hydro = morison or mcf"),
    (dict(options=ModelOptions(layer="B")), "layer C"),
    (dict(n_peaks=0), "n_peaks"),
    (dict(t_start=1e6), "t_start"),
    (dict(hydro="potential"), "hydro = morison or mcf, not layer C with potential"),  # model options as keywords too
    (dict(layer="B"), "not layer B"),
    (dict(options="C"), "must be a tlpgen.options.ModelOptions"),
    (dict(ks_rho=1e-310), "ks_rho"),
    (dict(ramp=None, duration=60.0), "ends before its start-up ramp"),
])
def test_refusals(kwargs, words):
    kw = {**RK4, **kwargs}
    with pytest.raises(InputError, match=words):
        tg.time_domain(MODEL1, wave(2.0), ("draft",), **kw)


def test_too_many_directions_refused():
    model = CompiledModel(MODEL1, wave(2.0), MORISON_C)
    n = 17
    with pytest.raises(InputError, match="1 to 16 directions"):
        simulate(MODEL1, wave(2.0), options=MORISON_C, kinematics="direct",
                 tangents=(np.zeros((n, len(model.p))), np.zeros((n, 6))), **RK4)


def test_differences_refuse_a_bad_step_and_reach_a_field_at_its_bound():
    """A step outside (0, 0.01] is one message; a field at the bound of its range (model 1's tendon
    weight, 0 N/m) is differenced forwards, and agrees on what it moves, at the largest step, 0.01
    N/m (seen 3e-7 off on the KS tension and the mean surge; at the default's 1e-4 N/m the mean
    surge's derivative, 2.7e-7 m per N/m, is within 2e-4 of the differences' rounding, which moves
    with the CPU's instruction set; the mean heave's, 1.2e-9 m per N/m, within 3e-3 even at 0.01)."""
    with pytest.raises(InputError, match="step = 0: must be > 0"):
        tg.finite_differences(MODEL1, wave(2.0), ("draft",), 0, **RK4)
    exact = tg.time_domain(MODEL1, wave(2.0), ("tendon_weight",), **RK4)
    fd = tg.finite_differences(MODEL1, wave(2.0), ("tendon_weight",), 0.01, t_start=exact["t_start"],
                               ks_rho=exact["ks_rho"], **RK4)
    for key in ("tension_ks_min", "surge_mean"):
        assert exact[f"d_{key}"][0] == pytest.approx(fd[f"d_{key}"][0], rel=1e-5), key
    with pytest.raises(InputError, match="the same fields"):
        tg.relative_error(exact, {**fd, "fields": ("draft",)})


def test_gradient_check_calls_a_motion_below_a_micrometre_and_a_tension_below_a_newton_zero():
    """The check's floors (tlpgen.gradients: NEGLIGIBLE_POSITION, NEGLIGIBLE_TENSION, per unit
    relative change of a field): a mean heave of 1e-12 m or a leg's tension sigma of 0.007 N (a sea
    of 1e-6 m) whose differences only round is no error; a gradient 1 % off above them is 1e-2."""
    exact = tg.time_domain(MODEL1, wave(2.0), ("draft",), **RK4)
    x = exact["field_scales"]
    fd = {k: np.array(v, float) for k, v in exact.items() if k.startswith("d_")} | {"fields": exact["fields"]}
    assert tg.relative_error(exact, fd) == 0
    legs = len(exact["tension_std"])
    tiny = dict(exact, heave_mean=1.4e-12, d_heave_mean=np.array([1.2e-13]) / x,
                tension_std=np.full(legs, 0.0074), d_tension_std=np.full((legs, 1), 1.3e-2) / x)
    rounded = dict(fd, d_heave_mean=np.array([-2.4e-11]) / x, d_tension_std=np.full((legs, 1), 1.1e-2) / x)
    assert tg.relative_error(tiny, rounded) == 0
    assert {"heave_mean", "tension_std"} <= set(tg.below_resolution(tiny)) and "surge_mean" not in tg.below_resolution(exact)
    wrong = dict(fd, d_tension_mean=fd["d_tension_mean"] * 1.01)
    assert tg.relative_error(exact, wrong) == pytest.approx(0.01 / 1.01, rel=1e-6)
    wrong = dict(fd, d_heave_std=fd["d_heave_std"] * 1.01)
    assert tg.relative_error(exact, wrong) == pytest.approx(0.01 / 1.01, rel=1e-6)


def test_statistics_warn_of_fewer_peaks_than_averaged_and_of_a_loose_ks_bound():
    """n_peaks past the window's peaks, and a ks_rho whose bound ln(n)/rho is looser than the
    tension's own standard deviation, each say so (one warning naming what it is of)."""
    with pytest.warns(UserWarning, match=r"n_peaks = 1000: .* surge \(7\), heave \(11\)"):
        tg.time_domain(MODEL1, wave(2.0), (), n_peaks=1000, **RK4)
    with pytest.warns(UserWarning, match="ks_rho = 1e-15 1/N: the KS tension minimum may lie"):
        out = tg.time_domain(MODEL1, wave(2.0), (), n_peaks=5, ks_rho=1e-15, **RK4)
    assert out["tension_ks_min"] < -1e15


@pytest.mark.parametrize("fields, message", [(5, "a field's name or a list"), ([1], "1 is not a field's name"),
                                             (["diameter", "diameter"], "each field once"),
                                             ({"draft": 99.0}, "a mapping, a set or bytes is none"),
                                             ({"draft", "diameter"}, "a mapping, a set or bytes is none")])
def test_gradients_refuse_fields_and_platforms_that_are_not_names_and_platforms(fields, message):
    """Every gradient (at rest, spectral, a run's) refuses what is not a platform and fields that
    are not names, in one message; a numpy array of names is names; relative_error refuses
    results of other fields or none."""
    from tlpgen import gradients as G, spectral_gradients as SG
    sea = Jonswap(hs=2.0, tp=9.5)
    for call in (lambda f: G.at_rest(MODEL1, f), lambda f: SG.spectral(MODEL1, sea, f),
                 lambda f: tg.time_domain(MODEL1, wave(2.0), f, **RK4)):
        with pytest.raises(InputError, match=message):
            call(fields)
    for call in (lambda: G.at_rest("model1", ["draft"]), lambda: SG.spectral(None, sea, ["draft"]),
                 lambda: tg.time_domain({}, wave(2.0), ["draft"], **RK4)):
        with pytest.raises(InputError, match="must be a tlpgen.Platform"):
            call()
    exact = G.at_rest(MODEL1, np.array(["draft", "diameter"]))
    assert exact["fields"] == ("draft", "diameter") and exact["d_equilibrium"].shape == (3, 2)
    once = G.finite_differences(MODEL1, (f for f in ("draft", "diameter")))        # a generator, read once
    assert once["fields"] == ("draft", "diameter") and G.relative_error(exact, once) < 1e-6
    for fd in ({}, G.finite_differences(MODEL1, ["diameter", "draft"]), G.finite_differences(MODEL1, ["draft"])):
        with pytest.raises(InputError, match="the same fields in the same order"):
            G.relative_error(exact, fd)
    with pytest.raises(InputError, match="the same fields in the same order"):
        G.relative_error(G.at_rest(MODEL1), G.finite_differences(MODEL1, ["draft"]))


def test_driver_tensions_and_their_tangents_match_the_generated_pieces_and_differences():
    """tlp_tensions (the statistics' tensions, in C) against the generated tensions and
    tensions_qp called row by row and composed here (T_q s + T_p dp), and against central
    differences of the tensions along each direction; a slack leg's tension and tangent are 0."""
    model = CompiledModel(MODEL1, load_case(2), MORISON_C)
    dp, _ = tg.directions(model, fields_of(MODEL1))
    rng = np.random.default_rng(3)
    y = np.zeros((5, 6))
    y[:, :3] = rng.normal(0, [2.0, 0.2, 0.02], (5, 3))
    y[4, :3] = [-3.0, 0.1, -0.03]                           # leg 3 slack (test_one_step_tangent_...)
    s = rng.normal(0, 1, (5, len(dp), 6))
    T, dT = tg._tensions(model, y, s, dp)
    legs = T.shape[1]
    for r in range(len(y)):
        assert np.allclose(T[r], model.lib.call("tensions", y[r, :3], model.p), rtol=0, atol=0)
        J = model.lib.call("tensions_qp", y[r, :3], model.p).reshape(legs, -1)
        want = J[:, :3] @ s[r, :, :3].T + J[:, 3:] @ dp.T
        want[T[r] == 0] = 0.0
        assert np.allclose(dT[r], want, rtol=1e-12, atol=1e-9 * np.abs(T).max())
        for k in range(len(dp)):
            h = 1e-6
            at = lambda e: model.lib.call("tensions", y[r, :3] + e * s[r, k, :3], model.p + e * dp[k])
            fd = (at(h) - at(-h)) / (2 * h)
            taut = T[r] > 0
            assert np.allclose(dT[r, taut, k], fd[taut], rtol=1e-5, atol=1e-6 * np.abs(T).max()), (r, k)
    assert (T[4] == 0).any() and np.all(dT[4][T[4] == 0] == 0)
    T0, none = tg._tensions(model, y, None, None)
    assert none is None and np.array_equal(T0, T)
