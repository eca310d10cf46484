"""Exact time-domain design gradients of layer C (MODEL.md section 10.4): a run's forward
sensitivities s_k = dy/dp_k along design directions, integrated with the state by the C driver,
and the gradients of smooth statistics of the run.

The sensitivity obeys s' = f_y s + f_p dp, s(0) = d y0: the driver evaluates f_y s + f_p dp with
the right-hand side's stages in tangent mode (derivation/tangents.py: each piece's generated
``_jvp``, the wave field's spatial derivatives summed over the components once per evaluation),
and integrates s with the state under its error control (Dormand-Prince 5(4): one weighted RMS
over the state and the sensitivities, each state's sensitivity with its own absolute tolerance
and the run's relative one, and at least the state's own RMS, so that it is held as in a run
without them; with RK4 s is the exact derivative of the discrete run). A direction is a platform field's: dp/d field by dual numbers
through the parameter map (tlpgen.gradients.parameter_tangents), the Rayleigh damping's by its
generated derivative, d y0 the equilibrium's move by the implicit function theorem when the run
starts there. Each direction is scaled by its field's value (a relative change), so that the
sensitivities have the units of the states and share their tolerances; the gradients returned
are per unit of each field.

What is held: the sea (its components, the water depth and density: site fields, whose tangents
the wave field's derivatives do not follow, :func:`directions` refuses them), the start-up ramp
(the run's, resolved once), the turbulence. Morison's inertia or MacCamy-Fuchs's (hydro = morison
or mcf: each component's factor c moves with the column's diameter, d c / dD from
tlpgen.waves.maccamy_fuchs_radius_derivative, which the field's derivative along D carries); not
potential flow, whose coefficients come from a BEM solve. The wave field is summed directly or
read from the kinematics grid (the run's settings): the grid's spatial derivatives are its
B-splines' (the x and depth weights' derivatives, the depth grading's chain rule), of its float
coefficients, so a run on the grid has the derivative of the grid's field, within the grid's
accuracy of the direct sum's; with MacCamy-Fuchs the grid holds no derivative along the diameter
(tlpgen.sim refuses that direction there).

Statistics over the window t >= t_start (default: after the ramp), each with its gradient:
mean and standard deviation of surge, heave, pitch and of each leg's top tension; the mean of
the N largest peaks (local maxima) of each; and the Kreisselmeier-Steinhauser aggregate of the
bottom tension's minimum over the legs and the window, KS = -(1/rho) ln sum exp(-rho T_b), a
smooth lower bound of the minimum within ln(n)/rho. Through a slack event the right-hand side is
continuous but its derivative jumps (the tendon's stiffness switches off): the sensitivities stay
those of the run, and the statistics' derivatives hold while no sample's slack state changes
between the compared designs; the KS aggregate stays smooth."""
from __future__ import annotations

import math
import warnings

import numpy as np

from .compiled import CompiledModel
from .contract import contract
from .dual import field_scales, value_and_tangent
from .errors import InputError, SimulationError, check_integer, check_number
from .gradients import (MORISON_C, NEGLIGIBLE, NEGLIGIBLE_POSITION, NEGLIGIBLE_TENSION, Seeded, check_fields,
                        check_pair, equilibrium_tangents, largest, parameter_tangents, reference_verdict,
                        relative_entries, richardson, weights)
from .options import ModelOptions, check_options, settings_and_options
from .params import LoadCase, Platform
from .sim import simulate, starts_at_equilibrium
from .verdict.measures import tendon_weight

N_PEAKS = 10          # peaks averaged per channel
KS_SHARPNESS = 50.0   # rho = KS_SHARPNESS / the bottom tension's standard deviation at the first design
STATES = ("surge", "heave", "pitch")


