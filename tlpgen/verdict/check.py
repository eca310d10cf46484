"""`tlpgen design-check OUT`: the verdict on a finished sweep. The cases are grouped (a design, a
DLC and its conditions: the cases that differ only in their seeds), each group's characteristic
extremes taken by the criteria's method (tlpgen.verdict.extremes), every criterion
(tlpgen.verdict.criteria) evaluated per group, per DLC (its worst group) and per design (its worst
DLC), the tendons' lifetime fatigue summed over DLC 1.2's bins; written as DESIGN_CHECK.md,
design_check.json and plots. The verdict passes only if every design passes every criterion it
was assessed on, every case ran to its end, and no design is infeasible."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .criteria import CRITERIA, parse as default_criteria
from .extremes import over_seeds

SWEEP_DLC = "sweep"            # the DLC label of cases that are not a DLC's (no partial safety factor: 1)


def _group_key(r):
    design = {k: v for k, v in r.items() if k.startswith("design_")}
    what = r.get("dlc_group") or json.dumps({k: r.get(k) for k in sorted(r) if k.startswith("sea_") and
                                             k != "sea_WaveSeed" or k in ("wind_speed_m_s", "heading_deg")},
                                            default=str)
    return json.dumps([r.get("platform"), design, r.get("dlc") or SWEEP_DLC, what], sort_keys=True, default=str)


def design_label(r) -> str:
    """A row's design: its platform and design values."""
    design = {k[7:]: v for k, v in r.items() if k.startswith("design_") and v is not None}
    return r.get("platform", "") + ("" if not design else " (" + ", ".join(f"{k}={v:.4g}" for k, v in design.items()) + ")")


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
    # beside the chosen method, the cheap ones (POT's bootstrap of GPD fits, about 2 s a group and
    # quantity, only when it is the method)
    every = {"raw": max(raw), "mean_of_maxima": float(np.mean(raw)),
             "rayleigh": float(np.mean([r[f"{quantity}_mpm_{unit}"] for r in rows])),
             "gumbel": over_seeds(raw, "gumbel", ratio)["value"] if len(raw) >= 5 else None}
    if method == "rayleigh":
        chosen = dict(value=every["rayleigh"], method="rayleigh", ci=None,
                      note="mean over seeds of each case's Rayleigh MPM over its own window")
    else:
        chosen = over_seeds(raw, method, ratio, kept, span)
    return {**chosen, "all_methods": every, "seeds": len(rows)}


def _entry(name, value, limit, u, strict=False, note="", **extra):
    passed = None if u is None else (u < 1.0 if strict else u <= 1.0)
    return dict(criterion=name, what=CRITERIA[name]["what"], unit=CRITERIA[name]["unit"], value=value, limit=limit,
                utilisation=u, passed=passed, note=note, **extra)


def evaluate_group(rows, details, criteria) -> list:
    """Every criterion of one group (cases that differ in their seeds), as entries: criterion,
    value, limit, utilisation, passed (None: not assessed), note, and the extreme's method and
    confidence interval."""
    ex = criteria["extremes"]
    gamma = float(rows[0].get("safety_factor") or 1.0)
    T0, depth = rows[0]["pretension_N"], rows[0]["water_depth_m"]
    out = []
    c = criteria.get("tendon_min_tension")
    if c is not None:
        low = characteristic(rows, details, "tension_low", "N", ex)
        t_min = -low["value"] + 0.0
        limit = c["margin"] * T0
        u = gamma * (T0 - t_min) / (T0 - limit)
        out.append(_entry("tendon_min_tension", t_min, limit, u, strict=True, method=low["method"],
                          ci=None if low["ci"] is None else [-low["ci"][1], -low["ci"][0]],
                          note=f"u = {gamma:g} (T0 - T_min) / (T0 - limit), T0 = {T0:.4g} N"))
    c, high = criteria.get("tendon_strength"), characteristic(rows, details, "tension_max", "N", ex)
    t_mean = float(np.mean([r["tension_mean_N"] for r in rows]))
    if c is not None:
        g_env = gamma if c["gamma_env"] is None else c["gamma_env"]
        design = c["gamma_mean"] * t_mean + g_env * (high["value"] - t_mean)
        if c["mbl"] is None:
            out.append(_entry("tendon_strength", design, None, None, method=high["method"], ci=high["ci"],
                              note="not assessed: give criteria.tendon_strength.mbl (the tendon's minimum "
                                   "breaking load, N)"))
        else:
            limit = c["mbl"] / c["material_factor"]
            out.append(_entry("tendon_strength", design, limit, design / limit, method=high["method"], ci=high["ci"],
                              note=f"T_d = {c['gamma_mean']:g} T_mean + {g_env:g} (T_max - T_mean), T_mean "
                                   f"{t_mean:.4g} N, T_max {high['value']:.4g} N; limit MBL / {c['material_factor']:g}"))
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
        limit = c.get("share_of_depth") or c.get("limit") or c.get("limit_deg")
        value = ext["value"] * factor
        out.append(_entry(name, value, limit, value / limit, method=ext["method"],
                          ci=None if ext["ci"] is None else [v * factor for v in ext["ci"]],
                          note="serviceability: unfactored"))
    return out


