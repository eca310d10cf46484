"""Layer C, the engineering model: tethers that cannot push (against MoorPy), energy through slack
and snap, the snap's convergence, the keel's added-mass excitation and MacCamy-Fuchs against
closed forms, the tendons as engineers define them, and the MIT/NREL TLP against its sources."""
import math

import numpy as np
import pytest
import scipy.special as sps

import tlpgen
from tlpgen.tethers import tether_stiffness
from tlpgen import InputError, Platform, load_case
from tlpgen.compiled import CompiledModel
from tlpgen.options import ModelOptions
from tlpgen.params import Hydro, LoadCase

C = ModelOptions(layer="C", hydro="morison")   # the tethers' physics with the strips' hydrodynamics (the hull's
                                               # potential flow: tests/test_hydro.py)


def _moorpy(pl, q):
    """MoorPy's model of a platform's tendons, its body at pose q of G: (system, body)."""
    mp = pytest.importorskip("moorpy")
    dv, h, w = pl.derived, pl.site.water_depth, pl.tendon_weight
    ms = mp.System(depth=h, rho=pl.site.rho_water, g=pl.site.g)
    d = 0.1   # a line's diameter only sets its buoyancy: the mass is chosen so that the submerged weight is w
    ms.lineTypes["tendon"] = dict(name="tendon", d_vol=d, m=w / pl.site.g + pl.site.rho_water * math.pi * d * d / 4,
                                  EA=pl.tether_ea, w=w, MBL=1e12, cost=0, Cd=0, Ca=0, CdAx=0, CaAx=0)
    body = ms.addBody(-1, [q[0], 0, dv.z_G + q[1], 0, q[2], 0])
    for k in range(4):
        fx, fy = dv.P_a * math.cos(k * math.pi / 2), dv.P_a * math.sin(k * math.pi / 2)
        for _ in range(pl.n_tethers // 4):
            ms.addPoint(1, [fx, fy, -h])                                     # anchor below the fairlead
            ms.addPoint(1, [0, 0, 0])
            body.attachPoint(len(ms.pointList), [fx, fy, -dv.dh])           # fairlead at the keel
            ms.addLine(dv.L_u, "tendon", pointA=len(ms.pointList) - 1, pointB=len(ms.pointList))
    ms.initialize()
    return ms, body


def _poses(n=20, seed=3):
    """Rest and n random poses of G (surge m, heave m, pitch rad): taut, and slack on one side or all."""
    rng = np.random.default_rng(seed)
    return [np.zeros(3)] + [rng.uniform([-6, -0.5, -0.03], [6, 0.5, 0.03]) for _ in range(n)]


def test_tendon_tensions_and_stiffness_against_moorpy_taut_and_slack():
    # the paper's light tendons (1 N/m, where MoorPy's analytic stiffness is exact). Measured: the
    # tensions within 4.7e-6 of T0, the stiffness within 1.6e-5 of its diagonal scale; held at
    # about twice that (1e-5, 3e-5)
    pl = Platform.preset("model1").replace(tendon_weight=1.0)
    model = CompiledModel(pl, options=C)
    K0 = tether_stiffness(pl, about=(0.0, None))
    scale = np.sqrt(np.outer(np.diag(K0), np.diag(K0)))
    n_slack = 0
    for q in _poses():
        ms, body = _moorpy(pl, q)
        theirs = np.array([line.TB for line in ms.lineList])               # tension at the fairlead
        ours = model.tensions(q)
        assert np.max(np.abs(ours - theirs)) <= 1e-5 * pl.derived.T0, q
        n_slack += int(np.sum(theirs < 1e-3 * pl.derived.T0))
        K_theirs = body.getStiffnessA(lines_only=True)[np.ix_([0, 2, 4], [0, 2, 4])]
        assert np.max(np.abs(tether_stiffness(pl, about=(0.0, None), at=q) - K_theirs) / scale) <= 3e-5, q
    assert n_slack >= 8    # the poses do take tethers slack


def test_heavy_tendons_of_the_mit_nrel_tlp_against_moorpys_catenary_while_taut():
    # 1010.5 N/m: taut from end to end, the fairlead carries T = EA/L_u (l - L_u) along the chord and
    # half the tendon's weight; MoorPy solves the elastic catenary. Measured: the tensions within
    # 2.5e-4 of T0 and the horizontal stiffness 2.4e-3 below the catenary's (the chord neglects the
    # sag); held at about twice that (5e-4, 5e-3)
    pl = Platform.preset("mit_nrel_tlp")
    model = CompiledModel(pl, options=C)
    dv, w = pl.derived, pl.tendon_weight
    taut = 0
    for q in _poses(40):
        ms, _ = _moorpy(pl, q)
        # clearly taut (anchor tension above a fifth of the pretension): at low tension an inclined
        # heavy tendon sags off its chord (MODEL.md section 3.2), which the chord model neglects
        if min(line.TA for line in ms.lineList) < 0.2 * dv.T0:
            continue
        taut += 1
        theirs = np.array([line.TB for line in ms.lineList])
        assert np.max(np.abs(model.tensions(q) - theirs)) <= 5e-4 * dv.T0, q
    assert taut >= 15
    # and its horizontal stiffness against the exact catenary's w / ln(T_top / T_anchor), per tether
    T_top, T_anchor = dv.T0, dv.T0 - w * dv.L_u
    assert tether_stiffness(pl, about=(0.0, None))[0, 0] == pytest.approx(
        pl.n_tethers * w / math.log(T_top / T_anchor), rel=5e-3)


def test_a_tether_shorter_than_its_unstretched_length_carries_no_tension():
    pl = Platform.preset("model1")
    dv = pl.derived
    stretch = dv.L - dv.L_u                            # at rest: about 0.27 m for model 1
    up = np.array([0.0, -1.5 * stretch, 0.0])          # heave down past the unstretched length
    assert np.all(CompiledModel(pl, options=C).tensions(up) == 0.0)
    assert np.all(CompiledModel(pl).tensions(up) < 0)   # model B's linear tethers push
    # layer C's restoring is then gravity and hydrostatics alone
    model = CompiledModel(pl, options=C)
    R = model.lib.call("restoring_c", up, model.p)
    assert R[1] == pytest.approx(-(dv.buoyancy - dv.M * pl.site.g - pl.site.rho_water * pl.site.g * dv.A_c * up[1]),
                                 rel=1e-12)
    # a weighted tendon hangs from the fairlead: its suspended part's weight (MODEL.md section 3.2)
    heavy = pl.replace(tendon_weight=1000.0)
    top = CompiledModel(heavy, options=C).tensions(up)[0]
    suspended = dv.L + up[1]                            # the vertical chord: what hangs below the fairlead
    assert suspended < heavy.derived.L_u
    assert top == pytest.approx(1000.0 * suspended * (1 - 1000.0 * suspended / (2 * pl.tether_ea)), rel=1e-12)


def _potential(model, q, n=4000):
    """V(q) - V(0) as the work of the restoring force along the straight path 0 -> q (N m): a
    conservative force's potential, whatever the path (the slack kink is handled by many points)."""
    s = (np.arange(n) + 0.5) / n
    return float(sum(model.lib.call("restoring_c", si * q, model.p) @ q for si in s) / n)


def test_energy_is_conserved_through_slack_and_snap():
    # undamped, no drag, a wetted length frozen so that the mass matrix is constant: M q'' = -R(q)
    pl = Platform.preset("model1").replace(hydro=Hydro(cd=0.0))
    opts = ModelOptions(layer="C", hydro="morison", freeze_wetted=True, rayleigh_alpha=0.0, rayleigh_beta=0.0)
    still = LoadCase(wave_height=0.0, wind_speed=0.0)
    stretch = pl.derived.L - pl.derived.L_u
    y0 = [0.5, -2.0 * stretch, 0.004, 0, 0, 0]         # starts slack, snaps taut, goes slack again
    model = CompiledModel(pl, still, opts)
    M = model.mass(np.zeros(3))
    drift = {}
    for rtol in (1e-8, 1e-10):
        res = tlpgen.simulate(pl, still, duration=20.0, dt=0.01, ramp=0.0, options=opts, y0=y0, rtol=rtol,
                              atol=rtol / 100)
        assert res.ok and len(res.slack_episodes()) >= 10
        E = np.array([0.5 * qd @ M @ qd + _potential(model, q) for q, qd in zip(res.q[::100], res.qd[::100])])
        drift[rtol] = np.max(np.abs(E - E[0])) / abs(E[0])
    assert drift[1e-10] <= 1e-7 and drift[1e-10] < drift[1e-8] / 10   # to the integrator's tolerance


def test_the_snap_peak_converges_as_rtol_tightens():
    pl, case = Platform.preset("model1"), load_case(2)
    peaks = {}
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9):
        res = tlpgen.simulate(pl, case, duration=160.0, dt=0.01, ramp=60.0, options=C, rtol=rtol, atol=rtol / 100)
        snaps = [e for e in res.slack_episodes() if e["snap_peak_N"] is not None and e["start_s"] > 100.0]
        peaks[rtol] = snaps[0]["snap_peak_N"]
    err = {r: abs(p - peaks[1e-9]) / peaks[1e-9] for r, p in peaks.items() if r != 1e-9}
    assert err[1e-8] < 1e-4 and err[1e-8] <= err[1e-6]      # stated tolerance: 1e-4 of the peak at rtol 1e-8


