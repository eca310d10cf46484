"""Bad input, as a new user and a hostile tester would give it: every case is refused with one
line that names the field (or the file, or the option) and the allowed range or the remedy, with
exit code 2 at the command line, never a traceback. The README's "Reliability" counts them."""
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import tlpgen
import tlpgen.inputs
import tlpgen.kinematics
import tlpgen.sea
import tlpgen.sweeps
from tlpgen.cli import main
from tlpgen.errors import InputError

ROOT = Path(__file__).resolve().parent.parent
MODEL1 = tlpgen.Platform.preset("model1")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "a_file").write_text("x")
    (d / "uneven.Elev").write_text("0 0\n0.25 0.1\n0.6 0.2\n0.85 0.1\n")
    (d / "nan.txt").write_text("omega S\n0.1 0.0\n0.5 nan\n1.0 0.2\n")
    (d / "wind.csv").write_text("time,speed\n0,x\n")
    (d / "broken.yaml").write_text("grid:\n  seed: [1, 2\n")
    (d / "unknown.yaml").write_text("grid: {seed: [1]}\ncolour: red\n")
    base = MODEL1.to_yaml(d / "model1.yaml").read_text()
    variants = {
        "draft": ("draft:", "draft: -5.0  #"),
        "ea_text": ("tether_ea:", "tether_ea: stiff  #"),
        "unknown_key": ("name: model1", "name: model1\nhull_colour: red"),
        "hub": ("hub_height:", "hub_height: 50.0  #"),
        "cg": ("cg_height:", "cg_height: -500.0  #"),
        "tethers": ("n_tethers:", "n_tethers: 3  #"),
        "malformed": ("name: model1", "name: [model1"),
        "depth": ("water_depth:", "water_depth: -150.0  #"),
    }
    for name, (old, new) in variants.items():
        (d / f"{name}.yaml").write_text(base.replace(old, new, 1))
    return d


