"""Potential flow on the hull (MODEL.md section 7.2): the BEM against closed forms and its own
identities, the shipped coefficients against a fresh solve, WAMIT files both ways, the radiation
memory's fit, and the time domain against the linear answer where it must agree."""
import math

import numpy as np
import pytest

import tlpgen
from tlpgen.compiled import mesh_for
from tlpgen.errors import InputError
from tlpgen.hydro import bem, radiation, store, wamit
from tlpgen.hydro.coefficients import HydroCoefficients
from tlpgen.options import ModelOptions

MIT = tlpgen.Platform.preset("mit_nrel_tlp")
POTENTIAL = ModelOptions(layer="C", hydro="potential")


@pytest.fixture(scope="module")
def mit():
    return store.coefficients(MIT)


def _solve(D, d, omegas, mesh="default", h=200.0):
    """A bare column's coefficients (a platform of that hull; its masses do not enter the BEM)."""
    pl = MIT.replace(diameter=D, draft=d, site={"water_depth": h}, mass=1000.0, pretension=None, tendon_length=None,
                     pitch_inertia=1.0, cg_z=-d / 2)
    return bem.solve(pl, mesh, omegas=omegas)


@pytest.mark.skipif(not bem.available(), reason="the bem extra")
def test_a_long_columns_added_mass_grows_by_the_strip_value_per_metre():
    """Infinite frequency (a rigid free surface): the ends of a long column add the same to its
    surge added mass whatever its length, so two lengths differ by rho pi R^2 per metre, the 2-D
    circle's (d/R = 10 and 20)."""
    short, long = (_solve(8.0, d, [0.5]) for d in (40.0, 80.0))
    rho, R = MIT.site.rho_water, 4.0
    strip = rho * math.pi * R ** 2 * 40.0
    assert (long.A_inf[0, 0] - short.A_inf[0, 0]) / strip == pytest.approx(1.0, abs=0.02)


@pytest.mark.skipif(not bem.available(), reason="the bem extra")
def test_the_excitation_is_the_haskind_relations_of_the_radiation_potentials():
    """Capytaine directly on tlpgen's mesh: the diffraction excitation equals rho int (phi_0
    dphi_j/dn - phi_j dphi_0/dn) dS over the radiation potentials (Haskind) within 1 %."""
    import capytaine as cpt
    from capytaine.bem.airy_waves import airy_waves_potential, airy_waves_velocity
    n_theta, n_z, n_r = bem.MESHES["coarse"]
    R, d = 9.0, 47.89
    a = 2 * np.pi / n_theta
    Rv = R * np.sqrt(a / np.sin(a))
    profile = np.array([(r, 0.0, -d) for r in np.linspace(0, Rv, n_r + 1)] +
                       [(Rv, 0.0, z) for z in np.linspace(-d, 0, n_z + 1)[1:]])
    hull = cpt.RotationSymmetricMesh.from_profile_points(profile, n=n_theta)
    lid = cpt.mesh_disk(radius=Rv, center=(0, 0, 0), normal=(0, 0, 1), resolution=(n_r, n_theta), axial_symmetry=True)
    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=cpt.rigid_body_dofs(only=["Surge", "Pitch"],
                                                                              rotation_center=(0, 0, 0)))
    solver = cpt.BEMSolver(method="direct")
    w, rho = 1.0, 1025.0
    diff = solver.solve(cpt.DiffractionProblem(body=body, omega=w, water_depth=200.0, rho=rho), keep_details=True)
    mesh = body.mesh
    phi0 = airy_waves_potential(mesh.faces_centers, diff.problem)
    dphi0 = np.sum(airy_waves_velocity(mesh.faces_centers, diff.problem) * mesh.faces_normals, axis=1)
    for dof in body.dofs:
        rad = solver.solve(cpt.RadiationProblem(body=body, radiating_dof=dof, omega=w, water_depth=200.0, rho=rho),
                           keep_details=True)
        hull_part = body.hull_mask
        haskind = rho * np.sum((phi0 * rad.problem.boundary_condition[hull_part] - rad.potential[hull_part] * dphi0)
                               * mesh.faces_areas)
        fk = cpt.assemble_dataset([diff], hydrostatics=False).diffraction_force.sel(influenced_dof=dof).values.ravel()[0]
        froude_krylov = cpt.assemble_dataset([diff], hydrostatics=False).Froude_Krylov_force.sel(
            influenced_dof=dof).values.ravel()[0]
        assert abs(haskind - (fk + froude_krylov)) <= 0.01 * abs(fk + froude_krylov), dof