def _held_column(layer="C", **hydro):
    """Model 1's column alone (no drag, spokes of no size), held upright, no stretching."""
    pl = Platform.preset("model1").replace(hydro=Hydro(cd=0.0, spoke_diameter=1e-9, **hydro))
    return pl, ModelOptions(layer=layer, stretch="none", hydro="morison" if layer == "C" else None)


def test_keel_added_mass_excitation_against_the_closed_form():
    pl, opts = _held_column()
    case = load_case(2)
    comp = tlpgen.waves.regular_components(case, pl.site)[0]
    A, om, k = comp[0], comp[1], comp[2]
    h, d, R, rho = pl.site.water_depth, pl.draft, pl.diameter / 2, pl.site.rho_water
    disk = 2 * sps.j1(k * R) / (k * R)                 # the disk average of cos(kx)
    froude_krylov = rho * pl.site.g * A * math.cosh(k * (h - d)) / math.cosh(k * h) * math.pi * R ** 2 * disk
    plate = rho * pl.hydro.keel_ca * 2 / 3 * math.pi * R ** 3 * A * om ** 2 * math.sinh(k * (h - d)) / math.sinh(k * h) * disk
    Fz = tlpgen.wave_loads(pl, case, 0.0, np.zeros(3), np.zeros(3), options=opts)[1]   # crest over the column
    assert Fz == pytest.approx(froude_krylov - plate, rel=1e-10)
    assert tlpgen.wave_loads(pl, case, 0.0, np.zeros(3), np.zeros(3), options=ModelOptions(stretch="none"))[1] \
        == pytest.approx(froude_krylov, rel=1e-10)     # model B: the pressure alone


