"""Layer C's tendons against MoorDyn's lumped-mass lines (PyPI ``moordyn``, MoorDyn-C v2), driven
by the same fairlead motion: the MIT/NREL TLP in a sea that takes its tendons slack, so that the
oracle judges what the design check reports (tension ranges while taut, snap-pulse peaks, time
slack). MoorDyn keeps what our model leaves out (the tendon's mass, drag and axial waves,
MODEL.md section 3.2); the agreement below is how much that matters here.

The lines are r-test's (OpenFAST/r-test, glue-codes/openfast/5MW_TLP_DLL_WTurb_WavesIrr_WavesMulti/
NRELOffshrBsline5MW_MIT_NREL_TLP_MoorDyn.dat): line type at line 7 (diameter 0.127 m, 116.027
kg/m, EA 1.5e9 N, BA 6e6 N s, Cd 1.6, Ca 1.0, CdAx 0.1), two per leg (lines 30-37, 10 segments),
dtM 0.001 s (line 39); the geometry and the mass per metre come from our platform (its submerged
weight 1010.5 N/m gives 116.02 kg/m)."""
import math

import numpy as np
import pytest

import tlpgen
from tlpgen import sea
from tlpgen.statistics import snap_peak

moordyn = pytest.importorskip("moordyn")

DIAMETER = 0.127      # m: r-test MoorDyn.dat line 7
START = 100.0         # s: the ramp and MoorDyn's start-up left out of the comparison


def _input_file(pl, path):
    """A MoorDyn v2 input for pl's tendons: each tether a line from its anchor (straight below its
    fairlead's rest position) to a coupled point at its fairlead."""
    dv, s, per_leg = pl.derived, pl.site, pl.n_tethers // 4
    mass = pl.tendon_weight / s.g + s.rho_water * math.pi * DIAMETER ** 2 / 4
    anchors, fairleads, lines = [], [], []
    for k in range(pl.n_tethers):
        c, sn = [(1, 0), (0, 1), (-1, 0), (0, -1)][k % 4]
        anchors.append(f"{k + 1} Fixed {dv.P_a * c:.9g} {dv.P_a * sn:.9g} {-s.water_depth:.9g} 0 0 0 0")
        fairleads.append(f"{pl.n_tethers + k + 1} Coupled {dv.P_a * c:.9g} {dv.P_a * sn:.9g} {dv.z_G - dv.dh:.9g} 0 0 0 0")
        lines.append(f"{k + 1} main {k + 1} {pl.n_tethers + k + 1} {dv.L_u:.9g} 10 -")
    assert per_leg == 2
    path.write_text("\n".join([
        "--------------------- MoorDyn Input File ------------------------------------", "tlpgen's tendons",
        "---------------------- LINE TYPES -----------------------------------",
        "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx", "(name) (m) (kg/m) (N) (N-s/-) (-) (-) (-) (-) (-)",
        f"main {DIAMETER} {mass:.9g} {pl.tether_ea:.9g} 6.0E6 0.0 1.6 1.0 0.1 0.0",
        "---------------------- POINTS --------------------------------",
        "ID Attachment X Y Z Mass Volume CdA CA", "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)", *anchors, *fairleads,
        "---------------------- LINES --------------------------------------",
        "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs", "(#) (name) (#) (#) (m) (-) (-)", *lines,
        "---------------------- OPTIONS -----------------------------------------",
        "0.001 dtM", f"{s.water_depth} WtrDpth", f"{s.g} g", f"{s.rho_water} rho", "3.0e4 kbot", "3.0e4 cbot",
        "2.0 dtIC", "60.0 TmaxIC", "4.0 CdScaleIC", "0.01 threshIC",
        "------------------------- need this line --------------------------------------", ""]))


def _fairleads(pl, y):
    """Every tether's fairlead position and velocity (m, m/s; MoorDyn's coupled DOFs) at state y of
    G: the body point (P_a cos psi, P_a sin psi, -dh) moved by surge, heave and pitch (MODEL.md
    section 3.2, derivation/model.py body_point)."""
    dv = pl.derived
    c, s = math.cos(y[2]), math.sin(y[2])
    x, v = [], []
    for k in range(pl.n_tethers):
        a, b = [(1, 0), (0, 1), (-1, 0), (0, -1)][k % 4]
        xi, eta, zeta = dv.P_a * a, dv.P_a * b, -dv.dh
        x += [y[0] + xi * c + zeta * s, eta, dv.z_G + y[1] - xi * s + zeta * c]
        v += [y[3] + (-xi * s + zeta * c) * y[5], 0.0, y[4] + (-xi * c - zeta * s) * y[5]]
    return np.array(x), np.array(v)


