"""`tlpgen design-check OUT`: the verdict on a finished sweep. The cases are read from their case
files, each checked against its digest (the results table is a view of them, not trusted), and
grouped (a design, a DLC and its conditions: the cases that differ only in their seeds); each
group's characteristic extremes are taken by the criteria's method (tlpgen.verdict.extremes),
every criterion (tlpgen.verdict.criteria) evaluated per group, per DLC (its worst group) and per
design (its worst DLC), the tendons' lifetime fatigue summed over DLC 1.2's bins (a fatigue DLC
is judged by fatigue and slack: its partial safety factor is 1.0, not an ultimate check); written as
DESIGN_CHECK.md, design_check.json and plots. A design's verdict is PASS when every criterion
was assessed and passes, FAIL when one fails or the design is infeasible, INCOMPLETE when none
fails but one could not be assessed (a missing input, part of the fatigue bins); the sweep's
is PASS only if every design's is."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .criteria import CRITERIA, parse as default_criteria
from .extremes import over_seeds, rayleigh_level

SWEEP_DLC = "sweep"            # the DLC label of cases that are not a DLC's (no partial safety factor: 1)


# a row's columns that define its case (tlpgen.sweeps.runner.labels and inputs), the seeds apart
CONDITIONS = ("platform", "dlc", "dlc_kind", "dlc_group", "safety_factor", "probability", "window_s", "wind_speed_m_s",
              "turbulence_intensity", "roughness_m", "heading_deg")
SEEDS = ("seed", "sea_WaveSeed")
# the columns every criterion reads, each a finite number in a finished case's row
NEEDED = ("pretension_N", "water_depth_m", "tension_low_raw_N", "tension_low_mpm_N", "tension_max_raw_N",
          "tension_mean_N", "tendon_weight_N", "slack_fraction", "fatigue_span_s")


def _group_key(r):
    """The cases that differ only in their seeds share a key: every other column of their case."""
    return json.dumps({k: r.get(k) for k in sorted(r) if k in CONDITIONS or k.startswith(("design_", "sea_"))
                       and k not in SEEDS}, sort_keys=True, default=str)


def design_label(r) -> str:
    """A row's design: its platform and design values (tlpgen.sweeps.design.label)."""
    from ..sweeps.design import label
    design = {k[7:]: v for k, v in r.items() if k.startswith("design_") and v is not None}
    return r.get("platform", "") + ("" if not design else f" ({label(design)})")


def characteristic(rows, details, quantity, unit, extremes):
    """A group's characteristic extreme of a measure (tlpgen.verdict.measures.EXTREMES) by the
    criteria's method, with the others beside it for the report."""
    method = extremes["method"]
    raw = [r[f"{quantity}_raw_{unit}"] for r in rows]
    windows = [r.get("window_s") or (r.get("fatigue_span_s") or 0.0) for r in rows]
    window = float(np.mean(windows)) if windows else 0.0
    ratio = (extremes.get("target_s") or window) / window if window > 0 else 1.0
    kept = [(details.get(r["case"]) or {}).get("peaks", {}).get(quantity) or {} for r in rows]
    span = sum((details.get(r["case"]) or {}).get("span_s", 0.0) for r in rows)
    # each case's Rayleigh MPM over the target duration (its up-crossings scaled), from its terms
    terms = [(details.get(r["case"]) or {}).get("mpm", {}).get(quantity) or {} for r in rows]
    mpm = [rayleigh_level(t["mean"], t["sigma"], t["crossings"], ratio) if "sigma" in t else r[f"{quantity}_mpm_{unit}"]
           for r, t in zip(rows, terms)]
    # beside the chosen method, the cheap ones (POT's bootstrap of GPD fits, about 2 s a group and
    # quantity, only when it is the method)
    every = {"raw": max(raw), "mean_of_maxima": float(np.mean(raw)), "rayleigh": float(np.mean(mpm)),
             "gumbel": over_seeds(raw, "gumbel", ratio)["value"] if len(raw) >= 5 else None}
    if method == "rayleigh":
        chosen = dict(value=every["rayleigh"], method="rayleigh", ci=None,
                      note=f"mean over seeds of each case's Rayleigh MPM over {ratio * window:.4g} s")
    else:
        chosen = over_seeds(raw, method, ratio, kept, span)
    if ratio != 1.0 and chosen["method"] != method:
        chosen["unconverted"] = (f"extremes.target_s = {extremes['target_s']:g} s asks for {method}, which fell back to "
                                 f"{chosen['method']} ({chosen.get('note', '')}), and that converts no duration: more "
                                 "seeds, or method rayleigh")
    return {**chosen, "all_methods": every, "seeds": len(rows)}


