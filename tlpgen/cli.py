"""Command line: `tlpgen COMMAND ...`. It parses, calls and prints: the settings and their flags are
tlpgen.options' (through tlpgen.schema), what a user names is resolved by tlpgen.resolve, the
answers are formatted by tlpgen.tables.

Exit codes: 0 done; 1 a sweep with failed cases; 2 bad input (one line on stderr naming the
field, file or option and what it may be); 3 a run that stopped early (what it had is written);
70 an internal error (a bug: one line, please report it); 74 the system refused (a full disk, a
read-only folder, a closed output, no memory); 130 interrupted."""
from __future__ import annotations

import argparse
import errno
import json
import os
import sys
import threading
import time
from pathlib import Path

from .display import counted
from .errors import BuildError, InputError, SimulationError, check_seed, finite, shown

EXIT_OK, EXIT_FAILED_CASES, EXIT_INPUT, EXIT_RUN_STOPPED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_SYSTEM, EXIT_INTERNAL = 74, 70     # sysexits' EX_IOERR (the file system, the memory) and EX_SOFTWARE (a bug)
EXIT_DESIGN_FAILS = 4                   # design-check: not a pass (a criterion fails or was not assessed, a design is infeasible)


def _require(name, value, allowed, ok):
    """A command-line number, finite and in its range, else one message naming the option."""
    if value is not None and (finite(value) is None or not ok(value)):
        raise InputError(f"{name} = {value!r}: must be {allowed}" + ("" if finite(value) is not None else " (finite)"))
    return value


def _out(args):
    """The command's --out folder, made and checked writable before any work (tlpgen.files), or
    None when the command writes nothing without it."""
    from .files import output_dir
    return output_dir(args.out) if args.out is not None else None


def _print(lines):
    print("\n".join(lines))


def cmd_sim(args):
    from . import resolve
    from .files import atomic_write, safe_name
    from .params import load_case
    from .sim import simulate
    t_start = time.perf_counter()
    if args.sea is None and resolve.sea_flags_given(args):
        raise InputError(f"{', '.join(resolve.sea_flags_given(args))}: only with --sea (jonswap, regular, spectrum, "
                         "elev); without it the run is --load-case's regular wave")
    if args.sea_file is not None and args.sea not in ("spectrum", "elev"):
        raise InputError(f"{args.sea_file}: a sea file is read only with --sea spectrum or --sea elev"
                         + (f", not --sea {args.sea}" if args.sea else ""))
    unused = [name for name, given in (("--format", args.format is not None), ("--no-plot", args.no_plot),
                                       ("--plot-spectra", args.plot_spectra)) if given]
    if args.out is None and unused:
        raise InputError(f"{', '.join(unused)}: only with --out DIR (without it nothing is written)")
    if args.no_plot and args.plot_spectra:
        raise InputError("--no-plot and --plot-spectra: give one of them")
    platform, case = resolve.platform(args.model), load_case(args.load_case)
    if args.heading is not None:
        case = case.replace(heading=args.heading)
    wind = None
    if args.wind_file:
        from .wind import from_csv
        mean, wind = from_csv(args.wind_file)
        try:        # the file's mean and intensity replace the load case's (its header says so)
            case = case.replace(wind_speed=mean, turbulence_intensity=min(float(wind[1].std()) / max(mean, 1e-9), 0.99))
        except InputError as exc:
            raise InputError(f"--wind-file {args.wind_file}: {exc}") from None
    settings, options = resolve.settings_from_flags(args)
    out_dir = _out(args)
    sea = resolve.sea_from_flags(args, args.sea)
    if sea is not None:
        case = case.replace(sea=sea)
    res = simulate(platform, case, settings, options, wind=wind, progress=not args.json)
    t_run = time.perf_counter()
    s = res.summary()
    s.update(wall_time_s=res.wall_time, kinematics=res.kinematics, hydro=res.hydro, description=res.describe())
    phases = {"load and set up": t_run - t_start - res.wall_time, "integrate": res.wall_time}
    files = []
    if out_dir is not None:
        stem = out_dir / safe_name(f"{platform.name}_lc{case.number}" + (f"_{args.sea}" if args.sea else ""))
        from .files import check_targets     # every file of the run checked before the first is written
        check_targets([Path(f"{stem}{e}") for e in [f".{f}" for f in args.format or DEFAULT_FORMATS] + (
            [] if args.no_plot else [".png", "_spectra.png"]) + ["_summary.json"]])
        t0 = time.perf_counter()
        files = res.write(stem, args.format or DEFAULT_FORMATS)
        phases["write"] = time.perf_counter() - t0
        if not args.no_plot and len(res.t) > 1:
            t0 = time.perf_counter()
            files.append(res.plot(f"{stem}.png"))
            if args.plot_spectra or args.sea in ("jonswap", "spectrum", "elev"):
                try:
                    files.append(res.plot_spectra(f"{stem}_spectra.png"))
                except InputError as exc:     # a run too short for them: the rest is written
                    import warnings
                    warnings.warn(f"no spectra plot: {exc}")
            phases["plot"] = time.perf_counter() - t0
        files.append(atomic_write(Path(f"{stem}_summary.json"), (json.dumps(s, indent=1) + "\n").encode()))
        s["files"] = [str(f) for f in files]
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        if "warning" in s:
            _say(f"no statistics: {s['warning']}; run longer than the cut ({s['t_cut_s']:g} s: the later of 100 s and "
                 "the wave ramp; a shorter --ramp moves it)")
        else:
            from . import tables
            _print(tables.run_summary(s, res))
        print("wrote " + ", ".join(s["files"]) if files else "wrote nothing (give --out DIR for the .out, .csv, plots "
              "and the summary JSON)")
        print("phases: " + ", ".join(f"{k} {v:.2f} s" for k, v in phases.items()))
    if not res.ok:
        print(f"tlpgen: run stopped: {res.message}" + (" (what it had is written)" if files else ""), file=sys.stderr)
        return EXIT_RUN_STOPPED
    return EXIT_OK