# (argv, the fragment the one-line message must hold); {d} is the fixture's folder
CLI_CASES = [
    (["sim", "--duration", "-1"], "duration"),
    (["sim", "--duration", "0"], "duration"),
    (["sim", "--dt", "0"], "dt"),
    (["sim", "--dt", "5"], "natural period"),
    (["sim", "--duration", "1e12"], "GiB"),
    (["sim", "--duration", "10", "--dt", "1e-9"], "GiB"),
    (["sim", "--duration", "nan"], "duration"),
    (["sim", "--model", "7"], "model"),
    (["sim", "--model", "{d}/missing.yaml"], "cannot be read"),
    (["sim", "--load-case", "9"], "load case"),
    (["sim", "--heading", "400"], "heading"),
    (["sim", "--ramp", "-5"], "ramp"),
    (["sim", "--mcf"], "mcf"),
    (["sim", "--sea", "jonswap", "--hs", "-1"], "hs (WaveHs)"),
    (["sim", "--sea", "jonswap", "--tp", "0"], "tp (WaveTp)"),
    (["sim", "--sea", "jonswap", "--low-cutoff", "2", "--high-cutoff", "1"], "high_cutoff"),
    (["sim", "--sea", "jonswap", "--low-cutoff", "0"], "low_cutoff"),
    (["sim", "--sea", "jonswap", "--gamma", "0.5"], "gamma"),
    (["sim", "--sea", "jonswap", "--seed", "1", "2", "3"], "seed"),
    (["sim", "--sea", "jonswap", "--wave-dt", "5"], "WaveDT"),
    (["sim", "--sea", "jonswap", "--wave-tmax", "-10"], "WaveTMax"),
    (["sim", "--sea", "jonswap", "--hs", "14", "--tp", "6"], "breaking limit"),
    (["sim", "--sea", "regular", "--hs", "30", "--tp", "9.5"], "breaking limit"),
    (["sim", "--sea", "regular", "--hs", "130", "--tp", "40"], "water depth"),
    (["sim", "--sea", "spectrum"], "give the file"),
    (["sim", "--sea", "spectrum", "{d}/missing.txt"], "cannot be read"),
    (["sim", "--sea", "elev", "{d}/missing.Elev"], "cannot be read"),
    (["sim", "--sea", "elev", "{d}/uneven.Elev"], "increase by one step"),
    (["sim", "--sea", "spectrum", "{d}/nan.txt"], "line 3"),
    (["sim", "--kinematics", "grid"], "irregular sea state"),
    (["sim", "--sea", "jonswap", "--grid-reach", "-1"], "grid.reach"),
    (["sim", "--sea", "jonswap", "--grid-dt", "5"], "grid.dt"),
    (["sim", "--out", "{d}/a_file"], "is a file"),
    (["sim", "--out", "/proc/tlpgen-x"], "cannot be created"),
    (["sim", "--wind-file", "{d}/missing.csv"], "cannot be read"),
    (["sim", "--wind-file", "{d}/wind.csv"], "wind"),
    (["sim", "--model", "{d}/draft.yaml"], "draft"),
    (["sim", "--model", "{d}/ea_text.yaml"], "tether_ea"),
    (["sim", "--model", "{d}/unknown_key.yaml"], "hull_colour"),
    (["sim", "--model", "{d}/hub.yaml"], "hub_height"),
    (["sim", "--model", "{d}/cg.yaml"], "cg_height"),
    (["sim", "--model", "{d}/tethers.yaml"], "n_tethers"),
    (["sim", "--model", "{d}/malformed.yaml"], "malformed YAML at line"),
    (["sim", "--model", "{d}/depth.yaml"], "water_depth"),
    (["rao", "--n", "1"], "--n"),
    (["rao", "--n", "100000000"], "--n"),
    (["rao", "--amplitude", "-1"], "--amplitude"),
    (["rao", "--drag-amplitude", "-1"], "--drag-amplitude"),
    (["rao", "--model", "9"], "model"),
    (["rao", "--out", "/proc/tlpgen-x"], "cannot be created"),
    (["wind", "--duration", "-1"], "--duration"),
    (["wind", "--duration", "0"], "--duration"),
    (["wind", "--duration", "1e12"], "GiB"),
    (["wind", "--seed", "-1"], "--seed"),
    (["wind", "--speed", "-5"], "--speed"),
    (["wind", "--speed", "3000"], "--speed"),
    (["wind", "--intensity", "1.5"], "--intensity"),
    (["wind", "--out", "{d}/a_file"], "is a file"),
    (["paper", "--workers", "0"], "--workers"),
    (["paper", "--duration", "5"], "--duration"),
    (["paper", "--out", "{d}/a_file"], "is a file"),
    (["model-tests", "--workers", "-1"], "--workers"),
    (["model-tests", "--out", "/proc/tlpgen-x"], "cannot be created"),
    (["eigen", "--model", "9"], "model"),
    (["eigen", "--load-case", "7"], "load case"),
    (["scale", "--lambda", "0"], "--lambda"),
    (["scale", "--lambda", "-3"], "--lambda"),
    (["spectral", "--hs", "-1", "--duration", "0"], "hs (WaveHs)"),
    (["spectral", "--tp", "0", "--duration", "0"], "tp (WaveTp)"),
    (["spectral", "--duration", "-5"], "--duration"),
    (["sweep", "{d}/missing.yaml"], "cannot be read"),
    (["sweep", "{d}/broken.yaml"], "malformed YAML at line"),
    (["sweep", "{d}/unknown.yaml"], "unknown key 'colour'"),
    (["sweep", str(ROOT / "tlpgen" / "examples" / "sweep.yaml"), "--out", "{d}/a_file"], "is a file"),
    (["sweep-report", "{d}"], "no results.parquet"),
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
    (["teleport"], "teleport"),
]


@pytest.mark.parametrize("argv, fragment", CLI_CASES, ids=[" ".join(a)[:60] for a, _ in CLI_CASES])
def test_cli_refuses_with_one_line(argv, fragment, files, capsys):
    argv = [a.replace("{d}", str(files)) for a in argv]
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


