"""Bad input, as a new user and a hostile tester would give it: every case is refused with one
line that names the field (or the file, or the option) and the allowed range or the remedy, with
exit code 2 at the command line, never a traceback. The README's "Reliability" counts them."""
import dataclasses
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import tlpgen
import tlpgen.options
import tlpgen.gradients
import tlpgen.kinematics
import tlpgen.linear
import tlpgen.rao
import tlpgen.spectral
import tlpgen.sea
import tlpgen.sweeps
from tlpgen.cli import main
from tlpgen.errors import InputError
from tlpgen.spectral import spectral_response

ROOT = Path(__file__).resolve().parent.parent
MODEL1 = tlpgen.Platform.preset("model1")
JONSWAP = tlpgen.sea.Jonswap(hs=6.0, tp=10.0)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "a_file").write_text("x")
    (d / "uneven.Elev").write_text("0 0\n0.25 0.1\n0.6 0.2\n0.85 0.1\n")
    (d / "nan.txt").write_text("omega S\n0.1 0.0\n0.5 nan\n1.0 0.2\n")
    (d / "wind.csv").write_text("time,speed\n0,x\n")
    (d / "broken.yaml").write_text("grid:\n  seed: [1, 2\n")
    (d / "unknown.yaml").write_text("grid: {seed: [1]}\ncolour: red\n")
    (d / "dots.yaml").write_text("name: '..'\nplatform: model1\nvariables: {diameter: [16, 24]}\nobjective: displacement\n")
    (d / "two.yaml").write_text("name: a\n---\nname: b\n")
    base = MODEL1.to_yaml(d / "model1.yaml").read_text()
    variants = {
        "draft": ("draft:", "draft: -5.0  #"),
        "ea_text": ("tether_ea:", "tether_ea: stiff  #"),
        "unknown_key": ("name: model1", "name: model1\nhull_colour: red"),
        "hub": ("hub_height:", "hub_height: 50.0  #"),
        "cg": ("cg_height:", "cg_height: -500.0  #"),
        "tethers": ("n_tethers:", "n_tethers: 3  #"),
        "malformed": ("name: model1", "name: [model1"),
        "wamit": ("  wamit: null", "  wamit: files/tlp"),
        "depth": ("water_depth:", "water_depth: -150.0  #"),
    }
    for name, (old, new) in variants.items():
        (d / f"{name}.yaml").write_text(base.replace(old, new, 1))
    return d