def cmd_spectral(args):
    from . import resolve, tables
    from .spectral import COMPARE_DURATION, MAX_N, MIN_COMPARE_DURATION, MIN_N, N, compare
    _require("--duration", args.duration, COMPARE_DURATION, lambda v: v == 0 or v >= MIN_COMPARE_DURATION)
    n = N if args.n is None else args.n
    _require("--n", n, f"an integer from {MIN_N} to {MAX_N} (frequencies)", lambda v: MIN_N <= v <= MAX_N)
    if n >= 10 * N:     # the answer's time and memory grow with the frequencies (1e5: tens of s, about a GB)
        print(f"tlpgen: spectral: --n {n}, {n / N:.0f} times the default's frequencies: the answer takes as many "
              "times the time and memory (Ctrl-C stops it)", file=sys.stderr, flush=True)
    unused = [f for f in resolve.sea_flags_given(args) if f in ("--seed", "--nd-amp", "--wave-tmax", "--wave-dt")]
    if args.duration == 0 and unused:
        raise InputError(f"{', '.join(unused)}: of the seeded time-domain run, which --duration 0 leaves out")
    platform = resolve.platform(args.model)
    sea = resolve.sea_from_flags(args, "jonswap")
    options = resolve.options_from_flags(args)
    c = compare(platform, sea, duration=args.duration, drag=not args.no_drag, options=options, n=n)
    lin = c["linear"]
    out = {"platform": platform.name, "sea": sea.describe(), "wave_band_rad_s": list(c["band"]),
           "frequencies": len(lin["omega"]), "grid_error": lin["grid_error"],
           "drag_iterations": lin["iterations"], "sigma_eta_linear_m": lin["sigma_eta"],
           "duration_s": args.duration, "seed": list(sea.seed)}
    for key in ("sigma_linear", "sigma_linear_band", "sigma_time", "sigma_time_band"):
        if key in c:
            out[key] = {f"{n}_{u}": float(v) for (n, u, _), v in zip(tables.DOF_UNITS, c[key])}
    if "sigma_time" in c:
        out.update(sigma_eta_time_m=c["sigma_eta_time"], t_cut_s=c["t_cut"])
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        _print(tables.spectral(out, c))
    return EXIT_OK


def cmd_sweep(args):
    from . import tables
    from .sweeps import sweep
    _require("--workers", args.workers, "an integer from 1 to 1024", lambda v: 1 <= v <= 1024)
    res = sweep(args.file, out=args.out, workers=args.workers, dask=args.dask, force=args.force)
    _print(tables.sweep(res))
    # an infeasible design is an answer (its row says why), not a case that failed
    return EXIT_OK if all(r["status"] in ("ok", "infeasible") for r in res["rows"]) else EXIT_FAILED_CASES


def cmd_design_check(args):
    from . import tables
    from .verdict import check, report
    from .files import FigureProcess, remove_named
    if Path(args.dir).is_dir():
        remove_named(args.dir, report.VERDICT_FILES)      # a check that is refused leaves no verdict of before
    try:
        with FigureProcess() as drawing:               # matplotlib imported beside the check
            verdict = check.check(args.dir)
            files = report.write(verdict, args.dir, drawing)
    except BaseException:                              # interrupted: no figures left without their verdict
        if Path(args.dir).is_dir():
            remove_named(args.dir, report.VERDICT_FILES)
        raise
    if args.json:
        print(report.as_json(verdict))
    else:
        _print(tables.design_check(verdict) + ["wrote " + ", ".join(str(p) for p in files)])
    return EXIT_OK if verdict["passed"] else EXIT_DESIGN_FAILS


