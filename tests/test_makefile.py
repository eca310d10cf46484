"""Every Makefile target runs (the long ones with short settings through their *_ARGS), with this
interpreter (PY) and its installation taken as done (RUNTIME, FULL), its outputs under a
temporary OUT. `make test` is this suite itself."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TESTED = {"setup", "derive", "sim", "paper", "model-tests", "bench", "hydro", "clean"}


def _make(tmp_path, *args, cwd=ROOT, timeout=900):
    stamp = tmp_path / "installed"
    stamp.touch()                            # newer than pyproject.toml: setup is done
    cmd = ["make", "--no-print-directory", *args, f"PY={sys.executable}", f"RUNTIME={stamp}", f"FULL={stamp}",
           f"OUT={tmp_path / 'out'}"]
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_every_target_is_tested_here():
    text = (ROOT / "Makefile").read_text()
    phony = set(re.search(r"^\.PHONY:(.*)$", text, re.M).group(1).split())
    assert phony - {"test"} == TESTED


def test_make_setup_and_derive(tmp_path):
    _make(tmp_path, "setup")
    assert "generated/ is up to date" in _make(tmp_path, "derive")


def test_make_sim_prints_the_quick_start(tmp_path):
    out = _make(tmp_path, "sim")
    assert "model1: load case 2: regular wave H 6.6 m, T 9.5 s, 1000 s, layer B, dopri5" in out
    assert "20001 rows" in out
    for suffix in (".out", ".csv", ".png", "_summary.json"):
        assert (tmp_path / "out" / "sim" / f"model1_lc2{suffix}").stat().st_size > 0


def test_make_paper_short(tmp_path):
    _make(tmp_path, "paper", "PAPER_ARGS=--duration 300")
    text = (tmp_path / "out" / "paper" / "REPORT.md").read_text()
    assert "Table 4" in text and "Table 6" in text


def test_make_model_tests_short(tmp_path):
    _make(tmp_path, "model-tests", "MODEL_TESTS_ARGS=--duration 300")
    text = (tmp_path / "out" / "model_tests" / "MODEL_TESTS.md").read_text()
    assert "## Table 10" in text and "| 12 |" in text


@pytest.mark.skipif(not __import__("tlpgen.hydro.bem", fromlist=["available"]).available(), reason="the bem extra")
def test_make_hydro_quick(tmp_path):
    """`make hydro` solves a preset's hull (here at four frequencies, into a temporary folder, so
    the shipped data is not touched) and writes its coefficients file."""
    out = _make(tmp_path, "hydro", f"HYDRO_ARGS=--quick --into {tmp_path / 'hydro'} model1")
    assert "model1:" in out and list((tmp_path / "hydro").glob("*.npz"))


def test_make_bench_quick(tmp_path):
    out = _make(tmp_path, "bench", "BENCH_ARGS=--quick")
    rows = json.loads((tmp_path / "out" / "bench.json").read_text())
    assert rows["rhs_ns_compiled_from_python"] > 0 and "x the C" in out
    assert rows["wave_load_quadrature_rel_err"] < 1e-5


def test_make_clean_removes_what_runs_made(tmp_path):
    tree = tmp_path / "tree"
    tree.mkdir()
    shutil.copy(ROOT / "Makefile", tree / "Makefile")
    made = ["out/sim/x.out", ".tlpgen-cache/lib.so", ".pytest_cache/v", "build/lib/x", "tlpgen.egg-info/PKG-INFO"]
    for rel in made:
        (tree / rel).parent.mkdir(parents=True, exist_ok=True)
        (tree / rel).write_text("x")
    (tree / "keep.txt").write_text("x")
    subprocess.run(["make", "clean"], cwd=tree, check=True, capture_output=True)
    assert not any((tree / rel.split("/")[0]).exists() for rel in made)
    assert (tree / "keep.txt").exists()
