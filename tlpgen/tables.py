"""Text tables for the terminal, one function per command's answer: a run's summary, the linear
frequency-domain answer beside a run's, the natural periods, the RAOs, a sweep's outcome. Angles
in degrees (tlpgen.display), every column with its unit."""
from __future__ import annotations

import numpy as np

from .display import counted, shown

DOF_UNITS = (("surge", "m", "length"), ("heave", "m", "length"), ("pitch", "rad", "angle"))


def run_summary(s: dict, res) -> list:
    """The lines `tlpgen sim` prints for a run's summary (tlpgen.statistics.summary)."""
    lines = [f"{res.describe().split('; status')[0]}: {len(res.t)} rows, {res.stats['n_rhs']} right-hand sides, "
             f"{res.wall_time:.3f} s wall; statistics from t = {s['t_cut_s']:g} s"]
    kin = res.kinematics or {}
    if kin.get("mode") == "grid":
        lines.append(kin["description"])
    if res.hydro and "coefficients" in res.hydro:
        lines.append(f"potential flow: {res.hydro['coefficients']}; {res.hydro['radiation']}; excitation "
                     f"{res.hydro['excitation']}")
    if "wave_elevation" in s:
        e = s["wave_elevation"]
        tz = f"{e['tz']:.2f} s" if e["tz"] else "-"
        lines.append(f"wave elevation at x = 0: 4 sigma {e['significant']:.3f} m, zero-up-crossing period {tz}, "
                     f"max {e['max']:.3f} m, min {e['min']:.3f} m")
    lines.append(f"{'':10}{'max':>11}{'min':>11}{'mean':>11}{'std':>11}{'4 sigma':>11}{'Tz (s)':>9}{'peak':>11}"
                 f"{'harmonic':>11}")
    for name, unit, kind in DOF_UNITS:
        d = s[name]
        conv = lambda v: shown(kind, unit, v)[0] if v is not None else None
        shown_unit = shown(kind, unit, 0.0)[1]
        row = f"{name + ' ' + shown_unit:10}" + "".join(f"{conv(d[k]):11.4g}" for k in ("max", "min", "mean", "std",
                                                                                        "significant"))
        row += (f"{d['tz']:9.2f}" if d["tz"] else f"{'-':>9}") + f"{conv(d['peak']):11.4g}"
        row += f"{conv(d['harmonic']):11.4g}" if d["harmonic"] is not None else f"{'-':>11}"
        lines.append(row)
    if "tension" not in s:
        return lines + [s.get("channels", "")]
    lines.append(f"max horizontal acceleration: {s['max_horizontal_acceleration']:.4g} m/s^2 at G, "
                 f"{s['max_horizontal_acceleration_nacelle']:.4g} m/s^2 at the nacelle")
    ten = s["tension"]
    what = "pushing" if res.layer == "B" else "slack"
    line = f"tether tension (at the fairlead): max {ten['max'] / 1e3:.1f} kN, min {ten['min'] / 1e3:.1f} kN"
    if ten["slack_events_legs"]:
        first = ten["episodes"][0]
        snaps = [g["max_snap_N"] for g in ten["legs"] if g["max_snap_N"] is not None]
        line += (f"; {what}: {ten['slack_events_legs']} episodes over the legs ({ten['slack_events_tethers']} of tethers), "
                 f"at most {100 * ten['slack_fraction']:.1f} % of the time, the first at t = {first['start_s']:.2f} s on leg "
                 f"{first['leg']}" + (f", largest snap {max(snaps) / 1e3:.1f} kN" if snaps and res.layer == "C" else ""))
    else:
        line += f"; no tether {what}"
    lines.append(line)
    if "note" in ten:
        lines.append(f"note: {ten['note']}")
    return lines


