"""`make paper`: the paper's nine cases (models 1-3 x load cases 1-3), our default start-up and
the paper's sudden start side by side, layer C beside B, the "as printed" readings one at a
time, and a report (REPORT.md) against Tables 4-6."""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..compiled import CompiledModel
from ..options import PRINTED_READINGS, ModelOptions
from ..params import Platform, load_case
from ..progress import Progress
from ..sim import simulate
from ..files import atomic_write, figure, save_figure

# Tables 4, 5, 6: [load case][model] = (surge m, heave m, pitch rad, max horizontal acceleration m/s^2)
PAPER = {
    1: {1: (1.17, 0.01, -0.005, 0.039), 2: (0.78, 0.18, -0.017, 0.018), 3: (0.90, 0.07, -0.009, 0.035)},
    2: {1: (3.20, 0.11, -0.016, 0.65), 2: (2.40, 0.81, -0.069, 0.41), 3: (2.90, 0.36, -0.029, 0.59)},
    3: {1: (3.04, 0.11, -0.015, 0.60), 2: (2.30, 0.81, -0.064, 0.39), 3: (2.82, 0.36, -0.025, 0.56)},
}
TABLE_OF_CASE = {1: 4, 2: 5, 3: 6}
QUANTITIES = (("surge", "m"), ("heave", "m"), ("pitch", "rad"), ("acceleration", "m/s^2"))
RATIO_STAT = "peak"   # the statistic of ours that the ratio to the paper uses (see the report)
DURATION = 1200.0     # s of every run


def pitch_stiffness(platform, printed=()):
    """K55 at rest (N m/rad) of model B, or of B with the given "as printed" readings, from the
    generated tangent stiffness (derivation/model.py: restoring_b)."""
    model = CompiledModel(platform, options=ModelOptions(printed=printed))
    return float(model.lib.call("stiffness_b", np.zeros(3), model.p).reshape(3, 3)[2, 2])