def _maccamy_fuchs_force(A, k, h, d, a, rho, g, t, omega, n_modes=30, n_theta=256):
    """F_x(t) on a fixed vertical cylinder from the diffraction potential, integrated around it
    (independent of tlpgen.waves.maccamy_fuchs): phi = -(i g A / omega) prof sum_m eps_m i^m
    (J_m - J_m' H_m / H_m') cos m theta at r = a, p = i omega rho phi, F = -integral p cos theta a dtheta."""
    x = k * a
    th = np.arange(n_theta) * 2 * np.pi / n_theta
    phi = np.zeros(n_theta, complex)
    for m_ in range(n_modes):
        eps = 1 if m_ == 0 else 2
        term = sps.jv(m_, x) - sps.jvp(m_, x) * sps.hankel1(m_, x) / sps.h1vp(m_, x)
        phi += eps * (1j ** m_) * term * np.cos(m_ * th)
    phi *= -1j * g * A / omega
    per_depth = -np.sum(1j * omega * rho * phi * np.cos(th)) * a * 2 * np.pi / n_theta
    depth = (math.sinh(k * h) - math.sinh(k * (h - d))) / (k * math.cosh(k * h))
    return np.real(per_depth * depth * np.exp(-1j * omega * t))


@pytest.mark.parametrize("period", [9.5, 5.0, 4.0])
def test_maccamy_fuchs_inertia_on_a_fixed_column_against_the_diffraction_solution(period):
    pl, _ = _held_column()
    # the linear solution is wet to SWL: the wetted length frozen there (else a trough shortens it)
    opts = ModelOptions(layer="C", stretch="none", hydro="mcf", freeze_wetted=True)
    case = LoadCase(wave_height=2.0, wave_period=period)
    A, om, k, _ = tlpgen.waves.regular_components(case, pl.site)[0]
    for t in np.linspace(0, period, 7):
        Fx = tlpgen.wave_loads(pl, case, t, np.zeros(3), np.zeros(3), options=opts)[0]
        want = _maccamy_fuchs_force(A, k, pl.site.water_depth, pl.draft, pl.diameter / 2, pl.site.rho_water,
                                    pl.site.g, t, om)
        assert Fx == pytest.approx(want, abs=1e-8 * abs(_maccamy_fuchs_force(
            A, k, pl.site.water_depth, pl.draft, pl.diameter / 2, pl.site.rho_water, pl.site.g, period / 4, om)) + 1e-6)