def spectral(out: dict, c: dict) -> list:
    """The lines of `tlpgen spectral`: sigma per DOF, linear and time domain, over all frequencies
    and over the wave band (pitch in degrees)."""
    lin = c["linear"]
    td = "sigma_time" in c
    lo, hi = c["band"]
    how = (f"the drag linearised stochastically ({lin['iterations']} iterations)" if lin["drag"] else "no drag")
    lines = [f"{out['platform']}: {out['sea']}; linear frequency domain, {how}",
             f"{'':10}{'linear':>11}" + (f"{'time domain':>13}{'ratio':>8}" if td else "")
             + f"   | wave band {lo:.3f}-{hi:.3g} rad/s: {'linear':>9}" + (f"{'time domain':>13}{'ratio':>8}" if td else "")]
    eta_t = f"{c['sigma_eta_time']:13.4g}{c['sigma_eta_time'] / lin['sigma_eta']:8.3f}" if td else ""
    lines.append(f"{'eta m':10}{lin['sigma_eta']:11.4g}{eta_t}")
    for i, (name, unit, kind) in enumerate(DOF_UNITS):
        conv = lambda v: shown(kind, unit, v)[0]
        line = f"{name + ' ' + shown(kind, unit, 0.0)[1]:10}{conv(c['sigma_linear'][i]):11.4g}"
        if td:
            line += f"{conv(c['sigma_time'][i]):13.4g}{c['sigma_time'][i] / c['sigma_linear'][i]:8.3f}"
        line += f"   | {'':>31}{conv(c['sigma_linear_band'][i]):9.4g}"
        if td:
            line += f"{conv(c['sigma_time_band'][i]):13.4g}{c['sigma_time_band'][i] / c['sigma_linear_band'][i]:8.3f}"
        lines.append(line)
    if td:
        lines.append(f"time domain: a seeded run of {out['duration_s']:g} s (seed {' '.join(map(str, out['seed']))}), "
                     f"statistics from t = {c['t_cut']:g} s; sigma is the standard deviation (4 sigma: the significant "
                     "response)")
    return lines


def _no_minus_zero(ratio):
    """A damping ratio that rounds to -0.00 % (a BEM's noise at its band's edge) shown as 0."""
    return 0.0 if ratio is not None and -5e-5 < ratio < 0 else ratio


def eigen(out: dict, equilibrium_shown) -> list:
    """The lines of `tlpgen eigen`: per mode the undamped and damped periods, the damping ratio,
    layer C's period with Morison hydrodynamics (the strips' added mass; `--layer C` gives layer
    C's modes with its own, potential flow by default) and the mode shape in m, m and deg, 1 in its dominant DOF (1 deg of pitch
    for the pitch mode)."""
    eq = equilibrium_shown
    lines = [f"{out['platform']}: linearised at surge {eq[0]:.4g} m, heave {eq[1]:.4g} m, pitch {np.degrees(eq[2]):.4g} deg",
             f"{'mode':7}{'period (s)':>12}{'damped (s)':>12}{'damping':>10}{'C Morison (s)':>14}   "
             "shape (x1 m, x3 m, x5 deg)"]
    for m in out["modes"]:
        shown_shape = np.array([m["shape"][0], m["shape"][1], np.degrees(m["shape"][2])])
        shown_shape /= shown_shape[("surge", "heave", "pitch").index(m["name"])]
        shape = ", ".join(f"{v:.4g}" for v in shown_shape)
        num = lambda v, w, f, scale=1.0: f"{scale * v:{w}.{f}f}" if v is not None else f"{'-':>{w}}"
        lines.append(f"{m['name']:7}{num(m['period_s'], 12, 4)}{num(m['damped_period_s'], 12, 4)}"
                     f"{num(_no_minus_zero(m['damping_ratio']), 9, 2, 100) + '%' if m['damping_ratio'] is not None else num(None, 10, 0)}"
                     f"{num(m['period_s_layer_c'], 14, 4)}   ({shape})")
    over = [m["name"] for m in out["modes"] if m["damped_period_s"] is None]
    if over:
        lines.append(f"the {', '.join(over)} mode{'s are' if len(over) > 1 else ' is'} overdamped: no damped period "
                     "(it returns to rest without oscillating)")
    # below -1e-4 of critical: past the noise of a BEM's damping at its band's edge (heave's, -1e-6 there)
    unstable = [m["name"] for m in out["modes"] if m["damping_ratio"] is not None and m["damping_ratio"] < -1e-4]
    if unstable:
        lines.append(f"warning: the {', '.join(unstable)} mode{'s' if len(unstable) > 1 else ''} "
                     f"{'have' if len(unstable) > 1 else 'has'} negative damping: "
                     "the linearised platform is unstable there (check its tendons and damping)")
    if out.get("hydro") == "potential":
        lines.append(f"layer C with potential flow ({out['hydro_source']}): the periods where omega^2 (M + A(omega)) "
                     "meets K; the damping the radiation's there and Rayleigh's (no viscous drag: a linear answer); "
                     "the C Morison column, layer C's periods with the strips' hydrodynamics instead")
    d = out["jacobian_max_rel_diff"]
    lines.append(f"Jacobians (default {out['jacobian_default']}): SymPy vs CasADi {d['sympy_vs_casadi']:.2e}, "
                 f"SymPy vs finite differences {d['sympy_vs_fd']:.2e} (largest difference relative to its row)")
    return lines