# (argv, the fragment the one-line message must hold); {d} is the fixture's folder
CLI_CASES = [
    (["sim", "--duration", "-1"], "--duration = -1 s: must be > 0 s"),
    (["sim", "--duration", "0"], "--duration = 0 s: must be > 0 s"),
    (["sim", "--dt", "0"], "--dt = 0 s: must be > 0 s"),
    (["sim", "--dt", "5"], "--dt = 5 s: must be <= a tenth of the shortest natural period, i.e. <= 0.2676 s; the shortest is heave's, 2.676 s"),
    (["sim", "--duration", "1e12"], "a run of 1e+12 s at --dt 0.05 s (2e+13 output rows): needs"),
    (["sim", "--duration", "1e9"], "a run of 1e+09 s at --dt 0.05 s (2e+10 output rows): needs"),
    (["sim", "--duration", "10", "--dt", "1e-9"], "a run of 10 s at --dt 1e-09 s (1e+10 output rows): needs"),
    (["sim", "--duration", "nan"], "--duration = nan: must be finite (> 0 s)"),
    (["sim", "--model", "7"], "platform preset '7': must be one of model1, model2, model3, mit_nrel_tlp"),
    (["sim", "--model", "{d}/missing.yaml"], "platform file {d}/missing.yaml: cannot be read (No such file or directory)"),
    (["sim", "--load-case", "9"], "load case 9: must be 1, 2 or 3 (Table 1)"),
    (["sim", "--heading", "400"], "--heading = 400 deg: must be > -180 and <= 180 deg"),
    (["sim", "--ramp", "-5"], "--ramp = -5 s: must be >= 0 s"),
    (["sim", "--hydro", "mcf"], "--hydro = mcf: an option of layer C (layer B is the paper's Morison model); use --layer C"),
    (["sim", "--sea", "jonswap", "--hs", "-1"], "--hs (WaveHs) = -1.0 m: must be > 0 m"),
    (["sim", "--sea", "jonswap", "--tp", "0"], "--tp (WaveTp) = 0.0 s: must be >= 0.1 s"),
    (["sim", "--sea", "jonswap", "--low-cutoff", "2", "--high-cutoff", "1"], "--high-cutoff (WvHiCOff) = 1.0 rad/s: must be > low_cutoff (2 rad/s)"),
    (["sim", "--sea", "jonswap", "--low-cutoff", "0"], "--low-cutoff (WvLowCOff) = 0.0 rad/s: must be >= 0.001 rad/s"),
    (["sim", "--sea", "jonswap", "--gamma", "0.5"], '--gamma (WavePkShp) = 0.5: must be >= 1 and <= 7, or "DEFAULT"'),
    (["sim", "--sea", "jonswap", "--seed", "1", "2", "3"], "--seed (WaveSeed) = (1, 2, 3): must be one or two integers"),
    (["sim", "--sea", "jonswap", "--wave-dt", "5"], "--wave-dt (WaveDT) = 5.0 s: must be >= 0.001 s and <= 1 s"),
    (["sim", "--sea", "jonswap", "--wave-tmax", "-10"], "--wave-tmax (WaveTMax) = -10.0 s: must be >= 1 s"),
    (["sim", "--sea", "jonswap", "--hs", "14", "--tp", "6"], "JONSWAP Hs = 14 m, Tp = 6 s: steepness H/wavelength = 0.249 is past the breaking limit 1/7 = 0.143, outside Airy theory"),
    (["sim", "--sea", "regular", "--hs", "30", "--tp", "9.5"], "Regular wave H = 30 m, T = 9.5 s: steepness H/wavelength = 0.213 is past the breaking limit 1/7 = 0.143, outside Airy theory"),
    (["sim", "--sea", "regular", "--hs", "130", "--tp", "40"], "Regular wave H = 130 m, T = 40 s: H = 130 m is above 0.78 of the water depth (117 m): the wave breaks in this depth"),
    (["sim", "--sea", "spectrum"], "--sea spectrum: give the file (--sea spectrum FILE)"),
    (["sim", "--sea", "spectrum", "{d}/missing.txt"], "spectrum file {d}/missing.txt: cannot be read (No such file or directory)"),
    (["sim", "--sea", "elev", "{d}/missing.Elev"], "wave elevation file {d}/missing.Elev: cannot be read (No such file or directory)"),
    (["sim", "--sea", "elev", "{d}/uneven.Elev"], "wave elevation file {d}/uneven.Elev: times must increase by one step (found steps from 0.25 to 0.35 s)"),
    (["sim", "--sea", "spectrum", "{d}/nan.txt"], "spectrum file {d}/nan.txt, line 3: expected 2 finite numbers (omega rad/s, S m^2 s/rad)"),
    (["sim", "--kinematics", "grid"], "--kinematics = grid: needs an irregular sea state (JONSWAP, a user spectrum or an .Elev series), whose components lie on the bins of its record"),
    (["sim", "--sea", "jonswap", "--grid-reach", "0.5"], "--grid-reach = 0.5 m: must be >= 1 and <= 1000 m"),
    (["sim", "--sea", "jonswap", "--grid-dt", "5"], "--grid-dt = 5 s: must be > 0 and <= 1 s"),
    (["sim", "--out", "{d}/a_file"], "--out {d}/a_file: is a file, not a folder"),
    (["sim", "--out", "/proc/tlpgen-x"], "--out /proc/tlpgen-x: cannot be written (No such file or directory)"),
    (["sim", "--wind-file", "{d}/missing.csv"], "wind file {d}/missing.csv: cannot be read (No such file or directory)"),
    (["sim", "--wind-file", "{d}/wind.csv"], "wind file {d}/wind.csv: needs at least two rows of 'time,speed'"),
    (["sim", "--model", "{d}/draft.yaml"], "platform.draft = -5 m: must be > 0 and <= 11000 m"),
    (["sim", "--model", "{d}/ea_text.yaml"], "platform.tether_ea = 'stiff': must be a number (> 0 and <= 1e+16 N)"),
    (["sim", "--model", "{d}/unknown_key.yaml"], "{d}/unknown_key.yaml: unknown field 'hull_colour'"),
    (["sim", "--model", "{d}/hub.yaml"], "turbine.hub_height = 50 m: must be >= turbine.tower_height (87.6 m): the hub sits on the tower top"),
    (["sim", "--model", "{d}/cg.yaml"], "turbine.cg_height = -500 m: puts the tower's centre of mass at -1094 m, outside the tower (0 to 87.6 m above SWL)"),
    (["sim", "--model", "{d}/tethers.yaml"], "platform.n_tethers = 3: must be a multiple of 4 (four legs)"),
    (["sim", "--model", "{d}/malformed.yaml"], "platform file {d}/malformed.yaml: malformed YAML at line 3, column 9"),
    (["sim", "--model", "{d}/depth.yaml"], "site.water_depth = -150 m: must be > 0 and <= 11000 m"),
    (["rao", "--n", "1"], "--n = 1: must be an integer from 2 to 2000 (frequencies)"),
    (["sim", "--model", "m" * 5000], "File name too long (a file or folder name the system cannot take; a shorter one)"),
    (["sim", "--event-tol", "1e-20"], "--event-tol = 1e-20 s: must be >= 1e-12 and <= 1 s"),
    (["sim", "--damping-omega", "0.5", "0.5"], "--damping-omega = 0.5 0.5 rad/s: two different frequencies"),
    (["rao", "--n", "100000000"], "--n = 100000000: must be an integer from 2 to 2000 (frequencies)"),
    (["rao", "--amplitude", "-1"], "--amplitude = -1.0: must be >= 0.001 m"),
    (["rao", "--drag-amplitude", "-1"], "--drag-amplitude = -1.0: must be from 1e-06 to 10 m"),
    (["rao", "--model", "9"], "platform preset '9': must be one of model1, model2, model3, mit_nrel_tlp"),
    (["rao", "--out", "/proc/tlpgen-x"], "--out /proc/tlpgen-x: cannot be written (No such file or directory)"),
    (["wind", "--duration", "-1"], "--duration = -1.0: must be >= 10 s"),
    (["wind", "--duration", "0"], "--duration = 0.0: must be >= 10 s"),
    (["wind", "--duration", "1e12"], "a turbulent wind record of 1e+12 s at 0.25 s (4e+12 samples): needs"),
    (["wind", "--seed", "-1"], "--seed = -1: must be an integer from 0 to 4294967295"),
    (["wind", "--speed", "-5"], "--speed = -5.0: must be >= 0.1 and <= 80 m/s"),
    (["wind", "--speed", "3000"], "--speed = 3000.0: must be >= 0.1 and <= 80 m/s"),
    (["wind", "--intensity", "1.5"], "--intensity = 1.5: must be >= 0 and < 1"),
    (["wind", "--out", "{d}/a_file"], "--out {d}/a_file: is a file, not a folder"),
    (["paper", "--workers", "0"], "--workers = 0: must be an integer from 1 to 1024"),
    (["paper", "--duration", "5"], "--duration = 5.0: must be >= 300 s (the statistics start at 100 s or after the ramp, and need a window of wave periods after it)"),
    (["paper", "--out", "{d}/a_file"], "--out {d}/a_file: is a file, not a folder"),
    (["model-tests", "--workers", "-1"], "--workers = -1: must be an integer from 1 to 1024"),
    (["model-tests", "--out", "/proc/tlpgen-x"], "--out /proc/tlpgen-x: cannot be written (No such file or directory)"),
    (["eigen", "--model", "9"], "platform preset '9': must be one of model1, model2, model3, mit_nrel_tlp"),
    (["hydro", "--model", "9"], "platform preset '9': must be one of model1, model2, model3, mit_nrel_tlp"),
    (["hydro", "--solve", "--model", "{d}/wamit.yaml"], "--solve: model1's coefficients are its WAMIT files"),
    (["eigen", "--hydro", "potential"], "--hydro = potential: an option of layer C"),
    (["eigen", "--load-case", "7"], "load case 7: must be 1, 2 or 3 (Table 1)"),
    (["scale", "--lambda", "0"], "--lambda = 0.0: must be > 1 and <= 10000 (prototype over model)"),
    (["scale", "--lambda", "-3"], "--lambda = -3.0: must be > 1 and <= 10000 (prototype over model)"),
    (["scale", "--lambda", "10001"], "--lambda = 10001.0: must be > 1 and <= 10000 (prototype over model)"),
    (["rao", "--linear-only", "--drag-amplitude", "20"], "--drag-amplitude = 20.0: must be from 1e-06 to 10 m"),
    (["sim", "--heading", "180.0000001"], "--heading = 180.0000001 deg: must be > -180 and <= 180 deg"),
    (["sim", "--heading", "-180"], "--heading = -180 deg: must be > -180 and <= 180 deg"),
    (["rao", "--n", "2", "--amplitude", "10"], "amplitude (--amplitude) = 10 m: the time-domain RAO's wave at 2.348 rad/s"),
    (["spectral", "--hs", "-1", "--duration", "0"], "--hs (WaveHs) = -1.0 m: must be > 0 m"),
    (["spectral", "--tp", "0", "--duration", "0"], "--tp (WaveTp) = 0.0 s: must be >= 0.1 s"),
    (["spectral", "--duration", "-5"], "--duration = -5.0: must be 0 (no time-domain run) or >= 300 s"),
    (["spectral", "--n", "5", "--duration", "0"], "--n = 5: must be an integer from 20 to 100000 (frequencies)"),
    (["sweep", "{d}/missing.yaml"], "sweep file {d}/missing.yaml: cannot be read (No such file or directory)"),
    (["sweep", "{d}/broken.yaml"], "sweep file {d}/broken.yaml: malformed YAML at line 3, column 1"),
    (["sweep", "{d}/unknown.yaml"], "{d}/unknown.yaml: unknown key 'colour'"),
    (["sweep", str(ROOT / "tlpgen" / "examples" / "sweep.yaml"), "--out", "{d}/a_file"], "--out {d}/a_file: is a file, not a folder"),
    (["sweep-report", "{d}"], "{d}: no results.parquet (run `tlpgen sweep` into it first)"),
    (["design-check", "{d}"], "{d}: no sweep.json (run `tlpgen sweep` into it first)"),
    (["design-check", "{d}/missing"], "{d}/missing: no sweep.json"),
    (["optimize", "{d}/missing.yaml"], "optimisation file {d}/missing.yaml: cannot be read (No such file or directory)"),
    (["optimize", "{d}/broken.yaml"], "optimisation file {d}/broken.yaml: malformed YAML at line 3, column 1"),
    (["optimize", "{d}/unknown.yaml"], "{d}/unknown.yaml: unknown key 'grid'; allowed: check, constraints"),
    (["optimize", "{d}/dots.yaml"], "{d}/dots.yaml.name = '..': must hold a letter or a digit"),
    (["optimize", "{d}/two.yaml"], "optimisation file {d}/two.yaml: a second YAML document (---) at line 2"),
    (["optimize", str(ROOT / "tlpgen" / "examples" / "optimize_model1.yaml"), "--check-gradients", "--resume"],
     "--check-gradients: only compares the gradients at the start (it optimises nothing, writes nothing): leave "
     "--resume out"),
    (["optimize", str(ROOT / "tlpgen" / "examples" / "optimize_model1.yaml"), "--workers", "0"],
     "--workers = 0: must be an integer from 1 to 1024"),
]

# argparse's own refusals: exit 2 and a usage line naming the option
ARGPARSE_CASES = [
    (["sim", "--method", "euler"], "--method"),
    (["sim", "--layer", "D"], "--layer"),
    (["sim", "--format", "xlsx"], "--format"),
    (["sim", "--duration", "long"], "--duration"),
    (["sim", "--kinematics", "fast"], "--kinematics"),
    (["sim", "--sea", "storm"], "--sea"),
    (["rao", "--n", "many"], "--n"),
    (["sweep"], "file"),
    (["optimize"], "file"),
    (["teleport"], "teleport"),
    (["sim", "--dt", "a" * 5000], "--dt"),          # the long value quoted cut short (below)
]


@pytest.mark.parametrize("argv, fragment", CLI_CASES, ids=[" ".join(a)[:60] for a, _ in CLI_CASES])
def test_cli_refuses_with_one_line(argv, fragment, files, capsys):
    argv = [a.replace("{d}", str(files)) for a in argv]
    fragment = fragment.replace("{d}", str(files))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("tlpgen: ") and fragment in err, err
    assert len(err.strip().splitlines()) <= 2, err      # one message (an rebuild note at most before it)