@pytest.fixture(scope="module")
def driven(tmp_path_factory):
    """Our run (layer C, strips; JONSWAP Hs 6 m, Tp 10 s, 600 s, slack about a fifth of the time
    on the wave-facing legs) and MoorDyn driven by its fairlead motion: t, our tension per leg,
    MoorDyn's per leg (its line k, leg k % 4), and MoorDyn's stretched length of leg 1's line."""
    pl = tlpgen.Platform.preset("mit_nrel_tlp")
    res = tlpgen.simulate(pl, tlpgen.LoadCase(wave_height=0.0), sea=sea.Jonswap(hs=6.0, tp=10.0, seed=1),
                          duration=600.0, dt=0.02, layer="C", hydro="morison")
    assert res.status == 0, res.message
    ours = np.asarray(res.channel(*[f"tension_leg{k + 1}" for k in range(4)]))
    path = tmp_path_factory.mktemp("moordyn") / "tendons.dat"
    _input_file(pl, path)
    system = moordyn.Create(str(path))
    try:
        moordyn.Init(system, *_fairleads(pl, res.y[0]))
        lines = [moordyn.GetLine(system, k + 1) for k in range(4)]
        theirs, stretched = np.empty_like(ours), np.empty(len(res.t))
        theirs[0] = [moordyn.GetLineFairTen(line) for line in lines]
        n = moordyn.GetLineN(lines[0])
        for i in range(1, len(res.t)):
            moordyn.Step(system, *_fairleads(pl, res.y[i]), res.t[i - 1], res.t[i] - res.t[i - 1])
            theirs[i] = [moordyn.GetLineFairTen(line) for line in lines]
            nodes = np.array([moordyn.GetLineNodePos(lines[0], j) for j in range(n + 1)])
            stretched[i] = np.linalg.norm(np.diff(nodes, axis=0), axis=1).sum()
    finally:
        moordyn.Close(system)
    keep = res.t >= START
    return pl, res.t[keep], ours[keep], theirs[keep], stretched[keep]


def test_tension_ranges_while_taut_agree_with_moordyn(driven):
    # measured: the standard deviations within 0.22 % on every leg; held at 1 %
    pl, t, ours, theirs, _ = driven
    for k in range(4):
        taut = (ours[:, k] > 0.2 * pl.derived.T0) & (theirs[:, k] > 0.2 * pl.derived.T0)
        assert taut.mean() > 0.5
        assert theirs[taut, k].std() == pytest.approx(ours[taut, k].std(), rel=0.01), k


def test_snap_pulse_peaks_agree_with_moordyn(driven):
    """Each pulse of ours (its first local maximum after re-tautening, tlpgen.statistics.snap_peak)
    against MoorDyn's from the same instant: measured a median of +0.07 to +0.13 % (MoorDyn higher)
    over 27 to 72 pulses per leg, the middle half within 0 to +0.16 %; held at a median within 1 %
    and the middle half within 2 %. A leg is slack while its chord is shorter than L_u, where
    our fairlead carries the suspended tendon's weight, w l (1 - w l / 2 EA)."""
    pl, t, ours, theirs, _ = driven
    slack_below = 1.01 * pl.tendon_weight * pl.derived.L_u
    pulses = 0
    for k in range(4):
        taut = ours[:, k] > slack_below
        ratios = []
        for i in np.nonzero(~taut[:-1] & taut[1:])[0]:
            a, b = snap_peak(t, ours[:, k], t[i + 1]), snap_peak(t, theirs[:, k], t[i + 1])
            if a and b and a[3]:          # a pulse whose peak is inside the run
                ratios.append(b[0] / a[0] - 1)
        pulses += len(ratios)
        if ratios:
            assert abs(np.median(ratios)) <= 0.01, k
            assert np.percentile(ratios, 25) >= -0.02 and np.percentile(ratios, 75) <= 0.02, k
    assert pulses >= 40     # the sea does take the tendons slack, many times


def test_moordyn_spends_a_little_less_time_slack(driven):
    """MoorDyn's line is slack while its stretched length (the sum of its segments) is below L_u;
    its mass and drag slow the fall of the fairlead's end, so it is slack a little less often:
    measured 4.6 % less than ours on leg 1 (0.155 against 0.162 of the 500 s); held at 0 to 20 %
    less."""
    pl, t, ours, _, stretched = driven
    share_ours = np.mean(ours[:, 0] <= 1.01 * pl.tendon_weight * pl.derived.L_u)
    share_theirs = np.mean(stretched < pl.derived.L_u)
    assert share_ours > 0.05
    assert 0.8 * share_ours <= share_theirs <= share_ours