def cmd_optimize(args):
    from .files import output_dir
    from .optimizer import check_gradients, load, optimize
    from .optimizer import report
    from .optimizer.solve import GRADIENT_TOL, TIME_GRADIENT_TOL
    from .optimizer.spec import describe
    from .optimizer.verify import check_optimum
    _require("--workers", args.workers, "an integer from 1 to 1024", lambda v: 1 <= v <= 1024)
    given = [f for f, v in (("--resume", args.resume), ("--no-check", args.no_check), ("--out", args.out is not None))
             if v]
    if args.check_gradients and given:
        raise InputError(f"--check-gradients: only compares the gradients at the start (it optimises nothing, writes "
                         f"nothing): leave {' and '.join(given)} out")
    spec = load(args.file)
    if args.check_gradients:
        g = check_gradients(spec)

        def line(path, err, tol=GRADIENT_TOL, note="", referenced=True):
            verdict = "" if err <= tol else f": FAILS (more than {tol:g})" if referenced else ": NOT CHECKED"
            return (f"gradient check ({path}): max relative error {err:.2e} over "
                    f"{counted(g['variables'], 'design variable')}{verdict}" + (f" ({note})" if note else ""))
        _print([line("at rest: equilibrium, tensions, natural periods", g["at_rest"], note=g["at_rest_note"],
                     referenced=g["at_rest_referenced"]),
                line("frequency domain: the sea's sigmas and tensions", g["spectral"], note=g["spectral_note"],
                     referenced=g["spectral_referenced"])
                if g["spectral"] is not None
                else "gradient check (frequency domain): not available (no design sea state: give sea: in the file)",
                line("time domain: a run's means, sigmas, peaks, KS tension minimum", g["time_domain"], TIME_GRADIENT_TOL,
                     g["time_domain_note"], g["time_domain_referenced"]) if g["time_domain"] is not None
                else f"gradient check (time domain): not available ({g['time_domain_note']})"])
        checked = [(g["at_rest"], GRADIENT_TOL), (g["spectral"], GRADIENT_TOL), (g["time_domain"], TIME_GRADIENT_TOL)]
        passed = all(err <= tol for err, tol in checked if err is not None)     # NaN passes nothing
        return EXIT_OK if passed else EXIT_FAILED_CASES
    from .optimizer.log import Log, read
    out = output_dir(args.out if args.out is not None else Path("out") / "optimize" / spec["name"])
    resumed = read(out, spec) if args.resume else []
    print(f"optimising {spec['name']}: {describe(spec['objective'])[0]} of {spec['platform'].name} over "
          f"{', '.join(spec['fields'])} (SLSQP, exact gradients at rest"
          f"{'' if spec['sea'] is None else ' and in ' + spec['sea'].describe()})"
          + (f", resumed from iteration {len(resumed) - 1} of {out / 'optimize_log.jsonl'}" if resumed else ""), flush=True)
    result = optimize(spec, progress=lambda line: print(line, flush=True), log=Log(out, spec, resumed),
                      resumed=resumed)
    verdict = None
    run_check = spec["check"] is not None and result["converged"] and not args.no_check
    skipped = "" if spec["check"] is None else "its check was left out (--no-check)" if args.no_check else \
        "the optimisation did not converge" if not result["converged"] else \
        "its check was refused or did not finish (the command said why)"
    s = report.summary(spec, result, None, skipped)
    files = report.write(s, out)                      # the optimum kept, whatever its check does
    if run_check:
        print(f"the optimum in the time domain: {spec['check']} into {out / 'check'}", flush=True)
        verdict, _ = check_optimum(spec, result["x"], out, workers=args.workers)
        s = report.summary(spec, result, verdict)
        files = report.write(s, out)
    _print(report.markdown(s).splitlines()[2:])
    print("wrote " + ", ".join(str(p) for p in files))
    if not result["converged"]:
        return EXIT_FAILED_CASES
    return EXIT_OK if verdict is None or verdict["passed"] else EXIT_DESIGN_FAILS


def cmd_sweep_report(args):
    from .sweeps import report
    print("wrote " + ", ".join(str(p) for p in report(args.dir)))
    return EXIT_OK


