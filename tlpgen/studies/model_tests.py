"""`make model-tests`: the paper's 1:135 model tests (Section 3) against the numerical model:
Table 7 (the scaled specification), Table 9 (surge against wave heading) and Table 10 (surge
against wind speed on the model), written to MODEL_TESTS.md with plots."""
from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..linear import equilibrium
from ..params import LoadCase, Platform
from ..scaling import scale_case, scale_platform, scale_result_back
from ..sim import simulate
from ..files import atomic_write, figure, save_figure

LAMBDA = 135.0
# Table 9: surge (m, prototype scale) at headings (deg), for H = 3 m and 6.6 m, T = 9.5 s
TABLE9 = {0: (1.70, 3.90), 30: (1.90, 4.10), 45: (2.00, 4.25), 60: (2.10, 4.30)}
# Table 10: surge (m) at model-scale wind speeds (m/s) for H = 3 m and 6.6 m, T = 9.5 s
TABLE10 = {0: (1.70, 3.90), 6: (1.70, 3.90), 12: (1.60, 3.80)}
HEIGHTS = (3.0, 6.6)
DURATION = 800.0   # s, prototype scale


def table7(lam=LAMBDA):
    """Rows of Table 7: (parameter, prototype, our model value, paper's model value, unit, verdict, reason)."""
    proto = Platform.preset("model1")
    proto = proto.replace(site=dataclasses.replace(proto.site, rho_water=1000.0))   # Table 7's own density
    model = scale_platform(proto, lam, 1000.0)
    dp, dm = proto.derived, model.derived
    total_m = dm.M
    rows = [
        ("Displacement", "kg", 1000.0 * dp.V, 1000.0 * dm.V, 4.95, 2, ""),
        ("Weight", "kg", proto.mass, model.mass, 3.80, 2,
         f"3.80 kg is the total mass with the turbine: {dp.M / 1e3:,.0f} t / 135^3 = {total_m:.3f} kg"),
        ("Mooring tension per line", "N", dp.T0, dm.T0, 1.47, 2,
         f"printed in kN, it is N; and 1.47 = prototype x 1.025 / 135^3 = {dp.T0 * 1.025 / lam ** 3:.3f}: the "
         "sea/fresh density ratio applied the wrong way round"),
        ("Mooring tension per leg", "N", 2 * dp.T0, 2 * dm.T0, 2.94, 2, "as per line (two tethers a leg)"),
        ("Water depth", "m", proto.site.water_depth, model.site.water_depth, 1.1, 1, ""),
        ("Draft", "m", proto.draft, model.draft, 0.35, 2, ""),
        ("Diameter of the cylinder", "m", proto.diameter, model.diameter, 0.13, 2, ""),
        ("Length of a pontoon (fairlead radius P_a)", "m", dp.P_a, dm.P_a, 0.13, 2, ""),
        ("Vertical centre of gravity", "m", dp.z_G, dm.z_G, -0.24, 2, ""),
        ("Number of tethers", "-", proto.n_tethers, model.n_tethers, 8, 0, ""),
        ("Length of the tethers", "m", dp.L, dm.L, 0.75, 2, ""),
        ("Stiffness of the tethers (EA)", "N", proto.tether_ea, model.tether_ea, 11111e3, 0,
         f"11,111 kN = 1,500,000 kN / 135, a lambda^1 scaling; EA is a force (lambda^3): "
         f"{model.tether_ea:.4g} N, and EA/L scales as lambda^2 (Eq. 52): "
         f"{proto.tether_ea / dp.L:.4g} -> {model.tether_ea / dm.L:.4g} N/m"),
    ]
    out = []
    for name, unit, p, ours, paper, decimals, reason in rows:
        half = 0.5 * 10 ** (-decimals)
        if abs(ours - paper) <= half * (1 + 1e-9):
            verdict = "agrees (to the printed digits)"
        elif math.floor(abs(ours) * 10 ** decimals) == round(abs(paper) * 10 ** decimals) and ours * paper > 0:
            verdict = "agrees if truncated"
        else:
            verdict = "disagrees"
        out.append((name, unit, p, ours, paper, verdict, reason))
    return out


def _summary(res, t_cut):
    s = res.summary(t_cut)
    oop = res.loads["out_of_plane"][res.t >= t_cut]
    inp = res.loads["wave"][res.t >= t_cut]
    return {"surge_amplitude": s["surge"]["amplitude"], "surge_peak": s["surge"]["peak"],
            "surge_mean": s["surge"]["mean"], "surge_harmonic": s["surge"]["harmonic"],
            "heave_amplitude": s["heave"]["amplitude"], "pitch_amplitude": s["pitch"]["amplitude"],
            "tension_amplitude": float(np.ptp(res.channel("tension_leg1")[res.t >= t_cut]) / 2),   # forward leg
            "sway_force": float(np.abs(oop[:, 0]).max()), "roll_moment": float(np.abs(oop[:, 1]).max()),
            "yaw_moment": float(np.abs(oop[:, 2]).max()), "surge_force": float(np.abs(inp[:, 0]).max()),
            "pitch_moment": float(np.abs(inp[:, 2]).max())}


