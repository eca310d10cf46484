"""The command line: a run's summary and files, and bad input refused in one line."""
import json
import subprocess
import sys

from tlpgen.build import ROOT


def test_cli_sim_json_and_clean_errors(tmp_path):
    run = subprocess.run([sys.executable, "-m", "tlpgen", "sim", "--model", "1", "--load-case", "1", "--duration",
                          "150", "--json", "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    s = json.loads(run.stdout)
    for key in ("surge", "heave", "pitch", "max_horizontal_acceleration", "tension", "status", "wall_time_s"):
        assert key in s
    assert set(s["surge"]) >= {"max", "min", "mean", "std", "amplitude", "peak", "harmonic"}
    out = (tmp_path / "model1_lc1.out").read_text().splitlines()
    assert out[6].split("\t")[:4] == ["Time", "PtfmSurge", "PtfmHeave", "PtfmPitch"] and out[7].split("\t")[3] == "(deg)"
    assert (tmp_path / "model1_lc1.png").stat().st_size > 1000
    bad = subprocess.run([sys.executable, "-m", "tlpgen", "sim", "--model", "1", "--dt", "3"], cwd=ROOT,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "dt = 3 s" in bad.stderr


def test_a_warning_is_shown_once_per_command():
    """The spectral answer and its seeded run both check the sea: the band's warning (cut-offs that
    hold a fifth of its variance) is printed once."""
    run = subprocess.run([sys.executable, "-m", "tlpgen", "spectral", "--hs", "2", "--tp", "10", "--low-cutoff", "0.6",
                          "--high-cutoff", "0.7", "--duration", "300"], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert run.stderr.count("holds only 22.2 % of its variance") == 1, run.stderr


def test_spectral_takes_its_grids_size():
    """`tlpgen spectral --n`: the linear answer's grid, the size its warnings advise, its default
    the API's (tlpgen.spectral.N): 20 points are warned of as too coarse (their half grid's sigmas
    move by tens of percent), the default's are not; ten times the default's are announced first
    (their time and memory grow with them)."""
    from tlpgen.spectral import N
    helped = subprocess.run([sys.executable, "-m", "tlpgen", "spectral", "--help"], cwd=ROOT, capture_output=True,
                            text=True)
    assert f"default {N}," in " ".join(helped.stdout.split())
    for n, coarse in (("20", True), (str(N), False), (str(10 * N), False)):
        run = subprocess.run([sys.executable, "-m", "tlpgen", "spectral", "--n", n, "--duration", "0", "--json"],
                             cwd=ROOT, capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        assert ("more points (n, --n)" in run.stderr) == coarse, (n, run.stderr)
        assert ("times the default's frequencies" in run.stderr) == (int(n) >= 10 * N), (n, run.stderr)
        answer = json.loads(run.stdout)
        assert answer["frequencies"] >= int(n) and (answer["grid_error"] > 0.05) == coarse, answer