def cmd_eigen(args):
    from . import resolve, tables
    from .linear import EQUILIBRIUM_TOL, eigen_analysis
    from .options import STATE_SCALE
    from .params import load_case
    options = resolve.options_from_flags(args)
    out = eigen_analysis(resolve.platform(args.model), load_case(args.load_case) if args.load_case is not None else None,
                         options)
    if args.json:
        print(json.dumps(out, indent=1))
        return EXIT_OK
    # a position below the equilibrium's Newton tolerance is rounding: shown as 0
    eq = [v if abs(v) >= EQUILIBRIUM_TOL * s else 0.0 for v, s in zip(out["equilibrium"], STATE_SCALE)]
    _print(tables.eigen(out, eq))
    return EXIT_OK


def cmd_rao(args):
    from . import rao, resolve, tables
    from .rao import MIN_AMPLITUDE
    from .files import safe_name
    _require("--n", args.n, "an integer from 2 to 2000 (frequencies)", lambda v: 2 <= v <= 2000)
    if args.linear_only and args.amplitude is not None:
        raise InputError("--amplitude: the wave amplitude of the time-domain runs, which --linear-only skips")
    _require("--amplitude", args.amplitude, ">= 0.001 m (below, the response is lost in the integrator's tolerance) "
             "and <= 10 m (above, the response is not an RAO's)", lambda v: 1e-3 <= v <= 10)
    _require("--drag-amplitude", args.drag_amplitude, f"from {MIN_AMPLITUDE:g} to 10 m", lambda v: MIN_AMPLITUDE <= v <= 10)
    out = _out(args)
    platform = resolve.platform(args.model)
    opts = resolve.options_from_flags(args)
    table = rao.rao_table(platform, n=args.n, amplitude=args.amplitude if args.amplitude is not None else RAO_AMPLITUDE,
                          time_domain=not args.linear_only, progress=True, drag_amplitude=args.drag_amplitude,
                          options=opts)
    name = safe_name(platform.name)
    csv = rao.write_csv(table, out / f"rao_{name}.csv")
    dense = rao.write_csv(table, out / f"rao_{name}_dense.csv", dense=True)
    png = rao.plot(table, out / f"rao_{name}.png", f"{platform.name}: RAOs per m of wave amplitude")
    _print(tables.rao(table))
    if opts.layer == "C" and opts.hydro_model == "potential" and args.drag_amplitude is None:
        given = opts.damping_zeta is not None or opts.rayleigh_alpha is not None or opts.rayleigh_beta is not None
        print("note: these linear RAOs of layer C with potential flow carry the radiation damping "
              + ("and the Rayleigh damping given (no viscous drag)" if given else
                 "alone (no viscous drag; Rayleigh's is 0 with potential flow)") +
              ": at the surge and heave resonances they are what a lightly damped mode gives; --drag-amplitude "
              "linearises the drag there (in the CSV beside them), and the time-domain RAOs are the nonlinear model's")
    print(f"wrote {csv}, {dense} (the linear RAOs on {len(table['dense_omega'])} frequencies), {png}")
    return EXIT_OK


def cmd_hydro(args):
    from . import resolve, tables
    from .compiled import mesh_for
    from .hydro import store
    platform = resolve.platform(args.model)
    if args.solve and platform.hydro.wamit:
        raise InputError(f"--solve: {platform.name}'s coefficients are its WAMIT files ({platform.hydro.wamit}); "
                         "remove hydro.wamit from the platform file to solve its hull")
    runs_mesh = "default" if platform.hydro.wamit else mesh_for(platform)
    mesh = args.mesh or runs_mesh
    if args.solve:
        from .hydro.bem import solve
        raw = store.save_cached(platform, mesh, solve(platform, mesh, progress=True))
        coefficients = raw.about(platform.derived.z_G)       # what was solved now, not a shipped set
        raw.check(platform)
    else:
        coefficients = store.coefficients(platform, mesh, progress=True)
    if not platform.hydro.wamit and mesh != runs_mesh:
        print(f"note: runs of {platform.name} use its {runs_mesh} mesh's coefficients "
              f"(tlpgen.compiled.mesh_for); the {mesh} mesh's are for comparison")
    out = _out(args)
    from .hydro.report import report
    lines, files = report(platform, coefficients, out)
    _print(lines)
    if files:
        print("wrote " + ", ".join(map(str, files)))
    return EXIT_OK


def cmd_paper(args):
    from .studies import paper
    _require("--workers", args.workers, "an integer from 1 to 1024", lambda v: 1 <= v <= 1024)
    _require("--duration", args.duration, ">= 300 s (the statistics start at 100 s or after the ramp, and need a "
             "window of wave periods after it)", lambda v: v >= 300)
    paper.main(str(_out(args)), workers=args.workers, duration=args.duration)
    return EXIT_OK