def directions(model: CompiledModel, fields) -> tuple:
    """(dp, x): each field's parameter tangent times its scale x (n x TLP_NP; a relative change,
    tlpgen.dual.field_scales) and the scales. The sea's parameters (manifest:
    sea_parameters) must not move."""
    P = parameter_tangents(model, fields)
    for name in model.lib.manifest["sea_parameters"]:
        row = P[model.index(name)]
        if np.any(row != 0):
            moved = [f for f, v in zip(fields, row) if v != 0]
            raise InputError(f"time-domain gradients: {', '.join(moved)} move(s) the sea's parameter {name}, which "
                             "the wave field's derivatives do not follow")
    x = field_scales([getattr(model.platform, f) for f in fields])
    return (P * x).T, x


def time_domain(platform: Platform, case: LoadCase, fields=(), settings=None, options: ModelOptions | None = None, *,
                sea=None, wind=None, grid=None, t_start=None, ks_rho=None, n_peaks: int = N_PEAKS,
                **overrides) -> dict:
    """A run of layer C (Morison or MacCamy-Fuchs; the direct sum or the kinematics grid, as the
    settings choose) and its statistics, with their derivatives along ``fields``
    (tlpgen.gradients.FIELDS) by forward sensitivities. settings/overrides, sea, wind and grid
    (a tlpgen.kinematics.GridSpec): as :func:`tlpgen.sim.simulate` (its ramp resolved by the first run: pass ``ramp`` to hold it for
    another design); t_start: the statistics' window's start, s (default the ramp's end); ks_rho:
    the KS aggregate's sharpness, 1/N (default KS_SHARPNESS over the bottom tension's standard
    deviation). Returns the statistics (:func:`statistics`), each with d_<name> (its shape x the
    fields, per unit of each field), and the run's ``result``, ``ramp``, ``t_start``, ``ks_rho``."""
    fields = check_fields(platform, fields, optional=True)
    check_options(options)
    n_peaks = check_integer("n_peaks", n_peaks, 1, 1000)
    settings, options = settings_and_options(settings, options or MORISON_C, **overrides)
    if options.layer != "C" or options.hydro_model not in ("morison", "mcf"):   # the options as merged with the keywords
        raise InputError(f"time-domain gradients: layer C with hydro = morison or mcf, not layer {options.layer} with "
                         f"{options.hydro_model}" + (" (potential flow's coefficients come from a BEM solve, which the "
                                                     "run's sensitivities do not follow)" if options.layer == "C" else
                                                     " (the engineering model is the one differentiated)"))
    model = CompiledModel(platform, case, options, 0.0, settings.backend)   # the tensions' (and the directions')
    tangents = dp = x = y0 = None
    if fields:
        dp, x = directions(model, fields)
        dy0 = np.zeros((len(fields), 6))
        if starts_at_equilibrium(platform, options):     # the run's rest state (tlpgen.sim.rest_state), solved once
            y0 = np.zeros(6)
            y0[:3], dq = equilibrium_tangents(platform, fields, options, settings.backend)
            dy0[:, :3] = (dq * x).T
        tangents = (dp, dy0)
    res = simulate(platform, case, settings, options, sea=sea, wind=wind, grid=grid, tangents=tangents, y0=y0)
    if not res.ok:
        raise SimulationError(f"time-domain gradients: the run stopped: {res.message}", result=res)
    ramp = res.settings.ramp
    if t_start is None and ramp >= res.t[-1]:
        raise InputError(f"duration = {res.t[-1]:g} s: the run ends before its start-up ramp ({ramp:g} s) does, "
                         "where the statistics' window starts: lengthen it, or give ramp (s) or t_start (s)")
    t_start = ramp if t_start is None else check_number("t_start", t_start, f"from 0 to {res.t[-1]:g} s",
                                                        lambda v: 0 <= v < res.t[-1])
    out = statistics(res, model, fields, dp, x, t_start, ks_rho, n_peaks)
    if fields and len(res.events):
        warnings.warn(f"{len(res.events)} slack events: the gradients are the run's derivatives, but through slack the "
                      "run is a rough function of the design whose derivative holds only over changes below about 1e-8 "
                      "of it (MODEL.md 10.4): no gradient for an optimiser; the spectral tension_low is the design's "
                      "constraint on slack", stacklevel=2)
    if fields:
        for k in [k for k in out if k.startswith("d_")]:
            out[k] = out[k] / x                       # per unit of each field
        out["field_values"], out["field_scales"] = np.array([getattr(platform, f) for f in fields], float), x
    out.update(result=res, ramp=ramp, t_start=t_start, fields=fields)
    return out