def stats(res, t_cut=None):
    """Our statistics of a run in the paper's four quantities, plus tension and steadiness."""
    s = res.summary(t_cut)
    if not res.ok or "surge" not in s:   # a run that stopped early gives no statistics (listed in the report)
        nan = float("nan")
        out = {q: {k: nan for k in ("peak", "amplitude", "harmonic", "mean", "max", "min")} for q, _ in QUANTITIES[:3]}
        out["acceleration"] = {"peak": nan, "nacelle": nan}
        out["steadiness"], out["t_cut_s"] = nan, s["t_cut_s"]
        out["tension"] = {"max_kN": nan, "min_kN": nan, "slack_events": 0, "slack_fraction": nan, "first": None,
                          "max_snap_kN": nan, "corr_pitch": nan}
        return out
    out = {q: {k: s[q][k] for k in ("peak", "amplitude", "harmonic", "mean", "max", "min")}
           for q, _ in QUANTITIES[:3]}
    out["acceleration"] = {"peak": s["max_horizontal_acceleration"], "nacelle": s["max_horizontal_acceleration_nacelle"]}
    sel = res.t >= s["t_cut_s"]
    mid = res.t[sel][len(res.t[sel]) // 2]
    halves = [s["surge"]["amplitude"], res.summary(mid)["surge"]["amplitude"]]
    out["steadiness"] = abs(halves[1] - halves[0]) / halves[0]
    pitch, tension = res.q[sel, 2], res.channel("tension_leg1")[sel]   # the forward leg
    ten = s["tension"]
    snaps = [g["max_snap_N"] for g in ten["legs"] if g["max_snap_N"] is not None]
    out["tension"] = {"max_kN": ten["max"] / 1e3, "min_kN": ten["min"] / 1e3, "slack_events": ten["slack_events_legs"],
                      "slack_fraction": ten["slack_fraction"], "first": ten["episodes"][0] if ten["episodes"] else None,
                      "max_snap_kN": max(snaps) / 1e3 if snaps else float("nan"),
                      "corr_pitch": float(np.corrcoef(pitch, tension)[0, 1])}
    out["t_cut_s"] = s["t_cut_s"]
    return out


def run_all(out_dir: Path, workers: int = 2, duration: float = DURATION):
    """Every run of the report; returns {key: stats} with keys (variant, model, case)."""
    jobs = []
    for model in (1, 2, 3):
        for case in (1, 2, 3):
            jobs += [("default", model, case, ModelOptions(), None, True),
                     ("paper", model, case, ModelOptions(), 0.0, True),
                     ("layer_c", model, case, ModelOptions(layer="C"), None, False)]
            jobs += [(f"printed_{r}", model, case, ModelOptions(printed=(r,)), None, False) for r in PRINTED_READINGS]
    progress = Progress(len(jobs), "runs")
    results = {}

    def one(job):
        variant, model, case, options, ramp, write = job
        pl, lc = Platform.preset(f"model{model}"), load_case(case)
        res = simulate(pl, lc, duration=duration, dt=0.05, ramp=ramp, options=options)
        st = stats(res, t_cut=100.0 if ramp == 0 else None)
        st["ok"], st["message"], st["ramp_s"] = res.ok, res.message, res.ramp
        if write:
            stem = out_dir / "cases" / f"model{model}_lc{case}_{variant}"
            stem.parent.mkdir(parents=True, exist_ok=True)
            res.write(stem, ["csv"])
            res.plot(stem.with_suffix(".png"))
        progress.step(f"model {model}, load case {case}, {variant}")
        results[(variant, model, case)] = st
    with ThreadPoolExecutor(max_workers=workers) as ex:
        list(ex.map(one, jobs))
    return results


def ours(results, variant, model, case, q, stat=RATIO_STAT):
    return results[(variant, model, case)][q][stat]


def _fmt(v):
    return f"{v:.3g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def table_section(results, case):
    """Table 4, 5 or 6 side by side with ours."""
    lines = [f"### Table {TABLE_OF_CASE[case]} (load case {case})", "",
             "| model | quantity | paper | B peak | B amplitude | B harmonic | B mean | B sudden start, peak | "
             "C peak | B/paper | C/paper |", "|---" * 11 + "|"]
    for model in (1, 2, 3):
        for i, (q, unit) in enumerate(QUANTITIES):
            paper = PAPER[case][model][i]
            b = results[("default", model, case)][q]
            row = [f"{model}", f"{q} ({unit})", _fmt(paper), _fmt(b["peak"])]
            if q == "acceleration":
                row += ["", "", "", _fmt(ours(results, "paper", model, case, q)), _fmt(ours(results, "layer_c", model, case, q))]
            else:
                row += [_fmt(b["amplitude"]), _fmt(b["harmonic"]), _fmt(b["mean"]),
                        _fmt(ours(results, "paper", model, case, q)), _fmt(ours(results, "layer_c", model, case, q))]
            row += [f"{b['peak'] / paper:.2f}", f"{ours(results, 'layer_c', model, case, q) / paper:.2f}"]
            lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


def distance(results, variant):
    """Mean |log(ours/paper)| of the signed peaks over the table entries (a sign mismatch adds
    log 10), the count of sign mismatches, and the count of cases whose run stopped early."""
    d, wrong, failed = [], 0, 0
    for case in (1, 2, 3):
        for model in (1, 2, 3):
            if not results[(variant, model, case)]["ok"]:
                failed += 1
                continue
            for i, (q, _) in enumerate(QUANTITIES):
                o, p = ours(results, variant, model, case, q), PAPER[case][model][i]
                d.append(abs(math.log(abs(o) / abs(p))) + (0 if o * p > 0 else math.log(10)))
                wrong += o * p <= 0
    return (float(np.mean(d)) if d else float("nan")), wrong, failed


def claims_section(results):
    lines = ["## The paper's qualitative claims, on our numbers (model B, default start-up)", ""]
    # 1. doubled wave height -> more than twice the response
    rows, holds = [], True
    for model in (1, 2, 3):
        ratios = [ours(results, "default", model, 2, q, "amplitude") / ours(results, "default", model, 1, q, "amplitude")
                  for q in ("surge", "heave", "pitch")]
        holds &= all(r > 2 for r in ratios)
        rows.append(f"model {model}: surge {ratios[0]:.2f}, heave {ratios[1]:.2f}, pitch {ratios[2]:.2f}")
    lines += [f"1. *Doubling the wave height more than doubles the response* (amplitude ratio load case 2 / 1): "
              f"**{'holds' if holds else 'does not hold'}** — " + "; ".join(rows) + ".", ""]
    # 2. model 1 has the least heave and pitch
    parts, holds = [], True
    for case in (1, 2):
        for q in ("heave", "pitch"):
            vals = {mdl: ours(results, "default", mdl, case, q, "amplitude") for mdl in (1, 2, 3)}
            holds &= min(vals, key=vals.get) == 1
            parts.append(f"{q} LC{case}: " + ", ".join(f"m{mdl} {_fmt(v)}" for mdl, v in vals.items()))
    lines += [f"2. *Model 1 has the least heave and pitch* (amplitudes): **{'holds' if holds else 'does not hold'}** — "
              + "; ".join(parts) + ".", ""]
    # 3. wind widens the mean offset but reduces the range and the acceleration
    parts, holds = [], True
    for mdl in (1, 2, 3):
        m2, m3 = results[("default", mdl, 2)], results[("default", mdl, 3)]
        wider = abs(m3["surge"]["mean"]) > abs(m2["surge"]["mean"])
        smaller = m3["surge"]["amplitude"] < m2["surge"]["amplitude"]
        calmer = m3["acceleration"]["peak"] < m2["acceleration"]["peak"]
        holds &= wider and smaller and calmer
        parts.append(f"model {mdl}: mean surge {_fmt(m2['surge']['mean'])} -> {_fmt(m3['surge']['mean'])} m, "
                     f"amplitude {_fmt(m2['surge']['amplitude'])} -> {_fmt(m3['surge']['amplitude'])} m "
                     f"(wave-frequency part {_fmt(m2['surge']['harmonic'])} -> {_fmt(m3['surge']['harmonic'])} m), "
                     f"acceleration {_fmt(m2['acceleration']['peak'])} -> {_fmt(m3['acceleration']['peak'])} m/s^2")
    lines += [f"3. *Wind (case 3 against case 2) widens the mean offset but reduces the oscillation and the "
              f"acceleration*: **{'holds' if holds else 'does not hold'}** — " + "; ".join(parts) + ". "
              "The turbulence carries energy near the surge natural period (about 50-90 s), so it adds a slow "
              "surge oscillation; the relative-velocity drag of the tower is the damping the paper describes, "
              "but at 23 m/s it is a few tenths of a percent of critical in surge.", ""]
    # 4. tension follows pitch
    corr = {(mdl, c): results[("default", mdl, c)]["tension"]["corr_pitch"] for mdl in (1, 2, 3) for c in (1, 2, 3)}
    holds = all(abs(v) > 0.9 for v in corr.values())
    lines += [f"4. *Tether tension follows pitch* (correlation of the forward-leg tension with pitch, criterion "
              f"|r| > 0.9): **{'holds' if holds else 'does not hold'}** — "
              + ", ".join(f"m{mdl} LC{c} r = {v:.3f}" for (mdl, c), v in corr.items()) + ".", ""]
    return lines


def report(results, out_dir: Path, duration: float) -> str:
    steady = max(r["steadiness"] for k, r in results.items() if k[0] == "default")
    ramps = {mdl: results[("default", mdl, 1)]["ramp_s"] for mdl in (1, 2, 3)}
    base, base_wrong, _ = distance(results, "default")
    lines = ["# tlpgen: the paper reproduced (Ebrahimi et al. 2014, Tables 4-6)", "",
             "Made by `make paper` (`tlpgen paper`). Model B of `derivation/MODEL.md` unless said otherwise; "
             "every run is %g s with outputs every 0.05 s (Dormand-Prince, rtol 1e-6)." % duration, "",
             "**Start-up.** Default: the wave amplitude ramps up over twice the longest natural period "
             f"({', '.join(f'model {m}: {v:.0f} s' for m, v in ramps.items())}) and statistics start at its end. "
             f"Why the run is long enough: after the ramp, the surge amplitude over the second half of the window "
             f"differs from that over the whole window by at most {100 * steady:.1f} % across the nine cases. "
             "The paper's procedure (sudden start, the first 100 s discarded) is the column 'B sudden start'; "
             "there the free surge oscillation the start excites is still in the statistics.", "",
             "**Which of our statistics is compared.** The paper does not say. Its pitch values are negative "
             "and its surge positive, so they are signed extremes, not amplitudes: the ratio uses our signed "
             "peak (the value of largest magnitude after the cut). Amplitude (max - min)/2, the first-harmonic "
             "amplitude at the wave frequency and the mean are shown beside it. Acceleration: the largest "
             "|x1''| at G.", ""]
    lines += ["## How close, and why not closer", ""]
    for i, (q, _) in enumerate(QUANTITIES):
        r = {(mdl, c): ours(results, "default", mdl, c, q) / PAPER[c][mdl][i] for mdl in (1, 2, 3) for c in (1, 2, 3)}
        absr = [abs(v) for v in r.values()]
        lines.append(f"- **{q}**: |ours/paper| from {min(absr):.2f} to {max(absr):.2f} (geometric mean "
                     f"{np.exp(np.mean(np.log(absr))):.2f}); model 1: "
                     + ", ".join(f"LC{c} {r[(1, c)]:.2f}" for c in (1, 2, 3)) + ".")
    pl2 = Platform.preset("model2")
    k_b, k_a = pitch_stiffness(pl2), pitch_stiffness(pl2, ("eq13",))
    acc = [PAPER[2][m][3] / PAPER[1][m][3] for m in (1, 2, 3)]
    # forces at most quadratic in the wave height give an acceleration ratio of at most 4 for a doubled height
    misprint = ("no model with forces at most quadratic in the wave height does that, so Table 4's "
                "accelerations look misprinted" if min(acc) > 4 else
                "within the factor of 4 that forces quadratic in the wave height allow")
    heave = [(ours(results, "default", mdl, c, "heave"), PAPER[c][mdl][1]) for mdl in (1, 2, 3) for c in (1, 2, 3)]
    heave_factor = float(np.exp(np.mean([math.log(abs(p / o)) for o, p in heave])))
    heave_text = (f"(iii) The paper's heave is {'positive in every case' if all(p > 0 for _, p in heave) else 'of mixed sign'} "
                  f"and {heave_factor:.1f} times ours (geometric mean of |paper/ours|)"
                  + (": a heave that large needs a heave stiffness or excitation the printed equations do not give "
                     "(see the forensics for Eq. 10 as printed). " if heave_factor > 1.5 else ". "))
    lines += ["",
              f"Why not closer. (i) Pitch of models 2 and 3: model B's K55 = F_b GM + 4 (EA/L) P_a^2 is "
              f"{k_b / k_a:.0f} times the printed Eq. 13 at rest for model 2 ({k_b:.3g} against {k_a:.3g} N m/rad); "
              "the paper's pitch is what a much softer pitch spring gives (see the forensics). (ii) The paper's "
              f"load-case-1 accelerations are {', '.join(f'{a:.0f}' for a in acc)} times smaller than its own "
              f"load-case-2 values for models 1-3, for a doubled wave height: {misprint}. " + heave_text +
              "(iv) Which statistic the paper reports, its run length and its start-up are not stated; the sudden "
              "start column shows how much the start-up alone moves a peak.", ""]
    for case in (1, 2, 3):
        lines += table_section(results, case)
    # accelerations: CG or nacelle?
    cg, nac = [], []
    for case in (1, 2, 3):
        for mdl in (1, 2, 3):
            p = PAPER[case][mdl][3]
            a = results[("default", mdl, case)]["acceleration"]
            cg.append(abs(math.log(a["peak"] / p)))
            nac.append(abs(math.log(a["nacelle"] / p)))
    lines += ["## Maximum horizontal acceleration: at G or at the nacelle?", "",
              f"Mean |log(ours/paper)| over the nine cases: at G {np.mean(cg):.2f}, at the nacelle {np.mean(nac):.2f}: "
              f"the paper's numbers are closer to the acceleration {'at G' if np.mean(cg) < np.mean(nac) else 'at the nacelle'}.",
              "", "| model | LC | paper | ours at G | ours at nacelle |", "|---|---|---|---|---|"]
    for case in (1, 2, 3):
        for mdl in (1, 2, 3):
            a = results[("default", mdl, case)]["acceleration"]
            lines.append(f"| {mdl} | {case} | {PAPER[case][mdl][3]} | {_fmt(a['peak'])} | {_fmt(a['nacelle'])} |")
    lines += [""] + claims_section(results)
    lines += ["## Forensics: which printed reading moves us toward the paper?", "",
              "Each evaluable 'as printed' reading of MODEL.md switched on alone, all nine cases rerun (default "
              "start-up). Distance = mean over the 36 table entries of |log(ours/paper)| on the signed peaks "
              "(a sign mismatch adds log 10). Lower is closer to the paper.", "",
              "| reading | distance | change against B | sign mismatches | runs stopped early | surge | heave | "
              "pitch | acceleration |", "|---|---|---|---|---|---|---|---|---|",
              f"| none (model B) | {base:.3f} | | {base_wrong} | 0 | | | | |"]
    for r in PRINTED_READINGS:
        d, wrong, failed = distance(results, f"printed_{r}")
        per_q = []
        for i, (q, _) in enumerate(QUANTITIES):
            ratios = [ours(results, f"printed_{r}", mdl, c, q) / ours(results, "default", mdl, c, q)
                      for mdl in (1, 2, 3) for c in (1, 2, 3) if results[(f"printed_{r}", mdl, c)]["ok"]]
            per_q.append(f"x{np.exp(np.mean(np.log(np.abs(ratios)))):.2f}" if ratios else "-")
        lines.append(f"| Eq. {r[2:]} | {d:.3f} | {d - base:+.3f} | {wrong} | {failed} | " + " | ".join(per_q) + " |")
    soft = [pitch_stiffness(pm) / pitch_stiffness(pm, ("eq13",)) for pm in map(Platform.preset, ("model1", "model2", "model3"))]
    pl1 = Platform.preset("model1")
    hydro = pl1.derived.buoyancy * pl1.derived.GM
    # the printed K55 = k_a + (k_b - F_b GM) cos(x5) x5 (Eqs. 11, 13) vanishes near x5 = -k_a / (k_b - F_b GM)
    limit = pitch_stiffness(pl1, ("eq13",)) / (pitch_stiffness(pl1) - hydro)
    eq13_failed = sum(not results[("printed_eq13", mdl, c)]["ok"] for mdl in (1, 2, 3) for c in (1, 2, 3))
    diverges = ("every run diverges" if eq13_failed == 9 else f"{eq13_failed} of the 9 runs diverge")
    lines += ["", "(surge ... acceleration: geometric-mean factor by which the reading changes our peak.)", "",
              "Eq. 13 as printed, K55 = F_b GM + 2 (T0 + dT5) P_a with dT5 = (EA/L) P_a cos(x5) x5 taken as the "
              "stiffness, makes the pitch moment K55 x5 quadratic in x5: it softens for negative pitch and the "
              f"stiffness vanishes at x5 = -{limit:.3f} rad for model 1. At rest it is "
              + ", ".join(f"{s:.0f}" for s in soft) + f" times softer than B's (models 1-3), the pitch grows by about "
              f"that factor, and {diverges} (listed below)."
              + (" The reading moves pitch the paper's way but cannot be the paper's code as printed; a constant "
                 "K55 = F_b GM + 2 T0 P_a would be the nearest evaluable reading." if eq13_failed else ""), "",
              "## Layer B against layer C", "",
              "Model B keeps the paper's linear tethers, which push (tension < 0) where the geometry says so; layer C "
              "(`--layer C`, the engineering model: MODEL.md section 3.2) has tethers that go slack and snap taut again, "
              "EA/L_u over their unstretched length, and the hull by potential flow (its default: the BEM's added "
              "mass, excitation and radiation memory, Morison's drag kept; MODEL.md section 7.2). Statistics "
              "after the ramp; a leg's episodes are counted once (its tethers go slack together); the slack fraction is "
              "the largest leg's; the snap is the pulse's peak after a leg is taut again (its first local maximum, "
              "MODEL.md section 3.2).", "",
              "| model | LC | surge peak B (m) | C | pitch peak B (rad) | C | min tension B (kN) | C | B pushing (% of time) "
              "| C slack (% of time) | C slack episodes | C largest snap (kN) |", "|---" * 12 + "|"]
    for case in (1, 2, 3):
        for mdl in (1, 2, 3):
            b, c = results[("default", mdl, case)], results[("layer_c", mdl, case)]
            tb, tc = b["tension"], c["tension"]
            lines.append(f"| {mdl} | {case} | {_fmt(b['surge']['peak'])} | {_fmt(c['surge']['peak'])} | "
                         f"{_fmt(b['pitch']['peak'])} | {_fmt(c['pitch']['peak'])} | {tb['min_kN']:.0f} | {tc['min_kN']:.0f} | "
                         f"{100 * tb['slack_fraction']:.1f} | {100 * tc['slack_fraction']:.1f} | {tc['slack_events']} | "
                         + (f"{tc['max_snap_kN']:.0f}" if tc["slack_events"] else "-") + " |")
    lines += ["", "The paper's sudden start against our ramp (model B, tethers pushing):", "",
              "| model | LC | variant | pushing episodes | first (time, leg) | min tension (kN) |", "|---|---|---|---|---|---|"]
    for case in (1, 2, 3):
        for mdl in (1, 2, 3):
            for variant in ("default", "paper"):
                t = results[(variant, mdl, case)]["tension"]
                first = f"{t['first']['start_s']:.2f} s, leg {t['first']['leg']}" if t["first"] else "none"
                lines.append(f"| {mdl} | {case} | {variant} | {t['slack_events']} | {first} | {t['min_kN']:.0f} |")
    failed = [f"{k}: {r['message']}" for k, r in results.items() if not r["ok"]]
    lines += ["", "## Runs that stopped early", ""] + ([f"- {f}" for f in failed] or ["none"])
    lines += ["", "## Files", "", "`cases/model{m}_lc{c}_{default|paper}.csv` (time histories with a units row) "
              "and `.png`; `tables.png` (paper against ours, per table)."]
    return "\n".join(lines) + "\n"


def bar_chart(results, path):
    fig, axes = figure(3, 4, figsize=(14, 9))
    for r, case in enumerate((1, 2, 3)):
        for c, (q, unit) in enumerate(QUANTITIES):
            ax = axes[r, c]
            x = np.arange(3)
            paper = [abs(PAPER[case][m][c]) for m in (1, 2, 3)]
            b = [abs(ours(results, "default", m, case, q)) for m in (1, 2, 3)]
            cc = [abs(ours(results, "layer_c", m, case, q)) for m in (1, 2, 3)]
            ax.bar(x - 0.25, paper, 0.25, label="paper")
            ax.bar(x, b, 0.25, label="ours B")
            ax.bar(x + 0.25, cc, 0.25, label="ours C")
            ax.set_xticks(x, [f"model {m}" for m in (1, 2, 3)])
            ax.set_title(f"Table {TABLE_OF_CASE[case]}: |{q}| ({unit})", fontsize=9)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)


def main(out="out/paper", workers=2, duration=DURATION):
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    results = run_all(out_dir, workers, duration)
    bar_chart(results, out_dir / "tables.png")
    text = report(results, out_dir, duration)
    atomic_write(out_dir / "REPORT.md", text.encode())
    print(f"wrote {out_dir / 'REPORT.md'}, {out_dir / 'tables.png'} and {out_dir / 'cases'}/")
    return results, text
