"""The criteria a design is judged on, as data with their source (:data:`CRITERIA`), and a sweep
file's ``criteria:`` section that sets their parameters (or turns one off with ``false``)::

    criteria:
      extremes: {method: mean_of_maxima}       # tlpgen.verdict.extremes.METHODS
      tendon_min_tension: {margin: 0.1}        # T_min >= 10 % of the pretension
      tendon_strength: {mbl: 1.5e7, material_factor: 1.15}
      offset: {share_of_depth: 0.05}
      fatigue: {sn_curve: {curve: D-seawater-cp, area: 0.01478}, design_life_years: 25, dff: 10}

Each criterion gives, per group of seeds, a value, its limit and a utilisation u (pass: u <= 1;
the minimum tension's: u < 1, its limit touched is slack):

- tendon_min_tension: the bottom (anchor) tension, where a tendon goes slack first
  (tlpgen.verdict.measures): T_d = T_mean - gamma (T_mean - T_min) against margin x its value at
  rest, u = gamma (T_mean - T_min) / (T_mean - margin T0_b); T0_b the pretension less the
  tendon's submerged weight, T_mean the mean over the legs;
- tendon_strength: T_d = gamma_mean T_mean + gamma_env (T_max - T_mean) (DNV-OS-C105 / API RP 2T
  style) against MBL / material_factor; gamma_env null: the DLC's partial safety factor;
- snap_load: the largest snap peak, factored as tendon_strength, against the same limit;
- slack: the share of the window a leg is slack against ``limit`` (0: none allowed);
- offset, nacelle_acceleration, pitch: serviceability, unfactored (gamma 1);
- fatigue: the lifetime Miner damage times the design fatigue factor, over DLC 1.2's bins.

T_max, T_min, offsets and the rest are each group's characteristic extreme by the ``extremes``
method (the IEC default: the mean of the seed maxima)."""
from __future__ import annotations

import copy

from ..errors import InputError, check_number

CRITERIA = {
    "tendon_min_tension": dict(
        what="tendon minimum tension (bottom)", unit="N", margin=0.0,
        source="the TLP's defining condition (API RP 2T: tendons must not go slack); margin: the designer's"),
    "tendon_strength": dict(
        what="tendon design tension", unit="N", mbl=None, gamma_mean=1.0, gamma_env=None, material_factor=1.15,
        source="DNV-OS-C105 / API RP 2T style split of mean and environmental tension; gamma_env the DLC's PSF "
               "(WEIS's defaults); material factor 1.15: assumption, set your standard's; MBL: the tendon's"),
    "snap_load": dict(
        what="snap load (pulse peak after re-tautening)", unit="N",
        source="the tendon_strength limit; the tendons' own dynamics are not modelled (MODEL.md section 3: "
               "quasi-static tendons), so the peak is the tension of the platform's motion"),
    "slack": dict(what="share of the time a leg is slack", unit="-", limit=0.0,
                  source="assumption: no slack allowed (a TLP's tendons are designed to stay taut)"),
    "offset": dict(what="maximum offset / water depth", unit="-", share_of_depth=0.05,
                   source="assumption: 5 % of the depth, a common TLP offset limit (set-down and riser budget); "
                          "set yours"),
    "nacelle_acceleration": dict(what="nacelle horizontal acceleration", unit="m/s^2", limit=2.94,
                                 source="assumption: 0.3 g, a typical turbine maker's limit; set your turbine's"),
    "pitch": dict(what="platform pitch", unit="deg", limit_deg=10.0,
                  source="assumption: 10 deg, a common floating turbine limit; set yours"),
    "fatigue": dict(what="lifetime tendon fatigue damage x DFF", unit="-", sn_curve=None, design_life_years=25.0,
                    dff=10.0, source="Miner's rule over DLC 1.2; DFF 10: DNV-OS-C101's factor for parts without "
                                     "access for inspection whose failure has substantial consequences (assumption "
                                     "that tendons are such); design life 25 years: assumption"),
}
EXTREMES = dict(method="mean_of_maxima", target_s=None,
                source="IEC 61400-1 ed. 4 section 7.6.2: the mean of the seed maxima; target_s: the duration the "
                       "extremes are for (null: the cases' window; 10800 from 1-h windows gives 3-h extremes by "
                       "the gumbel, pot and rayleigh methods)")