def test_without_maccamy_fuchs_and_the_end_plate_layer_c_wave_loads_are_model_bs():
    pl = Platform.preset("model2").replace(hydro=Hydro(keel_ca=0.0))
    case = load_case(2)
    b, c = CompiledModel(pl, case), CompiledModel(pl, case, ModelOptions(layer="C", hydro="morison"))
    rng = np.random.default_rng(4)
    for _ in range(20):
        y, t = rng.uniform(-1, 1, 6) * [3, 0.3, 0.02, 1, 0.2, 0.01], rng.uniform(0, 60)
        assert np.array_equal(b.wave_loads(t, y), c.wave_loads(t, y))


def test_maccamy_fuchs_is_an_option_of_layer_c():
    with pytest.raises(InputError, match="layer C"):
        ModelOptions(hydro="mcf")


# -- tendons as engineers define them ---------------------------------------------------------
def test_pretension_and_unstretched_length_give_each_other():
    pl = Platform.preset("model1")
    dv = pl.derived
    by_length = pl.replace(tendon_length=dv.L_u)
    assert by_length.derived.T0 == pytest.approx(dv.T0, rel=1e-12)
    by_tension = pl.replace(pretension=dv.T0)
    assert by_tension.derived.L_u == pytest.approx(dv.L_u, rel=1e-12)
    # over the unstretched length: EA/L_u (L - L_u) is the pretension (no weight)
    assert pl.tether_ea / dv.L_u * (dv.L - dv.L_u) == pytest.approx(dv.T0, rel=1e-12)
    # with a submerged weight the top carries half of it more
    heavy = pl.replace(tendon_weight=800.0)
    assert pl.tether_ea / heavy.derived.L_u * (dv.L - heavy.derived.L_u) + 800.0 * heavy.derived.L_u / 2 \
        == pytest.approx(dv.T0, rel=1e-12)


@pytest.mark.parametrize("changes,words", [
    (dict(tendon_length=-5.0), "platform.tendon_length = -5 m: must be > 0"),
    (dict(tendon_length=110.0), "tendon_length = 110 m: must be < the fairlead-to-anchor distance"),
    (dict(tendon_length=101.8, pretension=2.0e6), "disagree"),
    (dict(pretension=3.0e6), "ballast"),
    (dict(fairlead_radius=0.0), "platform.fairlead_radius"),
    (dict(tendon_weight=-1.0), "platform.tendon_weight"),
])
def test_bad_tendons_are_refused_with_the_numbers(changes, words):
    with pytest.raises(InputError, match=words):
        Platform.preset("model1").replace(**changes)


