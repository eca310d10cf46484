"""Tendon fatigue: rainflow counting by fatpack (a maintained library), S-N curves by their
parameters (DNV-RP-C203 curves as named presets), Palmgren-Miner damage and 1-Hz
damage-equivalent loads in pCrunch's convention (WISDEM/pCrunch ``FatigueParams.compute_del``):
ranges from ``fatpack.find_rainflow_ranges(y, k=256)`` counted in 100 bins
(``fatpack.find_range_count``), DEL = (sum n_i S_i^m / T)^(1/m) with T the series' span, s."""
from __future__ import annotations

import numpy as np

from ..errors import InputError, check_keys, check_number

RAINFLOW_K = 256          # fatpack's reversal levels (pCrunch's)
RAINFLOW_BINS = 100       # range bins (pCrunch's default)
DEL_EXPONENTS = (3, 4, 5, 10)   # Woehler exponents of the DELs (the issue's; pCrunch's usual set)
SN_SOURCE = "DNV-RP-C203 (October 2024)"
# S-N curves (stress ranges in MPa): N = 10^log_a1 S^-m1 up to n_switch cycles, 10^log_a2 S^-m2
# beyond (m2, log_a2 None: one slope). Values of DNV-RP-C203 (2024) Tables 2-1, 2-2 and 2-4.
SN_PRESETS = {
    "D-seawater-cp": dict(m1=3.0, log_a1=11.764, m2=5.0, log_a2=15.606, n_switch=1e6,
                          source=f"{SN_SOURCE} Table 2-2, D, seawater with cathodic protection"),
    "E-seawater-cp": dict(m1=3.0, log_a1=11.610, m2=5.0, log_a2=15.350, n_switch=1e6,
                          source=f"{SN_SOURCE} Table 2-2, E, seawater with cathodic protection"),
    "F-seawater-cp": dict(m1=3.0, log_a1=11.455, m2=5.0, log_a2=15.091, n_switch=1e6,
                          source=f"{SN_SOURCE} Table 2-2, F, seawater with cathodic protection"),
    "F1-seawater-cp": dict(m1=3.0, log_a1=11.299, m2=5.0, log_a2=14.832, n_switch=1e6,
                           source=f"{SN_SOURCE} Table 2-2, F1, seawater with cathodic protection"),
    "D-air": dict(m1=3.0, log_a1=12.164, m2=5.0, log_a2=15.606, n_switch=1e7,
                  source=f"{SN_SOURCE} Table 2-1, D, in air"),
    "D-free-corrosion": dict(m1=3.0, log_a1=11.687, m2=None, log_a2=None, n_switch=None,
                             source=f"{SN_SOURCE} Table 2-4, D, seawater with free corrosion"),
}
SN_KEYS = ("curve", "m1", "log_a1", "m2", "log_a2", "n_switch", "area", "source")


def sn_curve(spec, where: str = "fatigue.sn_curve") -> dict:
    """An S-N curve from a preset's name (:data:`SN_PRESETS`) or a mapping of m1, log_a1 and,
    for two slopes, m2, log_a2, n_switch (stress in MPa), with ``area``: the tendon's
    cross-section, m^2, that turns its tension (N) into stress; checked, one line per fault."""
    if isinstance(spec, str):
        spec = {"curve": spec}
    if not isinstance(spec, dict):
        raise InputError(f"{where}: must be a preset's name ({', '.join(SN_PRESETS)}) or a mapping of "
                         "m1, log_a1 (and m2, log_a2, n_switch for two slopes), area")
    check_keys(where, spec, SN_KEYS)
    out = {}
    if "curve" in spec:
        if spec["curve"] not in SN_PRESETS:
            raise InputError(f"{where}.curve = {spec['curve']!r}: must be one of {', '.join(SN_PRESETS)} (or give m1, "
                             "log_a1 ... instead)")
        out.update(SN_PRESETS[spec["curve"]], name=spec["curve"])
    elif not all(k in spec for k in ("m1", "log_a1")):
        raise InputError(f"{where}: an S-N curve needs its parameters: m1 and log_a1 (and m2, log_a2, n_switch for a "
                         f"second slope), or a preset's name as curve ({', '.join(SN_PRESETS)})")
    else:
        out.update(m2=None, log_a2=None, n_switch=None, name="user", source=spec.get("source", "user's parameters"))
    for key in ("m1", "log_a1", "m2", "log_a2", "n_switch"):
        if key in spec and spec[key] is not None:
            out[key] = check_number(f"{where}.{key}", spec[key], **{
                "m1": dict(allowed="> 0 and <= 20", ok=lambda v: 0 < v <= 20),
                "m2": dict(allowed="> 0 and <= 20", ok=lambda v: 0 < v <= 20),
                "log_a1": dict(allowed="from 1 to 40", ok=lambda v: 1 <= v <= 40),
                "log_a2": dict(allowed="from 1 to 40", ok=lambda v: 1 <= v <= 40),
                "n_switch": dict(allowed="from 1e3 to 1e12 cycles", ok=lambda v: 1e3 <= v <= 1e12)}[key])
    if (out["m2"] is None) != (out["n_switch"] is None) or (out["m2"] is None) != (out["log_a2"] is None):
        raise InputError(f"{where}: a second slope needs m2, log_a2 and n_switch together")
    if "area" not in spec:
        raise InputError(f"{where}.area: the tendon's steel cross-section, m^2, is needed to turn its tension into "
                         "stress")
    out["area"] = check_number(f"{where}.area", spec["area"], "> 0 and <= 100 m^2", lambda v: 0 < v <= 100, "m^2")
    out["source"] = str(spec.get("source", out["source"]))
    return out


