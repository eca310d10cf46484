"""Command line: `tlpgen sim --model 1 --load-case 2 [--duration S] [--dt S] [--out DIR] [--json]`."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import BuildError, InputError


def _platform(spec):
    from .params import Platform
    if spec in ("1", "2", "3"):
        return Platform.preset(f"model{spec}")
    if spec.endswith((".yaml", ".yml")):
        return Platform.from_yaml(spec)
    return Platform.preset(spec)


def _print_summary(s, res):
    print(f"{res.platform.name}, load case {res.case.number}: {res.method}, {len(res.t)} rows, "
          f"{res.stats['n_rhs']} right-hand sides, {res.wall_time:.3f} s wall; statistics from t = {s['t_cut_s']:g} s")
    print(f"{'':8}{'max':>11}{'min':>11}{'mean':>11}{'std':>11}{'amplitude':>11}{'peak':>11}{'harmonic':>11}")
    for name, unit in (("surge", "m"), ("heave", "m"), ("pitch", "rad")):
        d = s[name]
        print(f"{name + ' ' + unit:8}" + "".join(f"{d[k]:11.4g}" for k in
                                                  ("max", "min", "mean", "std", "amplitude", "peak", "harmonic")))
    print(f"max horizontal acceleration: {s['max_horizontal_acceleration']:.4g} m/s^2 at G, "
          f"{s['max_horizontal_acceleration_nacelle']:.4g} m/s^2 at the nacelle")
    ten = s["tension"]
    print(f"tether tension: max {ten['max'] / 1e3:.1f} kN, min {ten['min'] / 1e3:.1f} kN, "
          f"{ten['slack_count']} slack samples (tension <= 0; first at "
          + (f"t = {ten['slack_events'][0]['t_s']:g} s, tether {ten['slack_events'][0]['tether']})" if ten['slack_count'] else "none)"))


def cmd_sim(args):
    from .params import load_case
    from .sim import simulate
    platform, case = _platform(args.model), load_case(args.load_case)
    if args.heading is not None:
        case = case.replace(heading=args.heading)
    res = simulate(platform, case, duration=args.duration, dt=args.dt, method=args.method,
                   ramp=args.ramp, backend=args.backend)
    s = res.summary()
    s["wall_time_s"] = res.wall_time
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        stem = f"{platform.name}_lc{case.number}"
        files = [res.write_out(out / f"{stem}.out"), res.write_csv(out / f"{stem}.csv"), res.plot(out / f"{stem}.png")]
        (out / f"{stem}_summary.json").write_text(json.dumps(s, indent=1) + "\n")
        s["files"] = [str(f) for f in files]
    if args.json:
        print(json.dumps(s, indent=1))
    else:
        _print_summary(s, res)
        if args.out:
            print("wrote " + ", ".join(s["files"]))
    if not res.ok:
        print(f"tlpgen: run stopped: {res.message}", file=sys.stderr)
        return 3
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tlpgen", description="TLP floating wind turbine dynamics (Ebrahimi et al. 2014)")
    sub = ap.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("sim", help="simulate a platform under a load case")
    sim.add_argument("--model", default="1", help="1, 2, 3, a preset name, or a platform YAML file (default 1)")
    sim.add_argument("--load-case", type=int, default=2, help="1, 2 or 3 (Table 1; default 2)")
    sim.add_argument("--duration", type=float, default=1000.0, help="s (default 1000)")
    sim.add_argument("--dt", type=float, default=0.05, help="output step, s (default 0.05)")
    sim.add_argument("--method", default="dopri5", choices=["dopri5", "rk4"])
    sim.add_argument("--ramp", type=float, default=None, help="wave start-up ramp, s (default: 2 x the longest "
                                                              "natural period; 0 = sudden start)")
    sim.add_argument("--heading", type=float, default=None, help="wave heading to the forward leg, deg")
    sim.add_argument("--backend", default="sympy", choices=["sympy", "casadi"])
    sim.add_argument("--out", default=None, help="folder for .out, .csv, .png and the summary JSON")
    sim.add_argument("--json", action="store_true", help="print the summary as JSON")
    sim.set_defaults(func=cmd_sim)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (InputError, BuildError) as exc:
        print(f"tlpgen: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
