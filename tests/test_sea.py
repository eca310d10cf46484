"""Irregular seas (tlpgen.sea), the precomputed kinematics (tlpgen.kinematics) against the direct
sum, and the linear frequency-domain answer (tlpgen.spectral) against the time domain."""
import math
import warnings

import numpy as np
import pytest
from scipy.signal import welch

import tlpgen
from tlpgen import kinematics as K
from tlpgen.compiled import CompiledModel
from tlpgen.contract import WAVE_LOADS
from tlpgen.contract import contract
from tlpgen.errors import InputError
from tlpgen.options import ModelOptions
from tlpgen.sea import ElevationSeries, Jonswap, Regular, UserSpectrum, default_peak_shape, from_hydrodyn, jonswap
from tlpgen.waves import model_components

SITE = tlpgen.Platform.preset("model1").site


def elevation_series(comps, dt, n):
    """eta(0, t_m) = sum A cos(-omega t_m + phi) on m = 0 .. n - 1, by the direct sum (no FFT)."""
    t = np.arange(n) * dt
    out = np.zeros(n)
    for A, om, _, ph in comps:
        out += A * np.cos(-om * t + ph)
    return t, out


# -- sea states --------------------------------------------------------------------------------
def test_three_hour_record_has_its_significant_height_and_spectrum():
    sea = Jonswap(hs=6.6, tp=9.5, seed=(7, 3), dt=0.5)
    comps = sea.components(SITE, 10800.0)
    t, eta = elevation_series(comps, 0.5, 21600)
    assert abs(4 * eta.std() / 6.6 - 1) < 0.03
    # Welch's estimate (600 s Hann segments, 35 of them) against the target, averaged over
    # bands of 0.05 rad/s where the target holds 98 % of its energy: within 20 %
    f, Sf = welch(eta, fs=2.0, nperseg=1200)
    w, S = 2 * np.pi * f, Sf / (2 * np.pi)
    target = jonswap(w, 6.6, 9.5, sea.peak_shape)
    edges = np.arange(0.45, 1.3, 0.05)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (w >= lo) & (w < hi)
        assert abs(S[sel].mean() / target[sel].mean() - 1) < 0.2, (lo, hi)


def test_record_repeats_after_wave_tmax_and_warns_when_shorter_than_the_run():
    sea = Jonswap(hs=2.0, tp=8.0, tmax=600.0, seed=2)
    with pytest.warns(UserWarning, match="repeats every 600 s"):
        comps = sea.components(SITE, 1000.0)
    _, a = elevation_series(comps, 0.37, 50)
    t, _ = elevation_series(comps, 0.37, 1)
    shifted = sum(A * np.cos(-om * (np.arange(50) * 0.37 + 600.0) + ph) for A, om, _, ph in comps)
    np.testing.assert_allclose(shifted, a, atol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sea.components(SITE, 600.0)        # the run fits the record: no warning


def test_default_peak_shape_follows_iec():
    # IEC 61400-3 Annex B: gamma = 5 for Tp/sqrt(Hs) <= 3.6, exp(5.75 - 1.15 Tp/sqrt(Hs)) to 5, then 1
    hs = 4.0
    assert default_peak_shape(hs, 3.0 * 2) == 5.0
    assert default_peak_shape(hs, 4.2 * 2) == pytest.approx(math.exp(5.75 - 1.15 * 4.2))
    assert default_peak_shape(hs, 5.5 * 2) == 1.0


def test_pierson_moskowitz_is_jonswap_with_gamma_one():
    hs, tp = 3.0, 8.0
    w = np.linspace(0.2, 3.0, 50)
    wp = 2 * np.pi / tp
    pm = 5 / 16 * hs ** 2 * wp ** 4 * w ** -5 * np.exp(-1.25 * (wp / w) ** 4)     # one-sided in omega
    np.testing.assert_allclose(jonswap(w, hs, tp, 1.0), pm, rtol=1e-12)
    # and with any gamma the spectrum holds Hs^2 / 16 to the normalisation's 1 - 0.287 ln gamma accuracy
    w = np.linspace(0.01, 20, 200000)
    for gamma in (1.0, 3.3, 5.0):
        m0 = np.trapezoid(jonswap(w, hs, tp, gamma), w)
        assert abs(m0 / (hs ** 2 / 16) - 1) < 0.02


def test_elev_file_comes_back_as_its_components(tmp_path):
    T, dt = 400.0, 0.25
    d_omega = 2 * np.pi / T
    known = [(0.7, 23, 0.4), (0.3, 41, -2.0), (0.05, 160, 1.1)]      # amplitude m, bin, phase rad
    comps = np.array([[A, j * d_omega, 0.0, ph] for A, j, ph in known])
    t, eta = elevation_series(comps, dt, int(T / dt))
    path = tmp_path / "sea.Elev"
    np.savetxt(path, np.column_stack([t, eta]), header="Time Wave1Elev\n(s) (m)", comments="")
    got = ElevationSeries(path=str(path)).components(SITE, 300.0)
    assert len(got) == 3
    np.testing.assert_allclose(got[:, 0], [A for A, _, _ in known], rtol=1e-9)
    np.testing.assert_allclose(got[:, 1], [j * d_omega for _, j, _ in known], rtol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (got[:, 3] - [ph for _, _, ph in known]))), 0, atol=1e-9)