def heading_sweep(headings=range(0, 91, 5), workers=2, duration=DURATION):
    pl = Platform.preset("model1")

    def one(job):
        beta, H = job
        res = simulate(pl, LoadCase(wave_height=H, wave_period=9.5, heading=float(beta)), duration=duration)
        return (beta, H), _summary(res, res.default_cut())
    with ThreadPoolExecutor(max_workers=workers) as ex:
        return dict(ex.map(one, [(b, H) for H in HEIGHTS for b in headings]))


def wind_sweep(speeds=(0.0, 3.0, 6.0, 9.0, 12.0), lam=LAMBDA, workers=2, duration=DURATION):
    """Model-scale runs (basin water 1000 kg/m^3, real air 1.225 kg/m^3, steady wind at the model's
    hub) scaled back to prototype."""
    proto = Platform.preset("model1")
    ratio = proto.site.rho_water / 1000.0
    model = scale_platform(proto, lam, 1000.0)
    model = model.replace(site=dataclasses.replace(model.site, rho_air=1.225))

    def one(job):
        V, H = job
        case = scale_case(LoadCase(wave_height=H, wave_period=9.5, turbulence_intensity=0.0), lam).replace(wind_speed=V)
        # start at the mean-wind equilibrium, so that a sudden wind does not excite the free surge
        y0 = np.concatenate([equilibrium(model, case), np.zeros(3)])
        res = simulate(model, case, duration=duration / math.sqrt(lam), dt=0.05 / math.sqrt(lam), y0=y0)
        if not res.ok:
            raise RuntimeError(f"model-scale run at {V} m/s, H = {H} m: {res.message}")
        # the basin's wind is no Froude-scaled prototype wind (Table 10 gives model-scale speeds: 9 m/s would be
        # 105 m/s, past the 80-m/s limit of a load case), so the prototype case is named by its wave alone
        proto_case = LoadCase(wave_height=H, wave_period=9.5, turbulence_intensity=0.0)
        s = scale_result_back(res, lam, ratio, platform=proto, case=proto_case).summary(
            t_cut=res.ramp * math.sqrt(lam))["surge"]
        return (V, H), {"surge_amplitude": s["amplitude"], "surge_mean": s["mean"], "surge_harmonic": s["harmonic"],
                        "surge_peak": s["peak"]}
    with ThreadPoolExecutor(max_workers=workers) as ex:
        return dict(ex.map(one, [(V, H) for H in HEIGHTS for V in speeds]))