def cmd_wind(args):
    from .params import load_case
    from .studies import wind_series
    V = args.speed if args.speed is not None else load_case(3).wind_speed
    _require("--speed", V, ">= 0.1 and <= 80 m/s", lambda v: 0.1 <= v <= 80)
    _require("--intensity", args.intensity, ">= 0 and < 1", lambda v: 0 <= v < 1)
    _require("--duration", args.duration, ">= 10 s", lambda v: v >= 10)
    check_seed("--seed", args.seed)
    mean, std, files = wind_series.main(_out(args), V, args.intensity, args.duration, args.seed)
    print(f"mean {mean:.3f} m/s, std {std:.3f} m/s (target {args.intensity * V:.3f}); wrote "
          + ", ".join(map(str, files)))
    return EXIT_OK


def cmd_scale(args):
    from .scaling import LAMBDA_MAX
    from .studies.model_tests import print_table7
    _require("--lambda", args.lam, f"> 1 and <= {LAMBDA_MAX:g} (prototype over model)", lambda v: 1 < v <= LAMBDA_MAX)
    print_table7(args.lam)
    return EXIT_OK


def cmd_model_tests(args):
    from .studies import model_tests
    _require("--workers", args.workers, "an integer from 1 to 1024", lambda v: 1 <= v <= 1024)
    _require("--duration", args.duration, ">= 300 s (the statistics start after the wave ramp, about 110 s, and "
             "need a window of wave periods after it)", lambda v: v >= 300)
    model_tests.main(str(_out(args)), workers=args.workers, duration=args.duration)
    return EXIT_OK


DEFAULT_FORMATS = ("out", "csv")   # sim's time-history files when --format is not given
RAO_AMPLITUDE = 0.05               # m, rao's time-domain wave amplitude when --amplitude is not given
MODEL_HELP = "1, 2, 3 (the paper's models), a preset (model1-3, mit_nrel_tlp) or a platform YAML file (default 1)"


class _Parser(argparse.ArgumentParser):
    """argparse's parser whose usage errors quote a long value cut short, as InputError's messages
    (tlpgen.errors.MESSAGE_MAX; its subcommands' parsers are of this class too)."""

    def error(self, message):
        from .errors import MESSAGE_MAX
        if len(message) > MESSAGE_MAX:
            message = message[:MESSAGE_MAX - 200] + " ... " + message[-195:]
        super().error(message)