@pytest.mark.parametrize("argv, fragment", ARGPARSE_CASES, ids=[" ".join(a) for a, _ in ARGPARSE_CASES])
def test_cli_argument_errors_are_argparse_usage_lines(argv, fragment, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and fragment in err
    assert all(len(line) <= 700 for line in err.splitlines()), max(map(len, err.splitlines()))


# the Python API: (a call, the fragment)
API_CASES = [
    # found by a hostile review (2026-12-24): each a class of input, the mechanism fixed
    (lambda: dataclasses.replace(MODEL1, tendon_weight=1e6), "platform.tendon_weight = 1e+06 N/m: over its"),
    (lambda: dataclasses.replace(MODEL1, pretension=1e-300), "platform.pretension = 1e-300 N: must be >= 1"),
    (lambda: tlpgen.LoadCase(wind_speed=1e-300), "load_case.wind_speed = 1e-300 m/s: must be 0 or >= 0.1 m/s"),
    (lambda: tlpgen.options.ModelOptions(damping_omega=(0.5, 0.5)), "damping_omega = 0.5 0.5 rad/s: two different"),
    (lambda: tlpgen.options.ModelOptions(damping_omega=(1e300, 1e300)), "damping_omega = 1e+300 1e+300 rad/s"),
    (lambda: tlpgen.rao.excitations(MODEL1, [1e-300]), "omegas = [1e-300]: must be one or more finite numbers from 1e-05"),
    (lambda: tlpgen.rao.excitations(MODEL1, [0.5], amplitude=5e-324), "amplitude = 5e-324 m: must be from 1e-06 to 10 m"),
    (lambda: tlpgen.rao.rao_table(MODEL1, n=2, time_domain=False, drag_amplitude=0), "drag_amplitude = 0 m: must be from 1e-06"),
    (lambda: tlpgen.linear.eigen_analysis(MODEL1, None, "C"), "options = 'C': must be a tlpgen.options.ModelOptions"),
    (lambda: tlpgen.gradients.at_rest(MODEL1, ["diameter"], backend=[10]), "backend = [10]: must be one of sympy"),
    (lambda: spectral_response(MODEL1, tlpgen.sea.Jonswap(hs=2.0, tp=9.0), drag="no"), "drag = 'no': must be True"),
    (lambda: tlpgen.tether_stiffness(MODEL1, at=(1 + 0j, 0, 0)), "at = ((1+0j), 0, 0): must be 3 finite numbers"),
    (lambda: tlpgen.tether_stiffness(MODEL1, about=(1e300, 0)), "about[0] = 1e+300: must be a number within"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=150.0).plot(5), "output file 5: must be a path"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=150.0).plot_spectra(None), "output file None: must be"),
    (lambda: tlpgen.sweeps.parse({"name": "s", "platforms": ["model1"], "outputs": [["summary"]],
                                  "list": [{"wind_speed": 0.0}]}), "outputs = [['summary']]: must be a list of"),
    (lambda: tlpgen.simulate(None, tlpgen.load_case(1)), "platform = None: must be a tlpgen.Platform (Platform.preset('model1'), Platform.from_yaml(path))"),
    (lambda: tlpgen.simulate(MODEL1, None), 'case = None: must be a tlpgen.LoadCase (tlpgen.load_case(2), LoadCase(...))'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=True), 'duration = True: must be a number (> 0 s)'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=-np.float32(10)), 'duration = -10 s: must be > 0 s'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[1.0, 0.0, 0.1, 0.0]]), 'sea: every component needs amplitude >= 0 m, omega > 0 rad/s and k > 0 1/m'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[-1.0, 0.6, 0.04, 0.0]]), 'sea: every component needs amplitude >= 0 m, omega > 0 rad/s and k > 0 1/m'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=np.zeros((2, 3))), 'sea: wave components must be n x 4 (amplitude m, omega rad/s, k 1/m, phase rad), got shape (2, 3)'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[1.0, math.nan, 0.1, 0.0]]), 'sea: wave components must be finite'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea="rough"), 'sea: must be a sea state (tlpgen.sea) or wave components, n x 4 numbers'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), method="euler"), "method = 'euler': must be one of dopri5, rk4"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), y0=[0, 0, 0]), 'y0: must be 6 finite values (surge m, heave m, pitch rad, and their rates)'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), y0=[0, 0, 3.0, 0, 0, 0]), 'y0: a pitch of 3 rad is past the 1 rad at which a run stops as a runaway (derivation/contract.py); give a pitch between -1 and 1 rad'),
    (lambda: tlpgen.linearize(MODEL1, about=[1e300, 0, 0, 0, 0, 0]), 'about: a surge of 1e+300 m is past the water depth (150 m) the tendons span; give a surge from -150 to 150 m'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), y0=[0, -200.0, 0, 0, 0, 0]), 'y0: a heave of -200 m puts the keel (47.89 m draft) below the seabed (150 m deep); give a heave from -102.11 to 47.89 m'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), y0=[0, 0, 0, 1e300, 0, 0]), 'y0: rates of 1e+300, 0, 0 (m/s, m/s, rad/s): each must be within +-100'),
    (lambda: tlpgen.restoring(MODEL1, [1e300, 0, 0]), 'q: a surge of 1e+300 m is past the water depth'),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), -1e300, [0, 0, 0], [0, 0, 0]), 't = -1e+300: must be a time from -1e+09 to 1e+09 s'),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 10, [0, -1e300, 0], [0, 0, 0]), 'q: a heave of -1e+300 m puts the keel'),
    (lambda: tlpgen.linearize(MODEL1, about=[0, 0, -1.0, 0, 0, 0]), 'about: a pitch of -1 rad is past the 1 rad at which a run stops as a runaway (derivation/contract.py); give a pitch between -1 and 1 rad'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), rtol=2.0), 'rtol = 2: must be >= 1e-12 and < 1'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), rk4_substeps=0, method="rk4"), 'rk4_substeps = 0: must be an integer >= 1 and <= 10000'),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), wind=(0.0, [1.0])), 'wind: must be (dt > 0 s, finite speeds m/s)'),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 10, [0, 0], [0, 0, 0, 0]), 'q = [0, 0]: must be 3 finite numbers (surge, heave, pitch), got shape (2,)'),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), math.nan, [0, 0, 0], [0, 0, 0]), 't = nan: must be a time from -1e+09 to 1e+09 s'),
    (lambda: tlpgen.wave_loads(MODEL1, 2, 0.0, [0, 0, 0], [0, 0, 0]), 'sea: wave components must be n x 4 (amplitude m, omega rad/s, k 1/m, phase rad), got shape ()'),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 0.0, [0, 100.0, 0], [0, 0, 0]), "q: a heave of 100 m lifts the keel (47.89 m draft) out of the water, where the model does not hold"),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 0.0, [0, math.nan, 0], [0, 0, 0]), 'q = [0, nan, 0]: must be 3 finite numbers (surge, heave, pitch), got shape (3,)'),
    (lambda: tlpgen.wave_loads("model1", tlpgen.load_case(1), 0.0, [0, 0, 0], [0, 0, 0]), "platform = 'model1': must be a tlpgen.Platform"),
    (lambda: tlpgen.restoring(MODEL1, [0, 0]), 'q = [0, 0]: must be 3 finite numbers (surge, heave, pitch), got shape (2,)'),
    (lambda: tlpgen.LoadCase(sea="jonswap"), "load_case.sea = 'jonswap': must be a sea state of tlpgen.sea (Jonswap, UserSpectrum, ElevationSeries, Regular, Still) or None"),
    (lambda: tlpgen.LoadCase(wind_speed=3000.0), 'load_case.wind_speed = 3000 m/s: must be >= 0 and <= 80 m/s'),
    (lambda: tlpgen.LoadCase(wave_height=-1.0), 'load_case.wave_height = -1 m: must be >= 0 and <= 1000 m'),
    (lambda: tlpgen.LoadCase(seed=1.5), 'load_case.seed = 1.5: must be an integer >= 0'),
    (lambda: tlpgen.Platform.preset("model9"), "platform preset 'model9': must be one of model1, model2, model3, mit_nrel_tlp"),
    (lambda: MODEL1.replace(draft=-3.0), 'platform.draft = -3 m: must be > 0 and <= 11000 m'),
    (lambda: MODEL1.replace(draft=500.0), 'platform.draft = 500 m: must be > 0 and < site.water_depth (150 m)'),
    (lambda: MODEL1.replace(tether_ea=math.inf), 'platform.tether_ea = inf: must be finite (> 0 and <= 1e+16 N)'),
    (lambda: tlpgen.sea.Jonswap(hs="big"), "JONSWAP.hs (WaveHs) = 'big' m: must be a number, > 0 m"),
    (lambda: tlpgen.sea.Jonswap(hs=2.0, tp=8.0, nd_amp="yes"), "JONSWAP.nd_amp (WaveNDAmp) = 'yes': must be true or false"),
    (lambda: tlpgen.sea.Regular(height=2.0, period=0.0), 'Regular.period (WaveTp) = 0.0 s: must be >= 0.1 s and <= 1e4 s'),
    (lambda: tlpgen.sea.from_hydrodyn({"WaveMod": 7}), 'sea.WaveMod = 7: must be 0, 1, 2, 4 or 5'),
    (lambda: tlpgen.sea.from_hydrodyn({"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0, "WaveDir": 270}), 'sea.WaveDir = 270 deg: must be > -180 and <= 180 deg'),
    (lambda: tlpgen.kinematics.GridSpec(column_nz=2), 'grid.column_nz = 2: must be an integer from 4 to 1000'),
    (lambda: tlpgen.kinematics.GridSpec(column_grade=0.0), 'grid.column_grade = 0.0: must be > 0 and <= 1'),
    (lambda: tlpgen.kinematics.GridSpec(threads=0), 'grid.threads = 0: must be an integer from 1 to 1024'),
    (lambda: tlpgen.kinematics.GridSpec(keel_nz=4.5), 'grid.keel_nz = 4.5: must be an integer from 4 to 1000'),
    (lambda: tlpgen.kinematics.GridSpec(threads=True), 'grid.threads = True: must be an integer from 1 to 1024'),
    (lambda: tlpgen.kinematics.GridSpec(column_nz=None), 'grid.column_nz = None: must be an integer from 4 to 1000'),
    (lambda: tlpgen.kinematics.GridSpec(threads=10 ** 30), 'must be an integer from 1 to 1024'),
    (lambda: tlpgen.kinematics.GridSpec(reach=1e308), 'grid.reach = 1e+308: must be from 0 to 1000 m'),
    (lambda: tlpgen.kinematics.GridSpec(eta_dx=1e308), 'grid.eta_dx = 1e+308: must be > 0 m and <= 10 m'),
    (lambda: tlpgen.kinematics.GridSpec().replace(nope=1), "grid: unknown field 'nope'; allowed: column_dx, column_grade"),
    (lambda: tlpgen.options.ModelOptions(layer="D"), "layer = 'D': must be one of B, C"),
    (lambda: tlpgen.options.ModelOptions(stretch="linear"), "stretch = 'linear': must be one of wheeler, none, extrapolation"),
    (lambda: tlpgen.options.ModelOptions(printed=("eq99",)), "printed = ('eq99',): must be a list of eq5, eq10, eq13, eq17, eq18, eq35"),
    (lambda: tlpgen.sweeps.parse({"grid": {"seed": [1]}, "run": {"layer": 3}}), 'sweep.run.layer = 3: must be one of B, C'),
    # the linear answers' arguments, by class: the platform, a grid of frequencies, integers
    (lambda: spectral_response("model1", JONSWAP), "spectral: platform = 'model1': must be a tlpgen.Platform"),
    (lambda: tlpgen.rao.excitations(None, [0.5]), "excitations: platform = None: must be a tlpgen.Platform"),
    (lambda: tlpgen.Platform.from_yaml(None), "platform file None: must be a file's path"),
    (lambda: spectral_response(MODEL1, JONSWAP, omegas=np.linspace(3.5, 0.05, 200)), "omegas: must be 20 or more finite frequencies > 0 rad/s, increasing"),
    (lambda: spectral_response(MODEL1, JONSWAP, omegas=[0.66]), "omegas: must be 20 or more finite frequencies"),
    (lambda: spectral_response(MODEL1, JONSWAP, omegas=np.ones((20, 2))), "omegas: must be 20 or more finite frequencies"),
    (lambda: spectral_response(MODEL1, JONSWAP, omegas=["a", "b"]), "omegas: must be frequencies, rad/s"),
    (lambda: spectral_response(MODEL1, JONSWAP, omegas=np.linspace(0.6, 0.7, 50)), "omegas: 0.6 to 0.7 rad/s does not cover the sea's cut-offs"),
    (lambda: spectral_response(MODEL1, JONSWAP, max_iter=1.5), "max_iter = 1.5: must be an integer from 1 to 100000"),
    (lambda: spectral_response(MODEL1, JONSWAP, max_iter=None), "max_iter = None: must be an integer from 1 to 100000"),
    (lambda: spectral_response(MODEL1, JONSWAP, n=400.0), "n = 400.0: must be an integer from 20 to 100000 (frequencies)"),
    (lambda: tlpgen.rao.drag_linearised_rao(None, MODEL1, [0.5], 1.0, tol=0.0), "tol = 0.0: must be > 0 and < 1"),
    (lambda: tlpgen.rao.drag_linearised_rao(None, MODEL1, [0.5], 1.0, max_iter="a"), "max_iter = 'a': must be an integer from 1 to 100000"),
    (lambda: tlpgen.rao.time_domain_rao(MODEL1, [0.5], workers=-1), "workers = -1: must be an integer from 1 to 1024"),
    (lambda: tlpgen.rao.frequency_grid(None, 0.1, 1.0, 2.5), "n = 2.5: must be an integer from 2 to 100000 (frequencies)"),
    (lambda: spectral_response(MODEL1.replace(hydro=dataclasses.replace(MODEL1.hydro, cd=0.0)), JONSWAP, drag=False,
                               options=tlpgen.options.ModelOptions(damping_zeta=(0.0, 0.0))),
     "spectral: the surge mode (53 s) is damped"),
    (lambda: tlpgen.spectral.compare(MODEL1, JONSWAP, duration=1.0), "duration = 1.0 s: must be 0 (no time-domain run) or >= 300 s"),
    (lambda: tlpgen.linear.linearize(MODEL1, about=[math.nan] * 6), "about: must be 6 finite values"),
    (lambda: tlpgen.linear.linearize(MODEL1, about=["a"] * 6), "about: must be 6 finite values"),
    (lambda: tlpgen.sweeps.parse({"name": "x" * 81, "grid": {"seed": [1]}}), "must be at most 80 printable characters"),
    (lambda: tlpgen.sweeps.parse({"name": ["a"], "grid": {"seed": [1]}}), "name = ['a']: must be text"),
]


@pytest.mark.parametrize("call, fragment", API_CASES, ids=[f"api{i}" for i in range(len(API_CASES))])
def test_api_refuses_naming_the_argument(call, fragment):
    with pytest.raises(InputError) as err:
        call()
    assert fragment in str(err.value), str(err.value)


def test_numpy_numbers_are_numbers():
    res = tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=np.float32(10.0), dt=np.float64(0.05))
    assert res.ok and len(res.t) == 201


def test_a_grids_whole_numbers_may_be_written_as_floats():
    """12.0 points in depth are 12 (the schema's rule): the grid is built with them (a float count
    failed in NumPy's shape with a traceback)."""
    grid = tlpgen.kinematics.GridSpec(column_nz=12.0, keel_nz=np.float64(4), threads=2.0)
    assert (grid.column_nz, grid.keel_nz, grid.threads) == (12, 4, 2) and isinstance(grid.column_nz, int)
    res = tlpgen.simulate(MODEL1, tlpgen.load_case(2), sea=tlpgen.sea.Jonswap(hs=2.0, tp=10.0, tmax=300.0), duration=20.0,
                          kinematics="grid", grid=grid)
    assert res.ok and res.kinematics["mode"] == "grid"


def test_yaml_numbers_as_engineers_write_them(tmp_path):
    text = MODEL1.to_yaml(tmp_path / "m.yaml").read_text()
    line = next(l for l in text.splitlines() if l.startswith("tether_ea:"))
    (tmp_path / "m.yaml").write_text(text.replace(line, "tether_ea: 1.5E9"))
    assert tlpgen.Platform.from_yaml(tmp_path / "m.yaml").tether_ea == 1.5e9
    # a number past a double's range is refused as written, with its line (not read as inf, where
    # the message would then say "inf: must be a number"); .inf is YAML's infinity, the field's to refuse
    n = text.splitlines().index(line) + 1
    for big in ("1e400", "-2.5E+309", "1" + "0" * 5000 + ".0"):
        (tmp_path / "m.yaml").write_text(text.replace(line, f"tether_ea: {big}"))
        with pytest.raises(InputError, match=rf"m.yaml, line {n}: {re.escape(big[:40])}.*past a double's range"):
            tlpgen.Platform.from_yaml(tmp_path / "m.yaml")
    (tmp_path / "m.yaml").write_text(text.replace(line, "tether_ea: .inf"))
    with pytest.raises(InputError, match="tether_ea = inf: must be finite"):
        tlpgen.Platform.from_yaml(tmp_path / "m.yaml")
    # one too small for a double (read as 0 it would be "0 N: must be > 0"), a tag on no number,
    # and an integer of more digits than any float: each refused as written, with its line
    for bad, words in (("1e-400", "too small for a double"), ("-0.000001e-400", "too small for a double"),
                       ("!!float abc", r"abc: tagged a number \(!!float\), but not one"),
                       ('!!float ""', r"'': tagged a number"), ("!!int abc", r"tagged an integer \(!!int\)"),
                       ("1" + "0" * 308, "an integer of 309 digits")):
        (tmp_path / "m.yaml").write_text(text.replace(line, f"tether_ea: {bad}"))
        with pytest.raises(InputError, match=rf"m.yaml, line {n}: .*{words}"):
            tlpgen.Platform.from_yaml(tmp_path / "m.yaml")
    for written in ("1.5e9", "15.e8", "1500000000.", "1_500_000_000.0"):     # YAML 1.2's core schema's floats
        (tmp_path / "m.yaml").write_text(text.replace(line, f"tether_ea: {written}"))
        assert tlpgen.Platform.from_yaml(tmp_path / "m.yaml").tether_ea == 1.5e9, written


def test_a_platform_name_never_leaves_the_output_folder(tmp_path, capsys):
    text = MODEL1.to_yaml(tmp_path / "m.yaml").read_text()
    (tmp_path / "m.yaml").write_text(text.replace("name: model1", "name: ../escaped/a"))
    out = tmp_path / "out"
    assert main(["sim", "--model", str(tmp_path / "m.yaml"), "--duration", "150", "--out", str(out), "--no-plot"]) == 0
    written = [p for p in tmp_path.rglob("*") if p.is_file() and p.name not in ("m.yaml",)]
    assert written and all(out in p.parents for p in written)


def test_a_folder_that_cannot_be_written_is_refused_before_the_run(tmp_path, monkeypatch, capsys):
    """The folder is probed by writing a file in it (a permission check would pass for root on a
    read-only file system): a refused probe is refused before the run, naming the folder."""
    import errno
    import tlpgen.files as files
    real_open = files.os.open

    def read_only(path, *args, **kw):
        if ".probe." in str(path):
            raise OSError(errno.EROFS, "Read-only file system", str(path))
        return real_open(path, *args, **kw)
    monkeypatch.setattr(files.os, "open", read_only)
    assert main(["sim", "--out", str(tmp_path / "ro")]) == 2
    assert f"--out {tmp_path / 'ro'}: cannot be written (Read-only file system)" in capsys.readouterr().err


ENV_CASES = [
    ({"TLPGEN_CACHE": ""}, "TLPGEN_CACHE is set but empty"),
    ({"TLPGEN_CACHE": "/proc/tlpgen-x"}, "TLPGEN_CACHE"),
    ({"CC": "no-such-compiler-tlpgen", "TLPGEN_CACHE": "{tmp}"}, "CC"),
]


@pytest.mark.parametrize("env, fragment", ENV_CASES, ids=["cache-empty", "cache-proc", "cc"])
def test_environment_is_checked(env, fragment, tmp_path):
    env = {**os.environ, **{k: v.replace("{tmp}", str(tmp_path)) for k, v in env.items()}}
    proc = subprocess.run([sys.executable, "-m", "tlpgen", "sim", "--duration", "20"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and fragment in proc.stderr, proc.stderr


def test_broken_pipe_exits_quietly():
    proc = subprocess.run(f"{sys.executable} -m tlpgen sim --json --duration 150 | head -c 10", shell=True, cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr, proc.stderr


def test_every_command_has_refused_cases_here():
    """A command added without a case of bad input here fails this test."""
    from tlpgen.cli import parser
    commands = set(next(a for a in parser()._actions if a.dest == "command").choices)
    tried = {argv[0] for argv, _ in CLI_CASES + ARGPARSE_CASES}
    assert commands <= tried, sorted(commands - tried)


def _bad_values(meta):
    """Values a schema field must refuse (tlpgen.schema): past each bound, the wrong type."""
    kind = meta["kind"]
    if kind in ("choice", "choices"):
        return ["no-such-choice"]
    if kind == "bool":
        return ["maybe"]
    past = {"gt": lambda b: b, "ge": lambda b: b - 1.0, "lt": lambda b: b, "le": lambda b: b + 1.0}
    return ["many"] + [past[key](meta[key]) for key in past if meta.get(key) is not None]


def _schema_cases():
    from tlpgen.options import ModelOptions, RunSettings
    from tlpgen.schema import fields
    return [(f.name, f.metadata, v) for cls in (RunSettings, ModelOptions) for f in fields(cls) for v in _bad_values(f.metadata)]


@pytest.mark.parametrize("name, meta, value", _schema_cases(), ids=[f"{n}={v}" for n, _, v in _schema_cases()])
def test_every_setting_refuses_values_outside_its_range_at_the_cli_and_the_api(name, meta, value, capsys):
    """Each run setting and model option (tlpgen.options), past each of its bounds or of the wrong
    type, is refused at the command line naming its flag and the range, and in the API naming it."""
    from tlpgen.schema import flag_name, range_text
    flag = flag_name(name)
    argv = ["sim", flag] + ([str(value)] * (2 if meta["kind"] == "pair" else 1))
    try:
        code = main(argv)
    except SystemExit as exc:     # argparse refuses a choice or a type itself: a usage line naming the flag
        code = exc.code
        assert flag in capsys.readouterr().err
    else:
        err = capsys.readouterr().err
        assert f"{flag} = " in err and range_text({**meta, "optional": False}) in err, err
    assert code == 2
    api_value = (value, value) if meta["kind"] == "pair" else value
    with pytest.raises(InputError) as exc:
        tlpgen.simulate(MODEL1, tlpgen.load_case(1), **{name: api_value})
    assert str(exc.value).startswith(name) and "must be" in str(exc.value), str(exc.value)


# -- Class: resources. Every driver of a job's memory or work (output rows, a sea's frequency
# bins, a turbulence record, a kinematics grid, RK4's substeps, a sweep's cases, a file's size and
# nesting), each at magnitudes past any machine and through each command that spends it, is
# refused before it is spent: tried in one child interpreter under a memory cap (tests/attack.py),
# so that a miss fails the test instead of the machine.
HUGE = ("1e9", "1e13", "1e300")


def _resource_cases(d):
    cases = []
    for v in HUGE:
        cases += [
            (["sim", "--duration", v], "output rows"),
            (["sim", "--duration", "200", "--sea", "jonswap", "--wave-tmax", v], "frequency bins"),
            (["sim", "--duration", "200", "--sea", "spectrum", f"{d}/spectrum.txt", "--wave-tmax", v], "frequency bins"),
            (["sim", "--load-case", "3", "--duration", v, "--dt", "0.25", "--channels", "false"], "needs"),
            (["spectral", "--duration", v], "needs"),
            (["wind", "--duration", v], "turbulent wind record"),
        ]
    for dt in ("1e-7", "1e-12", "1e-308", "5e-324"):
        cases.append((["sim", "--duration", "100", "--dt", dt], "output rows"))
    for tmax in ("1e8", "1e10"):       # at the finest WaveDT, 1 ms
        cases.append((["sim", "--duration", "200", "--sea", "jonswap", "--wave-dt", "0.001", "--wave-tmax", tmax],
                      "frequency bins"))
    cases += [
        (["sim", "--duration", "200", "--sea", "jonswap", "--wave-tmax", "2e5", "--kinematics", "grid", "--grid-dt",
          "1e-3"], "kinematics grid"),
        # thousands of days at this machine's measured cost of a right-hand side (53574 components summed
        # directly): past the day's limit on any machine (a regular wave's cheap right-hand sides put a
        # run's estimate within a few times of it, on either side with the machine's speed)
        (["sim", "--method", "rk4", "--rk4-substeps", "10000", "--duration", "1e5", "--dt", "0.2", "--channels",
          "false", "--sea", "jonswap", "--wave-tmax", "1e5", "--kinematics", "direct", "--load-case", "1"],
         "would take at least"),
        (["sim", "--method", "rk4", "--rk4-substeps", "10000", "--duration", "1e5", "--dt", "0.2", "--channels", "false",
          "--sea", "jonswap", "--wave-tmax", "1e5", "--kinematics", "direct"],
         "use fewer wave components (a shorter WaveTMax (--wave-tmax), a larger WaveDT (--wave-dt) or narrower "
         "cut-offs)"),
    ]
    for name in ("grid", "list", "case_record", "run_duration", "bomb", "deep", "big"):
        cases.append((["sweep", f"{d}/sweep_{name}.yaml", "--out", f"{d}/sweep_out_{name}"],
                      {"grid": "cases, more than", "list": "more than", "case_record": "frequency bins",
                       "run_duration": "output rows", "bomb": "alias", "deep": "nested deeper", "big": "MiB"}[name]))
    for name, fragment in (("bomb", "alias"), ("deep", "nested deeper"), ("big", "MiB")):
        cases.append((["sim", "--model", f"{d}/platform_{name}.yaml"], fragment))
    return cases


def _resource_files(d):
    (d / "spectrum.txt").write_text("".join(f"{w:.3f} {math.exp(-(w - 0.8) ** 2 * 20):.6f}\n"
                                            for w in np.linspace(0.2, 2.0, 50)))
    sweeps = {
        "grid": {"grid": {"seed": list(range(100)), "heading": [float(h) for h in range(100)],
                          "wind_speed": [float(v) / 10 for v in range(100)]}},
        "list": {"list": [{"seed": i} for i in range(120_000)]},
        "case_record": {"run": {"duration": 200}, "list": [{"sea": {"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0,
                                                                    "WaveTMax": 1e12}}]},
        "run_duration": {"run": {"duration": 1e10}, "list": [{"seed": 1}]},
    }
    for name, spec in sweeps.items():
        (d / f"sweep_{name}.yaml").write_text(json.dumps(spec))
    bomb = 'a: &a ["x","x","x","x","x","x","x","x","x"]\n' + "".join(
        f'{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)},*{chr(97 + i)},*{chr(97 + i)},*{chr(97 + i)},*{chr(97 + i)}]\n'
        for i in range(8))
    deep = "name: " + "[" * 200 + "]" * 200 + "\n"
    big = "name: model1\n" + "# padding\n" * 200_000
    for name, text in (("bomb", bomb), ("deep", deep), ("big", big)):
        (d / f"sweep_{name}.yaml").write_text(text)
        (d / f"platform_{name}.yaml").write_text(text)


def test_resource_drivers_are_refused_before_they_are_spent_under_a_memory_cap(tmp_path):
    from tests.attack import one_line, run_all
    _resource_files(tmp_path)
    cases = _resource_cases(tmp_path)
    results = run_all([argv for argv, _ in cases])
    bad = [(argv, code, err[-300:]) for (argv, fragment), (code, err) in zip(cases, results)
           if code != 2 or not one_line(err) or fragment not in err]
    assert not bad, "\n".join(map(str, bad))


# -- Class: silent wrong answers. Input that would run but mean nothing is refused: a flag the
# chosen command or sea does not use, a duplicated key anywhere in a YAML file, a seed outside
# the generator's range at every place a seed is given, a sea with no energy where its
# components are, a wind series shorter than the run.
def _ignored_flag_cases(d):
    from tlpgen.resolve import SEA_FLAGS, SEA_KIND_FLAGS
    given = {"hs": ["2"], "tp": ["8"], "gamma": ["2"], "seed": ["3"], "low_cutoff": ["0.2"], "high_cutoff": ["3"],
             "wave_tmax": ["600"], "wave_dt": ["0.5"], "nd_amp": []}
    files = {"spectrum": [f"{d}/spectrum.txt"], "elev": [f"{d}/record.Elev"]}
    cases = []
    for flag in SEA_FLAGS:
        option = ["--" + flag.replace("_", "-"), *given[flag]]
        cases.append((["sim", *option], "only with --sea"))
        for kind, used in SEA_KIND_FLAGS.items():
            if flag not in used:
                cases.append((["sim", "--sea", kind, *files.get(kind, []), *option], f"not used by --sea {kind}"))
    cases += [
        (["sim", f"{d}/spectrum.txt"], "a sea file is read only with --sea spectrum or --sea elev"),
        (["sim", "--sea", "jonswap", f"{d}/spectrum.txt"], "not --sea jonswap"),
        (["sim", "--format", "csv"], "only with --out"),
        (["sim", "--no-plot"], "only with --out"),
        (["sim", "--plot-spectra"], "only with --out"),
        (["rao", "--linear-only", "--amplitude", "0.1"], "which --linear-only skips"),
        (["sim", "--kinematics", "direct", "--grid-dt", "0.5"], "which --kinematics direct does not use"),
        (["sim", "--kinematics", "direct", "--grid-reach", "20"], "which --kinematics direct does not use"),
        (["sim", "--rk4-substeps", "4"], "which --method dopri5 does not use"),
        (["sim", "--method", "rk4", "--rtol", "1e-3"], "which --method rk4"),
        (["sim", "--method", "rk4", "--atol", "1e-3"], "which --method rk4"),
        (["sim", "--rayleigh-alpha", "0.1", "--damping-zeta", "0.05", "0.05"], "give one way"),
        (["sweep", f"{d}/ok_sweep.yaml", "--dask", ""], "give a scheduler's address"),
    ]
    return cases


def _duplicate_key_cases(d):
    base = MODEL1.to_yaml(d / "dup_base.yaml").read_text()
    platform = {
        "top": base + "mass: 1.0\n",
        "turbine": base.replace("turbine:\n", "turbine:\n  rotor_mass: 1.0\n"),
        "hydro": base.replace("hydro:\n", "hydro:\n  cd: 9.0\n"),
        "site": base.replace("site:\n", "site:\n  water_depth: 300.0\n"),
    }
    sweep = {
        "top": "name: a\nname: b\nlist: [{seed: 1}]\n",
        "run": "run: {duration: 200, duration: 300}\nlist: [{seed: 1}]\n",
        "grid": "grid: {seed: [1], seed: [2]}\n",
        "case": "list: [{seed: 1, seed: 2}]\n",
        "sea": "list: [{sea: {WaveMod: 1, WaveHs: 1, WaveHs: 2, WaveTp: 8}}]\n",
    }
    cases = []
    for where, text in platform.items():
        (d / f"dup_platform_{where}.yaml").write_text(text)
        cases.append((["sim", "--model", f"{d}/dup_platform_{where}.yaml"], "is given twice"))
    for where, text in sweep.items():
        (d / f"dup_sweep_{where}.yaml").write_text(text)
        cases.append((["sweep", f"{d}/dup_sweep_{where}.yaml", "--out", f"{d}/dup_out"], "is given twice"))
    return cases


BAD_SEEDS = (-1, 2 ** 32, 2 ** 32 + 1, 2 ** 64, 10 ** 40)


def _seed_cases(d):
    cases = []
    for seed in BAD_SEEDS:
        cases += [(["sim", "--sea", "jonswap", "--seed", str(seed)], "must be an integer from 0 to 4294967295"),
                  (["sim", "--sea", "jonswap", "--seed", "1", str(seed)], "must be an integer from 0 to 4294967295"),
                  (["wind", "--seed", str(seed), "--out", f"{d}/wind_out"], "must be an integer from 0 to 4294967295")]
        for key, case in (("seed", {"seed": seed}), ("WaveSeed", {"sea": {"WaveMod": 2, "WaveHs": 2, "WaveTp": 8,
                                                                           "WaveSeed": [seed]}})):
            path = d / f"seed_{key}_{seed}.yaml"
            path.write_text(json.dumps({"list": [case]}))
            cases.append((["sweep", str(path), "--out", f"{d}/seed_out"], "must be an integer from 0 to 4294967295"))
    return cases


def _no_energy_cases(d):
    (d / "zero.txt").write_text("0.1 0\n1 0\n2 0\n")
    (d / "outside.txt").write_text("5 1\n6 1\n")
    (d / "flat.Elev").write_text("".join(f"{0.25 * i:g} 1.0\n" for i in range(400)))
    sim = ["sim", "--duration", "200", "--sea"]
    cases = [(sim + ["jonswap", "--tp", tp], "of its variance") for tp in ("1e4", "1e6", "0.3")]
    cases += [(sim + ["jonswap", "--low-cutoff", lo, "--high-cutoff", hi], "of its variance")
              for lo, hi in (("3.0", "3.5"), ("20", "30"), ("0.01", "0.05"))]
    cases += [(sim + ["jonswap", "--hs", "1e-300"], "zero everywhere"),
              (sim + ["jonswap", "--wave-tmax", "1"], "none of its frequency bins"),
              (sim + ["jonswap", "--wave-tmax", "2"], "too short to resolve the spectrum"),
              (sim + ["spectrum", f"{d}/zero.txt"], "S is zero everywhere"),
              (sim + ["spectrum", f"{d}/outside.txt"], "of its variance"),
              (sim + ["elev", f"{d}/flat.Elev"], "no wave in it"),
              (["spectral", "--low-cutoff", "10", "--high-cutoff", "11", "--duration", "0"], "of its variance")]
    return cases


def _short_wind_cases(d):
    cases = []
    for covered in (1, 50, 199):
        path = d / f"wind_{covered}.csv"
        path.write_text("time,speed\n" + "".join(f"{t},{11 + 0.1 * t}\n" for t in range(covered + 1)))
        cases.append((["sim", "--duration", "200", "--wind-file", str(path)], "shorter than the run"))
    return cases


def _silent_files(d):
    (d / "spectrum.txt").write_text("".join(f"{w:.3f} {math.exp(-(w - 0.8) ** 2 * 20):.6f}\n"
                                            for w in np.linspace(0.2, 2.0, 50)))
    (d / "record.Elev").write_text("".join(f"{0.25 * i:g} {1.5 * math.cos(2 * math.pi * 0.25 * i / 9.375):.6f}\n"
                                           for i in range(2400)))
    (d / "ok_sweep.yaml").write_text(json.dumps({"run": {"duration": 150}, "list": [{"seed": 1}]}))


def test_input_that_would_mean_nothing_is_refused(tmp_path):
    from tests.attack import one_line, run_all
    _silent_files(tmp_path)
    cases = (_ignored_flag_cases(tmp_path) + _duplicate_key_cases(tmp_path) + _seed_cases(tmp_path)
             + _no_energy_cases(tmp_path) + _short_wind_cases(tmp_path))
    results = run_all([argv for argv, _ in cases])
    bad = [(argv, code, err[-300:]) for (argv, fragment), (code, err) in zip(cases, results)
           if code != 2 or not one_line(err) or fragment not in err]
    assert not bad, "\n".join(map(str, bad))


@pytest.mark.parametrize("seed", BAD_SEEDS)
def test_a_seed_outside_the_generators_range_is_refused_in_the_api(seed):
    for make in (lambda: tlpgen.LoadCase(seed=seed), lambda: tlpgen.sea.Jonswap(hs=2.0, tp=8.0, seed=(seed,)),
                 lambda: tlpgen.sea.Jonswap(hs=2.0, tp=8.0, seed=(1, seed))):
        with pytest.raises(InputError, match="must be an integer"):
            make()


# -- Class: tracebacks. Every number flag of every command, at the edges of the float range and
# past them, ends in a run or one line with exit 2 (or 3: a run that stopped), never a traceback.
EDGES = ("inf", "-inf", "nan", "1e308", "-1e308", "1e-308", "0", "-0", "1e400", "99999999999999999999999")
SHORT = {"sim": ["--duration", "20", "--dt", "0.1"], "spectral": ["--duration", "0"], "wind": ["--duration", "10"],
         "rao": ["--linear-only", "--n", "2"], "eigen": [], "scale": [], "paper": [], "model-tests": [], "sweep": [],
         "optimize": [str(ROOT / "tlpgen" / "examples" / "optimize_model1.yaml"), "--no-check"]}


def _number_flags():
    """(command, flag, how many values) of every flag that takes numbers, from the parser."""
    from tlpgen.cli import parser
    sub = next(a for a in parser()._actions if a.dest == "command")
    out = []
    for command, p in sub.choices.items():
        for action in p._actions:
            typ = getattr(action.type, "__name__", "")
            if action.option_strings and typ in ("float", "int", "number", "integer"):
                out.append((command, action.option_strings[0], action.nargs if isinstance(action.nargs, int) else 1))
    return out


def _edge_cases(d):
    cases = []
    for command, flag, n in _number_flags():
        base = [a for a in SHORT[command] if a != flag]
        if flag in SHORT[command]:       # the flag's own value replaces the short default
            i = SHORT[command].index(flag)
            base = SHORT[command][:i] + SHORT[command][i + 2:]
        extra = {"sweep": [f"{d}/ok_sweep.yaml"], "rao": ["--out", f"{d}/rao"], "wind": ["--out", f"{d}/wind"],
                 "paper": ["--out", f"{d}/paper"], "model-tests": ["--out", f"{d}/mt"],
                 "optimize": ["--out", f"{d}/optimize"]}.get(command, [])
        if command == "sim" and flag.startswith(("--hs", "--tp", "--gamma", "--seed", "--low", "--high", "--wave",
                                                 "--nd")):
            extra = ["--sea", "jonswap"]
        for value in EDGES:
            if command in ("paper", "model-tests") and value in ("1e-308", "0", "-0"):
                continue      # in range for --workers' parser or valid: a whole paper run, not an edge
            cases.append([command, *base, *extra, flag, *([value] * n)])
    return cases


def test_numbers_at_the_edge_of_the_float_range_never_end_in_a_traceback(tmp_path):
    from tests.attack import one_line, run_all
    _silent_files(tmp_path)
    cases = _edge_cases(tmp_path)
    results = run_all(cases, timeout=1200)
    bad = [(argv, code, err[-300:]) for argv, (code, err) in zip(cases, results)
           if code not in (0, 2, 3) or (code and not one_line(err)) or "Traceback" in err]
    assert not bad, "\n".join(map(str, bad))


def _platform_field_cases(d):
    """Each field of a platform file (its sections' too) at the edges and of the wrong type."""
    import dataclasses
    text = MODEL1.to_yaml(d / "base.yaml").read_text().splitlines()
    values = (".inf", "-.inf", ".nan", "1e308", "-1e308", "1e-308", "0", "-1", "1e400", "1" + "0" * 400, "1" + "0" * 5000, "[1, 2]",
              "{a: 1}", "null", "'text'", "true")
    cases = []
    for i, line in enumerate(text):
        if ":" not in line or line.lstrip().startswith("#") or line.rstrip().endswith(":"):
            continue
        key = line.split(":")[0]
        for j, value in enumerate(values):
            path = d / f"field_{i}_{j}.yaml"
            path.write_text("\n".join(text[:i] + [f"{key}: {value}"] + text[i + 1:]) + "\n")
            cases.append(["sim", "--model", str(path), "--duration", "20", "--dt", "0.1", "--channels", "false"])
    return cases


def test_every_platform_field_at_the_edges_and_of_the_wrong_type_never_ends_in_a_traceback(tmp_path):
    from tests.attack import one_line, run_all
    cases = _platform_field_cases(tmp_path)
    results = run_all(cases, timeout=1200)
    bad = [(argv[2], code, err[-300:]) for argv, (code, err) in zip(cases, results)
           if code not in (0, 2, 3) or (code and not one_line(err)) or "Traceback" in err]
    assert not bad, "\n".join(map(str, bad))


# the API: each argument of the public calls replaced by values of the wrong type, shape or size
JUNK = (None, "x", [], [1.0, 2.0], {}, {"a": 1}, np.ones((2, 2)), -1, 0, math.nan, math.inf, 1e308, True, object(),
        10 ** 400)


def _api_calls():
    import dataclasses
    pl, lc = MODEL1, tlpgen.load_case(2)
    short = dict(duration=20.0, dt=0.1, channels=False)
    calls = []
    for junk in JUNK:
        calls += [("Platform.preset", lambda j=junk: tlpgen.Platform.preset(j)),
                  ("load_case", lambda j=junk: tlpgen.load_case(j)),
                  ("restoring q", lambda j=junk: tlpgen.restoring(pl, j)),
                  ("wave_loads t", lambda j=junk: tlpgen.wave_loads(pl, lc, j, [0, 0, 0], [0, 0, 0])),
                  ("tether_stiffness about", lambda j=junk: tlpgen.tether_stiffness(pl, about=j)),
                  ("tether_stiffness at", lambda j=junk: tlpgen.tether_stiffness(pl, at=j)),
                  ("scaled", lambda j=junk: pl.scaled(j)),
                  ("channel", lambda j=junk: tlpgen.simulate(pl, lc, duration=20.0, dt=0.1).channel(j)),
                  ("sweep workers", lambda j=junk: tlpgen.sweeps.sweep({"list": [{"seed": 1}]}, workers=j))]
        for kw in ("wind", "y0", "sea", "grid", "progress", "settings", "options", "duration", "dt", "method",
                   "ramp", "layer", "printed", "damping_zeta"):
            calls.append((f"simulate {kw}", lambda j=junk, k=kw: tlpgen.simulate(pl, lc, **{**short, k: j})))
        for cls, base in ((tlpgen.Platform, {}), (tlpgen.LoadCase, {}), (tlpgen.sea.Jonswap, {}),
                          (tlpgen.sea.Regular, {"height": 1.0, "period": 8.0})):
            for f in dataclasses.fields(cls):
                calls.append((f"{cls.__name__}.{f.name}", lambda j=junk, c=cls, b=base, n=f.name: c(**{**b, n: j})))
    return calls


def test_the_api_refuses_arguments_of_the_wrong_type_shape_or_size_with_input_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)        # a sweep that runs writes under out/
    bad = []
    for name, call in _api_calls():
        try:
            call()
        except InputError:
            pass
        except Exception as exc:       # anything else is a traceback a user would see
            bad.append(f"{name}: {type(exc).__name__}: {str(exc)[:100]}")
    assert not bad, "\n".join(bad)


# -- Class: sweep settings are checked before any case runs: every run setting and model option
# outside its range, every case key, the platforms; refused with exit 2 and no case recorded.
def _sweep_setting_cases(d):
    from tlpgen.options import ModelOptions, RunSettings
    from tlpgen.schema import fields
    cases = []
    for cls in (RunSettings, ModelOptions):
        for f in fields(cls):
            for k, value in enumerate(_bad_values(f.metadata)):
                value = [value, value] if f.metadata["kind"] == "pair" else value
                path = d / f"run_{f.name}_{k}.yaml"
                path.write_text(json.dumps({"run": {"duration": 150, f.name: value}, "list": [{"seed": 1}]}))
                cases.append((path, f"run.{f.name}"))
    for key, value in (("wind_speed", -5), ("wind_speed", 1e3), ("turbulence_intensity", 5), ("roughness", -1),
                       ("heading", 1e308), ("heading", "north"), ("platform", "model9"), ("seed", 1.5),
                       ("sea", {"WaveMod": 9}), ("sea", {"WaveMod": 2}), ("sea", {"WaveMod": 1, "WaveHs": 40, "WaveTp": 5}),
                       ("sea", {"WaveMod": 2, "WaveHs": 2, "WaveTp": 8, "WaveTMax": 1e12}),
                       ("sea", {"WaveMod": 4, "WvKinFile": "missing.txt"})):
        path = d / f"case_{key}_{abs(hash(json.dumps(value))) % 10 ** 6}.yaml"
        path.write_text(json.dumps({"run": {"duration": 150}, "list": [{"seed": 2}, {key: value}]}))
        cases.append((path, "case 2"))
    for platforms in (["model9"], ["missing.yaml"], [1], []):
        path = d / f"platforms_{len(cases)}.yaml"
        path.write_text(json.dumps({"platforms": platforms, "run": {"duration": 150}, "list": [{"seed": 1}]}))
        cases.append((path, "platform"))
    path = d / "short.yaml"
    path.write_text(json.dumps({"platforms": ["model2"], "run": {"duration": 150}, "list": [{"seed": 1}]}))
    cases.append((path, "the statistics of model2 start at"))
    return cases


def test_sweep_settings_are_refused_before_any_case_runs(tmp_path):
    from tests.attack import one_line, run_all
    cases = _sweep_setting_cases(tmp_path)
    argvs = [["sweep", str(path), "--out", str(tmp_path / f"out_{i}")] for i, (path, _) in enumerate(cases)]
    results = run_all(argvs)
    bad = [(path.name, code, err[-300:]) for (path, fragment), (code, err) in zip(cases, results)
           if code != 2 or not one_line(err) or fragment not in err]
    assert not bad, "\n".join(map(str, bad))
    assert not list(tmp_path.glob("out_*/cases/*.json"))     # no case ran, none was recorded


# -- Class: messages point at the cause, in the words of where the value was given.
CAUSE_CASES = [
    (lambda: MODEL1.replace(tether_ea=1e15), "sim", "tethers' axial stiffness"),
    (lambda: MODEL1.replace(draft=149.99), "sim", "tethers' axial stiffness"),
    (lambda: MODEL1.replace(pretension=1e8), "api", "platform.pretension = "),
    (lambda: MODEL1.replace(pretension=1e9), "api", "platform.pretension = "),
]


@pytest.mark.parametrize("make, where, words", CAUSE_CASES, ids=["ea", "draft", "pretension", "pretension2"])
def test_messages_name_the_cause(make, where, words, tmp_path, capsys):
    if where == "api":                # a platform that does not balance: the fix suggested is a real one
        with pytest.raises(InputError) as exc:
            make()
        assert words in str(exc.value) and "mass = -" not in str(exc.value), str(exc.value)
        return
    path = make().to_yaml(tmp_path / "p.yaml")
    assert main(["sim", "--model", str(path), "--duration", "20"]) == 2
    err = capsys.readouterr().err
    assert words in err and "memory" not in err, err


def test_cli_messages_use_flags_and_sweep_messages_use_the_files_keys(tmp_path, capsys):
    """Of all the refusals above, none at the command line names a setting as the API does
    (``dt = 0.5``, ``force=True``), and none in a sweep names a flag."""
    import re
    from tlpgen.options import names
    from tests.attack import run_all
    _silent_files(tmp_path)
    cli = [a for a, _ in _ignored_flag_cases(tmp_path) + _no_energy_cases(tmp_path) if a[0] != "sweep"]
    cli += [["sim", "--dt", "5"], ["sim", "--hydro", "potential"], ["sim", "--kinematics", "grid"], ["sim", "--sea", "jonswap", "--hs",
                                                                                        "14", "--tp", "6"]]
    sweeps = [["sweep", str(p), "--out", str(tmp_path / f"o{i}")] for i, (p, _) in
              enumerate(_sweep_setting_cases(tmp_path))]
    api_words = re.compile(r"(?<![\w.\-])(" + "|".join(names()) + r")\s?=\s?'|=True|=False|np\.float")
    flag_words = re.compile(r"(?<![\w-])--(?!force\b)[a-z]")
    for argv, (code, err) in zip(cli + sweeps, run_all(cli + sweeps)):
        assert not api_words.search(err), (argv, err)
        if argv[0] == "sweep":
            assert not flag_words.search(err.replace("--out", "")), (argv, err)


def test_a_message_is_one_line_however_long_the_value_it_quotes():
    """InputError's message is one line of at most MESSAGE_MAX characters: a frequency grid of 100
    values quoted in the refusal is cut in its middle, the rule it breaks kept."""
    from tlpgen.errors import MESSAGE_MAX
    from tlpgen.sea import Jonswap
    from tlpgen.spectral_gradients import spectral
    with pytest.raises(InputError) as err:
        spectral(MODEL1, Jonswap(hs=6.6, tp=9.5), ["diameter"], omegas=np.linspace(0.01, 1e6, 100))
    text = str(err.value)
    assert "\n" not in text and len(text) <= MESSAGE_MAX and text.endswith("must be one or more finite numbers from 1e-05 to 100 rad/s")
    long = str(InputError("field = " + "x" * 5000 + ": must be short"))
    assert len(long) == MESSAGE_MAX and long.endswith(": must be short") and str(InputError("a\n b")) == "a b"