@pytest.mark.skipif(not bem.available(), reason="the bem extra")
@pytest.mark.parametrize("preset", ["model1", "mit_nrel_tlp"])
def test_the_shipped_coefficients_are_a_fresh_solves(preset):
    """The presets' coefficients (tlpgen/data/hydro) against a solve now at the same mesh, at two
    of their frequencies: the same within 1 % (a BEM's rounding differs between machines), so
    nothing stale ships."""
    pl = tlpgen.Platform.preset(preset)
    path = store.shipped_path(pl)
    assert path.exists(), f"make hydro: {path.name} for {preset}"
    shipped = HydroCoefficients.load(path)
    fresh = bem.solve(pl, "default", omegas=[0.6, 1.6])
    fresh = HydroCoefficients(*(v for v in (fresh.omega, fresh.A, fresh.B, fresh.X)), fresh.A_inf, fresh.A_0, fresh.C)
    keep = [int(np.argmin(np.abs(fresh.omega - w))) for w in (0.6, 1.6)]
    fresh_A, fresh_B, fresh_X = fresh.A[keep], fresh.B[keep], fresh.X[keep]
    A, B, X = shipped.at([0.6, 1.6])
    for name, a, b in (("A", A, fresh_A), ("B", B, fresh_B), ("X", np.abs(X), np.abs(fresh_X))):
        for i, j in ((0, 0), (2, 2)):
            ref = np.abs(getattr(shipped, name)[..., i, j] if name != "X" else shipped.X[:, i]).max()
            got = a[:, i, j] if name != "X" else a[:, i]
            want = b[:, i, j] if name != "X" else b[:, i]
            assert np.max(np.abs(got - want)) <= 0.01 * ref, (name, i, j)


def test_the_presets_hulls_all_ship():
    for name in ("model1", "model2", "model3", "mit_nrel_tlp"):
        pl = tlpgen.Platform.preset(name)
        assert store.shipped_path(pl, mesh_for(pl)).exists(), (name, mesh_for(pl))


def test_wamit_files_round_trip_and_follow_hydrodyns_conventions(mit, tmp_path):
    """Written and read back (ULEN 1 and 10) within the files' 7 digits; the limits first with
    PER -1 (omega 0) and 0 (infinity); the surge excitation's phase +90 deg at long periods in
    WAMIT's e^(+i omega t) (the force leads the crest by a quarter period, inertia-dominated)."""
    raw = mit.about(0.0)
    s = MIT.site
    for ulen in (1.0, 10.0):
        wamit.write(raw, tmp_path / "tlp", s.rho_water, s.g, ulen)
        back = wamit.read(tmp_path / "tlp", s.rho_water, s.g, ulen)
        for name in ("A", "B", "X", "A_inf", "A_0", "C"):
            a, b = getattr(back, name), getattr(raw, name)
            assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b)), (ulen, name)
    first = (tmp_path / "tlp.1").read_text().splitlines()
    assert float(first[0].split()[0]) == -1.0 and float(first[9].split()[0]) == 0.0
    longest = [l.split() for l in (tmp_path / "tlp.3").read_text().splitlines()][0]
    assert int(longest[2]) == 1 and float(longest[4]) == pytest.approx(90.0, abs=1.0)


@pytest.mark.parametrize("damage, words", [
    (lambda t: t.replace(t.splitlines()[0] + "\n", ""), "no zero-frequency rows"),
    (lambda t: "\n".join(l for l in t.splitlines() if float(l.split()[0]) != 0.0), "no infinite-frequency rows"),
    (lambda t: t + "  12.0 1 1 abc 1.0\n", "expected numbers"),
    # a hostile review's (2026-12-24), which had ended in NumPy's and LAPACK's errors
    (lambda t: "\n".join(l for l in t.splitlines() if float(l.split()[0]) <= 0.0), "0 finite periods"),
    (lambda t: t + "  1e-300 1 1 1.0 1.0\n", "period 1e-300 s: a finite period must be from 0.05"),
    (lambda t: t + "  12.0 1 1 1.0 1e300\n", "a value past 1e\\+12"),
])
def test_bad_wamit_files_are_refused(mit, tmp_path, damage, words):
    s = MIT.site
    wamit.write(mit, tmp_path / "tlp", s.rho_water, s.g)
    (tmp_path / "tlp.1").write_text(damage((tmp_path / "tlp.1").read_text()))
    with pytest.raises(InputError, match=words):
        wamit.read(tmp_path / "tlp", s.rho_water, s.g)