def statistics(res, model: CompiledModel, fields, dp, scales, t_start: float, ks_rho=None,
               n_peaks: int = N_PEAKS) -> dict:
    """The run's statistics over t >= t_start and, with its sensitivities (res.sens, along the
    directions dp of :func:`directions`, whose ``scales`` they are; the model's tensions), their
    derivatives d_<name> along those directions: <state>_mean, _std, _peaks (m or rad), and
    tension_mean, tension_std, tension_peaks (N per leg, top), tension_ks_min (N, the bottom's)."""
    keep = res.t >= t_start - 1e-9
    if keep.sum() < 3:
        raise InputError(f"t_start = {t_start:g} s: the window must hold 3 or more output rows")
    y, S = res.y[keep], (res.sens[keep] if res.sens is not None else None)
    n, platform = len(fields), model.platform
    tension, d_tension = _tensions(model, y, S, dp)
    weight = value_and_tangent(tendon_weight(Seeded.along(platform, fields) if n else platform), n)
    bottom = tension - weight[0]
    out, found = {}, {}
    for i, name in enumerate(STATES):
        found[name] = _moments(out, name, y[:, i], S[:, :, i] if n else None, n_peaks)
    per_leg = [{} for _ in range(tension.shape[1])]
    for leg, o in enumerate(per_leg):
        found[f"leg {leg + 1}'s tension"] = _moments(o, "tension", tension[:, leg], d_tension[:, leg] if n else None,
                                                      n_peaks)
    few = {k: v for k, v in found.items() if v < n_peaks}
    if few:
        warnings.warn(f"n_peaks = {n_peaks}: the window holds fewer peaks of "
                      + ", ".join(f"{k} ({v})" for k, v in few.items()) + ": their peaks' mean is of all it has "
                      "(a longer run, or fewer peaks)", stacklevel=3)
    for key in per_leg[0]:
        out[key] = np.array([o[key] for o in per_leg])
    spread = max(np.std(bottom), 1e-6 * np.max(np.abs(bottom)), 1e-3)     # N: the tension's deviation, floored
    rho = KS_SHARPNESS / spread if ks_rho is None else \
        check_number("ks_rho", ks_rho, "from 1e-15 to 1000 (1/N: about 50 over the tension's standard deviation)",
                     lambda v: 1e-15 <= v <= 1e3, "1/N")
    b = bottom.ravel()
    m = b.min()
    w = np.exp(-rho * (b - m))
    out["tension_ks_min"] = m - np.log(w.sum()) / rho
    if np.log(len(b)) / rho > spread:         # the bound's gap past the tension's variation (the default's: ln(n) / 50 of it)
        warnings.warn(f"ks_rho = {rho:.3g} 1/N: the KS tension minimum may lie ln(n)/rho = {np.log(len(b)) / rho:.3g} N "
                      f"below the least bottom tension, more than its standard deviation ({spread:.3g} N): "
                      f"a larger ks_rho (the default: {KS_SHARPNESS:g} over that deviation)", stacklevel=3)
    if n:
        db = (d_tension - (np.asarray(weight[1]) * scales)[None, None, :]).reshape(-1, n)
        out["d_tension_ks_min"] = (w / w.sum()) @ db
    out["ks_rho"] = rho
    return out