def _entry(name, value, limit, u, strict=False, note="", ext=None, factored=None, **extra):
    """A criterion's entry; ``ext`` the characteristic extreme it reads (its method, interval and the
    other methods' values go beside it), ``factored`` the map from the extreme to the value judged
    (a safety factor's), which its interval goes through too."""
    passed = None if u is None else (u < 1.0 if strict else u <= 1.0)
    if ext is not None:
        f = factored or (lambda x: x)
        ci = None if ext.get("ci") is None else sorted(f(x) for x in ext["ci"])
        extra.update(method=ext["method"], ci=ci,
                     all_methods={k: None if x is None else f(x) for k, x in ext["all_methods"].items()})
        if ext.get("note"):
            note = f"{note}; {ext['note']}" if note else ext["note"]
        if ext.get("unconverted"):          # asked for another duration, which the fallback cannot give
            passed, note = None, f"not assessed: {ext['unconverted']}; {note}"
    return dict(criterion=name, what=CRITERIA[name]["what"], unit=CRITERIA[name]["unit"], value=value, limit=limit,
                utilisation=u, passed=passed, note=note, **extra)


def evaluate_group(rows, details, criteria) -> list:
    """Every criterion of one group (cases that differ in their seeds), as entries: criterion,
    value, limit, utilisation, passed (None: not assessed), note, and the extreme's method and
    confidence interval."""
    ex = criteria["extremes"]
    gamma = float(rows[0].get("safety_factor") or 1.0)
    T0, depth = rows[0]["pretension_N"], rows[0]["water_depth_m"]
    weight = float(rows[0]["tendon_weight_N"])
    out = []
    c = criteria.get("tendon_min_tension")
    if c is not None:        # the bottom tension (tlpgen.verdict.measures), factored from its mean
        low = characteristic(rows, details, "tension_low", "N", ex)
        t0b = T0 - weight
        tb_mean = float(np.mean([r["tension_mean_N"] for r in rows])) - weight
        limit = c["margin"] * t0b
        bottom_design = lambda extreme: tb_mean - gamma * (tb_mean + extreme)      # extreme = -T_min
        t_min = -low["value"] + 0.0
        u = gamma * (tb_mean - t_min) / (tb_mean - limit) if tb_mean > limit else math.inf
        slack_seeds = sum(1 for r in rows if -r["tension_low_raw_N"] <= 0.0)
        entry = _entry("tendon_min_tension", bottom_design(low["value"]), limit, u, strict=True, ext=low,
                       factored=bottom_design,
                       note=f"T_d = T_mean - {gamma:g} (T_mean - T_min), bottom tension (top less the tendon's "
                            f"weight {weight:.4g} N): T_mean {tb_mean:.4g} N, T_min {t_min:.4g} N, at rest "
                            f"{t0b:.4g} N; u = {gamma:g} (T_mean - T_min) / (T_mean - limit)")
        if slack_seeds and entry["passed"] is not None:      # a tendon that lost its tension fails, whatever the method
            reason = f"{slack_seeds} of {len(rows)} seeds went slack"
            entry.update(passed=False, reason=reason, note=entry["note"] + f"; {reason} (bottom tension 0): fails")
        out.append(entry)
    c, high = criteria.get("tendon_strength"), characteristic(rows, details, "tension_max", "N", ex)
    t_mean = float(np.mean([r["tension_mean_N"] for r in rows]))
    if c is not None:
        g_env = gamma if c["gamma_env"] is None else c["gamma_env"]
        factored = lambda extreme: c["gamma_mean"] * t_mean + g_env * (extreme - t_mean)
        design = factored(high["value"])
        if c["mbl"] is None:
            out.append(_entry("tendon_strength", design, None, None, ext=high, factored=factored,
                              note="not assessed: give criteria.tendon_strength.mbl (the tendon's minimum "
                                   "breaking load, N)"))
        else:
            limit = c["mbl"] / c["material_factor"]
            out.append(_entry("tendon_strength", design, limit, design / limit, ext=high, factored=factored,
                              note=f"T_d = {c['gamma_mean']:g} T_mean + {g_env:g} (T_max - T_mean), top tension: "
                                   f"T_mean {t_mean:.4g} N, T_max {high['value']:.4g} N; limit MBL / "
                                   f"{c['material_factor']:g}"))
    if criteria.get("snap_load") is not None:
        snaps = [r.get("snap_max_N") for r in rows]
        strength = criteria.get("tendon_strength") or CRITERIA["tendon_strength"]
        if not any(s is not None for s in snaps):
            out.append(_entry("snap_load", 0.0, None, 0.0, note="no slack, no snap"))
        elif strength.get("mbl") is None:
            out.append(_entry("snap_load", max(s for s in snaps if s is not None), None, None,
                              note="not assessed: give criteria.tendon_strength.mbl"))
        else:
            peak = max(s for s in snaps if s is not None)
            g_env = gamma if strength["gamma_env"] is None else strength["gamma_env"]
            design = strength["gamma_mean"] * t_mean + g_env * (peak - t_mean)
            limit = strength["mbl"] / strength["material_factor"]
            out.append(_entry("snap_load", design, limit, design / limit,
                              note=f"the largest snap peak over the seeds, {peak:.4g} N, factored as tendon_strength; "
                                   "quasi-static tendons (no tendon dynamics)"))
    c = criteria.get("slack")
    if c is not None:
        share = max(r["slack_fraction"] for r in rows)
        events = max(r.get("slack_events_legs") or 0 for r in rows)
        u = share / c["limit"] if c["limit"] > 0 else (0.0 if share == 0 else None)
        entry = _entry("slack", share, c["limit"], u, note=f"largest over the seeds; {events} slack episodes (legs)")
        if u is None:
            entry["passed"] = False
        out.append(entry)
    for name, quantity, unit, factor in (("offset", "surge_abs", "m", 1.0 / depth),
                                         ("nacelle_acceleration", "nacelle_acc", "m_s2", 1.0),
                                         ("pitch", "pitch_abs", "rad", 180.0 / math.pi)):
        c = criteria.get(name)
        if c is None:
            continue
        ext = characteristic(rows, details, quantity, unit, ex)
        limit = next(c[k] for k in ("share_of_depth", "limit", "limit_deg") if c.get(k) is not None)
        value = ext["value"] * factor
        out.append(_entry(name, value, limit, value / limit, ext=ext, factored=lambda x, f=factor: x * f,
                          note="serviceability: unfactored"))
    return out