def test_from_hydrodyn_reads_seastate_names():
    sea, heading = from_hydrodyn({"WaveMod": 2, "WaveHs": 6.6, "WaveTp": 9.5, "WavePkShp": "DEFAULT",
                                  "WvLowCOff": 0.1, "WvHiCOff": 3.5, "WaveSeed": [123, 456], "WaveDir": 30})
    assert isinstance(sea, Jonswap) and sea.seed == (123, 456) and heading == 30
    reg, _ = from_hydrodyn({"WaveMod": 1, "WaveHs": 2.0, "WaveTp": 8.0})
    assert reg == Regular(2.0, 8.0)
    with pytest.raises(InputError, match="WaveMod"):
        from_hydrodyn({"WaveMod": 3})
    with pytest.raises(InputError, match="unknown field 'WaveHeight'"):
        from_hydrodyn({"WaveMod": 2, "WaveHeight": 3})


@pytest.mark.parametrize("make, field", [
    (lambda: Jonswap(hs=0.0, tp=9.5), "hs"),
    (lambda: Jonswap(hs=6.6, tp=-1.0), "tp"),
    (lambda: Jonswap(hs=6.6, tp=9.5, low_cutoff=2.0, high_cutoff=1.0), "high_cutoff"),
    (lambda: Jonswap(hs=6.6, tp=9.5, low_cutoff=0.0), "low_cutoff"),
    (lambda: Jonswap(hs=6.6, tp=9.5, high_cutoff=math.inf), "high_cutoff"),
    (lambda: Jonswap(hs=6.6, tp=9.5, gamma=0.5), "gamma"),
    (lambda: Jonswap(hs=6.6, tp=9.5, seed=(1, 2, 3)), "seed"),
])
def test_bad_sea_states_are_refused_naming_the_field(make, field):
    with pytest.raises(InputError, match=field):
        make()


def test_a_sea_past_breaking_is_refused_unless_forced():
    steep = Jonswap(hs=14.0, tp=6.0, seed=1)           # Hs / wavelength at Tp = 0.25 > 1/7
    with pytest.raises(InputError, match="breaking limit 1/7"):
        steep.check(SITE)
    steep.check(SITE, force=True)
    with pytest.raises(InputError, match="steepness"):
        tlpgen.simulate(tlpgen.Platform.preset("model1"), tlpgen.LoadCase(sea=steep), duration=20.0)


def test_bad_files_are_refused(tmp_path):
    uneven = tmp_path / "uneven.Elev"
    uneven.write_text("0 0\n0.25 0.1\n0.6 0.2\n0.85 0.1\n")
    with pytest.raises(InputError, match="increase by one step"):
        ElevationSeries(path=str(uneven))
    backwards = tmp_path / "backwards.Elev"
    backwards.write_text("0 0\n0.5 0.1\n0.25 0.2\n")
    with pytest.raises(InputError, match="increase by one step"):
        ElevationSeries(path=str(backwards))
    nan = tmp_path / "nan.txt"
    nan.write_text("omega S\n0.1 0.0\n0.5 nan\n1.0 0.2\n")
    with pytest.raises(InputError, match="line 3"):
        UserSpectrum(path=str(nan))


