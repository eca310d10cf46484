"""An optimisation file, checked before anything runs::

    name: optimize_model1
    platform: model1              # a preset or a platform file (relative to this file)
    hydro: morison                # layer C's hydrodynamics: morison or mcf (potential flow's gradient costs BEM solves)
    variables:                    # platform fields (tlpgen.gradients.FIELDS) and their bounds, the field's unit
      diameter: [12.0, 24.0]
      draft: [30.0, 60.0]
    start: {diameter: 20.0}       # optional: a start inside the bounds (default: the platform's, clipped)
    objective: displacement       # displacement (m^3), pretension (N per tether at rest), hull_area (m^2),
                                  # tendon_steel (m^3), surge_sigma, heave_sigma (m), pitch_sigma (rad) in
                                  # the sea, or a mapping of them to weights (their sum is minimised)
    sea: {WaveMod: 2, WaveHs: 6.6, WaveTp: 9.5}   # optional: the design sea state (a spectrum) of the
                                  # spectral quantities (tlpgen.spectral_gradients), on the start's grid
    constraints:                  # each optional; at rest, at layer C's still-water equilibrium
      tension_min: 4.0e6          # N: every leg's top tension per tether, at least
      heave_period_max: 3.5       # s: the natural periods, outside the wave band
      pitch_period_max: 4.5
      surge_period_min: 25.0
      tension_low_min: 1.0e6      # N: in the sea, every leg's bottom (anchor) tension per tether, mean - 3 sigma,
                                  # at least (the top's less the tendon's submerged weight: where slack is judged)
      pitch_sigma_max: 0.02       # rad, and surge_sigma_max (m): the response's standard deviation
    check: optimize_check.yaml    # optional: a sweep file (its platform the same) run on the optimum

Each value is checked against its range, every unknown key refused naming the allowed ones."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError, as_given, check_keys, check_number
from ..schema import checked
from ..sweeps.design import field_meta
from ..gradients import FIELDS, check_fields
from ..options import ModelOptions

KEYS = {"name", "platform", "hydro", "variables", "start", "objective", "sea", "constraints", "check"}
# tlpgen.optimizer.solve.quantities; the sigmas are the sea's (the spectral answer)
OBJECTIVES = {"displacement": "m^3", "pretension": "N", "hull_area": "m^2", "tendon_steel": "m^3",
              "surge_sigma": "m", "heave_sigma": "m", "pitch_sigma": "rad"}
# constraint -> (its unit, the quantity it bounds, "min" or "max")
CONSTRAINTS = {"tension_min": ("N", "tension", "min"), "heave_period_max": ("s", "heave", "max"),
               "pitch_period_max": ("s", "pitch", "max"), "surge_period_min": ("s", "surge", "min"),
               "heave_period_min": ("s", "heave", "min"), "pitch_period_min": ("s", "pitch", "min"),
               "surge_period_max": ("s", "surge", "max"), "tension_low_min": ("N", "tension_low", "min"),
               "surge_sigma_max": ("m", "surge_sigma", "max"), "pitch_sigma_max": ("rad", "pitch_sigma", "max")}
# an objective's weight and a constraint's limit, in its unit (the margins are scaled by their
# limits, the objective by its start: a limit of 5e-324 N overflowed them into "incompatible")
MIN_VALUE, MAX_VALUE = 1e-6, 1e12
SPECTRAL = {"surge_sigma", "heave_sigma", "pitch_sigma", "tension_low_min", "surge_sigma_max", "pitch_sigma_max"}
HYDRO = ("morison", "mcf")


def load(path) -> dict:
    """An optimisation file (YAML), checked (:func:`parse`)."""
    from ..yamlio import load_file
    data = load_file(path, "optimisation file")   # checks that path is one first
    return parse(data, source=str(path), base=Path(path).parent)


def parse(data, source: str = "optimize", base: Path = Path(".")) -> dict:
    """The file's mapping checked and resolved: dict(name, platform (Platform), options
    (ModelOptions, layer C), fields, bounds (n x 2), start (n), objective, constraints
    {name: limit}, check (a sweep file's Path or None))."""
    from .. import resolve
    from ..files import check_name, safe_name
    if not isinstance(data, dict):
        raise InputError(f"{source}: must be a mapping of {', '.join(sorted(KEYS))}")
    check_keys(source, data, KEYS)
    for key in ("platform", "variables", "objective"):
        if key not in data:
            raise InputError(f"{source}: {key} is missing")
    name = safe_name(check_name(data["name"], source) if data.get("name") is not None else Path(source).stem,
                     "optimize")
    if not isinstance(data["platform"], str):
        raise InputError(f"{source}.platform = {data['platform']!r}: must be a preset's name or a platform file")
    platform_spec = data["platform"]
    if resolve.is_platform_file(platform_spec):         # absolute: the check sweep reads it from its own folder
        platform_spec = str((Path(platform_spec) if Path(platform_spec).is_absolute() else base / platform_spec).resolve())
    try:
        platform = resolve.platform(platform_spec)
    except InputError as exc:
        raise InputError(f"{source}.platform: {exc}") from None
    hydro = data.get("hydro", "morison")
    if hydro not in HYDRO:
        raise InputError(f"{source}.hydro = {hydro!r}: must be one of {', '.join(HYDRO)} (potential flow's gradient "
                         "along the diameter or the draft costs two BEM solves of about a minute each at every design "
                         "the optimiser tries, tlpgen.hydro.sensitivity: optimise with morison or mcf, and let the "
                         "check: sweep judge the optimum with potential flow)")
    variables = data["variables"]
    if not isinstance(variables, dict) or not variables:
        raise InputError(f"{source}.variables: must be a mapping of platform fields ({', '.join(FIELDS)}) to "
                         "[lower, upper] bounds")
    try:
        fields = check_fields(platform, list(variables))
    except InputError as exc:
        raise InputError(f"{source}.variables: {str(exc).removeprefix('fields: ')}") from None
    bounds = []
    for f in fields:
        b = variables[f]
        where = f"{source}.variables.{f}"
        if not isinstance(b, (list, tuple)) or len(b) != 2:
            raise InputError(f"{where}: must be [lower, upper] in the field's unit")
        meta = field_meta(f)
        lo, hi = (checked(f"{where}[{i}]", v, {**meta, "optional": False}) for i, v in enumerate(b))
        if not hi > lo:
            raise InputError(f"{where}: the upper bound {hi:g} must be > the lower bound {lo:g}")
        bounds.append((lo, hi))
    _check_corners(platform, fields, bounds, f"{source}.variables")
    start_given = data.get("start")
    start_given = {} if start_given is None else start_given
    if not isinstance(start_given, dict):
        raise InputError(f"{source}.start: must be a mapping of the variables to start values")
    check_keys(f"{source}.start", start_given, fields)
    start = []
    for f, (lo, hi) in zip(fields, bounds):
        if f in start_given:
            start.append(check_number(f"{source}.start.{f}", start_given[f], f"from {lo:g} to {hi:g}",
                                      lambda v: lo <= v <= hi))
        else:
            start.append(min(max(float(getattr(platform, f)), lo), hi))
    objective = data["objective"]
    if isinstance(objective, str):
        objective = {objective: 1.0}
    if not isinstance(objective, dict) or not objective:
        raise InputError(f"{source}.objective: must be one of {', '.join(OBJECTIVES)}, or a mapping of them to weights "
                         "(the sum of weight x quantity is minimised)")
    check_keys(f"{source}.objective", objective, OBJECTIVES)
    objective = {k: check_number(f"{source}.objective.{k}", w, f"from {MIN_VALUE:g} to {MAX_VALUE:g} (a weight per unit "
                                 "of the quantity)", lambda v: MIN_VALUE <= v <= MAX_VALUE) for k, w in objective.items()}
    given = data.get("constraints")
    given = {} if given is None else given
    if not isinstance(given, dict):
        raise InputError(f"{source}.constraints: must be a mapping of {', '.join(CONSTRAINTS)} to limits")
    check_keys(f"{source}.constraints", given, CONSTRAINTS)
    constraints = {k: check_number(f"{source}.constraints.{k}", v, f"from {MIN_VALUE:g} to {MAX_VALUE:g} {CONSTRAINTS[k][0]}",
                                   lambda v: MIN_VALUE <= v <= MAX_VALUE, CONSTRAINTS[k][0]) for k, v in given.items()}
    for mode in ("heave", "pitch", "surge"):
        low, high = constraints.get(f"{mode}_period_min"), constraints.get(f"{mode}_period_max")
        if low is not None and high is not None and not low < high:
            raise InputError(f"{source}.constraints: {mode}_period_min = {as_given(low)} s must be < {mode}_period_max = "
                             f"{high:g} s (no period meets both)")
    sea = data.get("sea")
    wants = sorted(SPECTRAL & (set(objective) | set(constraints)))
    if sea is not None:
        from ..sea import from_hydrodyn
        if isinstance(sea, dict) and isinstance(sea.get("WvKinFile"), str) and not Path(sea["WvKinFile"]).is_absolute():
            sea = {**sea, "WvKinFile": str(base / sea["WvKinFile"])}          # as platform: and check:, the file's
        try:
            sea, heading = from_hydrodyn(sea, f"{source}.sea")
            sea.check(platform.site)
        except InputError as exc:                 # the sea state's own checks, named for the file
            import re
            msg = re.sub(r"\s*\(give (--force|force=True) to run it anyway\)", "", str(exc))
            raise InputError(msg if msg.startswith(f"{source}.sea") else f"{source}.sea: {msg}") from None
        if heading not in (None, 0, 0.0):
            raise InputError(f"{source}.sea.WaveDir = {heading:g} deg: the spectral answer is of waves along the "
                             "plane of the motion (x): 0, or leave it out")
        if sea.spectrum(np.ones(1)) is None:
            raise InputError(f"{source}.sea: {sea.describe()} has no spectrum: the spectral quantities need one "
                             "(WaveMod 2, a JONSWAP, or a user spectrum)")
    elif wants:
        raise InputError(f"{source}: {', '.join(wants)} {'is' if len(wants) == 1 else 'are'} of the sea: give the "
                         "design sea state as sea: {WaveMod: 2, WaveHs: ..., WaveTp: ...}")
    check = data.get("check")
    if check is not None:
        if not isinstance(check, str) or not check.endswith((".yaml", ".yml")):
            raise InputError(f"{source}.check = {check!r}: must be a sweep file (.yaml) to run on the optimum")
        check = Path(check) if Path(check).is_absolute() else base / check
        if not check.is_file():
            raise InputError(f"{source}.check: {check} is not a file")
    spec = dict(name=name, source=source, platform=platform, platform_spec=platform_spec,
                options=ModelOptions(layer="C", hydro=hydro), fields=fields, bounds=bounds, start=start,
                objective=objective, constraints=constraints, check=check, sea=sea, spectral=bool(wants), omegas=None)
    if sea is not None:               # the spectral answer's grid, the start's, held through the optimisation
        import dataclasses
        from ..spectral import spectral_response
        at_start = dataclasses.replace(platform, **dict(zip(fields, start)))      # a platform: the box's corners are
        # the start's own grid: refined across its resonances as damped at the drag's fixed point
        spec["omegas"] = spectral_response(at_start, sea, options=spec["options"])["omega"]
    if check is not None:
        from .verify import check_sweep
        check_sweep(spec, start)            # its errors now, before the optimisation runs (not its cases' dt
        # against the natural periods: those are the optimum's, which may differ from the start's)
    return spec


MAX_CORNERS = 4096     # the bounds' corners checked as platforms (12 variables)


def _check_corners(platform, fields, bounds, where):
    """Every corner of the variables' box a platform (buoyancy above weight, the draft below the
    CG, the tendons taut ...), else one InputError naming the corner: a box whose corners are all
    platforms keeps the optimiser's steps among them (for the fields here, platforms' limits are
    monotone in each field)."""
    import dataclasses
    import itertools
    if 2 ** len(fields) > MAX_CORNERS:
        raise InputError(f"{where}: {len(fields)} variables: at most {MAX_CORNERS.bit_length() - 1}")
    for corner in itertools.product(*bounds):
        try:
            dataclasses.replace(platform, **dict(zip(fields, corner)))
        except InputError as exc:
            label = ", ".join(f"{f}={v:g}" for f, v in zip(fields, corner))
            raise InputError(f"{where}: the corner {label} of the bounds is no platform ({exc}): narrow the "
                             "bounds") from None


def describe(objective: dict) -> tuple:
    """(the objective as text, its unit): 'displacement', 'm^3'; or the weighted sum's terms."""
    if len(objective) == 1 and next(iter(objective.values())) == 1.0:
        name = next(iter(objective))
        return name, OBJECTIVES[name]
    return " + ".join(f"{w:g} x {k} ({OBJECTIVES[k]})" for k, w in objective.items()), "weighted"