def _moments(out, name, v, dv, n_peaks):
    """mean, std and the mean of the n_peaks largest peaks of v (:func:`_peaks`), with their
    derivatives from dv (rows x directions), into out; returns how many peaks v has."""
    mean, dev = v.mean(), v - v.mean()
    std = np.sqrt(np.mean(dev ** 2))
    peaks, d_peaks, found = _peaks(v, dv, n_peaks)
    out.update({f"{name}_mean": mean, f"{name}_std": std, f"{name}_peaks": peaks})
    if dv is not None:
        dmean = dv.mean(0)
        out.update({f"d_{name}_mean": dmean,
                    f"d_{name}_std": (dev @ (dv - dmean)) / len(v) / std if std > 0 else np.zeros(dv.shape[1]),
                    f"d_{name}_peaks": d_peaks})
    return found


def _peaks(v, dv, n_peaks):
    """The mean of the n_peaks largest local maxima of v, each the vertex of the parabola through
    its sample and their neighbours (v1 - a^2 / 8c, a = v2 - v0, c = v2 - 2 v1 + v0), its
    derivative from dv (None: not asked), and how many maxima there are. It is piecewise smooth: it kinks where a peak's highest
    sample moves to the next (by the parabola's O(dt^3) error: a sample's value would by O(dt^2))
    and where two peaks swap ranks."""
    i = np.flatnonzero((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])) + 1
    if not len(i):                                    # monotonic: its largest sample
        k = int(np.argmax(v))
        return v[k], (dv[k] if dv is not None else None), 1
    v0, v1, v2 = v[i - 1], v[i], v[i + 1]
    a, c = v2 - v0, v2 - 2 * v1 + v0
    c = np.where(c < 0, c, -np.inf)                   # a flat top (c = 0): its sample
    top = v1 - a * a / (8 * c)
    pick = np.argsort(top)[::-1][:n_peaks]
    if dv is None:
        return top[pick].mean(), None, len(i)
    i, a, c = i[pick], a[pick, None], c[pick, None]
    d0, d1, d2 = dv[i - 1], dv[i], dv[i + 1]
    d_top = d1 - a * (d2 - d0) / (4 * c) + a * a * (d2 - 2 * d1 + d0) / (8 * c * c)
    return top[pick].mean(), d_top.mean(0), len(i)


def _tensions(model, y, S, dp):
    """Each leg's top tension at the rows of y (n x legs, N) and, with S and the directions dp, its
    tangents (n x legs x directions): T_q s + T_p dp (the driver's tlp_tensions)."""
    n, n_dir, legs = len(y), (0 if dp is None else len(dp)), contract().n_legs
    T, dT = np.empty((n, legs)), np.empty((n, legs, n_dir))
    model.lib.driver["tlp_tensions"](model.p, n, y[:, :6], T, n_dir, S if n_dir else np.empty(0),
                                     dp if n_dir else np.empty(0), dT)
    return T, (dT if n_dir else None)


KEYS = tuple(f"{s}_{m}" for s in STATES for m in ("mean", "std", "peaks")) + \
    ("tension_mean", "tension_std", "tension_peaks", "tension_ks_min")


def finite_differences(platform: Platform, case: LoadCase, fields, step: float = 1e-4, scales=None, **kwargs) -> dict:
    """Central differences of whole runs (:func:`time_domain`'s statistics) along each field,
    Richardson-extrapolated (tlpgen.gradients.richardson, with its ``scales``); ``kwargs`` as
    time_domain's, with the ramp, t_start and ks_rho to hold (the first design's)."""
    def values(pl):
        v = time_domain(pl, case, (), **kwargs)
        return {k: v[k] for k in KEYS}
    fields = check_fields(platform, fields)          # once: a generator is read once
    return {f"d_{k}": v for k, v in richardson(platform, fields, values, step, scales).items()} | {"fields": fields}