def check(out) -> dict:
    """The verdict on the sweep folder ``out`` (tlpgen.sweeps.store's), as data: designs (each
    with its DLCs, their worst group per criterion, fatigue, passed), passed, and the inputs."""
    from ..sweeps.store import read_cases, read_state
    out = Path(out)
    state = read_state(out)
    if "criteria_section" not in state:
        raise InputError(f"{out}: its sweep state has no criteria (written by an older tlpgen): run `tlpgen sweep` "
                         "with its file into this folder, which reuses the finished cases")
    criteria = default_criteria(state["criteria_section"], f"{out / 'sweep.json'}: criteria")
    rows, details, problems = read_cases(out, state["ids"])
    if problems:
        raise InputError(f"{out}: {len(problems)} of the sweep's {len(dict.fromkeys(state['ids']))} cases cannot be "
                         f"judged ({problems[0]}{'; ...' if len(problems) > 1 else ''}): run `tlpgen sweep` with its "
                         "file into this folder, which runs those and no other")
    for r in rows:
        if r.get("status") != "ok":
            continue
        missing = [k for k in NEEDED if k not in r]
        if missing:
            raise InputError(f"{out}: case {r['case']} has no verdict column {missing[0]} (written by an older tlpgen): "
                             "run the sweep again into this folder, which reruns it")
        bad = [k for k in NEEDED if not (isinstance(r[k], (int, float)) and math.isfinite(r[k]))]
        if bad:
            raise InputError(f"{out}: case {r['case']}: {bad[0]} = {r[bad[0]]!r} is not a finite number: its case "
                             "file is not one a run wrote; delete it and run the sweep again")
    designs = {}
    for r in rows:
        designs.setdefault(design_label(r), []).append(r)
    verdict = dict(folder=str(out), sweep=state.get("name"), cases=len(rows), criteria=criteria, designs=[])
    for label, mine in designs.items():
        d = dict(design=label, values={k[7:]: v for k, v in mine[0].items() if k.startswith("design_")},
                 cases=len(mine), dlcs={}, problems=[])
        bad = [r for r in mine if r.get("status") != "ok"]
        if any(r.get("status") == "infeasible" for r in bad):
            d.update(passed=False, verdict="FAIL", infeasible=bad[0].get("message"), not_assessed=[])
            verdict["designs"].append(d)
            continue
        if bad:
            d["problems"] = [f"case {r['case']}: {r.get('status')}: {r.get('message')}" for r in bad]
        groups = {}
        for r in mine:
            if r.get("status") == "ok":
                groups.setdefault(_group_key(r), []).append(r)
        for key, g in groups.items():
            label_dlc = g[0].get("dlc") or SWEEP_DLC
            dlc = d["dlcs"].setdefault(label_dlc, dict(kind=g[0].get("dlc_kind") or "sweep", groups=[], worst={}))
            # a fatigue DLC (1.2, PSF 1.0) is judged by the lifetime fatigue and slack, not by ultimate criteria
            entries = evaluate_group(g, details, criteria if dlc["kind"] != "fatigue" else _slack_only(criteria))
            dlc["groups"].append(dict(group=g[0].get("dlc_group") or _describe(g[0]), seeds=len(g),
                                      wind_speed_m_s=g[0].get("wind_speed_m_s"), probability=g[0].get("probability"),
                                      slack_fraction=max(r["slack_fraction"] for r in g),
                                      tension_max_N=max(r["tension_max_N"] for r in g),
                                      tension_min_N=min(r["tension_min_N"] for r in g),
                                      damage=_damage(g, details, criteria),
                                      span_s=float(np.mean([r["fatigue_span_s"] for r in g])), criteria=entries))
            for e in entries:
                w = dlc["worst"].get(e["criterion"])
                if w is None or _worse(e, w):
                    dlc["worst"][e["criterion"]] = dict(e, group=dlc["groups"][-1]["group"], dlc=label_dlc)
        d["fatigue"] = _fatigue(d, criteria)
        entries = [e for dlc in d["dlcs"].values() for e in dlc["worst"].values()] + ([d["fatigue"]] if d["fatigue"]
                                                                                       else [])
        judged = {e["criterion"] for e in entries}
        for name in CRITERIA:            # on, but no case judged it (a sweep of DLC 1.2 alone: no ultimate case)
            if name != "fatigue" and criteria.get(name) is not None and name not in judged:
                entries.append(dict(_entry(name, None, None, None, note="not assessed: no ultimate case (DLC 1.6, "
                                           "6.1, or a plain sweep's) judged it"), dlc=None, group=None))
        assessed = [e for e in entries if e["passed"] is not None]
        d["not_assessed"] = list(dict.fromkeys(f"{e['criterion']} ({e['note'].removeprefix('not assessed: ')})"
                                               for e in entries if e["passed"] is None))
        failed = any(e["passed"] is False for e in assessed) or bool(d["problems"])
        d["verdict"] = "FAIL" if failed else "INCOMPLETE" if d["not_assessed"] or not assessed else "PASS"
        d["passed"] = d["verdict"] == "PASS"
        # the governing criterion: a failing one before a passing one, a number before none, the largest u
        d["governing"] = max(assessed, key=lambda e: (e["passed"] is False, e["utilisation"] is not None,
                                                      e["utilisation"] or 0.0), default=None)
        verdict["designs"].append(d)
    kinds = [d.get("verdict", "FAIL") for d in verdict["designs"]]
    verdict["verdict"] = ("PASS" if kinds and all(k == "PASS" for k in kinds) else
                          "FAIL" if not kinds or "FAIL" in kinds else "INCOMPLETE")
    verdict["passed"] = verdict["verdict"] == "PASS"
    return verdict


