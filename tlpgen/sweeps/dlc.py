"""Load cases from a metocean table (IEC 61400-3-1:2019 Table 1), a sweep file's ``dlc:``
section::

    dlc:
      metocean: metocean_mit_nrel_tlp.yaml   # relative to the sweep file
      window: 3600                           # s of statistics per case, the ramp excluded (1 h)
      cases:
        - {dlc: "1.2", seeds: 2}             # every bin of the table
        - {dlc: "1.6", seeds: 2, wind_speeds: [11.0, 25.0]}
        - {dlc: "6.1", seeds: 2, window: 10800}

The DLCs (:data:`DLCS`): 1.2 power production, normal turbulence (NTM) and normal sea state,
fatigue; 1.6 power production, NTM and the severe sea state, ultimate; 6.1 parked, the 50-year
wind (the turbulent extreme wind model, sigma = 0.11 V) and the 50-year sea state, ultimate.
Partial safety factors as WEIS's DLC generator sets them (1.35 normal, 1.0 fatigue); seas JONSWAP
with IEC's peak shape, waves and wind aligned (heading 0). The normal turbulence's intensity is
IEC 61400-1's NTM: sigma_1 = I_ref (0.75 V + 5.6), TI = sigma_1 / V, I_ref the table's.

This model has no rotor aerodynamics (MODEL.md section 8: the tower's drag, and a rotor drag area
if the platform gives one), so "power production" differs from "parked" only in its wind and sea:
the operating rotor's thrust is missing from DLC 1.x's mean offset and tension.

A metocean table (YAML; every value with its source beside it)::

    source: where the table comes from
    I_ref: 0.14          # IEC 61400-1 turbulence category (A 0.16, B 0.14, C 0.12)
    bins:                # hub-height wind speed bins, their sea states and probabilities
      - {wind_speed: 11.0, Hs: 1.34, Tp: 6.3, Hs_severe: 9.7, Tp_severe: 13.6, probability: 0.12}
    extreme: {wind_speed: 50.0, Hs: 9.7, Tp: 13.6}   # the 50-year conditions (DLC 6.1)

The probabilities are the bins' shares of the operating time and must sum to 1 (within 1e-3)."""
from __future__ import annotations

from pathlib import Path

from ..errors import SEED_MAX, InputError, check_keys, check_number, check_integer, check_records, check_seed

DLCS = {
    "1.2": dict(kind="fatigue", sea="normal", wind="NTM", safety_factor=1.0,
                what="power production, normal turbulence, normal sea state"),
    "1.6": dict(kind="ultimate", sea="severe", wind="NTM", safety_factor=1.35,
                what="power production, normal turbulence, severe sea state"),
    "6.1": dict(kind="ultimate", sea="extreme", wind="EWM", safety_factor=1.35,
                what="parked, 50-year turbulent wind, 50-year sea state"),
}
DLC_SOURCE = ("IEC 61400-3-1:2019 Table 1; partial safety factors as WEIS's DLC generator "
              "(weis/dlc_driver/dlc_generator.py: PSF 1.35 normal, 1.0 fatigue)")
EWM_SIGMA = 0.11          # the turbulent extreme wind model's sigma / V (IEC 61400-1 section 6.3.3.1)
PROBABILITY_TOL = 1e-3    # how far a table's probabilities may sum from 1
DEFAULT_WINDOW = 3600.0   # s of statistics (1 h, IEC 61400-3-1's sea-state duration)
SECTION_KEYS = {"metocean", "window", "cases"}
ENTRY_KEYS = {"dlc", "seeds", "wind_speeds", "window", "first_seed"}
BIN_KEYS = {"wind_speed", "Hs", "Tp", "Hs_severe", "Tp_severe", "probability", "source"}
TABLE_KEYS = {"source", "I_ref", "bins", "extreme", "notes"}


def ntm_intensity(speed: float, i_ref: float) -> float:
    """IEC 61400-1's normal turbulence intensity at hub speed V: I_ref (0.75 V + 5.6) / V."""
    return i_ref * (0.75 * speed + 5.6) / speed