def rao(table: dict) -> list:
    """The lines of `tlpgen rao`: the linear RAOs at the table's frequencies."""
    lines = [f"{'omega':>8}{'surge':>10}{'heave':>10}{'pitch':>10}{'tension':>10}   (linear; m/m, m/m, deg/m, kN/m)"]
    for i, w in enumerate(table["omega"]):
        H, T = table["linear"][i], table["linear_tension"][i]
        lines.append(f"{w:8.4f}{abs(H[0]):10.4g}{abs(H[1]):10.4g}{np.degrees(abs(H[2])):10.4g}{abs(T) / 1e3:10.4g}")
    return lines


def sweep(res: dict) -> list:
    """The lines of `tlpgen sweep`: how many cases ran, changed, finished before, failed."""
    rows = res["rows"]
    failed = [r for r in rows if r["status"] not in ("ok", "infeasible")]
    ok = [r for r in rows if r["status"] == "ok"]
    infeasible = [r for r in rows if r["status"] == "infeasible"]
    changed = (f" ({res['changed']} changed since the last run into this folder: a platform, a sea file, a run "
               "setting or the model)") if res["changed"] else ""
    lines = [f"{counted(len(rows), 'case')}: {res['ran']} run now{changed}, {res['skipped']} finished before; {len(ok)} ok, "
             f"{len(failed)} failed" + (f", {len(infeasible)} of infeasible designs" if infeasible else "")]
    seen = set()
    for r in infeasible:
        if r["message"] not in seen and len(seen) < 5:
            seen.add(r["message"])
            lines.append(f"infeasible: {r['message']}")
    if ok:
        slow = max(ok, key=lambda r: r["wall_time_s"])
        lines.append(f"slowest: case {slow['case']} ({slow['wall_time_s']:.2f} s); total wall of the cases "
                     f"{sum(r['wall_time_s'] for r in rows):.2f} s")
    lines += [f"failed: case {r['case']}: {r['message']}" for r in failed[:10]]
    return lines + ["wrote " + ", ".join(str(p) for p in res["tables"])]


def design_check(v: dict) -> list:
    """The lines of `tlpgen design-check`: the verdict, and per design its governing criterion and
    the criteria it could not be assessed on."""
    from .verdict.report import utilisation_text
    lines = [f"design check of {v['sweep']} ({counted(v['cases'], 'case')}): {v['verdict']}, "
             f"{sum(d['passed'] for d in v['designs'])} of {len(v['designs'])} designs pass"]
    for d in v["designs"]:
        if d.get("infeasible"):
            lines.append(f"  {d['design']}: infeasible: {d['infeasible']}")
            continue
        g = d.get("governing")
        why = "no criterion assessed" if g is None else (
            f"governing {g['criterion']} u = {utilisation_text(g)}"
            f"{' in DLC ' + g['dlc'] if g.get('dlc') not in (None, 'sweep') else ''} ({g['what']} {g['value']:.4g} {g['unit']}, limit "
            f"{'-' if g['limit'] is None else format(g['limit'], '.4g')})")
        extra = f"; {counted(len(d['problems']), 'case')} did not finish" if d["problems"] else ""
        extra += "".join(f"; not assessed: {item}" for item in d["not_assessed"])
        lines.append(f"  {d['design']}: {d['verdict']}: {why}{extra}")
    return lines