def range_counts(series, bins: int = RAINFLOW_BINS):
    """(counts, ranges) of a series' rainflow cycles (fatpack), the ranges in ``bins`` equal bins
    (their centres, the series' units); a series without reversals has none."""
    import fatpack
    y = np.asarray(series, float)
    if y.size < 3 or not np.all(np.isfinite(y)) or np.ptp(y) == 0:
        return np.zeros(0), np.zeros(0)
    try:
        ranges = fatpack.find_rainflow_ranges(y, k=RAINFLOW_K)
    except (ValueError, IndexError):        # fewer than the reversals a cycle needs
        return np.zeros(0), np.zeros(0)
    if ranges.size == 0:
        return np.zeros(0), np.zeros(0)
    n, s = fatpack.find_range_count(ranges, bins)
    return np.asarray(n, float), np.asarray(s, float)


def damage_equivalent_load(counts, ranges, span: float, m: float) -> float:
    """The 1-Hz damage-equivalent load range (the ranges' units): (sum n S^m / span)^(1/m), span
    in s (pCrunch's DEL)."""
    if not span > 0 or counts.size == 0:
        return 0.0
    return float(np.sum(counts * ranges ** m) / span) ** (1.0 / m)


def cycles_to_failure(curve: dict, stress_range):
    """N(S) of an S-N curve (:func:`sn_curve`) at stress ranges S, MPa."""
    s = np.maximum(np.asarray(stress_range, float), 1e-300)
    n = 10.0 ** curve["log_a1"] * s ** -curve["m1"]
    if curve["m2"] is not None:
        n = np.where(n > curve["n_switch"], 10.0 ** curve["log_a2"] * s ** -curve["m2"], n)
    return n


def miner_damage(counts, ranges_N, curve: dict) -> float:
    """Palmgren-Miner damage sum n_i / N(S_i) of tension ranges (N) on a tendon of the curve's
    area (stress S = range / area, MPa)."""
    if counts.size == 0:
        return 0.0
    return float(np.sum(counts / cycles_to_failure(curve, ranges_N / curve["area"] / 1e6)))


def fatigue_row(t, legs: dict) -> tuple:
    """(a case's fatigue columns, its cycles) from each leg's tension series (N) over times t (s):
    the 1-Hz DELs for the Woehler exponents :data:`DEL_EXPONENTS` per leg (``DEL_m3_leg1_N``
    ...) and fatigue_span_s; cycles: per leg its binned rainflow (counts, ranges N), from which
    design-check takes the Miner damage with the criteria's S-N curve of the day (so that a new
    curve or area needs no new run). A leg whose series equals one counted before (legs mirrored
    across the plane of the motion carry the same tension) takes its cycles."""
    span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    row, cycles, counted = {}, {}, []
    for leg, x in legs.items():
        n, s = next((c for y, c in counted if np.array_equal(x, y)), None) or range_counts(x)
        counted.append((x, (n, s)))
        cycles[str(leg)] = [n.tolist(), s.tolist()]
        for m in DEL_EXPONENTS:
            row[f"DEL_m{m}_leg{leg}_N"] = damage_equivalent_load(n, s, span, m)
    row["fatigue_span_s"] = span
    return row, cycles


def worst_leg_damage(cycles: dict, curve: dict) -> float:
    """The Miner damage of one tendon of the worst leg of a case, from its :func:`fatigue_row`
    cycles, on the S-N curve ``curve``."""
    return max((miner_damage(np.asarray(n, float), np.asarray(s, float), curve) for n, s in cycles.values()),
               default=0.0)


def lifetime_damage(per_bin: list, design_life_years: float) -> float:
    """Damage over a design life from the fatigue DLC's bins: sum over bins of probability x
    (design life / the case's span) x the bin's mean damage over seeds; per_bin: (probability,
    span s, mean damage) triples."""
    life = design_life_years * 365.25 * 86400.0
    return float(sum(p * life / span * d for p, span, d in per_bin if span > 0))