def _worse(a, b):
    ua = math.inf if a["utilisation"] is None and a["passed"] is False else (a["utilisation"] or 0.0)
    ub = math.inf if b["utilisation"] is None and b["passed"] is False else (b["utilisation"] or 0.0)
    return ua > ub


def _describe(r):
    parts = [f"{r.get('sea_WaveHs_m', '-')} m / {r.get('sea_WaveTp_s', '-')} s"]
    if r.get("wind_speed_m_s"):
        parts.append(f"wind {r['wind_speed_m_s']:g} m/s")
    if r.get("heading_deg"):
        parts.append(f"heading {r['heading_deg']:g} deg")
    return ", ".join(parts)


def _slack_only(criteria):
    """What a fatigue DLC is judged on besides the lifetime fatigue: slack (a TLP's tendons stay
    taut in normal operation); the factored ultimate criteria belong to the ultimate DLCs."""
    return {"extremes": criteria["extremes"], "slack": criteria.get("slack")}


def _damage(rows, details, criteria):
    """A group's Miner damage over its window, the mean over its seeds of the worst leg's, on the
    criteria's S-N curve (from each case's rainflow cycles); None without a curve."""
    from .fatigue import worst_leg_damage
    curve = (criteria.get("fatigue") or {}).get("sn_curve")
    if curve is None:
        return None
    return float(np.mean([worst_leg_damage((details.get(r["case"]) or {}).get("cycles") or {}, curve) for r in rows]))