def relative_error(exact: dict, *fds: dict) -> float:
    """The largest difference of time-domain gradients, each statistic's relative to its largest
    change per unit relative change of a field, x df/dx (x the field's scale,
    tlpgen.dual.field_scales), or to NEGLIGIBLE of its value, a motion's statistic at least to
    NEGLIGIBLE_POSITION (m or rad per unit relative change, as the equilibrium's at rest) and a
    tension's to NEGLIGIBLE_TENSION (N; in a sea of 1e-6 m the mean heave is 1e-12 m and a leg's
    tension sigma 0.007 N, which whole runs' differences only round); with
    several references (differences at several steps), per statistic the closest (each step has
    its own failure: a larger one averages over a kink, a smaller one rounds)."""
    check_pair("time_gradients", exact, fds, [f"d_{k}" for k in KEYS])

    def closest(k):       # of the references' errors the smallest that is a number (NaN if none is)
        errors = [largest(_entries(exact, f, k)) for f in fds]
        return min((e for e in errors if not math.isnan(e)), default=math.nan)
    return largest(closest(k) for k in KEYS)


def relative_errors(exact: dict, fd: dict) -> np.ndarray:
    """:func:`relative_error`'s differences against one reference one by one, a statistic's row along each field."""
    check_pair("time_gradients", exact, (fd,), [f"d_{k}" for k in KEYS])
    return np.concatenate([_entries(exact, fd, k) for k in KEYS])


def _entries(exact, fd, k):
    """Statistic k's relative differences against one reference, a row along each field
    (tlpgen.gradients.relative_entries, with the weights of tlpgen.gradients.weights)."""
    rows = list(zip(np.atleast_2d(exact[f"d_{k}"]), np.atleast_2d(fd[f"d_{k}"]), _scale(exact, k)))
    return relative_entries(rows, *weights(exact))


def _scale(exact, k):
    """A statistic's rows' values as relative_error weighs them: |value|, a motion's at least
    NEGLIGIBLE_POSITION / NEGLIGIBLE, a tension's NEGLIGIBLE_TENSION / NEGLIGIBLE."""
    return np.maximum(np.abs(np.atleast_1d(exact[k])),
                      (NEGLIGIBLE_POSITION if k.startswith(STATES) else NEGLIGIBLE_TENSION) / NEGLIGIBLE)


def below_resolution(exact) -> list:
    """The statistics whose gradient is below relative_error's floor in every row (x df/dx under
    NEGLIGIBLE of its weighed value): what whole runs' differences cannot check."""
    x = exact["field_scales"]
    return [k for k in KEYS if np.all(np.max(np.abs(np.atleast_2d(exact[f"d_{k}"])) * x, axis=1)
                                      < NEGLIGIBLE * _scale(exact, k))]


# the gradient check's run (assumption: 300 s after a 60 s ramp hold a few dozen wave periods, and RK4's
# fixed steps make the run a smooth function of the design wherever no slack switch falls between two designs)
CHECK_RUN = dict(duration=360.0, dt=0.1, method="rk4", rk4_substeps=2, ramp=60.0,
                 kinematics="direct")   # the grid's float rounding would put 1e-3 of noise into the differences
CHECK_STEPS = (1e-4, 1e-5, 1e-6)   # the differences' relative steps: at 1e-4 a peak whose highest sample moves inside
                             # the step kinks the peaks' mean (MODEL.md 10.4); at 1e-4 and 1e-5 two peaks may swap ranks
                             # inside it (model 1 in Hs 1.65 m: its 10th and 11th surge peaks, 1.2e-5 m apart, swap at a
                             # relative change of the diameter of 2.9e-6); at 1e-5 and 1e-6 a second-order mean in a
                             # small sea rounds (heave's at Hs 0.01 m: 1e-3 off)
CHECK_TOL = 1e-4             # the largest relative error that passes (issue 26's target: whole runs' differences
                             # carry more noise than those at rest)
HALVINGS = 12                # the check's sea height halved at most this often to find the tendons taut