def parser():
    """The command line's parser: every command and its flags (the settings' from their schema)."""
    from . import resolve
    from .writers import FORMATS
    ap = _Parser(prog="tlpgen", description="TLP floating wind turbine dynamics (Ebrahimi et al. 2014)")
    sub = ap.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("sim", help="simulate a platform under a load case or a sea state")
    sim.add_argument("--model", default="1", help=MODEL_HELP)
    sim.add_argument("--load-case", type=int, default=2, help="1, 2 or 3 (Table 1; default 2)")
    sim.add_argument("--heading", type=float, default=None, help="wave heading to the forward leg, deg")
    sim.add_argument("--wind-file", default=None, help="CSV of time (s) and hub wind speed (m/s) instead of "
                                                       "the Kaimal turbulence (the load case's mean is replaced)")
    sim.add_argument("--sea", default=None, choices=resolve.SEA_KINDS,
                     help="a sea state instead of the load case's regular wave (SeaState's WaveMod 0, 1, 2, 4, 5); "
                          "spectrum and elev take a FILE")
    sim.add_argument("sea_file", nargs="?", default=None, help="the spectrum (omega rad/s, S m^2 s/rad) or .Elev "
                                                              "(time s, elevation m) file of --sea spectrum / elev")
    resolve.add_sea_flags(sim)
    resolve.add_setting_flags(sim)
    sim.add_argument("--plot-spectra", action="store_true", help="also a PNG of the Welch spectra (irregular seas: always)")
    sim.add_argument("--format", nargs="+", default=None, choices=FORMATS,
                     help="time-history files written into --out: OpenFAST's text .out, its binary .outb, CSV "
                          "(default: out csv)")
    sim.add_argument("--no-plot", action="store_true", help="no PNG (with --out)")
    sim.add_argument("--out", default=None, help="folder for the .out, .csv, .png and the summary JSON (without it "
                                                 "nothing is written)")
    sim.add_argument("--json", action="store_true", help="print the summary as JSON (it is also written with --out)")
    sim.set_defaults(func=cmd_sim)
    pap = sub.add_parser("paper", help="the paper's nine cases and REPORT.md against Tables 4-6")
    pap.add_argument("--out", default="out/paper")
    pap.add_argument("--workers", type=int, default=2, help="parallel runs (threads)")
    pap.add_argument("--duration", type=float, default=1200.0, help="s of every run (default 1200)")
    pap.set_defaults(func=cmd_paper)
    wnd = sub.add_parser("wind", help="a turbulent hub-height wind series (Kaimal) and its spectrum plot")
    wnd.add_argument("--speed", type=float, default=None, help="mean at hub height, m/s (default 23)")
    wnd.add_argument("--intensity", type=float, default=0.12)
    wnd.add_argument("--duration", type=float, default=3600.0)
    wnd.add_argument("--seed", type=int, default=1)
    wnd.add_argument("--out", default="out/wind")
    wnd.set_defaults(func=cmd_wind)
    scl = sub.add_parser("scale", help="Table 7: the Froude-scaled model against the paper's model column")
    scl.add_argument("--lambda", dest="lam", type=float, default=135.0, help="length ratio prototype/model")
    scl.set_defaults(func=cmd_scale)
    mts = sub.add_parser("model-tests", help="MODEL_TESTS.md: Tables 7, 9, 10 against the model")
    mts.add_argument("--out", default="out/model_tests")
    mts.add_argument("--workers", type=int, default=2)
    mts.add_argument("--duration", type=float, default=800.0, help="s of every run, prototype scale (default 800)")
    mts.set_defaults(func=cmd_model_tests)
    spc = sub.add_parser("spectral", help="linear frequency-domain sigma for a JONSWAP sea, beside a seeded run's")
    spc.add_argument("--model", default="1", help=MODEL_HELP)
    resolve.add_sea_flags(spc)
    spc.add_argument("--duration", type=float, default=3600.0, help="s of the seeded time-domain run (0: none; "
                                                                    "default 3600)")
    spc.add_argument("--no-drag", action="store_true", help="linear RAOs without the linearised drag")
    spc.add_argument("--n", type=int, default=None, help="frequencies of the linear answer's grid over the cut-offs "
                                                         "(refined at the natural ones; default 400, tlpgen.spectral.N)")
    resolve.add_option_flags(spc)
    spc.add_argument("--json", action="store_true")
    spc.set_defaults(func=cmd_spectral)
    swp = sub.add_parser("sweep", help="run a sweep of cases (a YAML file) into a table of results, resumable")
    swp.add_argument("file", help="the sweep file (YAML; see tlpgen/examples/sweep.yaml)")
    swp.add_argument("--out", default=None, help="folder for the results (default out/sweeps/<name>)")
    swp.add_argument("--workers", type=int, default=None, help="parallel cases (default: the CPUs)")
    swp.add_argument("--dask", default=None, metavar="ADDRESS|local",
                     help="run on a Dask scheduler at ADDRESS, or 'local' for a LocalCluster (the dask extra)")
    swp.add_argument("--force", action="store_true", help="replace the results of another sweep in --out")
    swp.set_defaults(func=cmd_sweep)
    srp = sub.add_parser("sweep-report", help="REPORT.md and plots of a sweep's results")
    srp.add_argument("dir", help="the sweep's output folder")
    srp.set_defaults(func=cmd_sweep_report)
    dck = sub.add_parser("design-check", help="the design verdict on a finished sweep: every criterion per DLC, "
                         "DESIGN_CHECK.md, JSON and plots; exit 0 if every design passes every criterion, 4 if one "
                         "fails or could not be assessed (INCOMPLETE)")
    dck.add_argument("dir", help="the sweep's output folder")
    dck.add_argument("--json", action="store_true", help="print the verdict as JSON")
    dck.set_defaults(func=cmd_design_check)
    opt = sub.add_parser("optimize", help="size a platform by SLSQP with exact gradients (at rest; in the design sea "
                         "state by the spectral answer), then judge the "
                         "optimum in the time domain (the file's check sweep); exit 0 converged and passed, 1 not "
                         "converged, 4 the check is not a pass")
    opt.add_argument("file", help="the optimisation file (YAML; see tlpgen/examples/optimize_model1.yaml)")
    opt.add_argument("--out", default=None, help="folder for the report (default out/optimize/<name>)")
    opt.add_argument("--check-gradients", action="store_true",
                     help="only compare the gradients at the start with central differences, and print it")
    opt.add_argument("--no-check", action="store_true", help="leave the time-domain check out")
    opt.add_argument("--resume", action="store_true", help="go on from the last iteration of the optimisation "
                     "logged in the folder (optimize_log.jsonl; the same file's, else refused)")
    opt.add_argument("--workers", type=int, default=None, help="parallel cases of the check sweep (default: the CPUs)")
    opt.set_defaults(func=cmd_optimize)
    eig = sub.add_parser("eigen", help="natural periods, mode shapes and damping from the linearised model")
    eig.add_argument("--model", default="1", help=MODEL_HELP)
    eig.add_argument("--load-case", type=int, default=None, help="linearise under this case's mean wind (1, 2 or 3)")
    eig.add_argument("--json", action="store_true")
    resolve.add_option_flags(eig)
    eig.set_defaults(func=cmd_eigen)
    ra = sub.add_parser("rao", help="linear and time-domain RAOs over the paper's Figure 8 range")
    ra.add_argument("--model", default="1", help=MODEL_HELP)
    ra.add_argument("--n", type=int, default=30, help="wave frequencies (plus the natural ones; default 30)")
    ra.add_argument("--amplitude", type=float, default=None, help=f"wave amplitude of the time-domain runs, m "
                                                                  f"(default {RAO_AMPLITUDE:g})")
    ra.add_argument("--linear-only", action="store_true", help="skip the time-domain runs")
    ra.add_argument("--drag-amplitude", type=float, default=None,
                    help="also RAOs with the drag linearised about this wave amplitude, m (harmonic balance)")
    ra.add_argument("--out", default="out/rao", help="folder for the CSV and PNG (default out/rao)")
    resolve.add_option_flags(ra)
    ra.set_defaults(func=cmd_rao)
    hyd = sub.add_parser("hydro", help="the hull's potential-flow coefficients (BEM or WAMIT), at the natural "
                                       "frequencies and against omega, and the radiation memory's fit")
    hyd.add_argument("--model", default="1", help=MODEL_HELP)
    hyd.add_argument("--mesh", default=None, choices=("coarse", "default", "fine"),
                     help="the BEM mesh (default: the one runs use, tlpgen.compiled.mesh_for: 'default', 4608 "
                          "panels, or 'fine' where that does not resolve the pitch resonance)")
    hyd.add_argument("--solve", action="store_true", help="solve the hull with Capytaine even if coefficients exist "
                                                          "(the bem extra), into the cache")
    hyd.add_argument("--out", default=None, help="folder for the plot against omega and WAMIT files of the "
                                                 "coefficients (.1, .3, .hst, about the still-water origin; surge, "
                                                 "heave and pitch only, the model's DOF)")
    hyd.set_defaults(func=cmd_hydro)
    return ap