def _fatigue(d, criteria):
    """The lifetime damage of a design over its DLC 1.2 groups (tlpgen.verdict.fatigue)."""
    from .fatigue import lifetime_damage
    c = criteria.get("fatigue")
    groups = d["dlcs"].get("1.2", {}).get("groups", [])
    if c is None:
        return None
    if c.get("sn_curve") is None:
        return _entry("fatigue", None, 1.0, None, note="not assessed: give criteria.fatigue.sn_curve (a preset's "
                                                        "name and the tendon's area), or fatigue: false to leave it out")
    if not groups:
        return _entry("fatigue", None, 1.0, None, note="not assessed: the sweep has no DLC 1.2 cases (the lifetime "
                                                        "fatigue sums DLC 1.2's bins), or fatigue: false to leave it out")
    # a bin run more than once (other windows, other turbulence) counts once: its damage rate the
    # mean of its groups'
    bins = {}
    for g in groups:
        bins.setdefault(g["wind_speed_m_s"], []).append(g)
    per_bin = [(bs[0]["probability"] or 0.0, 1.0, float(np.mean([(g["damage"] or 0.0) / g["span_s"] for g in bs])))
               for bs in bins.values()]
    covered = sum(p for p, _, _ in per_bin)
    damage = lifetime_damage(per_bin, c["design_life_years"])
    value = damage * c["dff"]
    note = (f"Miner's sum over {len(bins)} bins of DLC 1.2, {c['design_life_years']:g} years, DFF {c['dff']:g}, "
            f"S-N curve {c['sn_curve']['name']} ({c['sn_curve']['source']}), area {c['sn_curve']['area']:g} m^2")
    note += ("; the bins' probabilities are of the operating time, so the whole design life is taken as "
             "operating (idle and parked time counted as operating: conservative)")
    entry = _entry("fatigue", value, 1.0, value, note=note, damage=damage, covered=covered)
    if covered < 1 - 1e-3 and entry["passed"]:      # a part of the bins can fail a design, never pass it
        entry.update(passed=None, note=f"not assessed: the bins run carry {100 * covered:.3g} % of the operating "
                                       f"time (run every bin of DLC 1.2); over those, {note}")
    return entry
