"""Threads arriving at once at what tlpgen initialises lazily (the manifest, the contract and its
ctypes classes, the compiled library), each time in a fresh interpreter so that no earlier test
has made the first use for them; and a 2-worker sweep, the README's command, in a fresh process."""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# 8 threads released together by a barrier, ROUNDS times; before each round every lazy value is
# forgotten (tlpgen.lazy.reset), so each round is a first use. Before the fix (an lru_cache on
# contract()) a round failed with "expected LP_tlp_run instance instead of tlp_run" in about a
# third of fresh interpreters, which 40 rounds would catch with a probability of 1 - (2/3)^40.
RACE = r"""
import sys, threading
from concurrent.futures import ThreadPoolExecutor
import numpy as np
import tlpgen, tlpgen.lazy
from tlpgen.build import load
from tlpgen.compiled import CompiledModel
from tlpgen.contract import contract, manifest
pl, case = tlpgen.Platform.preset("model1"), tlpgen.LoadCase(wave_height=2.0, wave_period=8.0)
ROUNDS, N = int(sys.argv[1]), 8

def first_use(i, barrier):
    barrier.wait()
    if i % 2:      # a whole run: manifest, contract, library, structs, the driver
        status = tlpgen.simulate(pl, case, duration=2.0, dt=0.1).status
    else:          # a right-hand side through a handle
        CompiledModel(pl, case).rhs(0.5, np.zeros(6))
        status = 0
    return status, id(manifest()), id(contract()), id(load("sympy"))

failures = []
for r in range(ROUNDS):
    tlpgen.lazy.reset()
    barrier = threading.Barrier(N)
    with ThreadPoolExecutor(N) as ex:
        futures = [ex.submit(first_use, i, barrier) for i in range(N)]
        seen = []
        for f in futures:
            try:
                seen.append(f.result())
            except Exception as exc:
                failures.append(f"round {r}: {type(exc).__name__}: {exc}")
    if any(s[0] for s in seen):
        failures.append(f"round {r}: a run failed")
    if any(len({s[k] for s in seen}) > 1 for k in (1, 2, 3)):
        failures.append(f"round {r}: two threads got different instances of a lazy value")
print("\n".join(failures) if failures else "ok")
sys.exit(1 if failures else 0)
"""


def test_lazy_entry_points_from_8_threads_at_once_in_a_fresh_interpreter():
    proc = subprocess.run([sys.executable, "-c", RACE, "40"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip() == "ok"


def test_a_two_worker_sweep_in_a_fresh_process(tmp_path):
    """The README's sweep command with 2 workers, three times over in new processes (each its first
    use of the library from two threads at once), on a short version of the example."""
    spec = {"name": "fresh", "platforms": ["model1"], "run": {"duration": 150.0, "dt": 0.1, "layer": "C"},
            "grid": {"sea": [{"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0}, {"WaveMod": 2, "WaveHs": 3.0, "WaveTp": 9.0}],
                     "seed": [1, 2]}}
    path = tmp_path / "fresh.yaml"
    path.write_text(json.dumps(spec))
    for k in range(3):
        out = tmp_path / f"out{k}"
        proc = subprocess.run([sys.executable, "-m", "tlpgen", "sweep", str(path), "--workers", "2", "--out", str(out)],
                              cwd=ROOT, capture_output=True, text=True, timeout=600,
                              env={**os.environ, "PYTHONFAULTHANDLER": "1"})
        assert proc.returncode == 0, proc.stderr
        assert "4 ok, 0 failed" in proc.stdout, proc.stdout