def test_coefficients_of_another_body_or_another_ulen_are_refused(mit, tmp_path):
    s = MIT.site
    wamit.write(mit, tmp_path / "tlp", s.rho_water, s.g, ulen=1.0)
    wrong_ulen = wamit.read(tmp_path / "tlp", s.rho_water, s.g, ulen=2.0)
    with pytest.raises(InputError, match="another body"):
        wrong_ulen.check(MIT)
    with pytest.raises(InputError, match="another body"):
        mit.check(MIT.replace(diameter=20.0, mass=MIT.mass))
    for draft in (42.0, 44.0, 52.0):       # the same waterplane, another draft: C55 holds V z_B
        other = MIT.replace(draft=draft, tendon_length=None)
        with pytest.raises(InputError, match="pitch hydrostatic stiffness C55"):
            mit.check(other)
    negative = HydroCoefficients(mit.omega, mit.A, -mit.B, mit.X, mit.A_inf, mit.A_0, mit.C, source="negated")
    with pytest.raises(InputError, match="radiation damping B11 is negative"):
        negative.check(MIT)


def test_a_platform_file_names_its_wamit_files(mit, tmp_path, capsys):
    """hydro.wamit, relative to the platform file: its coefficients are the run's (the same as
    the shipped ones they were written from), and a missing file is one line, exit 2."""
    s = MIT.site
    (tmp_path / "files").mkdir()
    wamit.write(mit.about(0.0), tmp_path / "files" / "tlp", s.rho_water, s.g)
    text = MIT.to_yaml(tmp_path / "p.yaml").read_text().replace("wamit: null", "wamit: files/tlp")
    (tmp_path / "p.yaml").write_text(text)
    pl = tlpgen.Platform.from_yaml(tmp_path / "p.yaml")
    got = store.coefficients(pl)
    assert np.max(np.abs(got.B - mit.B)) <= 1e-6 * np.abs(mit.B).max()
    (tmp_path / "p.yaml").write_text(text.replace("files/tlp", "files/none"))
    from tlpgen.cli import main
    assert main(["sim", "--model", str(tmp_path / "p.yaml"), "--layer", "C", "--duration", "150"]) == 2
    assert "WAMIT .1 file" in capsys.readouterr().err


def test_the_radiation_fit_reproduces_a_and_b_within_2_percent(mit):
    """Each fitted entry's A and B from the state space itself (not the fit's own report), and
    the stacked system stable."""
    r = radiation.fit(mit)
    K = r.K(mit.omega)
    for i, j in ((0, 0), (0, 2), (2, 0), (2, 2)):
        B_fit, A_fit = K[:, i, j].real, mit.A_inf[i, j] + K[:, i, j].imag / mit.omega
        assert np.max(np.abs(B_fit - mit.B[:, i, j])) <= 0.02 * np.abs(mit.B[:, i, j]).max(), (i, j)
        assert np.max(np.abs(A_fit - mit.A[:, i, j])) <= 0.02 * np.abs(mit.A[:, i, j]).max(), (i, j)
    assert np.all(np.linalg.eigvals(r.Ar).real < 0)
    assert np.allclose(r.K([1e-9])[0], 0.0, atol=1e-6 * np.abs(mit.B).max())      # no memory force at rest


def test_vector_fitting_recovers_a_known_rational_kernel():
    p, res = np.array([-0.3 + 1.1j, -0.8 + 2.5j]), np.array([2.0 - 0.5j, -1.0 + 0.7j])
    K = lambda s: sum(r / (s - a) + np.conj(r) / (s - np.conj(a)) for r, a in zip(res, p))
    res[1] = -res[0] * p[1] / p[0]     # K(0) = 0, as the fit imposes, with real parts balanced
    w = np.linspace(0.05, 4, 80)
    Ar, br, cr = radiation.vector_fit(w, K(1j * w), 4)
    assert np.max(np.abs(radiation.response(Ar, br, cr, w) - K(1j * w))) <= 1e-3 * np.abs(K(1j * w)).max()