def _terminate(signum, frame):
    """SIGTERM as Ctrl-C: the running integration stops at its next step, the files being
    written are left whole or not at all (their temporaries removed). A second one while that
    happens is ignored (:func:`_settle`)."""
    _settle()
    raise KeyboardInterrupt


def _settle():
    """Interrupts ignored from now on: the process is winding down after the first one."""
    import signal
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)


# SeaState's names (a sweep file's, tlpgen.sea.from_hydrodyn) and the sea flags that give them
SEA_NAME_FLAGS = {"WaveHs": "--hs", "WaveTp": "--tp", "WavePkShp": "--gamma", "WaveSeed": "--seed",
                  "WvLowCOff": "--low-cutoff", "WvHiCOff": "--high-cutoff", "WaveTMax": "--wave-tmax",
                  "WaveDT": "--wave-dt", "WaveNDAmp": "--nd-amp"}
CASE_FLAGS = {"load_case.heading": "--heading", "load_case.wind_speed": "its mean speed",
              "load_case.turbulence_intensity": "its turbulence intensity", "load_case.wave_height": "the wave height",
              "load_case.wave_period": "the wave period"}
# a load case's fields as a sweep file names them (tlpgen.sweeps.spec: CASE_KEYS, SeaState's names)
CASE_KEYS = {"load_case.wave_height": "sea.WaveHs", "load_case.wave_period": "sea.WaveTp",
             "load_case.heading": "heading", "load_case.wind_speed": "wind_speed",
             "load_case.turbulence_intensity": "turbulence_intensity", "load_case.roughness": "roughness",
             "load_case.seed": "seed"}