def _plots(head, wind, out):
    fig, axes = figure(2, 2, figsize=(10, 7), sharex=True)
    headings = sorted({b for b, _ in head})
    for ax, (key, label) in zip(axes.ravel(), (("surge_amplitude", "surge amplitude (m)"),
                                                ("heave_amplitude", "heave amplitude (m)"),
                                                ("pitch_amplitude", "pitch amplitude (rad)"),
                                                ("tension_amplitude", "forward-leg tension amplitude (N)"))):
        for j, H in enumerate(HEIGHTS):
            ax.plot(headings, [head[(b, H)][key] for b in headings], label=f"ours, H = {H} m")
            if key == "surge_amplitude":
                ax.plot(list(TABLE9), [v[j] for v in TABLE9.values()], "o", label=f"Table 9, H = {H} m")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("wave heading to the forward leg (deg)")
    fig.tight_layout()
    save_figure(fig, out / "heading_sweep.png", dpi=100)
    fig, ax = figure(figsize=(7, 4.5))
    speeds = sorted({v for v, _ in wind})
    for j, H in enumerate(HEIGHTS):
        ax.plot(speeds, [wind[(v, H)]["surge_amplitude"] for v in speeds], "-", label=f"ours amplitude, H = {H} m")
        ax.plot(speeds, [wind[(v, H)]["surge_mean"] for v in speeds], "--", label=f"ours mean, H = {H} m")
        ax.plot(list(TABLE10), [v[j] for v in TABLE10.values()], "o", label=f"Table 10, H = {H} m")
    ax.set_xlabel("wind speed at the model's hub (m/s, model scale)")
    ax.set_ylabel("surge (m, prototype scale)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out / "wind_sweep.png", dpi=100)


def report(t7, head, wind, lam=LAMBDA):
    f = lambda v: f"{v:.4g}"
    lines = ["# tlpgen: the 1:135 model tests (Section 3, Tables 7, 9 and 10)", "",
             "Made by `make model-tests` (`tlpgen model-tests`). Model 1, model B; Froude scaling "
             "(`tlpgen.scaling`): a quantity of dimension L^a M^b T^c scales as lambda^(a + 3b + c/2) "
             "(rho_p/rho_m)^b.", "", "## Table 7: the model's specification", "",
             "Prototype with Table 7's own water density, 1000 kg/m^3 (its displacement 12,187,000 kg is the "
             "volume in m^3 times 1000, and its pretension 3,543 kN follows from it); basin water 1000 kg/m^3.", "",
             "| parameter | prototype | ours at 1:135 | paper | unit | verdict | why |", "|---|---|---|---|---|---|---|"]
    for name, unit, p, ours, paper, verdict, reason in t7:
        lines.append(f"| {name} | {f(p)} | {f(ours)} | {f(paper)} | {unit} | {verdict} | {reason} |")
    lines += ["", "## Table 9: surge against the wave heading (T = 9.5 s, prototype scale)", "",
              "| heading (deg) | paper H = 3 m | ours amplitude | ours peak | paper H = 6.6 m | ours amplitude | ours peak |",
              "|---|---|---|---|---|---|---|"]
    for b, (p3, p6) in TABLE9.items():
        a3, a6 = head[(b, 3.0)], head[(b, 6.6)]
        lines.append(f"| {b} | {p3} | {f(a3['surge_amplitude'])} | {f(a3['surge_peak'])} | {p6} | "
                     f"{f(a6['surge_amplitude'])} | {f(a6['surge_peak'])} |")
    spread = {H: max(head[(b, H)]["surge_amplitude"] for b in TABLE9) / min(head[(b, H)]["surge_amplitude"]
                                                                              for b in TABLE9) - 1 for H in HEIGHTS}
    sym = max(abs(head[(30, H)]["surge_amplitude"] / head[(60, H)]["surge_amplitude"] - 1) for H in HEIGHTS)
    measured = [max(v[j] for v in TABLE9.values()) / min(v[j] for v in TABLE9.values()) - 1 for j in range(2)]
    lines += ["", f"Ours varies by {100 * spread[3.0]:.2f} % (H = 3 m) and {100 * spread[6.6]:.2f} % (H = 6.6 m) over "
              f"these headings; the paper's measured surge rises by {100 * measured[0]:.0f} % and "
              f"{100 * measured[1]:.0f} %. The four-spoke layout is "
              f"symmetric, so the 3-DOF response at beta equals that at -beta and at 90 deg - beta: ours at 30 and 60 "
              f"deg differ by {sym:.1e} ({'round-off' if sym < 1e-9 else 'more than round-off: the symmetry is broken'})."
              " Table 9's 30 deg (1.90 m) and 60 deg (2.10 m) can therefore "
              "not differ through the heading itself in a symmetric model: the difference is in what the tests had "
              "and the model has not (a model not quite symmetric, the sway and yaw it was free to make, flume "
              "reflections, reading error of film-tracked motions), or in the scatter of the measurement.", "",
              "Out-of-plane wave loads that the 3-DOF model drops (largest over the steady window, H = 6.6 m):", "",
              "| heading (deg) | sway force / surge force | roll moment / pitch moment | yaw moment (N m) |",
              "|---|---|---|---|"]
    for b in sorted({b for b, _ in head}):
        if b % 15:
            continue
        r = head[(b, 6.6)]
        lines.append(f"| {b} | {r['sway_force'] / r['surge_force']:.2e} | {r['roll_moment'] / r['pitch_moment']:.2e} | "
                     f"{r['yaw_moment']:.3g} |")
    dropped = max(max(r["sway_force"] / r["surge_force"], r["roll_moment"] / r["pitch_moment"])
                  for (b, H), r in head.items() if H == 6.6)
    lines += ["", f"The largest of those ratios over every heading is {dropped:.1e}"
              + (": the spokes' sway forces cancel in pairs for every heading (the wave is along x and the four "
                 "spokes are symmetric), so the dropped loads are round-off or second order and the 3-DOF model "
                 "loses nothing by dropping them in a uni-directional sea." if dropped < 1e-3 else
                 ": not negligible; a 6-DOF model would be needed at these headings."), "",
              "## Table 10: surge against the wind speed on the model", "",
              "Runs at model scale (basin water 1000 kg/m^3, real air 1.225 kg/m^3, steady wind at the model's hub "
              "as the paper's laminar wind generator, log profile with z0/135), scaled back to prototype.", "",
              "| wind at the model (m/s) | Froude-equivalent prototype wind (m/s) | H | paper | ours amplitude | "
              "ours mean | ours wave-frequency |", "|---|---|---|---|---|---|---|"]
    for V in TABLE10:
        for j, H in enumerate(HEIGHTS):
            r = wind[(float(V), H)]
            lines.append(f"| {V} | {V * math.sqrt(lam):.1f} | {H} | {TABLE10[V][j]} | {f(r['surge_amplitude'])} | "
                         f"{f(r['surge_mean'])} | {f(r['surge_harmonic'])} |")
    a0, a12 = wind[(0.0, 3.0)], wind[(12.0, 3.0)]
    lines += ["", f"A Froude-scaled wind is V_m = V_p / sqrt(135): the prototype's 23 m/s would be "
              f"{23 / math.sqrt(lam):.2f} m/s on the model, and the tests' 6 and 12 m/s stand for "
              f"{6 * math.sqrt(lam):.0f} and {12 * math.sqrt(lam):.0f} m/s at full scale. From 0 to 12 m/s at H = 3 m "
              f"our oscillation amplitude goes {f(a0['surge_amplitude'])} -> {f(a12['surge_amplitude'])} m (its "
              f"wave-frequency part {f(a0['surge_harmonic'])} -> {f(a12['surge_harmonic'])} m), while the mean "
              f"offset goes {f(a0['surge_mean'])} -> {f(a12['surge_mean'])} m. The tower's relative-velocity "
              "drag adds little damping at the wave frequency; what the wind changes is the offset. The paper's "
              "surge barely changes because, most likely, it reports the oscillation, not the offset (the runs "
              "start at the mean-wind equilibrium).", "",
              "## What the model tests show that the numerical model does not, and why", "",
              f"- A heading effect (Table 9): measured surge grows with heading by {100 * measured[0]:.0f} % and "
              f"{100 * measured[1]:.0f} %, ours varies by {100 * max(spread.values()):.2f} % at most and is "
              "symmetric about 45 deg. A symmetric four-spoke 3-DOF model "
              "cannot show it; the tests' asymmetries and the model's free sway and yaw can.",
              f"- Larger surge (Table 9 at 0 deg: {TABLE9[0][0]:.2f} and {TABLE9[0][1]:.2f} m; ours "
              f"{f(head[(0, 3.0)]['surge_amplitude'])} and {f(head[(0, 6.6)]['surge_amplitude'])} m; the paper's "
              "own numerical model 1 under H = 6.6 m: 3.20 m). The tests do not say how the model's tethers "
              "were made: Table 7 gives their stiffness with a lambda^1 scaling, so the model's surge stiffness "
              "(pretension over length) and pretension are the quantities to check first; the flume's waves "
              "are also not measured in the paper.",
              f"- A wind that reduces the surge slightly (Table 10: {TABLE10[0][0]:.2f} -> {TABLE10[12][0]:.2f} m at H = 3 m, "
              f"12 m/s): ours changes the mean offset by {f(a12['surge_mean'] - a0['surge_mean'])} m and the "
              f"amplitude by {100 * (a12['surge_amplitude'] / a0['surge_amplitude'] - 1):+.1f} % (at the offset the "
              "tethers are inclined and the wave excitation and stiffness change). The model tests' offset is absent "
              "from the paper's numbers, and their small reduction "
              + ("is reproduced." if a12["surge_amplitude"] < a0["surge_amplitude"] else "is not reproduced."), "",
              "Plots: `heading_sweep.png`, `wind_sweep.png`."]
    return "\n".join(lines) + "\n"


def main(out="out/model_tests", workers=2, duration=DURATION, headings=range(0, 91, 5)):
    """MODEL_TESTS.md and the plots into ``out``; runs of ``duration`` s (prototype scale)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t7 = table7()
    head = heading_sweep(headings, workers=workers, duration=duration)
    wind = wind_sweep(workers=workers, duration=duration)
    _plots(head, wind, out)
    text = report(t7, head, wind)
    atomic_write(out / "MODEL_TESTS.md", text.encode())
    print(f"wrote {out / 'MODEL_TESTS.md'}, {out / 'heading_sweep.png'}, {out / 'wind_sweep.png'}")
    return t7, head, wind, text


def print_table7(lam=LAMBDA):
    rows = table7(lam)
    print(f"Table 7 at 1:{lam:g} (prototype and basin water 1000 kg/m^3)")
    print(f"{'parameter':44}{'prototype':>14}{'ours':>12}{'paper':>12}  unit  verdict")
    for name, unit, p, ours, paper, verdict, reason in rows:
        print(f"{name:44}{p:14.6g}{ours:12.4g}{paper:12.4g}  {unit:4}  {verdict}")
        if reason and verdict == "disagrees":
            print(f"{'':46}why: {reason}")
    return rows