def test_a_pitch_decay_damps_as_the_radiation_damping_at_the_natural_frequency(mit):
    """No waves, no drag, no Rayleigh damping: the only damping of a pitch decay is the radiation
    memory's, and its log decrement gives B55(omega_n) / (2 omega_n (I55 + A55(omega_n)))."""
    from tlpgen.linear import linearize, natural_modes
    pl = MIT.replace(hydro={"cd": 0.0})
    lin = linearize(pl, options=POTENTIAL)
    pitch = [m for m in natural_modes(lin, mit) if m["name"] == "pitch"][0]
    y0 = np.concatenate([lin.y[:3], np.zeros(3)])
    y0[2] += 0.002
    res = tlpgen.simulate(pl, tlpgen.LoadCase(wave_height=0.0), None, POTENTIAL, duration=60.0, dt=0.01, y0=y0,
                          rtol=1e-9, atol=1e-11)
    x = res.q[:, 2] - lin.y[2]
    peaks = [i for i in range(1, len(x) - 1) if x[i] > x[i - 1] and x[i] >= x[i + 1] and res.t[i] > 4 * pitch["period_s"]]
    a0, a1, n = x[peaks[0]], x[peaks[-1]], len(peaks) - 1
    zeta = math.log(a0 / a1) / n / (2 * math.pi)
    assert zeta == pytest.approx(pitch["radiation_damping_ratio"], rel=0.05)
    period = (res.t[peaks[-1]] - res.t[peaks[0]]) / n
    assert period == pytest.approx(pitch["period_s"], rel=0.01)


def test_the_time_domain_follows_the_linear_rao_off_resonance(mit):
    """Small regular waves away from the resonances: the time domain's surge and pitch response
    (potential flow, drag off) is the linear RAO's with A(omega), B(omega), X(omega) within 2 %."""
    from tlpgen.linear import linearize
    from tlpgen.rao import linear_rao, time_domain_rao
    pl = MIT.replace(hydro={"cd": 0.0})
    omegas = np.array([0.5, 1.0, 1.3])
    lin = linearize(pl, options=POTENTIAL)
    H, _ = linear_rao(lin, pl, omegas, POTENTIAL)
    T, _ = time_domain_rao(pl, omegas, amplitude=0.05, options=POTENTIAL)
    for i in (0, 2):
        assert np.max(np.abs(np.abs(T[:, i]) / np.abs(H[:, i]) - 1)) <= 0.02, i


def test_potential_flow_puts_the_pitch_response_where_the_references_put_it():
    """The MIT/NREL TLP in layer C under a JONSWAP sea (Hs 6 m, Tp 10 s): the linear pitch sigma
    with potential flow against Morison's (the issue: RAFT with potential flow 0.0034 rad; Morison's
    strips 3.6 times that), and the time domain's against the linear answer within 10 %."""
    from tlpgen.spectral import compare
    from tlpgen.sea import Jonswap
    sea = Jonswap(hs=6.0, tp=10.0, seed=(1,))
    pot = compare(MIT, sea, duration=1800.0, options=POTENTIAL)
    mor = compare(MIT, sea, duration=0.0, options=ModelOptions(layer="C", hydro="morison"))
    assert pot["sigma_linear"][2] == pytest.approx(0.0034, rel=0.10)
    assert mor["sigma_linear"][2] / pot["sigma_linear"][2] > 3.0
    assert pot["sigma_time"][2] == pytest.approx(pot["sigma_linear"][2], rel=0.10)


def test_a_potential_flow_run_says_so(capsys, tmp_path):
    from tlpgen.cli import main
    assert main(["sim", "--model", "mit_nrel_tlp", "--layer", "C", "--duration", "150", "--out", str(tmp_path),
                 "--no-plot", "--format", "out"]) == 0
    out = capsys.readouterr().out
    assert "potential flow: Capytaine BEM" in out
    import re
    total = int(re.search(r"radiation memory: (\d+) states", out).group(1))
    parts = [int(n) for n in re.findall(r"K\d\d (\d+) states", out)]
    assert parts and sum(parts) == total            # every kernel's fit counted, and said with its error
    header = (tmp_path / "mit_nrel_tlp_lc2.out").read_text().splitlines()[:8]
    assert any("potential hydrodynamics" in line for line in header)
    assert main(["sim", "--hydro", "potential"]) == 2