def in_words(message: str, sweep: bool = False) -> str:
    """A message in the words of where the user gave the value. A setting named as the Python
    API names it (``dt = 0.5``, ``kinematics = 'grid'``, ``force=True``) becomes its flag
    (``--dt 0.5``, ``--kinematics grid``, ``--force``; at the start, the field refused: ``--dt =
    0.5``) and a sea field its flag (``JONSWAP.hs (WaveHs) = 2`` is ``--hs (WaveHs) = 2``); in a
    sweep (``sweep``) the setting becomes the file's key (``run.force = true``), and SeaState's
    names are the file's own."""
    import re
    from .options import names
    from .schema import flag_name
    pattern = re.compile(r"(?<![\w.\-])(" + "|".join(sorted(names(), key=len, reverse=True))
                         + r")\s?=\s?('[^']*'|\S+?)(?=[:;,)\s]|$)")

    def setting(m):
        value = m.group(2).strip("'")
        if sweep:
            return f"run.{m.group(1)} = " + {"True": "true", "False": "false"}.get(value, value)
        sep = " = " if m.start() == 0 else " "      # the field a message is about: "--dt = 5 s: must be ..."
        return flag_name(m.group(1)) + ("" if value == "True" else f"{sep}false" if value == "False" else f"{sep}{value}")
    message = pattern.sub(setting, message)
    if sweep:
        for name, key in CASE_KEYS.items():
            message = message.replace(name, key)
        return message
    message = re.sub(r"\b(?:JONSWAP|Regular|spectrum)\.\w+ \((\w+)\)",
                     lambda m: f"{SEA_NAME_FLAGS.get(m.group(1), m.group(1))} ({m.group(1)})", message)
    message = re.sub(r"(?<!\w)(" + "|".join(SEA_NAME_FLAGS) + r")\b(?! \(--|\)| [-\d.])",
                     lambda m: f"{m.group(1)} ({SEA_NAME_FLAGS[m.group(1)]})", message)
    for name, flag in CASE_FLAGS.items():
        message = message.replace(name, flag)
    return message


def _say(message: str):
    """One line on stderr; a closed or full stderr is not an error of its own."""
    try:
        print(f"tlpgen: {message}", file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _drop_stdout():
    """What is left in stdout's buffer dropped (its reader gone, its disk full), so that the
    interpreter's exit does not fail on it again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, AttributeError, ValueError):
        pass


def main(argv=None):
    import signal
    handlers = {}
    if threading.current_thread() is threading.main_thread():     # first: an interrupt may come at once
        handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
        signal.signal(signal.SIGTERM, _terminate)
    import warnings
    formatwarning, showwarning = warnings.formatwarning, warnings.showwarning
    try:
        try:
            args = parser().parse_args(argv)
        except KeyboardInterrupt:      # while the parser is built or reads the command line
            _settle()
            _say("interrupted")
            return EXIT_INTERRUPTED
        return _run(args)
    finally:
        warnings.formatwarning, warnings.showwarning = formatwarning, showwarning   # as they were (main from Python)
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def _once(show):
    """warnings.showwarning that shows each message once per command (two callers may check the
    same input: the spectral answer's sea and its seeded run's)."""
    shown, lock = set(), threading.Lock()

    def show_once(message, *rest, **kw):
        with lock:
            if str(message) in shown:
                return
            shown.add(str(message))
        show(message, *rest, **kw)
    return show_once


def _run(args):
    """The command of ``args``, its errors each one line on stderr and an exit code."""
    import warnings
    sweep = args.command in ("sweep", "optimize")     # messages in a file's words: its keys, SeaState's names
    warnings.formatwarning = lambda message, category, *rest: f"tlpgen: warning: {in_words(str(message), sweep)}\n"
    warnings.showwarning = _once(warnings.showwarning)
    if sys.stdout is None:           # `tlpgen ... >&-`
        sys.stdout = open(os.devnull, "w")
        _say("warning: standard output is closed: what the command prints is dropped (its files are written)")
    try:
        code = args.func(args)
        sys.stdout.flush()
        return code
    except (InputError, BuildError) as exc:
        _say(in_words(str(exc), sweep))
        return EXIT_INPUT
    except SimulationError as exc:   # a run the command needed stopped (a runaway in rao's time domain, ...)
        _say(f"run stopped: {in_words(str(exc), sweep)}")
        return EXIT_RUN_STOPPED
    except KeyboardInterrupt:
        _settle()
        _say("interrupted (the files written so far are whole; none is half-written)")
        return EXIT_INTERRUPTED
    except BrokenPipeError:          # `tlpgen sim --json | head`: the reader has gone, so go quietly
        _drop_stdout()
        return EXIT_OK
    except OSError as exc:           # the system's: a full disk, a read-only folder, a full or closed stdout
        if exc.errno == errno.ENAMETOOLONG:          # a name the user gave: bad input, not the system's
            _say(f"{shown(exc.filename)}: {exc.strerror} (a file or folder name the system cannot take; a shorter one)")
            return EXIT_INPUT
        if getattr(exc, "filename", None):
            _say(f"{exc.filename}: {exc.strerror or exc}")
        else:
            _drop_stdout()
            _say(f"the system refused: {exc.strerror or exc} (writing the output, or a file)")
        return EXIT_SYSTEM
    except MemoryError:
        _say("out of memory: the job needs more than the machine has (a shorter run or a larger dt needs less)")
        return EXIT_SYSTEM
    except Exception as exc:         # a bug: one line that says so, and how to report it
        import traceback
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        _say(f"internal error {type(exc).__name__}: {exc} (at {Path(frame.filename).name}:{frame.lineno}); "
             "please report it with the command line")
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