def load_table(path, where: str) -> dict:
    """A metocean table, checked: every key known, each bin with its wind speed, sea states and
    probability, the probabilities summing to 1."""
    from ..yamlio import load_file
    data = load_file(path, "metocean table")
    where = f"{where} ({path})"
    if not isinstance(data, dict):
        raise InputError(f"{where}: must be a mapping of {', '.join(sorted(TABLE_KEYS))}")
    check_keys(where, data, TABLE_KEYS)
    i_ref = check_number(f"{where}.I_ref", data.get("I_ref", 0.14), "from 0.01 to 0.5", lambda v: 0.01 <= v <= 0.5)
    bins = check_records(f"{where}.bins", data.get("bins"), BIN_KEYS, "bins (wind_speed, Hs, Tp, probability, ...)")
    out = []
    v_min = max(0.1, 5.6 * i_ref / (1 - 0.75 * i_ref) * 1.001)    # NTM's intensity below 1 (a turbulence's range)
    for i, b in enumerate(bins):
        at = f"{where}.bins[{i + 1}]"
        for key in ("wind_speed", "Hs", "Tp", "probability"):
            if key not in b:
                raise InputError(f"{at}: missing {key!r} (a bin needs wind_speed, Hs, Tp and probability)")
        out.append(dict(
            wind_speed=check_number(f"{at}.wind_speed", b["wind_speed"],
                                    f"from {v_min:.3g} to 80 m/s (below, NTM's intensity I_ref (0.75 V + 5.6) / V "
                                    f"would reach 1 with I_ref {i_ref:g})", lambda v: v_min <= v <= 80),
            Hs=check_number(f"{at}.Hs", b["Hs"], "> 0 and <= 40 m", lambda v: 0 < v <= 40),
            Tp=check_number(f"{at}.Tp", b["Tp"], "from 1 to 40 s", lambda v: 1 <= v <= 40),
            Hs_severe=None if b.get("Hs_severe") is None else check_number(
                f"{at}.Hs_severe", b["Hs_severe"], "> 0 and <= 40 m", lambda v: 0 < v <= 40),
            Tp_severe=None if b.get("Tp_severe") is None else check_number(
                f"{at}.Tp_severe", b["Tp_severe"], "from 1 to 40 s", lambda v: 1 <= v <= 40),
            probability=check_number(f"{at}.probability", b["probability"], "from 0 to 1", lambda v: 0 <= v <= 1)))
    total = sum(b["probability"] for b in out)
    if abs(total - 1.0) > PROBABILITY_TOL:
        raise InputError(f"{where}.bins: the probabilities sum to {total:.6g}, not 1 (within {PROBABILITY_TOL:g}): "
                         "they are the bins' shares of the operating time")
    speeds = [b["wind_speed"] for b in out]
    if len(set(speeds)) != len(speeds):
        raise InputError(f"{where}.bins: two bins have the same wind speed")
    extreme = data.get("extreme")
    if extreme is not None:
        if not isinstance(extreme, dict) or set(extreme) - {"wind_speed", "Hs", "Tp", "source"}:
            raise InputError(f"{where}.extreme: must be a mapping of wind_speed, Hs, Tp (the 50-year conditions)")
        for key in ("wind_speed", "Hs", "Tp"):
            if key not in extreme:
                raise InputError(f"{where}.extreme: missing {key!r}")
        extreme = dict(wind_speed=check_number(f"{where}.extreme.wind_speed", extreme["wind_speed"],
                                               "from 1 to 100 m/s", lambda v: 1 <= v <= 100),
                       Hs=check_number(f"{where}.extreme.Hs", extreme["Hs"], "> 0 and <= 40 m", lambda v: 0 < v <= 40),
                       Tp=check_number(f"{where}.extreme.Tp", extreme["Tp"], "from 1 to 40 s", lambda v: 1 <= v <= 40))
    return dict(source=str(data.get("source", "")), I_ref=i_ref, bins=out, extreme=extreme)