def check(out) -> dict:
    """The verdict on the sweep folder ``out`` (tlpgen.sweeps.store's), as data: designs (each
    with its DLCs, their worst group per criterion, fatigue, passed), passed, and the inputs."""
    from ..sweeps.store import read_details, read_state, read_table
    out = Path(out)
    state = read_state(out)
    criteria = state.get("criteria") or default_criteria(None)
    rows = read_table(out)
    need = ("pretension_N", "tension_low_raw_N", "tension_mean_N", "fatigue_span_s")
    old = [r["case"] for r in rows if r.get("status") == "ok" and any(k not in r for k in need)]
    if old:
        raise InputError(f"{out}: {len(old)} finished cases have no verdict columns (written by an older tlpgen, "
                         f"e.g. case {old[0]}): run the sweep again into this folder, which reruns them")
    details = read_details(out, [r["case"] for r in rows if r.get("status") == "ok"])
    designs = {}
    for r in rows:
        designs.setdefault(design_label(r), []).append(r)
    verdict = dict(folder=str(out), sweep=state.get("name"), cases=len(rows), criteria=criteria, designs=[])
    for label, mine in designs.items():
        d = dict(design=label, values={k[7:]: v for k, v in mine[0].items() if k.startswith("design_")},
                 cases=len(mine), dlcs={}, problems=[])
        bad = [r for r in mine if r.get("status") != "ok"]
        if any(r.get("status") == "infeasible" for r in bad):
            d.update(passed=False, infeasible=bad[0].get("message"))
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
            entries = evaluate_group(g, details, criteria)
            dlc["groups"].append(dict(group=g[0].get("dlc_group") or _describe(g[0]), seeds=len(g),
                                      wind_speed_m_s=g[0].get("wind_speed_m_s"), probability=g[0].get("probability"),
                                      slack_fraction=max(r["slack_fraction"] for r in g),
                                      tension_max_N=max(r["tension_max_N"] for r in g),
                                      tension_min_N=min(r["tension_min_N"] for r in g),
                                      damage=float(np.mean([r["damage_max"] for r in g])) if "damage_max" in g[0] else None,
                                      span_s=float(np.mean([r["fatigue_span_s"] for r in g])), criteria=entries))
            for e in entries:
                w = dlc["worst"].get(e["criterion"])
                if w is None or _worse(e, w):
                    dlc["worst"][e["criterion"]] = dict(e, group=dlc["groups"][-1]["group"], dlc=label_dlc)
        d["fatigue"] = _fatigue(d, criteria)
        assessed = [e for dlc in d["dlcs"].values() for e in dlc["worst"].values() if e["passed"] is not None]
        if d["fatigue"] and d["fatigue"]["passed"] is not None:
            assessed.append(d["fatigue"])
        d["passed"] = bool(assessed) and all(e["passed"] for e in assessed) and not d["problems"]
        # the governing criterion: a failing one before a passing one, a number before none, the largest u
        d["governing"] = max(assessed, key=lambda e: (e["passed"] is False, e["utilisation"] is not None,
                                                      e["utilisation"] or 0.0), default=None)
        verdict["designs"].append(d)
    verdict["passed"] = bool(verdict["designs"]) and all(d["passed"] for d in verdict["designs"])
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


def _fatigue(d, criteria):
    """The lifetime damage of a design over its DLC 1.2 groups (tlpgen.verdict.fatigue)."""
    from .fatigue import lifetime_damage
    c = criteria.get("fatigue")
    groups = d["dlcs"].get("1.2", {}).get("groups", [])
    if c is None or not groups:
        return None
    if c.get("sn_curve") is None:
        return dict(criterion="fatigue", what=CRITERIA["fatigue"]["what"], unit="-", value=None, limit=1.0,
                    utilisation=None, passed=None, note="not assessed: give criteria.fatigue.sn_curve (a preset's "
                                                        "name and the tendon's area)")
    per_bin = [(g["probability"] or 0.0, g["span_s"], g["damage"] or 0.0) for g in groups]
    covered = sum(p for p, _, _ in per_bin)
    damage = lifetime_damage(per_bin, c["design_life_years"])
    value = damage * c["dff"]
    note = (f"Miner's sum over {len(groups)} bins of DLC 1.2, {c['design_life_years']:g} years, DFF {c['dff']:g}, "
            f"S-N curve {c['sn_curve']['name']} ({c['sn_curve']['source']}), area {c['sn_curve']['area']:g} m^2")
    if covered < 1 - 1e-3:
        note += f"; PARTIAL: the bins run carry {100 * covered:.3g} % of the operating time"
    return dict(criterion="fatigue", what=CRITERIA["fatigue"]["what"], unit="-", value=value, limit=1.0,
                utilisation=value, passed=value <= 1.0, note=note, damage=damage, covered=covered)