# -- the second hostile review's findings (issue 24) ----------------------------------------------

def test_a_new_hulls_solve_is_cached_in_a_folder_made_for_it_and_a_truncated_file_is_solved_again(
        tmp_path, monkeypatch, capsys):
    """A hull with no coefficients: the solve's result lands in $TLPGEN_CACHE/hydro, made if
    missing; a truncated cache file is named in a warning and solved again, never trusted."""
    monkeypatch.setenv("TLPGEN_CACHE", str(tmp_path / "cache"))
    solved = []
    shipped = store.coefficients(MIT)

    def fake_solve(platform, mesh="default", omegas=None, progress=False):
        solved.append(mesh)
        return HydroCoefficients.load(store.shipped_path(MIT))
    monkeypatch.setattr(bem, "solve", fake_solve)
    other = MIT.replace(diameter=17.0, name="mit17")
    path = store.cache_path(other, "default")
    store._find(other, "default", False)
    assert path.exists() and solved == ["default"] and "solving it with Capytaine" in capsys.readouterr().err
    path.write_bytes(path.read_bytes()[:100])          # truncated, as by a full disk
    assert store._find(other, "default", False).omega.size == shipped.omega.size
    assert solved == ["default", "default"] and "solving the hull again" in capsys.readouterr().err
    assert HydroCoefficients.load(path).omega.size > 0


@pytest.mark.parametrize("name", ["model1", "mit_nrel_tlp"])
def test_the_radiation_fits_diagonals_take_energy_out_at_every_frequency(name):
    """Re K_ii(omega) >= 0 of the fitted memory from a twentieth of the lowest frequency solved
    to twice the highest: a fit dipping below 0 near the surge resonance fed it (the review's
    -5,396 N s/m at 0.099 rad/s against the BEM's +201)."""
    c = store.coefficients(tlpgen.Platform.preset(name))
    r = radiation.fit(c)
    w = np.geomspace(c.omega[0] / 20, 2 * c.omega[-1], 800)
    K = r.K(w)
    for i in range(3):
        assert K[:, i, i].real.min() >= 0.0


def test_an_undamped_surge_does_not_grow_on_the_radiation_memory():
    """The MIT/NREL TLP without drag (Cd 0) in a small regular wave for 20,000 s: the surge
    oscillation's amplitude stays as it was (the memory's fit is passive on the diagonal)."""
    pl = MIT.replace(hydro={"cd": 0.0})
    res = tlpgen.simulate(pl, tlpgen.LoadCase(wave_height=0.5, wave_period=9.5), duration=20000.0, dt=0.2,
                          layer="C", channels=False)
    amp = [0.5 * np.ptp(res.q[(res.t >= a) & (res.t < a + 4000), 0]) for a in (2000.0, 16000.0)]
    assert amp[1] <= amp[0] * 1.02


def test_one_triangle_of_couplings_is_refused():
    c = HydroCoefficients.load(store.shipped_path(MIT))
    A = c.A.copy()
    A[:, 2, 0] = 0.0                              # the "5 1" rows of a .1 file left out
    from dataclasses import replace
    with pytest.raises(InputError, match="A15 and A51 differ"):
        replace(c, A=A).check(MIT)


def test_rao_of_layer_c_with_potential_flow_runs(tmp_path):
    """The time-domain RAO waits out a lightly damped mode at 1 % of critical, not 4 / (zeta omega)
    with the linear modes' zeta of 0 (potential flow's damping is not Rayleigh's)."""
    from tlpgen.cli import main
    assert main(["rao", "--model", "mit_nrel_tlp", "--layer", "C", "--n", "2", "--out", str(tmp_path)]) == 0


def test_printed_readings_that_mean_nothing_with_the_options_are_refused():
    with pytest.raises(InputError, match="layer C has it already"):
        ModelOptions(layer="C", printed=("eq17",))
    with pytest.raises(InputError, match="potential flow replaces"):
        ModelOptions(layer="C", printed=("eq18",))
    ModelOptions(layer="C", hydro="morison", printed=("eq18",))
