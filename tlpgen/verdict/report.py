"""The verdict written for a designer (tlpgen.verdict.check's data): DESIGN_CHECK.md (the verdict,
its governing criterion and margin, each criterion per DLC with value, limit, utilisation and the
extreme's method and interval, fatigue, the cases that did not run), design_check.json, and plots:
utilisation per criterion and DLC with the limit line, tension extremes and slack against wind
speed, damage per bin, and for a design sweep the designs that pass over its two first variables."""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..files import atomic_write, figure, fit_text, save_figure
from ..sweeps.design import axis_label

ORDER = ("tendon_min_tension", "tendon_strength", "snap_load", "slack", "offset", "nacelle_acceleration", "pitch")


def _num(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    text = f"{v:.4g}"
    return f"{text} {unit}".strip() if unit and unit != "-" else text


def utilisation_text(e) -> str:
    """A criterion's utilisation as text: 4 significant digits ('inf' past any limit, 'over 0' for a
    share above a limit of 0, which has no ratio), and the reason of a failure that u does not show
    (a seed whose tendon went slack, with the extreme still inside its limit)."""
    u = e["utilisation"]
    if u is None:
        return "over 0" if e["passed"] is False else "-"
    text = "inf" if not math.isfinite(u) else f"{u:.4g}"
    return f"{text}, but {e['reason']}" if e["passed"] is False and e.get("reason") else text


def _u(e):
    if e["passed"] is None:
        return "not assessed"
    return f"{utilisation_text(e)} {'pass' if e['passed'] else '**FAIL**'}"


def _others(e):
    """The other methods' characteristic values beside the chosen one (raw maximum, Rayleigh MPM)."""
    m = e.get("all_methods") or {}
    return ", ".join(f"{k} {_num(m[k])}" for k in ("raw", "rayleigh") if m.get(k) is not None) or "-"


def markdown(v) -> str:
    """DESIGN_CHECK.md's text."""
    lines = [f"# Design check: {v['sweep']}", "", f"{v['cases']} cases in `{v['folder']}`. "
             f"Verdict: **{v['verdict']}** ({sum(d['passed'] for d in v['designs'])} of "
             f"{len(v['designs'])} designs pass).", "",
             f"Extremes: {v['criteria']['extremes']['method']} ({v['criteria']['extremes']['source']}); "
             "utilisation u <= 1 passes (the minimum tension's u < 1). A design passes only if every criterion was "
             "assessed and passes (INCOMPLETE: none fails, one could not be assessed). The criteria are those saved "
             "by the sweep's last run (sweep.json): after editing them in the sweep file, run `tlpgen sweep` again "
             "(it reruns no finished case). Criteria and their sources at the end.", ""]
    for d in v["designs"]:
        lines += [f"## {d['design']}: {d['verdict']}", ""]
        if d.get("infeasible"):
            lines += [f"Infeasible: {d['infeasible']}", ""]
            continue
        for item in d["not_assessed"]:
            lines.append(f"- not assessed: {item}")
        if d["not_assessed"]:
            lines.append("")
        g = d.get("governing")
        if g:
            lines += [f"Governing: {g['what']} ({g['criterion']}), utilisation {_u(g)}"
                      + (f" in DLC {g['dlc']}" if g.get("dlc") not in (None, "sweep") else "") + ".", ""]
        for p in d["problems"]:
            lines.append(f"- did not run to its end: {p}")
        if d["problems"]:
            lines.append("")
        lines += ["| DLC | criterion | value | limit | utilisation | method (90 % CI of the value) | raw max, Rayleigh "
                  "MPM (same factors) | worst group |", "|---|---|---|---|---|---|---|---|"]
        for label, dlc in d["dlcs"].items():
            for name in ORDER:
                e = dlc["worst"].get(name)
                if e is None:
                    continue
                ci = "" if not e.get("ci") else f" ({_num(e['ci'][0])} to {_num(e['ci'][1])})"
                lines.append(f"| {label} ({dlc['kind']}) | {e['what']} | {_num(e['value'], e['unit'])} | "
                             f"{_num(e['limit'], e['unit'])} | {_u(e)} | {e.get('method', '-')}{ci} | {_others(e)} | "
                             f"{e['group']} |")
        fatigue_only = [label for label, dlc in d["dlcs"].items() if dlc["kind"] == "fatigue"]
        if fatigue_only:
            lines += ["", f"DLC {', '.join(fatigue_only)} (fatigue, PSF 1.0) is judged by the lifetime fatigue and by "
                          "slack, not by the factored ultimate criteria."]
        f = d.get("fatigue")
        if f:
            lines += ["", f"Fatigue: {f['what']} = {_num(f['value'])} against 1: {_u(f)}. {f['note']}."]
        lines.append("")
    lines += ["## Criteria", ""]
    for name, c in v["criteria"].items():
        if c is None:
            lines.append(f"- {name}: off")
        elif name != "extremes":
            params = ", ".join(f"{k} {v_}" for k, v_ in c.items() if k not in ("what", "unit", "source", "sn_curve"))
            if c.get("sn_curve"):
                sn = c["sn_curve"]
                params += (f", S-N curve {sn['name']} (m1 {sn['m1']:g}, log a1 {sn['log_a1']:g}" +
                           (f", m2 {sn['m2']:g}, log a2 {sn['log_a2']:g} past {sn['n_switch']:g} cycles" if sn['m2'] else "")
                           + f"; {sn['source']}), area {sn['area']:g} m^2")
            lines.append(f"- {name} ({c['what']}){': ' + params if params else ''}. Source (of the default "
                         f"parameters, unless the sweep file gives its own): {c['source']}")
    lines += ["", "Snap loads are the tension of the platform's motion as a tendon takes load again: the tendons' "
              "own dynamics (their mass, waves along them) are not modelled (MODEL.md section 3).",
              "The turbine's rotor thrust is not modelled (MODEL.md section 8): power-production DLCs carry the "
              "tower's drag (and the rotor drag area, if the platform gives one) only."]
    return "\n".join(lines) + "\n"


CLIP = 5.0      # utilisation drawn up to this, a larger one written above its bar


def _dlc_name(label: str) -> str:
    """A legend's name of a DLC, or of a plain sweep's cases (their group "sweep")."""
    return "the sweep's cases" if label == "sweep" else f"DLC {label}"


def _clipped(ax, x, value):
    ax.annotate(f"{value:.3g}", (x, CLIP), textcoords="offset points", xytext=(0, 2), ha="center", fontsize=6)


def _governing(v):
    """(the design the figures show: of the feasible ones the one of largest utilisation, its
    title, its fatigue verdict if assessed) or None when no design is feasible."""
    feasible = [d for d in v["designs"] if not d.get("infeasible")]
    if not feasible:
        return None
    d = max(feasible, key=lambda d: (d.get("governing") or {}).get("utilisation") or 0.0) if len(feasible) > 1 \
        else feasible[0]
    fat = d.get("fatigue") if (d.get("fatigue") or {}).get("passed") is not None else None
    which = (f"the design of largest utilisation, of {len(feasible)}: " if len(feasible) > 1 else "") + d["design"]
    return d, which, fat


def utilisation_figure(v, shown, out: Path):
    """design_check_utilisation.png: each criterion's utilisation per DLC, with the limit."""
    d, which, fat = shown
    dlcs = list(d["dlcs"])
    names = [n for n in ORDER if any(n in d["dlcs"][k]["worst"] for k in dlcs)]
    if names:
        width_in = min(12.0, max(5.0, 0.45 * (len(names) + 1) * len(dlcs) + 2))
        fig, ax = figure(figsize=(width_in, 3.6), margins=(0.55, 0.75, 0.1, 0.4, 0))
        width, heights = 0.8 / max(len(dlcs), 1), [1.0]
        for j, label in enumerate(dlcs):
            entries = [d["dlcs"][label]["worst"].get(n) or {} for n in names]
            xs = [i + j * width for i in range(len(names))]
            bars = [min(e.get("utilisation") or 0.0, CLIP) for e in entries]
            heights += bars
            ax.bar(xs, bars, width, label=_dlc_name(label), color=f"C{j}")
            for x, e in zip(xs, entries):      # a criterion that fails with no utilisation (slack against 0)
                if (e.get("utilisation") or 0.0) > CLIP:
                    _clipped(ax, x, e["utilisation"])
                if e and e.get("passed") is None:          # not assessed: said, not drawn as a 0 that passes
                    ax.annotate("not\nassessed", (x, 0.0), textcoords="offset points", xytext=(0, 3), ha="center",
                                fontsize=5, color=f"C{j}")
                if e.get("passed") is False and e.get("utilisation") is None:
                    ax.plot(x, 1.05, "x", color=f"C{j}", ms=8)
                    ax.annotate("fails", (x, 1.05), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=6)
        if fat:
            x = len(names) + width * (len(dlcs) - 1) / 2
            heights.append(min(fat["utilisation"], CLIP))
            ax.bar(x, heights[-1], width, color="grey", label="fatigue (DLC 1.2, life x DFF)")
            if fat["utilisation"] > CLIP:
                _clipped(ax, x, fat["utilisation"])
        ticks = [n.replace("_", "\n") for n in names] + (["fatigue"] if fat else [])
        ax.set_xticks([i + width * (len(dlcs) - 1) / 2 for i in range(len(ticks))], ticks, fontsize=7)
        ax.axhline(1.0, color="k", lw=1, ls="--", label="limit")
        ax.set_ylabel(f"utilisation (clipped at {CLIP:g})", fontsize=8)
        ax.set_ylim(0, max(heights) * 1.15)
        ax.set_title(fit_text(which, width_in - 0.65, 8), fontsize=8)
        ax.legend(fontsize=7)
        return save_figure(fig, out / "design_check_utilisation.png", dpi=100)
    return None


def tension_figure(v, shown, out: Path):
    """design_check_tension.png: tendon tension extremes and slack share against wind speed."""
    d, which, _ = shown
    dlcs = list(d["dlcs"])
    groups = [(label, g) for label, dlc in d["dlcs"].items() for g in dlc["groups"] if g["wind_speed_m_s"] is not None]
    if len({g["wind_speed_m_s"] for _, g in groups}) > 1:     # against wind speed: more than one
        fig, (a1, a2) = figure(1, 2, figsize=(8.4, 3.6), margins=(0.55, 0.45, 0.1, 0.4, 0.75))
        for j, label in enumerate(dlcs):
            pts = sorted(((g["wind_speed_m_s"], g) for lab, g in groups if lab == label), key=lambda p: p[0])
            if not pts:
                continue
            x = [p[0] for p in pts]
            a1.plot(x, [p[1]["tension_max_N"] / 1e6 for p in pts], "o-", ms=4, color=f"C{j}", label=f"{label} max")
            a1.plot(x, [p[1]["tension_min_N"] / 1e6 for p in pts], "s--", ms=4, color=f"C{j}", label=f"{label} min (top)")
            a2.plot(x, [100 * p[1]["slack_fraction"] for p in pts], "o-", ms=4, color=f"C{j}", label=_dlc_name(label))
        fig.suptitle(fit_text(which, 8.0, 8), fontsize=8)
        a1.set_xlabel("wind speed at the hub (m/s)", fontsize=8)
        a1.set_ylabel("tendon top tension, over seeds (MN)", fontsize=8)
        a2.set_xlabel("wind speed at the hub (m/s)", fontsize=8)
        a2.set_ylabel("time a leg is slack (%)", fontsize=8)
        for a in (a1, a2):
            a.legend(fontsize=6)
            a.grid(alpha=0.3)
        return save_figure(fig, out / "design_check_tension.png", dpi=100)
    return None


def damage_figure(v, shown, out: Path):
    """design_check_damage.png: the lifetime fatigue damage of each DLC 1.2 wind-speed bin."""
    d, _, fat = shown
    bins = d["dlcs"].get("1.2", {}).get("groups", [])
    if fat and bins and all(g["damage"] is not None for g in bins):
        fig, ax = figure(figsize=(5.0, 3.2), margins=(0.75, 0.45, 0.1, 0.1, 0))
        life = v["criteria"]["fatigue"]["design_life_years"] * 365.25 * 86400.0
        ax.bar([g["wind_speed_m_s"] for g in bins],
               [(g["probability"] or 0.0) * life / g["span_s"] * g["damage"] for g in bins], 1.2)
        ax.set_xlabel("wind speed bin (m/s)", fontsize=8)
        ax.set_ylabel("lifetime damage of the bin", fontsize=8)
        ax.grid(alpha=0.3)
        return save_figure(fig, out / "design_check_damage.png", dpi=100)
    return None


def designs_figure(v, shown, out: Path):
    """design_check_designs.png: the designs over the first two design fields, pass or fail,
    with their slack share."""
    keys = list(dict.fromkeys(k for d_ in v["designs"] for k in d_["values"]))
    kx, ky = (keys + [None, None])[:2]
    # the map of the first two design fields, of the designs that set them (a list may set others)
    mapped = [d_ for d_ in v["designs"] if all(d_["values"].get(k) is not None for k in (kx, ky) if k)]
    if len(mapped) > 1 and kx:
        fig, ax = figure(figsize=(5.0, 3.8), margins=(0.7, 0.45, 0.45, 0.5, 0))
        for d_ in mapped:
            x = d_["values"].get(kx)
            y = d_["values"].get(ky) if ky else 0.0
            slack = max((g["slack_fraction"] for dlc in d_["dlcs"].values() for g in dlc["groups"]), default=None)
            style = ("x", "grey") if d_.get("infeasible") else ("o", "tab:green") if d_["passed"] else ("o", "tab:red")
            ax.plot(x, y, style[0], color=style[1], ms=9, mfc="none" if not d_["passed"] else style[1])
            if slack is not None:
                ax.annotate(f"{100 * slack:.2g} %", (x, y), textcoords="offset points", xytext=(6, 4), fontsize=7)
        ax.set_xlabel(axis_label(kx), fontsize=8)
        ax.set_ylabel(axis_label(ky) if ky else "", fontsize=8)
        if not ky:
            ax.set_yticks([])
        ax.set_title("designs: filled green pass, red fail, grey x infeasible; label: slack share", fontsize=7)
        ax.grid(alpha=0.3)
        return save_figure(fig, out / "design_check_designs.png", dpi=100)
    return None


FIGURES = (utilisation_figure, tension_figure, damage_figure, designs_figure)


def plots(v, out: Path, drawing=None) -> list:
    """The verdict's PNGs in ``out`` (FIGURES, each of the verdict and its governing design),
    drawn by ``drawing`` (a tlpgen.files.FigureProcess) if given; none when no design is feasible."""
    shown = _governing(v)
    if shown is None:
        return []
    if drawing is None:
        return [p for p in (fn(v, shown, Path(out)) for fn in FIGURES) if p is not None]
    for fn in FIGURES:
        drawing.submit(fn, v, shown, Path(out))
    return [p for p in drawing.results() if p is not None]


# what design-check writes into a sweep folder: removed by a sweep run and by a check that is refused
# (they are of the cases as they were), so that none can be read as today's
VERDICT_FILES = ("DESIGN_CHECK.md", "design_check.json", "design_check_utilisation.png", "design_check_tension.png",
                 "design_check_damage.png", "design_check_designs.png")


def write(v, out, drawing=None) -> list:
    """DESIGN_CHECK.md, design_check.json and the plots in the sweep folder ``out`` (drawn by
    ``drawing``, a tlpgen.files.FigureProcess, if given)."""
    out = Path(out)
    text = markdown(v)
    files = plots(v, out, drawing)
    text += "\n" + "\n".join(f"![{p.stem}]({p.name})" for p in files) + "\n"
    return [atomic_write(out / "DESIGN_CHECK.md", text.encode()),
            atomic_write(out / "design_check.json", (as_json(v) + "\n").encode()), *files]


def as_json(v) -> str:
    """The verdict as strict JSON: a number past every limit (an infinite utilisation) as the
    string "inf", anything else not a JSON value as its text."""
    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return "inf" if x > 0 else "-inf" if x < 0 else None
        if isinstance(x, dict):
            return {k: clean(y) for k, y in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(y) for y in x]
        return x
    return json.dumps(clean(v), indent=1, default=str, allow_nan=False)