def test_cli_refuses_a_bad_sea_without_a_traceback(capsys):
    from tlpgen.cli import main
    assert main(["sim", "--sea", "jonswap", "--hs", "-1", "--duration", "10"]) == 2
    err = capsys.readouterr().err
    assert "hs (WaveHs)" in err and "Traceback" not in err


# -- the kinematics grid against the direct sum ----------------------------------------------
@pytest.fixture(scope="module")
def irregular():
    pl = tlpgen.Platform.preset("model1")
    sea = Jonswap(hs=6.6, tp=9.5, seed=1)
    return pl, sea, sea.components(pl.site, 3600.0)


@pytest.mark.parametrize("options", [ModelOptions(), ModelOptions(layer="C", hydro="mcf")], ids=["B", "C-mcf"])
def test_grid_kinematics_match_the_direct_sum(irregular, options):
    """Wave loads at random states and times: the grid's error within 1e-3 of the loads'
    standard deviation over them (the target of issue 12; make bench measures it on a run)."""
    pl, sea, comps4 = irregular
    model = CompiledModel(pl, tlpgen.load_case(2), options, 0.0)
    comps = model_components(comps4, pl.diameter / 2, pl.hydro.cm, options.mcf)
    grid = K.build(model, comps, sea.record_length(3600.0), sea.dt)
    rng = np.random.default_rng(4)
    ch = contract().channels
    direct, fast = [], []
    for _ in range(60):
        t = rng.uniform(0, 3600)
        y = np.concatenate([rng.normal(0, [4, 0.2, 0.02]), rng.normal(0, [1, 0.2, 0.01])])
        direct.append(ch.take(model.rhs(t, y, comps4)[1], *WAVE_LOADS, "eta_column"))
        fast.append(ch.take(model.rhs(t, y, comps4, grid=grid)[1], *WAVE_LOADS, "eta_column"))
    direct, fast = np.array(direct), np.array(fast)
    assert np.all(np.abs(fast - direct).max(0) / direct.std(0) < 1e-3)