# the Python API: (a call, the fragment)
API_CASES = [
    (lambda: tlpgen.simulate(None, tlpgen.load_case(1)), "platform"),
    (lambda: tlpgen.simulate(MODEL1, None), "case"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=True), "duration"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=-np.float32(10)), "duration"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[1.0, 0.0, 0.1, 0.0]]), "omega > 0"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[-1.0, 0.6, 0.04, 0.0]]), "amplitude >= 0"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=np.zeros((2, 3))), "n x 4"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea=[[1.0, math.nan, 0.1, 0.0]]), "finite"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), sea="rough"), "sea"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), method="euler"), "method"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), y0=[0, 0, 0]), "y0"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), rtol=2.0), "rtol"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), rk4_substeps=0, method="rk4"), "rk4_substeps"),
    (lambda: tlpgen.simulate(MODEL1, tlpgen.load_case(1), wind=(0.0, [1.0])), "wind"),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 10, [0, 0], [0, 0, 0, 0]), "q ="),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), math.nan, [0, 0, 0], [0, 0, 0]), "t ="),
    (lambda: tlpgen.wave_loads(MODEL1, 2, 0.0, [0, 0, 0], [0, 0, 0]), "n x 4"),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 0.0, [0, 100.0, 0], [0, 0, 0]), "out of the water"),
    (lambda: tlpgen.wave_loads(MODEL1, tlpgen.load_case(1), 0.0, [0, math.nan, 0], [0, 0, 0]), "q ="),
    (lambda: tlpgen.wave_loads("model1", tlpgen.load_case(1), 0.0, [0, 0, 0], [0, 0, 0]), "platform"),
    (lambda: tlpgen.restoring(MODEL1, [0, 0]), "q ="),
    (lambda: tlpgen.LoadCase(sea="jonswap"), "load_case.sea"),
    (lambda: tlpgen.LoadCase(wind_speed=3000.0), "wind_speed"),
    (lambda: tlpgen.LoadCase(wave_height=-1.0), "wave_height"),
    (lambda: tlpgen.LoadCase(seed=1.5), "seed"),
    (lambda: tlpgen.Platform.preset("model9"), "model9"),
    (lambda: MODEL1.replace(draft=-3.0), "draft"),
    (lambda: MODEL1.replace(draft=500.0), "draft"),
    (lambda: MODEL1.replace(tether_ea=math.inf), "tether_ea"),
    (lambda: tlpgen.sea.Jonswap(hs="big"), "hs"),
    (lambda: tlpgen.sea.Jonswap(hs=2.0, tp=8.0, nd_amp="yes"), "nd_amp"),
    (lambda: tlpgen.sea.Regular(height=2.0, period=0.0), "period"),
    (lambda: tlpgen.sea.from_hydrodyn({"WaveMod": 7}), "WaveMod"),
    (lambda: tlpgen.sea.from_hydrodyn({"WaveMod": 2, "WaveDir": 270}), "WaveDir"),
    (lambda: tlpgen.kinematics.GridSpec(column_nz=2), "column_nz"),
    (lambda: tlpgen.kinematics.GridSpec(column_grade=0.0), "column_grade"),
    (lambda: tlpgen.kinematics.GridSpec(threads=0), "threads"),
    (lambda: tlpgen.inputs.ModelOptions(layer="D"), "layer"),
    (lambda: tlpgen.inputs.ModelOptions(stretch="linear"), "stretch"),
    (lambda: tlpgen.inputs.ModelOptions(printed=("eq99",)), "eq99"),
    (lambda: tlpgen.sweeps.parse({"grid": {"seed": [1]}, "run": {"layer": 3}}), "run.layer"),
]


@pytest.mark.parametrize("call, fragment", API_CASES, ids=[f"api{i}" for i in range(len(API_CASES))])
def test_api_refuses_naming_the_argument(call, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(")):
        call()


def test_numpy_numbers_are_numbers():
    res = tlpgen.simulate(MODEL1, tlpgen.load_case(1), duration=np.float32(10.0), dt=np.float64(0.05))
    assert res.ok and len(res.t) == 201


def test_yaml_numbers_as_engineers_write_them(tmp_path):
    text = MODEL1.to_yaml(tmp_path / "m.yaml").read_text()
    line = next(l for l in text.splitlines() if l.startswith("tether_ea:"))
    (tmp_path / "m.yaml").write_text(text.replace(line, "tether_ea: 1.5E9"))
    assert tlpgen.Platform.from_yaml(tmp_path / "m.yaml").tether_ea == 1.5e9


def test_a_platform_name_never_leaves_the_output_folder(tmp_path, capsys):
    text = MODEL1.to_yaml(tmp_path / "m.yaml").read_text()
    (tmp_path / "m.yaml").write_text(text.replace("name: model1", "name: ../escaped/a"))
    out = tmp_path / "out"
    assert main(["sim", "--model", str(tmp_path / "m.yaml"), "--duration", "150", "--out", str(out), "--no-plot"]) == 0
    written = [p for p in tmp_path.rglob("*") if p.is_file() and p.name not in ("m.yaml",)]
    assert written and all(out in p.parents for p in written)


def test_a_folder_that_cannot_be_written_is_refused_before_the_run(tmp_path, monkeypatch, capsys):
    import tlpgen.files as files
    monkeypatch.setattr(files.os, "access", lambda *a, **k: False)
    assert main(["sim", "--out", str(tmp_path / "ro")]) == 2
    assert "is not writable" in capsys.readouterr().err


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


def test_the_suite_counts_at_least_eighty_cases():
    assert len(CLI_CASES) + len(ARGPARSE_CASES) + len(API_CASES) + len(ENV_CASES) >= 80