RANGES = {   # parameter -> (allowed, check)
    "margin": (">= 0 and < 1 (a share of the bottom tension at rest)", lambda v: 0 <= v < 1),
    "mbl": ("> 0 and <= 1e10 N", lambda v: 0 < v <= 1e10),
    "gamma_mean": ("from 0.5 to 5", lambda v: 0.5 <= v <= 5),
    "gamma_env": ("from 0.5 to 5", lambda v: 0.5 <= v <= 5),
    "material_factor": ("from 1 to 5", lambda v: 1 <= v <= 5),
    "limit": (">= 0", lambda v: v >= 0),
    "nacelle_acceleration.limit": ("> 0 m/s^2 and <= 100 m/s^2", lambda v: 0 < v <= 100),
    "slack.limit": ("from 0 to 1 (a share of the time)", lambda v: 0 <= v <= 1),
    "share_of_depth": ("> 0 and <= 1", lambda v: 0 < v <= 1),
    "limit_deg": ("> 0 and <= 90 deg", lambda v: 0 < v <= 90),
    "design_life_years": ("> 0 and <= 200 years", lambda v: 0 < v <= 200),
    "dff": ("from 1 to 100", lambda v: 1 <= v <= 100),
    "target_s": ("from 60 s to 1e6 s", lambda v: 60 <= v <= 1e6),
}


def parse(section, source: str = "criteria") -> dict:
    """The criteria with the section's parameters over their defaults, checked: unknown
    criteria and parameters refused, numbers in range, the S-N curve complete."""
    from .extremes import METHODS
    from .fatigue import sn_curve
    out = copy.deepcopy(CRITERIA)
    out["extremes"] = dict(EXTREMES)
    if section is None:
        return out
    if not isinstance(section, dict):
        raise InputError(f"{source}: must be a mapping of criteria ({', '.join(CRITERIA)}, extremes) to their "
                         "parameters, or false to leave one out")
    for name, params in section.items():
        if name not in out:
            raise InputError(f"{source}: unknown criterion {name!r}; allowed: {', '.join(out)}")
        if params is False and name != "extremes":
            out[name] = None
            continue
        if not isinstance(params, dict):
            raise InputError(f"{source}.{name}: must be a mapping of its parameters" +
                             (" (the extremes' method cannot be turned off)" if name == "extremes" else " (or false)"))
        for key, value in params.items():
            if key in ("what", "unit") or key not in out[name]:
                allowed = [k for k in out[name] if k not in ("what", "unit")]
                raise InputError(f"{source}.{name}: unknown parameter {key!r}; allowed: {', '.join(allowed)}")
            where = f"{source}.{name}.{key}"
            if key == "source":
                out[name][key] = str(value)
            elif key == "method":
                if value not in METHODS:
                    raise InputError(f"{where} = {value!r}: must be one of {', '.join(METHODS)}")
                out[name][key] = value
            elif key == "sn_curve":
                out[name][key] = sn_curve(value, where)
            elif value is None and key in ("mbl", "gamma_env", "target_s"):
                out[name][key] = None
            else:
                allowed, ok = RANGES.get(f"{name}.{key}") or RANGES[key]
                out[name][key] = check_number(where, value, allowed, ok)
    ex = out["extremes"]
    if ex.get("target_s") is not None and ex["method"] in ("mean_of_maxima", "raw"):
        raise InputError(f"{source}.extremes.target_s = {ex['target_s']:g} s: the {ex['method']} method takes the "
                         "seeds' own maxima and converts no duration; use method gumbel, pot or rayleigh, or run "
                         "windows of that length (dlc window or a case's window) and leave target_s null")
    return out