def expand(section, source: str, base: Path) -> list:
    """The cases of a ``dlc:`` section (sweep case mappings with ``window`` and a ``dlc`` record:
    its label, kind, safety factor, bin, probability, group)."""
    if not isinstance(section, dict):
        raise InputError(f"{source}: must be a mapping of {', '.join(sorted(SECTION_KEYS))}")
    check_keys(source, section, SECTION_KEYS)
    if not isinstance(section.get("metocean"), str):
        raise InputError(f"{source}.metocean: the metocean table's file (YAML, relative to the sweep file)")
    path = Path(section["metocean"])
    table = load_table(path if path.is_absolute() else base / path, f"{source}.metocean")
    window = _window(section.get("window", DEFAULT_WINDOW), f"{source}.window")
    entries = check_records(f"{source}.cases", section.get("cases"), ENTRY_KEYS,
                            "DLCs, e.g. [{dlc: '1.2', seeds: 2}]")
    cases = []
    for i, e in enumerate(entries):
        at = f"{source}.cases[{i + 1}]"
        label = str(e.get("dlc"))
        if label not in DLCS:
            raise InputError(f"{at}.dlc = {e.get('dlc')!r}: must be one of {', '.join(DLCS)} (as text: '1.2')")
        d = DLCS[label]
        seeds = e.get("seeds", 1)
        seeds = check_integer(f"{at}.seeds", seeds, 1, 100)
        first = check_seed(f"{at}.first_seed", e.get("first_seed", 1))
        if first + seeds - 1 > SEED_MAX:
            raise InputError(f"{at}.first_seed = {first}: with {seeds} seeds the last would be {first + seeds - 1}, past "
                             f"the largest seed {SEED_MAX}: at most {SEED_MAX - seeds + 1}")
        win = _window(e.get("window", window), f"{at}.window")
        if d["sea"] == "extreme":
            if table["extreme"] is None:
                raise InputError(f"{at}: DLC {label} needs the table's extreme (50-year) conditions")
            conditions = [dict(table["extreme"], probability=None)]
        else:
            conditions = _bins(table, e.get("wind_speeds"), at)
            if d["sea"] == "severe":
                missing = [b["wind_speed"] for b in conditions if b["Hs_severe"] is None or b["Tp_severe"] is None]
                if missing:
                    raise InputError(f"{at}: DLC {label} needs Hs_severe and Tp_severe in the bins at "
                                     f"{', '.join(f'{v:g}' for v in missing)} m/s")
        for b in conditions:
            hs, tp = (b["Hs_severe"], b["Tp_severe"]) if d["sea"] == "severe" else (b["Hs"], b["Tp"])
            v = b["wind_speed"]
            ti = EWM_SIGMA if d["wind"] == "EWM" else ntm_intensity(v, table["I_ref"])
            for k in range(seeds):
                cases.append(dict(
                    sea={"WaveMod": 2, "WaveHs": hs, "WaveTp": tp}, wind_speed=v, turbulence_intensity=ti,
                    seed=first + k, window=win,
                    dlc=dict(label=label, kind=d["kind"], safety_factor=d["safety_factor"],
                             probability=b["probability"], wind_speed=v, group=f"{label} V={v:g}")))
    return cases


def _bins(table, speeds, where):
    if speeds is None:
        return table["bins"]
    if not isinstance(speeds, list) or not speeds:
        raise InputError(f"{where}.wind_speeds: must be a non-empty list of the table's wind speeds")
    have = {b["wind_speed"]: b for b in table["bins"]}
    out = []
    for v in speeds:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(f"{where}.wind_speeds: {v!r} is not a number: give the table's wind speeds, m/s")
        if v not in have:
            raise InputError(f"{where}.wind_speeds: {v!r} m/s is not a bin of the table "
                             f"({', '.join(f'{s:g}' for s in have)})")
        out.append(have[v])
    return out


def _window(value, where):
    return check_number(where, value, "from 60 s to 36000 s (10 h)", lambda v: 60 <= v <= 36000, "s")