def check(platform: Platform, sea, fields, options: ModelOptions | None = None, scales=None, steps=None) -> tuple:
    """The time-domain gradient check: :func:`time_domain` in ``sea`` (a spectral sea on a record
    of the run's length) against Richardson central differences of whole runs at CHECK_STEPS.
    Through slack events the run has a kink wherever a stage's slack state switches, so densely
    in a steep sea that no step of differences avoids them all (MODEL.md 10.4): where the design
    sea slackens the tendons, the check runs the same spectrum at its height halved until they
    stay taut (the gradient is the same code), and says so. ``scales``, ``steps``: the fields'
    weights and the differences' step scales (tlpgen.gradients.design_scales, design_steps;
    default the run's own). Returns (the largest relative
    error, what was compared, whether the differences are a reference), per derivative the closest
    reference (tlpgen.gradients.reference_verdict)."""
    import dataclasses
    from .sea import SeaState
    if not isinstance(sea, SeaState):
        raise InputError(f"sea = {sea!r:.80}: the check runs a sea state (a tlpgen.sea.SeaState: Jonswap, ...)")
    if hasattr(sea, "tmax"):
        sea = dataclasses.replace(sea, tmax=CHECK_RUN["duration"])
    case = LoadCase(wave_height=0.0, wind_speed=0.0)
    # a stiff design's heave period (0.74 s at a tendon EA of 1e10 N on model 1) wants a finer step than the run's 0.1 s
    shortest = float(CompiledModel(platform, case, options or MORISON_C, 0.0).natural_periods().min())
    settings = dict(CHECK_RUN, dt=min(CHECK_RUN["dt"], float(f"{0.99 * shortest / 10:.2g}")))
    run = lambda s, f: time_domain(platform, case, f, options=options, sea=s, **settings)
    events, checked = len(run(sea, ())["result"].events), sea
    if events and hasattr(sea, "hs") and getattr(sea, "gamma", None) == "DEFAULT":   # the same shape at any height
        from .sea import default_peak_shape
        sea = dataclasses.replace(sea, gamma=default_peak_shape(sea.hs, sea.tp))
        checked = sea
    for _ in range(HALVINGS if events and hasattr(sea, "hs") else 0):
        checked = dataclasses.replace(checked, hs=checked.hs / 2)
        if not len(run(checked, ())["result"].events):
            break
    exact = run(checked, fields)
    steps = exact["field_scales"] if steps is None else np.asarray(steps, float)
    if scales is not None:
        exact["field_scales"], exact["moving_scales"] = np.asarray(scales, float), steps
    taut = not len(exact["result"].events)
    hold = dict(options=options, sea=checked, t_start=exact["t_start"], ks_rho=exact["ks_rho"], **settings)
    fds = [finite_differences(platform, case, fields, step, steps, **hold) for step in CHECK_STEPS]
    what = (f"{CHECK_RUN['duration'] - CHECK_RUN['ramp']:g} s of {checked.describe()} (a {CHECK_RUN['duration']:g} s "
            f"record) after a {CHECK_RUN['ramp']:g} s ramp, RK4"
            + ("" if settings["dt"] == CHECK_RUN["dt"] else f" at dt {settings['dt']:g} s (a tenth of the shortest natural "
               f"period, {shortest:.3g} s)") + f"; differences at relative steps of "
            f"{', '.join(f'{h:g}' for h in CHECK_STEPS)}, per derivative the closest")
    if checked is not sea:
        what += (f"; the design sea (Hs {sea.hs:g} m) slackens the tendons ({events} slack events), where a run is no "
                 f"smooth function of the design, so checked at Hs {checked.hs:.3g} m"
                 + ("" if taut else ", still slack: its differences average over kinks"))
    elif events:
        what += f"; {events} slack events: the differences average over kinks (MODEL.md 10.4)"
    below = below_resolution(exact)
    if below:
        what += (f"; {len(below)} of {len(KEYS)} statistics move less than whole runs' differences resolve "
                 f"({NEGLIGIBLE_POSITION:g} m or rad, {NEGLIGIBLE_TENSION:g} N per unit relative change), not compared: "
                 f"{', '.join(below)}")
    error, referenced, why = reference_verdict(exact, fds, CHECK_STEPS, relative_errors, CHECK_TOL)
    return error, what + (f"; {why}" if why else ""), referenced