@pytest.mark.parametrize("fast", [True, False], ids=["pocketfft-into", "public-irfft"])
def test_inverse_ffts_land_time_major_in_a_strided_view(fast, monkeypatch):
    """The grid's inverse FFTs write each node's record into a time-major strided view, on
    SciPy's low-level path and on the public fallback alike, equal to NumPy's irfft."""
    import sys
    if not fast:
        monkeypatch.setitem(sys.modules, "scipy.fft._pocketfft.pypocketfft", None)   # its import fails
    rng = np.random.default_rng(7)
    n_t = 64
    spec = (rng.normal(size=(3, 5, n_t // 2 + 1)) + 1j * rng.normal(size=(3, 5, n_t // 2 + 1))).astype(np.complex64)
    coef = np.zeros((n_t + 5, 3, 5), np.float32)
    K.irfft_into(spec, n_t, np.moveaxis(coef[2:n_t + 2], 0, -1), 1)
    want = np.moveaxis(np.fft.irfft(spec.astype(np.complex128), n=n_t, axis=-1), -1, 0)
    np.testing.assert_allclose(coef[2:n_t + 2], want, atol=1e-5 * np.abs(want).max())
    assert not coef[:2].any() and not coef[n_t + 2:].any()


def test_a_point_outside_the_grid_falls_back_to_the_direct_sum(irregular):
    pl, sea, comps4 = irregular
    model = CompiledModel(pl, tlpgen.load_case(2), None, 0.0)
    comps = model_components(comps4, pl.diameter / 2, pl.hydro.cm, False)
    grid = K.build(model, comps, sea.record_length(3600.0), sea.dt, K.GridSpec(reach=2.0))
    y = np.array([100.0, 0.0, 0.0, 0.0, 0.0, 0.0])            # every wet point far beyond the 2 m reach
    _, direct = model.rhs(500.0, y, comps4)
    _, fast = model.rhs(500.0, y, comps4, grid=grid)
    wet = [i for i, n in enumerate(contract().channels.names) if n != "eta_ref"]   # x = 0 is on the grid
    np.testing.assert_allclose(fast[wet], direct[wet], rtol=1e-12, atol=1e-6)


def test_the_driver_refuses_a_grid_whose_boxes_points_are_not_consecutive(irregular):
    """The driver takes each box's wet points as one run of indices (point_box non-decreasing);
    a grid that breaks it is refused with the contract's bad-grid status, not read wrongly."""
    pl, sea, comps4 = irregular
    model = CompiledModel(pl, tlpgen.load_case(2), None, 0.0)
    comps = model_components(comps4, pl.diameter / 2, pl.hydro.cm, False)
    grid = K.build(model, comps, sea.record_length(3600.0), sea.dt)
    model.rhs(10.0, np.zeros(6), comps4, grid=grid)                      # as built: accepted
    grid.point_box = grid.point_box[::-1].copy()
    with pytest.raises(RuntimeError, match="kinematics grid is malformed"):
        model.rhs(10.0, np.zeros(6), comps4, grid=grid)


def test_one_component_through_the_irregular_path_is_the_regular_run(tmp_path):
    pl, H, T = tlpgen.Platform.preset("model1"), 4.0, 10.0
    t = np.arange(4000) * 0.25                              # 1000 s: the wave's bin 100
    path = tmp_path / "one.Elev"
    np.savetxt(path, np.column_stack([t, H / 2 * np.cos(-2 * np.pi / T * t)]))
    regular = tlpgen.simulate(pl, tlpgen.LoadCase(wave_height=H, wave_period=T), duration=300.0)
    one = tlpgen.simulate(pl, tlpgen.LoadCase(sea=ElevationSeries(path=str(path))), duration=300.0)
    assert np.max(np.abs(one.y - regular.y) / np.abs(regular.y).max(0)) < 1e-9
    grid = tlpgen.simulate(pl, tlpgen.LoadCase(sea=ElevationSeries(path=str(path))), duration=300.0, kinematics="grid")
    assert grid.kinematics["mode"] == "grid"
    assert np.max(np.abs(grid.q - regular.q) / regular.q.std(0)) < 1e-3


def test_grid_needs_a_sea_on_bins():
    with pytest.raises(InputError, match="irregular sea state"):
        tlpgen.simulate(tlpgen.Platform.preset("model1"), tlpgen.load_case(1), duration=20.0, kinematics="grid")
    with pytest.raises(InputError, match="kinematics"):
        tlpgen.simulate(tlpgen.Platform.preset("model1"), tlpgen.load_case(1), duration=20.0, kinematics="fast")


# -- statistics and the linear answer --------------------------------------------------------
def test_zero_upcrossing_period_of_a_sine():
    from tlpgen.statistics import zero_upcrossing_period
    t = np.arange(0, 200, 0.01)
    assert zero_upcrossing_period(t, 3 + np.sin(2 * np.pi * t / 7.3)) == pytest.approx(7.3, rel=1e-4)


def test_time_domain_sigma_follows_the_linear_one_in_a_small_sea():
    """Hs 1 m, where the drag matters little: in the wave band (above 1.5 x the surge natural
    frequency, where linear theory has no slow drift) surge and pitch sigma within 15 %."""
    from tlpgen.spectral import compare
    c = compare(tlpgen.Platform.preset("model1"), Jonswap(hs=1.0, tp=8.0, seed=1), duration=3600.0)
    for i in (0, 2):
        assert abs(c["sigma_time_band"][i] / c["sigma_linear_band"][i] - 1) < 0.15
    res = c["result"]
    sp = res.spectra()
    assert abs(4 * res.summary()["wave_elevation"]["std"] / 1.0 - 1) < 0.05
    assert set(sp) == {"omega", "wave_elevation", "surge", "heave", "pitch"}


@pytest.mark.parametrize("name", ["mit_nrel_tlp", "model2"])
def test_the_spectral_grid_error_estimate_bounds_the_error_and_warns_on_a_coarse_grid(name):
    """The quadrature's estimate (the sigmas over every other point) is at least the error of
    the sigmas and tension sigmas against a grid of 20000 points on coarse grids (over the same
    band: it does not see a band cut short), where the
    heave and pitch resonances fall between the points, and warns above GRID_TOL; on the default
    grid it stays far below (no warning)."""
    from tlpgen.spectral import GRID_TOL, spectral_response
    platform, sea = tlpgen.Platform.preset(name), Jonswap(hs=6.0, tp=10.0)
    ref = spectral_response(platform, sea, n=20000)
    exact = np.concatenate([ref["sigma"], ref["tension_sigma"]])
    for grid in (dict(n=20), dict(n=50), dict(omegas=np.linspace(ref["omega"][0], ref["omega"][-1], 25))):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = spectral_response(platform, sea, **grid)
        error = np.max(np.abs(np.concatenate([r["sigma"], r["tension_sigma"]]) / exact - 1))
        assert r["grid_error"] >= error, grid
        warned = [str(w.message) for w in caught if "does not resolve the response" in str(w.message)]
        assert bool(warned) == (r["grid_error"] > GRID_TOL), grid
        if "n" in grid and grid["n"] == 20:
            assert warned and "n)" in warned[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert spectral_response(platform, sea)["grid_error"] < GRID_TOL / 10


def test_potential_flows_pitch_resonance_is_resolved_by_the_default_grid():
    """With potential flow the linearisation's damping (which refines the grid) has neither the
    radiation nor the drag; the grid is refined again with them once the drag's fixed point is
    known: model 2's sigmas in a small sea (Hs 1 m, Tp 8 s), where its lightly damped pitch
    resonance matters most, within 2 % of 20000 more points (they were 40 % off)."""
    from tlpgen.spectral import spectral_response
    platform, sea, options = tlpgen.Platform.preset("model2"), Jonswap(hs=1.0, tp=8.0), ModelOptions(layer="C", hydro="potential")
    r = spectral_response(platform, sea, options=options)
    fine = spectral_response(platform, sea, options=options,
                             omegas=np.union1d(r["omega"], np.linspace(r["omega"][0], r["omega"][-1], 20000)))
    for key in ("sigma", "tension_sigma"):
        assert np.max(np.abs(r[key] / fine[key] - 1)) < 0.02, key


def test_the_spectral_answer_warns_when_its_grid_misses_the_seas_variance(tmp_path):
    """A wave record's spectrum is its Fourier lines: a few sinusoids of a 2400 s record are
    triangles 2 pi / 2400 rad/s wide, narrower than the default grid's spacing, which holds a
    share of their variance far from 1 and says so; 50000 points hold it whole (the spectrum's
    integral is the lines' variance), and a JONSWAP's the default grid holds whole."""
    from tlpgen.spectral import VARIANCE_TOL, spectral_response
    platform = tlpgen.Platform.preset("model1")
    dt, n = 0.25, 9600
    t = np.arange(n) * dt
    lines = ((1.0, 228), (0.6, 284), (0.4, 380))           # (amplitude m, line j: omega = 2 pi j / 2400 s)
    eta = sum(a * np.cos(2 * np.pi * j / (n * dt) * t + j) for a, j in lines)
    path = tmp_path / "record.Elev"
    path.write_text("\n".join(f"{a:.6f} {b:.9f}" for a, b in zip(t, eta)))
    record = ElevationSeries(path=str(path))
    variance = 0.5 * sum(a ** 2 for a, _ in lines)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = spectral_response(platform, record)
    assert r["variance_share"] == pytest.approx(np.sum(r["S"] * np.gradient(r["omega"])) / variance, rel=1e-6)
    assert abs(r["variance_share"] - 1) > VARIANCE_TOL
    assert any("variance between its cut-offs" in str(w.message) for w in caught)
    fine = spectral_response(platform, record, n=50000)
    assert fine["variance_share"] == pytest.approx(1.0, abs=1e-3)
    assert fine["sigma_eta"] == pytest.approx(math.sqrt(variance), rel=1e-3)
    assert spectral_response(platform, Jonswap(hs=6.0, tp=10.0))["variance_share"] == pytest.approx(1.0, abs=1e-3)