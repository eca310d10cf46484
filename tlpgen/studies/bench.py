"""`make bench`: speed and accuracy of the compiled model, with ratios to baselines measured in
the same run (model 1, load case 2). Not a test: it prints a table and writes JSON. The whole
runs are timed in interleaved rounds (ours, then each baseline, round after round): the table
gives each baseline's ratio to ours in the same round, the median and the spread, so that a
shared machine's load drift does not pick the winner. A CPU calibration figure (a fixed loop's
rate) is printed with it, so that two machines' tables can be compared. Right-hand sides are
timed as the best of REPEATS.

    python -m tlpgen.studies.bench [--duration 3600] [--rounds 5] [--runs 100] [--out out/bench.json]
"""
from __future__ import annotations

import argparse
import json
import os
import platform as _platform
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..display import counted
from ..contract import manifest
from ..waves import model_components
from ..files import atomic_write
from ..compiled import CompiledModel
from ..params import LoadCase, Platform, load_case
from ..options import STATE_SCALE
from ..sim import simulate


REPEATS = 5  # fast measurements are the best of this many (the machine's load varies)


def _best(fn, repeats=REPEATS):
    """Least wall time of fn() over repeats, s (the result of the last call too)."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _per_call(fn, n):
    fn()
    return _best(lambda: [fn() for _ in range(n)])[0] / n


def _machine():
    from ..build import _cpu_identity
    model = next((line.split(":", 1)[1].strip() for line in _cpu_identity().splitlines()
                  if line.startswith("model name")), "")
    return f"{model or _platform.processor()}, {os.cpu_count()} cores, {_platform.system()} {_platform.machine()}"


def rhs_costs(pl, case, rows, n=20000):
    """ns per right-hand side of each implementation."""
    from derivation.evaluate import Evaluator
    rng = np.random.default_rng(0)
    y = np.ascontiguousarray(rng.normal(size=(n, 6)) * [1, 0.1, 0.01, 0.5, 0.05, 0.005])
    t = rng.uniform(0, 100, n)
    f = np.empty_like(y)
    for backend in ("sympy", "casadi"):
        h = CompiledModel(pl, case, backend=backend).handle()
        h.rhs_many(t, y)
        rows[f"rhs_ns_{backend}_c"] = _best(lambda: h.rhs_many(t, y), 7)[0] / n * 1e9
    cm = CompiledModel(pl, case)
    sea = cm.sea()
    rows["rhs_ns_compiled_from_python"] = _per_call(lambda: cm.rhs(1.0, y[0], sea), 2000) * 1e9
    ev = Evaluator("sympy")
    waves = model_components(sea)
    rows["rhs_ns_lambdified_numpy"] = _per_call(lambda: ev.rhs(1.0, y[0], waves, 0.0, cm.p), 20) * 1e9
    from .numpy_rhs import NumpyRHS
    ref = NumpyRHS(pl, case, sea, cm.p[[cm.index("c11"), cm.index("c33"), cm.index("c55")]], manifest()["strips"])
    rows["rhs_ns_hand_vectorised_numpy"] = _per_call(lambda: ref(1.0, y[0]), 2000) * 1e9
    cas = Evaluator("casadi")
    comp = waves[0]
    rows["rhs_ns_casadi_function_from_python"] = _per_call(
        lambda: cas("composed", [1.0], y[0], comp, [0.0], cm.p), 2000) * 1e9
    return ref


SLOW_DURATION = 600.0   # s: solve_ivp's runs (a minute or more each at 3600 s) are timed over this, against ours over the same


def whole_runs(pl, case, duration, dt, rows, ref, rounds=5):
    """Wall time of a whole run by each method, timed in ``rounds`` interleaved rounds (ours,
    then each baseline, round after round, so that the machine's load drift hits them alike):
    per method the median and the spread of its ratio to ours in the same round; and the surge
    accuracy against a tight reference. solve_ivp's baselines run SLOW_DURATION s, and their
    ratios are to ours over the same SLOW_DURATION s in the same round."""
    from scipy.integrate import solve_ivp
    first = simulate(pl, case, duration=duration, dt=dt)
    ramp, t_eval = first.ramp, first.t
    atol = 1e-8 * STATE_SCALE
    ref_ramped = type(ref)(pl, case, ref.comps, ref.c, manifest()["strips"], ramp=ramp)
    cm = CompiledModel(pl, case, ramp=ramp)
    sea = cm.sea()

    def compiled_f(t, y):
        return cm.rhs(t, y, sea)[0]
    tight = solve_ivp(compiled_f, (0, duration), np.zeros(6), method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t_eval)

    def surge_err(surge):
        return float(np.max(np.abs(surge - tight.y[0])))
    ours_err = surge_err(first.q[:, 0])
    cvodes = _cvodes(cm, sea, t_eval)
    equal = {}
    for method in CVODES_METHODS:
        # The same tolerances are not the same accuracy: cvodes (its own local error estimate)
        # lands further from the reference than dopri5 at rtol 1e-6. Tighten it by decades until
        # it is as accurate as ours (the work-precision comparison), at most to 1e-10.
        for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
            _, surge = cvodes(rtol, method, repeats=1)
            if surge_err(surge) <= ours_err:
                break
        equal[method] = rtol
        rows[f"cvodes_{method}_equal_accuracy_rtol"] = rtol
        rows[f"surge_max_abs_err_m_cvodes_{method}_equal_accuracy"] = surge_err(surge)
        rows[f"surge_max_abs_err_m_cvodes_{method}"] = surge_err(cvodes(1e-6, method, repeats=1)[1])

    nfev = {}
    short = min(duration, SLOW_DURATION)
    t_short = t_eval[t_eval <= short + 1e-9]

    def ivp(name, fn):
        """Seconds of a solve_ivp run over ``short`` s (its right-hand-side count kept under ``name``)."""
        t0 = time.perf_counter()
        sol = solve_ivp(fn, (0, short), np.zeros(6), method="RK45", rtol=1e-6, atol=atol, t_eval=t_short)
        nfev[name] = int(sol.nfev)
        return time.perf_counter() - t0
    methods = {
        "ours_sympy": lambda: simulate(pl, case, duration=duration, dt=dt).wall_time,
        "ours_states_only": lambda: simulate(pl, case, duration=duration, dt=dt, channels=False).wall_time,
        "ours_casadi": lambda: simulate(pl, case, duration=duration, dt=dt, backend="casadi").wall_time,
        "ours_short": lambda: simulate(pl, case, duration=short, dt=dt).wall_time,
        "ours_short_states_only": lambda: simulate(pl, case, duration=short, dt=dt, channels=False).wall_time,
        "solve_ivp_numpy": lambda: ivp("numpy", ref_ramped),
        "solve_ivp_compiled_rhs": lambda: ivp("compiled", compiled_f),
        **{f"cvodes_{m}": (lambda m=m: cvodes(1e-6, m, repeats=1)[0]) for m in CVODES_METHODS},
        **{f"cvodes_{m}_equal_accuracy": (lambda m=m: cvodes(equal[m], m, repeats=1)[0]) for m in CVODES_METHODS},
    }
    times = {k: [] for k in methods}
    for r in range(rounds):
        for name, fn in methods.items():
            times[name].append(fn())
        print(f"    round {r + 1} of {rounds}", flush=True)
    for name, ts in times.items():
        slow = name.startswith("solve_ivp")
        ours = np.array(times["ours_short" if slow else "ours_sympy"])
        rows[f"run_s_{name}"] = float(np.median(ts))
        ratio = np.array(ts) / ours
        rows[f"ratio_{name}"] = dict(median=float(np.median(ratio)), min=float(ratio.min()), max=float(ratio.max()))
        states = np.array(ts) / np.array(times["ours_short_states_only" if slow else "ours_states_only"])
        rows[f"ratio_states_{name}"] = dict(median=float(np.median(states)), min=float(states.min()), max=float(states.max()))
    rows["rounds"] = rounds
    rows["run_n_rhs_ours"] = first.stats["n_rhs"]
    rows["run_n_rhs_ours_states_only"] = simulate(pl, case, duration=duration, dt=dt, channels=False).stats["n_rhs"]
    rows["run_n_rhs_solve_ivp_numpy"] = nfev["numpy"]
    rows["surge_max_abs_err_m_ours"] = ours_err
    rows["surge_max_abs_err_m_solve_ivp_rk45"] = surge_err(solve_ivp(compiled_f, (0, duration), np.zeros(6), method="RK45",
                                                                     rtol=1e-6, atol=atol, t_eval=t_eval).y[0])
    rows["slow_duration_s"] = short
    casadi = simulate(pl, case, duration=duration, dt=dt, backend="casadi")
    rows["surge_max_abs_diff_m_sympy_vs_casadi"] = float(np.max(np.abs(first.q[:, 0] - casadi.q[:, 0])))
    rows["ramp_s"] = ramp


def cpu_calibration(n=2_000_000):
    """A fixed loop's rate on this machine (million Python-level additions per s, best of 5):
    two machines' tables compare through it."""
    def loop():
        s = 0
        for i in range(n):
            s += i
        return s
    return n / _best(loop)[0] / 1e6


# cvodes' multistep methods: BDF (CasADi's default, for stiff problems) and Adams (non-stiff,
# what this problem is), both with Newton iterations (CasADi's default).
CVODES_METHODS = ("bdf", "adams")


def _cvodes(cm, sea, t_eval):
    """CasADi's cvodes on the whole right-hand side as one SX graph: run(rtol, method, repeats)
    -> (best seconds for the run, surge m at t_eval), with our tolerances: cvodes takes one
    abstol, so it integrates the states divided by STATE_SCALE, and abstol = rtol / 100 on those
    is our per-state atol (1e-8 x STATE_SCALE at rtol 1e-6)."""
    import casadi as ca
    from derivation import stages
    from derivation.mathns import CasadiMath
    x, t = ca.SX.sym("x", 6), ca.SX.sym("t")
    y = [x[i] * STATE_SCALE[i] for i in range(6)]
    comp = model_components(sea, cm.platform.diameter / 2, cm.platform.hydro.cm, cm.options.mcf)[0]
    rhs = stages.compose(CasadiMath(), _compiled_strips(), [list(map(float, comp))], t, y, 0.0)
    f, p = rhs["f"], ca.vertcat(*rhs["p"])
    dae = {"x": x, "t": t, "p": p, "ode": ca.vertcat(*[f[i] / STATE_SCALE[i] for i in range(6)])}

    def run(rtol, method, repeats=REPEATS):
        F = ca.integrator("F", "cvodes", dae, 0.0, t_eval[1:],
                          {"reltol": rtol, "abstol": rtol / 100, "linear_multistep_method": method})
        seconds, out = _best(lambda: F(x0=np.zeros(6), p=cm.p), repeats)
        return seconds, np.concatenate([[0.0], np.array(out["xf"])[0] * STATE_SCALE[0]])
    return run


def thread_scaling(pl, runs, duration, dt, rows, rounds=5):
    cases = [LoadCase(wave_height=6.6, wave_period=T) for T in np.linspace(6.0, 14.0, runs)]

    def one(c):
        return simulate(pl, c, duration=duration, dt=dt, ramp=100.0).wall_time
    def sweep(n):
        t0 = time.perf_counter()
        with ThreadPoolExecutor(max_workers=n) as ex:
            list(ex.map(one, cases))
        return time.perf_counter() - t0
    pairs = np.array([(sweep(1), sweep(2)) for _ in range(rounds)])       # interleaved rounds
    speedup = pairs[:, 0] / pairs[:, 1]
    rows["sweep_s_1_thread"], rows["sweep_s_2_threads"] = (float(v) for v in np.median(pairs, 0))
    rows["sweep_speedup_2_threads"] = dict(median=float(np.median(speedup)), min=float(speedup.min()), max=float(speedup.max()))


def _compiled_strips():
    """The strip grid the generated code was derived with (the manifest's), as a model Grid."""
    from derivation import model as m
    g = manifest()["strips"]
    return m.Strips(g["n_column"], g["n_spoke"], g["n_keel"], g["n_tower"])


def quadrature_error(platforms=("model1", "model2", "model3"), cases=(1, 2, 3), n_states=20):
    """Largest wave-load difference (F_x, F_z, M_y, relative to each one's largest value) of the
    compiled strip grid against a 64/32/32-point grid, over random states of each platform and
    load case; and the (platform, load case) where it is largest."""
    from derivation import model as m
    from derivation.evaluate import Evaluator, parameter_vector
    from ..inputs import parameter_values
    from ..waves import regular_components
    grid = _compiled_strips()
    evs = [Evaluator("casadi", g) for g in (grid, m.Strips(64, 32, 32, grid.n_tower))]
    rng = np.random.default_rng(3)
    worst = (0.0, None)
    for name in platforms:
        for number in cases:
            pl, case = Platform.preset(name), load_case(number)
            comps = model_components(regular_components(case, pl.site))
            states = [(rng.normal(size=6) * [1.5, 0.1, 0.01, 0.5, 0.05, 0.005], rng.uniform(0, 60))
                      for _ in range(n_states)]
            out = []
            for ev in evs:
                p = ev.with_damping(parameter_vector(parameter_values(pl, case)))
                out.append(np.array([ev.loads(t, y, comps, 0.0, p)[1] for y, t in states]))
            err = float(np.max(np.abs(out[0] - out[1]) / np.abs(out[1]).max(axis=0)))
            worst = max(worst, (err, f"{name} load case {number}"), key=lambda w: w[0])
    return worst


IRREGULAR_SEA = dict(hs=6.6, tp=9.5, low_cutoff=0.1, high_cutoff=3.5, seed=(1, 0))   # issue 12's targets


def _peak_memory_run(duration):
    """Peak resident memory (bytes) of a fresh process that runs model 1 in a JONSWAP sea of
    WaveTMax = duration for duration s with every output channel: the whole cost, Python included."""
    import subprocess
    import sys
    code = ("import resource, tlpgen\n"
            "from tlpgen.sea import Jonswap\n"
            f"sea = Jonswap(tmax={duration!r}, **{IRREGULAR_SEA!r})\n"
            f"r = tlpgen.simulate(tlpgen.Platform.preset('model1'), tlpgen.load_case(2).replace(sea=sea), duration={duration!r})\n"
            "assert r.ok, r.message\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, r.kinematics['bytes'])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    return int(out[0]), int(out[1])


def irregular_seas(pl, duration, dt, rows, rounds=5, memory_run=10800.0):
    """Issue 12's figures: a JONSWAP run against the regular wave of load case 2 (whole simulate()
    calls, grid set-up included, in interleaved rounds), its wave loads against the direct sum
    along its own trajectory, the direct sum's cost per component and wet point, the grid's
    set-up time, and a 3-hour run's peak memory."""
    from ..contract import WAVE_LOADS
    from ..contract import contract
    from ..sea import Jonswap
    regular, jonswap = load_case(2), load_case(2).replace(sea=Jonswap(**IRREGULAR_SEA))
    simulate(pl, regular, duration=20.0)     # compiled and imported before the clock starts
    times = {"regular": [], "jonswap": []}
    for _ in range(rounds):
        for name, case in (("regular", regular), ("jonswap", jonswap)):
            t0 = time.perf_counter()
            res = simulate(pl, case, duration=duration, dt=dt)
            times[name].append(time.perf_counter() - t0)
            if name == "jonswap":
                js = res
    ratios = np.array(times["jonswap"]) / np.array(times["regular"])
    rows.update(irregular_run_s_regular=float(np.median(times["regular"])), irregular_run_s_jonswap=float(np.median(times["jonswap"])),
                irregular_ratio_median=float(np.median(ratios)), irregular_ratio_min=float(ratios.min()),
                irregular_ratio_max=float(ratios.max()), irregular_rounds=rounds,
                irregular_integration_s=js.wall_time, irregular_setup_s=js.kinematics["setup_time_s"],
                irregular_grid_bytes=js.kinematics["bytes"], irregular_components=js.kinematics["n_components"],
                irregular_n_rhs=js.stats["n_rhs"], irregular_offgrid=js.stats["n_offgrid"])
    # the grid's loads against the direct sum at the run's own states (every 12 s)
    model = CompiledModel(pl, jonswap, None, js.ramp)
    comps = jonswap.sea.components(pl.site, duration)
    ch = contract().channels
    pick = np.arange(0, len(js.t), max(1, int(12.0 / dt)))
    direct = np.array([ch.take(model.rhs(js.t[i], js.y[i], comps)[1], *WAVE_LOADS) for i in pick])
    grid = js.channel(*WAVE_LOADS)[pick]
    rows["irregular_load_err_over_std"] = [float(v) for v in np.abs(grid - direct).max(0) / direct.std(0)]
    # the direct sum: cost per component and wet point, from 1 and 301 components
    n, rng = 4000, np.random.default_rng(3)
    y = np.ascontiguousarray(rng.normal(size=(n, 6)) * [1, 0.1, 0.01, 0.5, 0.05, 0.005])
    t = np.ascontiguousarray(rng.uniform(0, 600, n))
    cost, many = {}, min(301, len(comps))
    for m in (1, many):
        h = model.handle(comps[:m])
        cost[m] = _best(lambda: h.rhs_many(t, y))[0] / n
    rows["direct_ns_per_component_point"] = (cost[many] - cost[1]) / (many - 1) / manifest()["strips"]["n_wet"] * 1e9
    rows["irregular_3h_peak_bytes"], rows["irregular_3h_grid_bytes"] = _peak_memory_run(memory_run)
    rows["irregular_memory_run_s"] = memory_run


def potential_flow(rows, duration, rounds=5):
    """Issue 24's cost: the MIT/NREL TLP in layer C under a JONSWAP sea (Hs 6 m, Tp 10 s), the
    hull by potential flow (A_inf, the excitation history, the radiation memory's states) against
    Morison's strips, whole simulate() calls in interleaved rounds; and the answers' pitch std."""
    from ..sea import Jonswap
    pl = Platform.preset("mit_nrel_tlp")
    case = load_case(2).replace(sea=Jonswap(hs=6.0, tp=10.0, seed=(1,)))
    times, res = {"morison": [], "potential": []}, {}
    for hydro in times:
        simulate(pl, case, duration=20.0, layer="C", hydro=hydro)     # coefficients loaded, fitted, compiled
    for _ in range(rounds):
        for hydro in times:
            t0 = time.perf_counter()
            res[hydro] = simulate(pl, case, duration=duration, layer="C", hydro=hydro)
            times[hydro].append(time.perf_counter() - t0)
    ratios = np.array(times["potential"]) / np.array(times["morison"])
    rows.update(potential_run_s_morison=float(np.median(times["morison"])),
                potential_run_s_potential=float(np.median(times["potential"])),
                potential_ratio_median=float(np.median(ratios)), potential_ratio_min=float(ratios.min()),
                potential_ratio_max=float(ratios.max()), potential_rounds=rounds, potential_duration_s=duration,
                potential_pitch_std_rad={k: r.summary()["pitch"]["std"] for k, r in res.items()},
                potential_radiation_states=int(res["potential"].hydro["radiation"].split()[2]))


SWEEP_32 = {"name": "bench", "platforms": ["model1"], "run": {"duration": 300.0, "dt": 0.1},
            "grid": {"sea": [{"WaveMod": 2, "WaveHs": 2.0, "WaveTp": 8.0}, {"WaveMod": 2, "WaveHs": 4.0, "WaveTp": 10.0}],
                     "wind_speed": [0.0, 8.0, 11.4, 18.0], "heading": [0.0, 45.0], "seed": [1, 2]},
            "outputs": ["summary"]}


VERDICT_WORKERS = 2


def verdict_share(rows, quick=False, rounds=3):
    """The verdict's post-processing against a sweep's time, as a user meets it: `tlpgen sweep`
    of the example DLC set (tlpgen/examples/dlc_mit_nrel_tlp.yaml; quick: two bins, one seed,
    2 min) and then `tlpgen design-check`, each a new process, timed whole. The post-processing
    is the cases' statistics, extremes and rainflow (their post_time_s summed and shared by the
    sweep's VERDICT_WORKERS workers, which run them side by side) and the whole design-check
    (its start, imports, the criteria, the report and plots), over the sweep's time; the median of
    ``rounds`` (3: the middle one; of 2 the median would be the lower). Beside it, the cases'
    post-processing over their own run (post_time_s over wall_time_s)."""
    import statistics
    import subprocess
    import sys
    import tempfile
    from importlib.resources import files
    from ..sweeps.store import read_table
    from ..yamlio import load_file
    example = Path(str(files("tlpgen.examples") / "dlc_mit_nrel_tlp.yaml"))
    shares, runs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        if quick:
            data = load_file(example, "sweep file")
            data["dlc"] = {**data["dlc"], "metocean": str(example.parent / data["dlc"]["metocean"]), "window": 120,
                           "cases": [{"dlc": "1.2", "seeds": 1, "wind_speeds": [11.0, 25.0]}]}
            example = Path(tmp) / "quick.yaml"
            example.write_text(json.dumps(data))          # YAML reads JSON
        for k in range(1 if quick else rounds):
            out = Path(tmp) / f"out{k}"

            def timed(*args):
                t0 = time.perf_counter()
                done = subprocess.run([sys.executable, "-m", "tlpgen", *args], capture_output=True, text=True)
                if done.returncode not in (0, 4):
                    raise RuntimeError(f"tlpgen {' '.join(args)}: exit {done.returncode}: {done.stderr[-2000:]}")
                return time.perf_counter() - t0
            sweep_s = timed("sweep", str(example), "--out", str(out), "--workers", str(VERDICT_WORKERS))
            check_s = timed("design-check", str(out))
            ok = [r for r in read_table(out) if r["status"] == "ok"]
            post, wall = sum(r["post_time_s"] for r in ok), sum(r["wall_time_s"] for r in ok)
            shares.append((post / VERDICT_WORKERS + check_s) / sweep_s)
            runs.append(dict(sweep_s=sweep_s, check_s=check_s, case_post_s=post / VERDICT_WORKERS,
                             case_post_share=post / wall, cases=len(ok)))
    mid = runs[shares.index(statistics.median_low(shares))]
    rows.update(verdict_cases=mid["cases"], verdict_sweep_s=mid["sweep_s"], verdict_check_s=mid["check_s"],
                verdict_case_post_s=mid["case_post_s"], verdict_case_post_share=mid["case_post_share"],
                verdict_share=statistics.median_low(shares), verdict_share_range=(min(shares), max(shares)),
                verdict_rounds=len(shares))


# the MIT/NREL TLP's fields the gradient rows differentiate along (the first 1, 4 and 8)
GRADIENT_FIELDS = ["diameter", "draft", "tether_ea", "tendon_length", "mass", "fairlead_radius", "cg_z", "pitch_inertia"]


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _gradient_rounds(one, exact, fd, rounds, timed=_timed):
    """(the median time of one(), {n: medians of timed(exact(fields)) and timed(fd(fields)) over
    it}) for the first n = 1, 4, 8 of GRADIENT_FIELDS, in ``rounds`` interleaved rounds."""
    ratios = {n: {"exact": [], "fd": []} for n in (1, 4, 8)}
    evals = []
    for _ in range(rounds):
        t_one = timed(one)
        evals.append(t_one)
        for n in ratios:
            ratios[n]["exact"].append(timed(lambda: exact(GRADIENT_FIELDS[:n])) / t_one)
            ratios[n]["fd"].append(timed(lambda: fd(GRADIENT_FIELDS[:n])) / t_one)
    return float(np.median(evals)), {str(n): {k: float(np.median(v)) for k, v in r.items()} for n, r in ratios.items()}


def gradient_cost(rows, rounds=5, repeats=20):
    """tlpgen.gradients at rest on the MIT/NREL TLP: the time of the values with their exact
    gradient over 1, 4 and 8 fields, and of Richardson-extrapolated central differences of the
    same (4 evaluations a field), over the time of the values alone (one evaluation); medians of
    ``rounds`` interleaved rounds of ``repeats`` calls each."""
    from ..gradients import at_rest, finite_differences
    pl = Platform.preset("mit_nrel_tlp")
    at_rest(pl, GRADIENT_FIELDS)                           # the libraries loaded

    def per_call(fn):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        return (time.perf_counter() - t0) / repeats
    rows["gradient_eval_s"], rows["gradient_cost"] = _gradient_rounds(
        lambda: at_rest(pl), lambda f: at_rest(pl, f), lambda f: finite_differences(pl, f), rounds, per_call)


def spectral_gradient_cost(rows, rounds=3):
    """tlpgen.spectral_gradients on the MIT/NREL TLP in a JONSWAP (Hs 6.6 m, Tp 9.5 s): the time
    of the spectral answer with its exact gradient over 1, 4 and 8 fields, and of
    Richardson-extrapolated central differences of the same (4 evaluations a field), over the
    time of the answer alone (one evaluation, the same fixed point); medians of ``rounds``
    interleaved rounds."""
    from ..sea import Jonswap
    from ..spectral_gradients import finite_differences, spectral
    pl, sea = Platform.preset("mit_nrel_tlp"), Jonswap(hs=6.6, tp=9.5)
    omegas = spectral(pl, sea)["omega"]                    # the libraries loaded, the grid fixed
    rows["spectral_gradient_eval_s"], rows["spectral_gradient_cost"] = _gradient_rounds(
        lambda: spectral(pl, sea, omegas=omegas), lambda f: spectral(pl, sea, f, omegas=omegas),
        lambda f: finite_differences(pl, sea, f, omegas), rounds)
    rows["spectral_gradient_frequencies"] = len(omegas)


def time_gradient_cost(rows, rounds=3, short=300.0, long=3600.0):
    """tlpgen.time_gradients on the MIT/NREL TLP (Dormand-Prince): a ``short`` run (s) in load
    case 2's regular wave, in a JONSWAP (Hs 1.5 m, Tp 9.5 s, a record as long; taut: at 2 m its
    Morison model's pitch resonance slackens the fore and aft tendons, at 6.6 m 172 times) summed
    directly and on the kinematics grid, and a ``long`` run of that JONSWAP on the grid (a ramp of
    60 s, or a third of a shorter run): the time of the run's
    statistics with their exact gradient over 1, 4 and 8 fields (forward sensitivities in the
    driver), and of Richardson-extrapolated central differences of whole runs (4 runs a field),
    over the time of the statistics alone (one run); medians of ``rounds`` interleaved rounds; and
    the right-hand sides of the run with sensitivities over those of the run alone (the steps
    the error control on the sensitivities adds)."""
    from ..sea import Jonswap
    from ..time_gradients import finite_differences, time_domain
    pl, case = Platform.preset("mit_nrel_tlp"), load_case(2)
    out = {}
    for label, duration, kinematics in (("regular", short, "direct"), ("jonswap", short, "direct"),
                                        ("jonswap grid", short, "grid"), ("jonswap long grid", long, "grid")):
        sea = None if label == "regular" else Jonswap(hs=1.5, tp=9.5, tmax=duration)
        run = dict(duration=duration, dt=0.1, ramp=min(60.0, duration / 3), kinematics=kinematics)
        first = time_domain(pl, case, (), sea=sea, **run)      # the libraries loaded, the window fixed
        hold = dict(sea=sea, t_start=first["t_start"], ks_rho=first["ks_rho"], **run)
        n_rhs = {}                     # of the timed runs with sensitivities, by their number of fields

        def exact(f):
            n_rhs[len(f)] = time_domain(pl, case, f, **hold)["result"].stats["n_rhs"]
        eval_s, cost = _gradient_rounds(lambda: time_domain(pl, case, (), **hold), exact,
                                        lambda f: finite_differences(pl, case, f, **hold), rounds)
        for n, c in cost.items():      # how much of the cost is the sensitivities' error control
            c["rhs"] = n_rhs[int(n)] / first["result"].stats["n_rhs"]
        out[label] = dict(eval_s=eval_s, components=first["result"].kinematics["n_components"],
                          events=len(first["result"].events), cost=cost, duration=duration, kinematics=kinematics)
    rows["time_gradient"] = out


def optimize_cost(rows, rounds=5, in_the_sea=True):
    """tlpgen/examples/optimize_model1.yaml solved (no time-domain check) with the exact gradients
    and with scipy's forward differences of the same values, in interleaved rounds: the time
    (median) and the model evaluations of each, and the designs' largest relative difference.
    Not ``in_the_sea`` (the quick bench's smoke run): its sea and sea constraint left out, its
    tendons' pretension bounded at rest instead (7 MN), a minute's differences spared."""
    from importlib.resources import files
    from ..optimizer import optimize, parse
    from ..yamlio import load_file
    path = Path(str(files("tlpgen.examples") / "optimize_model1.yaml"))
    data = {k: v for k, v in load_file(path, "optimisation file").items() if k != "check"}
    if not in_the_sea:
        data = {**{k: v for k, v in data.items() if k != "sea"}, "constraints": {"tension_min": 7.0e6}}
    spec = parse(data, source=str(path), base=path.parent)
    rows["optimize_in_the_sea"] = in_the_sea
    optimize(spec, progress=None)                          # the libraries loaded
    times, runs = {"exact": [], "differences": []}, {}
    for _ in range(rounds):
        for kind in times:
            t0 = time.perf_counter()
            runs[kind] = optimize(spec, progress=None, gradients=kind)
            times[kind].append(time.perf_counter() - t0)
    a, b = runs["exact"]["x"], runs["differences"]["x"]
    rows.update(optimize_s={k: float(np.median(v)) for k, v in times.items()},
                optimize_evaluations={k: r["model_evaluations"] for k, r in runs.items()},
                optimize_iterations={k: r["iterations"] for k, r in runs.items()},
                optimize_ratio=float(np.median(np.array(times["differences"]) / np.array(times["exact"]))),
                optimize_design_difference=float(np.max(np.abs(a - b) / np.abs(a))))


def sweep_throughput(rows, rounds=3, definition=SWEEP_32):
    """Cases per second of the same sweep (32 cases of 300 s) on 1 and 2 local threads and on a
    2-worker Dask LocalCluster (started before the clock), in interleaved rounds, each into a
    fresh folder."""
    import tempfile
    from ..sweeps import dask_executor, parse, run_sweep
    spec = parse(definition)
    n = len(spec["cases"])
    with dask_executor("local", 2) as (executor, slots):
        with tempfile.TemporaryDirectory() as tmp:
            run_sweep(spec, Path(tmp), executor, slots, progress=False)    # the workers' library loaded
        times = {"1 thread": [], "2 threads": [], "dask 2 workers": []}
        for _ in range(rounds):
            for name in times:
                with tempfile.TemporaryDirectory() as tmp:
                    t0 = time.perf_counter()
                    if name.startswith("dask"):
                        run_sweep(spec, Path(tmp), executor, slots, progress=False)
                    else:
                        run_sweep(spec, Path(tmp), workers=int(name[0]), progress=False)
                    times[name].append(time.perf_counter() - t0)
    t1, t2, td = (np.array(times[k]) for k in times)
    rows.update(sweep_cases=n, sweep_rounds=rounds, sweep_case_s=float(spec["run"]["duration"]),
                sweep_cases_per_s={k: float(n / np.median(v)) for k, v in times.items()},
                sweep_speedup_2_over_1=float(np.median(t1 / t2)), sweep_dask_over_threads=float(np.median(td / t2)))


def writers(pl, rows, duration=10800.0, dt=0.05):
    """Seconds to write a 3-hour run (216,001 rows at 0.05 s, every channel) as .out, .csv and
    .outb, the best of 2, and the files' sizes."""
    import tempfile
    res = simulate(pl, load_case(2), duration=duration, dt=dt)
    rows["writers_rows"], rows["writers_run_s"] = len(res.t), duration
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in ("out", "csv", "outb"):
            seconds, files = _best(lambda: res.write(Path(tmp) / "run", [fmt]), 2)
            rows[f"write_s_{fmt}"] = seconds
            rows[f"write_bytes_{fmt}"] = files[0].stat().st_size


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m tlpgen.studies.bench", description=__doc__)
    ap.add_argument("--duration", type=float, default=3600.0, help="s of the whole-run comparisons (3600)")
    ap.add_argument("--dt", type=float, default=0.05, help="output step, s")
    ap.add_argument("--runs", type=int, default=100, help="runs in the thread-scaling sweep (100)")
    ap.add_argument("--sweep-duration", type=float, default=600.0, help="s of each sweep run (600)")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds of the whole-run comparisons (5)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run of every row at small sizes (the test suite's; its figures mean nothing)")
    ap.add_argument("--out", default="out/bench.json")
    args = ap.parse_args(argv)
    big = not args.quick
    if args.quick:
        args.duration, args.runs, args.sweep_duration, args.rounds = 60.0, 4, 30.0, 1
    pl, case = Platform.preset("model1"), load_case(2)
    rows = {"machine": _machine(), "grid": manifest()["strips"], "duration_s": args.duration,
            "cpu_calibration_M_additions_per_s": cpu_calibration()}
    print(f"tlpgen bench on {rows['machine']} (CPU calibration: {rows['cpu_calibration_M_additions_per_s']:.1f} M "
          f"Python additions/s): model 1, load case 2, {args.duration:g} s, {args.rounds} interleaved rounds", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)

    def keep():
        """What is measured so far, so that a late failure loses nothing before it."""
        atomic_write(out, (json.dumps(rows, indent=1) + "\n").encode())
    ref = rhs_costs(pl, case, rows)
    keep()
    print("  right-hand sides timed", flush=True)
    whole_runs(pl, case, args.duration, args.dt, rows, ref, args.rounds)
    keep()
    print("  whole runs timed", flush=True)
    thread_scaling(pl, args.runs, args.sweep_duration, args.dt, rows, args.rounds)
    keep()
    irregular_seas(pl, args.duration, args.dt, rows, args.rounds, memory_run=10800.0 if big else 120.0)
    keep()
    print("  irregular seas timed", flush=True)
    writers(pl, rows, duration=10800.0 if big else 120.0)
    potential_flow(rows, args.duration if big else 300.0, args.rounds if big else 1)
    keep()
    print("  potential flow timed", flush=True)
    sweep_throughput(rows, 3 if big else 1, SWEEP_32 if big else {
        **SWEEP_32, "run": {"duration": 110.0, "dt": 0.1, "ramp": 0.0}, "grid": {**SWEEP_32["grid"], "wind_speed": [0.0]}})
    keep()
    print("  sweeps timed", flush=True)
    verdict_share(rows, quick=not big)
    keep()
    print("  verdict timed", flush=True)
    gradient_cost(rows, args.rounds, 20 if big else 2)
    spectral_gradient_cost(rows, 3 if big else 1)
    time_gradient_cost(rows, 3 if big else 1, 300.0 if big else 60.0, 3600.0 if big else 120.0)
    optimize_cost(rows, min(args.rounds, 3), in_the_sea=big)       # the sea's differences: about a minute a round
    keep()
    print("  gradients timed", flush=True)
    rows["wave_load_quadrature_rel_err"], rows["wave_load_quadrature_worst_case"] = \
        quadrature_error(n_states=20 if big else 1)
    r = rows

    def vs(name):
        """A baseline's time over ours in the same round: median (min-max) with all output
        channels, and the median over ours with the states only (the baselines' output)."""
        q, st = r[f"ratio_{name}"], r[f"ratio_states_{name}"]
        return f"{q['median']:.1f} ({q['min']:.1f}-{q['max']:.1f}) / {st['median']:.1f}"

    def cvodes_lines(method):
        name = f"cvodes_{method}"
        as_accurate = r[f"surge_max_abs_err_m_{name}_equal_accuracy"] <= r["surge_max_abs_err_m_ours"]
        return [(f"whole run, CasADi integrator cvodes ({method}) on the SX model, same tolerances (surge error "
                 f"{r[f'surge_max_abs_err_m_{name}']:.1e} m)", f"{r[f'run_s_{name}']:.2f} s", vs(name)),
                (f"whole run, cvodes ({method}) at rtol {r[f'{name}_equal_accuracy_rtol']:.0e}, "
                 f"{'as accurate as ours' if as_accurate else 'the tightest tried'} (surge error "
                 f"{r[f'surge_max_abs_err_m_{name}_equal_accuracy']:.1e} m)",
                 f"{r[f'run_s_{name}_equal_accuracy']:.2f} s", vs(f"{name}_equal_accuracy"))]
    lines = [
        ("right-hand side, SymPy-generated C", f"{r['rhs_ns_sympy_c']:.0f} ns", ""),
        ("right-hand side, CasADi-generated C", f"{r['rhs_ns_casadi_c']:.0f} ns", ""),
        ("right-hand side, compiled, called from Python (a persistent handle)",
         f"{r['rhs_ns_compiled_from_python']:.0f} ns", f"{r['rhs_ns_compiled_from_python'] / r['rhs_ns_sympy_c']:.1f}x the C"),
        ("right-hand side, hand-vectorised NumPy", f"{r['rhs_ns_hand_vectorised_numpy']:.0f} ns",
         f"{r['rhs_ns_hand_vectorised_numpy'] / r['rhs_ns_sympy_c']:.0f}x the C"),
        ("right-hand side, lambdified SymPy (staged NumPy)", f"{r['rhs_ns_lambdified_numpy']:.0f} ns",
         f"{r['rhs_ns_lambdified_numpy'] / r['rhs_ns_hand_vectorised_numpy']:.1f}x the hand-vectorised"),
        ("right-hand side, CasADi Function from Python", f"{r['rhs_ns_casadi_function_from_python']:.0f} ns", ""),
        (f"whole run, tlpgen C dopri5 (SymPy C), all output channels, {r['run_n_rhs_ours']} rhs",
         f"{r['run_s_ours_sympy']:.3f} s", "1"),
        (f"whole run, tlpgen C dopri5 (SymPy C), states only, {r['run_n_rhs_ours_states_only']} rhs",
         f"{r['run_s_ours_states_only']:.3f} s", f"{r['ratio_ours_states_only']['median']:.2f}"),
        ("whole run, tlpgen C dopri5 (CasADi C), all output channels", f"{r['run_s_ours_casadi']:.3f} s",
         f"{r['ratio_ours_casadi']['median']:.2f}"),
        (f"{r['slow_duration_s']:g}-s run, solve_ivp RK45 + hand-vectorised NumPy, {r['run_n_rhs_solve_ivp_numpy']} rhs "
         f"(over ours for the same {r['slow_duration_s']:g} s)", f"{r['run_s_solve_ivp_numpy']:.2f} s", vs("solve_ivp_numpy")),
        (f"{r['slow_duration_s']:g}-s run, solve_ivp RK45 + compiled rhs per step", f"{r['run_s_solve_ivp_compiled_rhs']:.2f} s",
         vs("solve_ivp_compiled_rhs")),
        *[line for method in CVODES_METHODS for line in cvodes_lines(method)],
        (f"{args.runs} runs x {args.sweep_duration:g} s, 1 thread", f"{r['sweep_s_1_thread']:.2f} s", ""),
        (f"{args.runs} runs x {args.sweep_duration:g} s, 2 threads", f"{r['sweep_s_2_threads']:.2f} s",
         f"speed-up {r['sweep_speedup_2_threads']['median']:.2f} ({r['sweep_speedup_2_threads']['min']:.2f}-"
         f"{r['sweep_speedup_2_threads']['max']:.2f})"),
        ("surge error vs DOP853 rtol 1e-11, tlpgen rtol 1e-6", f"{r['surge_max_abs_err_m_ours']:.2e} m", ""),
        ("surge error vs DOP853 rtol 1e-11, solve_ivp RK45 rtol 1e-6", f"{r['surge_max_abs_err_m_solve_ivp_rk45']:.2e} m", ""),
        ("surge, SymPy C vs CasADi C", f"{r['surge_max_abs_diff_m_sympy_vs_casadi']:.2e} m", ""),
        (f"{args.duration:g} s JONSWAP Hs 6.6 m Tp 9.5 s ({r['irregular_components']} components, grid kinematics) "
         f"over the regular wave of load case 2, whole runs, median of {r['irregular_rounds']} interleaved rounds "
         f"(min {r['irregular_ratio_min']:.2f}, max {r['irregular_ratio_max']:.2f})",
         f"{r['irregular_run_s_jonswap']:.2f} s", f"{r['irregular_ratio_median']:.2f}"),
        (f"  of it, the grid's set-up ({r['irregular_grid_bytes'] / 2 ** 20:.0f} MiB) and the integration "
         f"({r['irregular_n_rhs']} rhs, {r['irregular_offgrid']} off-grid point evaluations)",
         f"{r['irregular_setup_s']:.2f} + {r['irregular_integration_s']:.2f} s", ""),
        ("JONSWAP wave loads, grid vs the direct sum along the run, max error / std (Fx, Fz, My)",
         " ".join(f"{v:.1e}" for v in r["irregular_load_err_over_std"]), ""),
        ("direct sum, per wave component and wet point", f"{r['direct_ns_per_component_point']:.1f} ns", ""),
        (f"{r['irregular_memory_run_s']:g}-s JONSWAP run (WaveTMax as long), peak memory of the whole process (of it, "
         "the grid)",
         f"{r['irregular_3h_peak_bytes'] / 2 ** 20:.0f} MiB", f"{r['irregular_3h_grid_bytes'] / 2 ** 20:.0f} MiB"),
        (f"sweep of {r['sweep_cases']} cases x {r['sweep_case_s']:g} s (tlpgen sweep), 1 thread / 2 threads / 2-worker Dask "
         f"LocalCluster, cases per s (median of {r['sweep_rounds']} rounds)",
         " / ".join(f"{v:.1f}" for v in r["sweep_cases_per_s"].values()),
         f"2 over 1: {r['sweep_speedup_2_over_1']:.2f}; Dask over threads: {r['sweep_dask_over_threads']:.2f} (time)"),
        (f"writing a {r['writers_run_s']:g}-s run ({r['writers_rows']} rows, every channel): .out + .csv "
         f"({(r['write_bytes_out'] + r['write_bytes_csv']) / 2 ** 20:.0f} MiB)",
         f"{r['write_s_out'] + r['write_s_csv']:.2f} s", ""),
        (f"  and as OpenFAST's binary .outb ({r['write_bytes_outb'] / 2 ** 20:.0f} MiB)", f"{r['write_s_outb']:.2f} s", ""),
        (f"{r['potential_duration_s']:g} s MIT/NREL TLP layer C, JONSWAP Hs 6 m Tp 10 s: potential flow "
         f"({r['potential_radiation_states']} radiation states, excitation history) over Morison, whole runs, median of "
         f"{r['potential_rounds']} interleaved rounds (min {r['potential_ratio_min']:.2f}, max "
         f"{r['potential_ratio_max']:.2f}); pitch std {r['potential_pitch_std_rad']['potential']:.4f} rad vs "
         f"{r['potential_pitch_std_rad']['morison']:.4f}",
         f"{r['potential_run_s_potential']:.2f} s", f"{r['potential_ratio_median']:.2f}"),
        (f"design verdict's post-processing, DLC example ({r['verdict_cases']} cases, {VERDICT_WORKERS} workers), "
         f"`tlpgen sweep` then `tlpgen design-check` as commands: the cases' statistics, extremes and rainflow "
         f"({r['verdict_case_post_s']:.2f} s of the sweep's wall time; {100 * r['verdict_case_post_share']:.1f} % of "
         f"a case's run) + the whole design-check ({r['verdict_check_s']:.2f} s), over the sweep "
         f"({r['verdict_sweep_s']:.1f} s), median of {r['verdict_rounds']} (min {100 * r['verdict_share_range'][0]:.1f}, "
         f"max {100 * r['verdict_share_range'][1]:.1f})", f"{100 * r['verdict_share']:.1f} %", "share"),
        *[(f"design gradient at rest (equilibrium, tensions, periods; MIT/NREL TLP) over {counted(n, 'field')}: "
           f"exact / Richardson central differences, over one evaluation ({1e3 * r['gradient_eval_s']:.1f} ms)",
           f"{g['exact']:.2f} / {g['fd']:.1f}", "cost")
          for n, g in ((int(k), v) for k, v in r["gradient_cost"].items())],
        *[(f"design gradient of the spectral answer (sigmas, tension sigma and mean - 3 sigma; MIT/NREL TLP, JONSWAP "
           f"6.6 m / 9.5 s, {r['spectral_gradient_frequencies']} frequencies) over {counted(n, 'field')}: "
           f"exact / Richardson central differences, over one evaluation ({r['spectral_gradient_eval_s']:.2f} s)",
           f"{g['exact']:.2f} / {g['fd']:.1f}", "cost")
          for n, g in ((int(k), v) for k, v in r["spectral_gradient_cost"].items())],
        *[(f"design gradient of a run's statistics (means, sigmas, peaks, KS tension minimum; MIT/NREL TLP, "
           f"{t['duration']:g} s, {'load case 2' if label == 'regular' else 'JONSWAP 1.5 m / 9.5 s'}, "
           f"{counted(t['components'], 'component')} {'summed directly' if t['kinematics'] == 'direct' else 'on the grid'}, "
           f"{counted(t['events'], 'slack event')}) over {counted(n, 'field')}: "
           f"forward sensitivities / Richardson central differences of runs, over one run ({t['eval_s']:.2f} s; "
           f"target 1 + 0.5 n = {1 + 0.5 * n:g}; right-hand sides x{g['rhs']:.2f})", f"{g['exact']:.2f} / {g['fd']:.1f}", "cost")
          for label, t in r["time_gradient"].items() for n, g in ((int(k), v) for k, v in t["cost"].items())],
        (f"optimize_model1 (2 variables, constrained {'in the design sea' if r['optimize_in_the_sea'] else 'at rest'}, "
         f"no time-domain check): exact gradients "
         f"({r['optimize_evaluations']['exact']} evaluations, {r['optimize_iterations']['exact']} iterations) / "
         f"scipy's forward differences ({r['optimize_evaluations']['differences']} evaluations, "
         f"{r['optimize_iterations']['differences']} iterations; designs within {r['optimize_design_difference']:.0e})",
         f"{r['optimize_s']['exact']:.1f} / {r['optimize_s']['differences']:.1f} s",
         f"{r['optimize_ratio']:.1f}"),
        (f"wave-load quadrature error, grid {r['grid']['n_column']}/{r['grid']['n_spoke']}/{r['grid']['n_keel']} "
         f"vs 64/32/32, worst of 3 platforms x 3 load cases ({r['wave_load_quadrature_worst_case']})",
         f"{r['wave_load_quadrature_rel_err']:.1e}", "relative"),
    ]
    w = max(len(a) for a, _, _ in lines)
    print(f"\nratio: time over ours in the same round, the median of {args.rounds} interleaved rounds (min-max);\n"
          "for the baselines, over ours with all output channels (min-max) / over ours with the states only,\n"
          "which is what the baselines return. CPU calibration: "
          f"{r['cpu_calibration_M_additions_per_s']:.1f} M Python additions/s")
    print(f"\n| {'what':{w}} | {'measured':>12} | ratio |\n|{'-' * (w + 2)}|{'-' * 14}|-------|")
    for a, b, c in lines:
        print(f"| {a:{w}} | {b:>12} | {c} |")
    keep()
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