def test_an_unbalanced_platform_is_told_the_ballast_that_balances_it():
    pl = Platform.preset("model1")
    with pytest.raises(InputError) as err:
        pl.replace(pretension=3.8e6)
    mass = float(str(err.value).split("platform.mass = ")[1].split(" kg")[0])
    assert pl.replace(pretension=3.8e6, mass=mass).derived.T0 == pytest.approx(3.8e6)


# -- the MIT/NREL TLP of OpenFAST's r-test ---------------------------------------------------
R_TEST = "OpenFAST/r-test glue-codes/openfast/5MW_TLP_DLL_WTurb_WavesIrr_WavesMulti"


def test_mit_nrel_tlp_tendons_as_built_against_map_plus_plus():
    # MoorDyn.dat:30-37 (MAP.dat:14) UnstrLen 151.73 m, kept as built; MAP++'s summary of the
    # r-test (MAP.sum, Line 1: T 3833338.091 N at the fairlead, TAnch 3680014.484 N) for the same
    # tendon: 1.5e9 N, 151.73 m, 1010.50 N/m, from 47.89 m to 200 m depth. Measured within 9.1e-7 and
    # 4.7e-7 (MAP's catenary carries 247 N sideways); held at 2e-6.
    pl = Platform.preset("mit_nrel_tlp")
    assert pl.derived.L_u == 151.73
    top = CompiledModel(pl, options=C).tensions(np.zeros(3))[0]
    assert top == pytest.approx(3833338.091, rel=2e-6)
    assert top - pl.tendon_weight * pl.derived.L_u == pytest.approx(3680014.484, rel=2e-6)


def test_mit_nrel_tlp_finds_its_own_equilibrium():
    # as built the tendons carry 8 x 3.833 MN at q = 0 while buoyancy minus weight is 31.32 MN (the
    # r-test's HydroDyn volume 12179.6 m^3 against our column's 12186.6 m^3 leaves OpenFAST's own
    # platform out of balance by a similar 0.6 MN): layer C rises until the vertical tendons
    # balance it, x3 = imbalance / (n_t EA / L_u + rho g A_wp), exact for pure heave
    from tlpgen.sim import rest_state
    pl = Platform.preset("mit_nrel_tlp")
    dv = pl.derived
    assert dv.imbalance == pytest.approx(dv.buoyancy - dv.M * pl.site.g - pl.n_tethers * 3833338.091, rel=1e-4)
    y0 = rest_state(pl, C)
    k = pl.n_tethers * pl.tether_ea / dv.L_u + pl.site.rho_water * pl.site.g * dv.A_c
    assert y0[1] == pytest.approx(dv.imbalance / k, rel=1e-9)
    assert abs(y0[0]) < 1e-12 and abs(y0[2]) < 1e-12
    res = tlpgen.simulate(pl, LoadCase(wave_height=0.0), duration=30.0, options=C)   # and stays there
    assert np.max(np.abs(res.q - y0[:3])) < 1e-9
    assert np.all(rest_state(Platform.preset("model1"), C) == 0.0)      # a balanced platform: q = 0


def test_mit_nrel_tlp_tendon_stiffness_about_the_still_water_line_against_userline():
    # FAST's linearised MIT/NREL TLP tendons (old-NWTC/HydroDyn Source/UserLine.f90, the block "Use
    # these values for the MIT/NREL TLP", Jonkman's): Stff(1,1) 197700 N/m, Stff(1,5) -9468000 N,
    # Stff(3,3) 79090000 N/m, Stff(5,5) 30750000000 N m/rad, about the platform reference point at
    # SWL, of the preset as built. Measured within 6.2e-4, 6.4e-4, 2.7e-5, 2.3e-5; held at 1e-3
    # (K11, K15) and 5e-5 (K33, K55).
    K = tether_stiffness(Platform.preset("mit_nrel_tlp"), about=(0.0, 0.0))
    assert K[0, 0] == pytest.approx(197700.0, rel=1e-3)
    assert K[0, 2] == pytest.approx(-9468000.0, rel=1e-3)
    assert K[1, 1] == pytest.approx(79090000.0, rel=5e-5)
    assert K[2, 2] == pytest.approx(3.075e10, rel=5e-5)


def test_mit_nrel_tlp_natural_periods_against_its_sources():
    # uncoupled periods from the sources' tendon stiffness (UserLine.f90 above), the waterplane's
    # rho g A_wp (HydroDyn.dat:109 PropD 18 m) and the system mass (ED.sum) with our added mass
    from tlpgen.linear import linearize, undamped_modes
    pl = Platform.preset("mit_nrel_tlp")
    lin = linearize(pl, options=C)
    periods = {m["name"]: m["period_s"] for m in undamped_modes(lin.K, lin.M)}
    M = CompiledModel(pl, options=C).mass(np.zeros(3))
    K_heave = 79090000.0 + pl.site.rho_water * pl.site.g * math.pi * 9.0 ** 2
    assert periods["heave"] == pytest.approx(2 * math.pi * math.sqrt(M[1, 1] / K_heave), rel=5e-3)
    assert periods["surge"] == pytest.approx(2 * math.pi * math.sqrt(M[0, 0] / 197700.0), rel=1e-2)


def test_the_snap_peak_is_the_pulse_peak_not_a_window_edge():
    """A snap pulse's peak is where the tension stops rising after re-tautening (tlpgen.statistics.
    snap_peak): on a made-up pulse that peaks 1.7 s after, the peak and its rise time are found,
    not the value 1 s in (the old window's edge, the tension still rising), and a pulse that
    rises to the end of the search says it is incomplete."""
    from tlpgen.statistics import snap_peak
    t = np.arange(0.0, 20.0, 0.01)
    x = np.where(t < 5.0, 0.0, 1e6 * np.sin(np.pi * (t - 5.0) / 3.4).clip(0))    # taut at 5 s, peak at 6.7 s
    peak, at, rise, complete = snap_peak(t, x, 5.0)
    assert peak == pytest.approx(1e6, rel=1e-4) and at == pytest.approx(6.7, abs=0.011) and complete
    assert rise == pytest.approx(1.7, abs=0.011) and peak > x[np.searchsorted(t, 6.0)] * 1.1
    ramp = np.where(t < 5.0, 0.0, (t - 5.0) * 1e5)
    assert snap_peak(t, ramp, 5.0)[3] is False          # still rising at the search's end: said so


def test_snap_peaks_in_a_jonswap_sea_are_pulse_peaks():
    """In a sea that slackens model 1's tethers (layer C, Morison, JONSWAP Hs 6.6 m, Tp 9.5 s), every
    complete snap peak is a local maximum of its leg's tension (the samples either side are lower),
    and some come later than 1 s after re-tautening, where the old 1-s window cut the pulse."""
    from tlpgen.sea import Jonswap
    from tlpgen.contract import contract
    pl = Platform.preset("model1")
    res = tlpgen.simulate(pl, LoadCase(wave_height=0.0, sea=Jonswap(hs=6.6, tp=9.5, seed=(3,))), duration=400.0,
                          dt=0.05, options=ModelOptions(layer="C", hydro="morison"))
    snaps = [e for e in res.slack_episodes() if e["snap_complete"]]
    assert len(snaps) >= 10
    for e in snaps:
        x = res.channel(contract().leg_channels[e["leg"] - 1])
        i = int(np.searchsorted(res.t, e["snap_t_s"]))
        assert x[i] >= x[i - 1] and x[i] >= x[i + 1]
    assert any(e["snap_rise_s"] > 1.0 for e in snaps)
