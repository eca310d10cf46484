"""Time-domain simulation of Eq. 44: one ctypes call integrates a whole run in C."""
from __future__ import annotations

import math
import time
import warnings

import numpy as np

from . import interrupt
from . import kinematics as kin
from .compiled import CompiledModel, check_state
from .contract import contract
from .errors import InputError, as_given
from .options import STATE_SCALE, ModelOptions, RunSettings, settings_and_options
from .params import LoadCase, Platform, check_platform
from .result import Result
from .sea import run_components
from .waves import model_components
from .wind import turbulence


def default_ramp(periods) -> float:
    """Wave start-up ramp: twice the longest of the uncoupled natural periods ``periods``, s
    (MODEL.md section 6)."""
    return 2.0 * float(np.max(periods))


def simulate(platform: Platform, case: LoadCase, settings: RunSettings | None = None,
             options: ModelOptions | None = None, *, wind=None, y0=None, sea=None, grid: kin.GridSpec | None = None,
             progress: bool = False, tangents=None, **overrides) -> Result:
    """Integrate a run of Eq. 44 and return its time histories.

    settings: the run (tlpgen.options.RunSettings: duration s, output step dt s, method, rtol,
    atol, ramp s, backend, kinematics, channels, ...); options: the model (ModelOptions: layer,
    stretching, damping, ...); any of their fields may also be given by name as a keyword
    (``simulate(pl, case, duration=600, layer="C")``). wind: None (the load case's Kaimal
    turbulence if it has wind) or (dt s, u'(t) m/s). y0: the initial state (None: at rest,
    :func:`rest_state`). sea: a sea state (tlpgen.sea) or wave components (n x 4: amplitude m,
    omega rad/s, k 1/m, phase rad) instead of the load case's. grid: the kinematics grid's
    resolution (tlpgen.kinematics.GridSpec; the settings' grid_dt and grid_reach override it).
    progress: the simulated time on stderr once the run has taken a few seconds. tangents: None,
    or (dp, dy0) of design directions (n x TLP_NP parameter tangents, n x 6 initial-state
    tangents; tlpgen.time_gradients builds them) whose forward sensitivities dy/dp the driver
    integrates with the state, under its error control (one weighted RMS over the state and the
    sensitivities, and at least the state's own; the result's ``sens``, n_rows x n x 6; no
    potential flow). A run that
    fails returns what it has, with ``status`` and ``message`` naming the time and the state;
    Ctrl-C stops the integration at its next step (tlpgen.interrupt) and raises KeyboardInterrupt."""
    check_platform(platform)
    if not isinstance(case, LoadCase):
        raise InputError(f"case = {case!r}: must be a tlpgen.LoadCase (tlpgen.load_case(2), LoadCase(...))")
    if grid is not None and not isinstance(grid, kin.GridSpec):
        raise InputError(f"grid = {grid!r}: must be a tlpgen.kinematics.GridSpec or None")
    if not isinstance(progress, bool):
        raise InputError(f"progress = {progress!r}: must be true or false")
    settings, options = settings_and_options(settings, options, **overrides)
    s, c = settings, contract()
    model = CompiledModel(platform, case, options, 0.0, s.backend)
    spec = grid_spec(s, grid)
    n, periods, (components, sea_state, record) = check_run(model, case, s, sea, spec)
    ramp = default_ramp(periods) if s.ramp is None else s.ramp
    model.set_parameter("T_ramp", ramp)
    if wind is None:
        wind = (turbulence(case.wind_speed, case.turbulence_intensity, s.duration + 1.0,
                           platform.turbine.hub_height, seed=case.seed)
                if case.wind_speed > 0 else (1.0, np.zeros(1)))
    else:
        wind = _given_wind(wind, s.duration)
    wind_dt, wind_u = wind
    y0 = rest_state(platform, options, s.backend) if y0 is None else check_state("y0", y0, platform)
    kin_grid = _kinematics_grid(model, platform, case, components, sea_state, record, s.kinematics, spec)
    sens_fields, out_sens = _sensitivity_fields(model, tangents, kin_grid, n, s.atol * STATE_SCALE, components)

    out_y = np.empty((n, 6))   # rows past n_written are dropped
    out_chan = np.empty((n, len(c.channels))) if s.channels else None
    info = np.zeros(len(c.info))
    h_max = float(largest_step(components, periods))
    run = model.run_config(components, (wind_dt, wind_u), y0=_with_memory(y0, model), n_out=n, dt_out=s.dt,
                           method=c.methods[s.method], channels=int(s.channels), rtol=s.rtol,
                           atol=_with_memory(s.atol * STATE_SCALE, model, s.atol), h_max=h_max, n_sub=s.rk4_substeps,
                           max_steps=int(s.duration / 1e-4) + 10000, event_tol=s.event_tol,
                           **(kin_grid.run_fields() if kin_grid else {}),
                           **_excitation_history(model, components, sea_state, record, kin_grid), **sens_fields)
    from .budget import rhs_cost, run_work
    from .compiled import Handle
    run_work(rhs_count(s, n, h_max), rhs_cost(Handle(model.lib, run)), f"a run of {s.duration:g} s at dt = {s.dt:g} s"
             f" ({s.method}, {len(components)} wave components, {kin_grid.describe() if kin_grid else 'summed directly'})",
             "shorten it, use fewer wave components (a shorter WaveTMax, a larger WaveDT or narrower cut-offs), the kinematics "
             "grid, or fewer RK4 substeps", announce=progress)
    events = np.empty((event_rows(n), len(c.events)))   # room for the slack events (a count beyond)
    reached = np.zeros(1)
    out = c.struct("tlp_out", {"run": run}, y=out_y, chan=out_chan, info=info, events=events, n_event_cap=len(events),
                   stop=interrupt.STOP, progress=reached, sens=out_sens)
    t0 = time.perf_counter()
    interrupt.call(model.lib.driver["tlp_simulate"], run, out,
                   progress=(reached, s.duration, "s simulated") if progress else None)
    wall = time.perf_counter() - t0
    status, written = int(c.info.get(info, "status")), int(c.info.get(info, "n_written"))
    message = c.status_messages[status]
    if status:
        state = c.info.take(info, *(f"y{i}" for i in range(6)))
        message = (f"{message} at t = {c.info.get(info, 't'):.4f} s, state (surge m, heave m, pitch rad, rates) = "
                   + ", ".join(f"{v:.6g}" for v in state) + f"; {written} of {n} output rows written")
    n_events = int(c.info.get(info, "n_events"))
    stats = {k: int(c.info.get(info, k)) for k in ("n_rhs", "n_steps", "n_rejected", "n_offgrid")}
    kin_info = dict(mode="grid" if kin_grid else "direct", n_components=len(components))
    if kin_grid:
        kin_info.update(description=kin_grid.describe(), setup_time_s=kin_grid.setup_time, bytes=kin_grid.nbytes)
        if stats["n_offgrid"]:
            share = stats["n_offgrid"] / max(1, stats["n_rhs"] * (model.lib.n_wet * 2 + 1))
            kin_info["warning"] = (f"{stats['n_offgrid']} wet-point evaluations ({100 * share:.2g} %) fell outside the "
                                   f"kinematics grid (reach {kin_grid.reach:.1f} m) and were summed directly: exact but "
                                   "slower; widen it with --grid-reach (grid_reach)")
            warnings.warn(kin_info["warning"], stacklevel=2)
    return Result(t=np.arange(written) * s.dt, y=out_y[:written], chan=out_chan[:written] if s.channels else None,
                  events=events[:min(n_events, len(events))], events_lost=max(0, n_events - len(events)),
                  status=status, message=message, stats=stats, wall_time=wall, platform=platform, case=case,
                  settings=s.replace(ramp=float(ramp)), options=options,
                  omega=float(components[0, 1]) if len(components) == 1 else 0.0, sea=sea_state, kinematics=kin_info,
                  hydro=hydro_info(model, kin_grid), sens=out_sens[:written] if out_sens is not None else None)


def _sensitivity_fields(model, tangents, kin_grid, n, atol, components):
    """The run's sensitivity fields (derivation/contract.py: n_sens, sens_p, sens_dcomp, sens_y0,
    sens_atol) of ``tangents`` = (dp, dy0), checked (CompiledModel.sensitivity_fields), and the
    array that receives them (n x directions x 6); none without."""
    if tangents is None:
        return {}, None
    try:
        dp, dy0 = (np.atleast_2d(np.asarray(a, float)) for a in tangents)
    except (TypeError, ValueError):
        raise InputError("tangents: (dp, dy0), n x TLP_NP and n x 6 numbers") from None
    fields = model.sensitivity_fields(dp, components, kin_grid)
    if dy0.shape != (len(dp), 6) or not np.all(np.isfinite(dy0)):
        raise InputError(f"tangents: dy0 must be {len(dp)} x 6 finite numbers, not shape {dy0.shape}")
    return (dict(fields, sens_y0=np.ascontiguousarray(dy0), sens_atol=np.ascontiguousarray(atol, float)),
            np.empty((n, len(dp), 6)))


def hydro_info(model, kin_grid) -> dict:
    """The hull's hydrodynamics of a run, for its summary: the model, and with potential flow
    where the coefficients come from, the radiation memory's states and fits, and how the
    excitation was evaluated."""
    info = {"model": model.options.hydro_model}
    if model.hydro is not None:
        info.update(coefficients=model.hydro.source, radiation=model.radiation.describe(),
                    excitation="a history over the record (quintic B-spline)" if kin_grid else "summed per component")
    return info


def _with_memory(body, model, atol=None):
    """A 6-state vector of the body with the radiation memory's states after it: 0 (at rest), or
    with ``atol`` the tolerance times the scale of the position whose rate drives each state."""
    if model.radiation is None:
        return body
    extra = np.zeros(model.radiation.n_states) if atol is None else atol * STATE_SCALE[model.radiation.state_dof]
    return np.concatenate([body, extra])


def _excitation_history(model, components, sea_state, record, kin_grid):
    """The run's excitation history fields (tlpgen.hydro.excitation.history) for a potential-flow
    run whose sea is on the bins of a record and uses the kinematics grid (the same many
    components); none otherwise (the driver sums the components)."""
    if model.hydro is None or kin_grid is None:
        return {}
    from .hydro.excitation import history
    coef, n_t, step = history(model.hydro, components, record, kin_grid.dt)
    return dict(exc_n_t=n_t, exc_dt=step, exc_coef=coef.ravel())


MAX_GUST = 100.0     # m/s: the largest turbulent fluctuation a wind series may hold


def _given_wind(wind, duration):
    """A user's turbulence (dt s, u'(t) m/s) checked: finite, and covering the run (the driver
    would hold its last value past its end)."""
    try:
        wind_dt, wind_u = float(wind[0]), np.ascontiguousarray(wind[1], float)
    except (TypeError, ValueError, IndexError, KeyError, OverflowError):
        raise InputError("wind: must be (dt s, u'(t) m/s): a step and a series of speeds") from None
    if wind_u.ndim != 1:
        raise InputError(f"wind: u'(t) must be one series of speeds, got shape {wind_u.shape}")
    if not (wind_dt > 0 and math.isfinite(wind_dt) and wind_u.size and np.all(np.isfinite(wind_u))):
        raise InputError("wind: must be (dt > 0 s, finite speeds m/s)")
    if np.max(np.abs(wind_u)) > MAX_GUST:
        raise InputError(f"wind: u'(t) reaches {np.max(np.abs(wind_u)):.4g} m/s, past the {MAX_GUST:g} m/s a "
                         "fluctuation may be (the load case's mean is at most 80 m/s)")
    covered = (wind_u.size - 1) * wind_dt
    if covered < duration - 1e-9 * duration:
        raise InputError(f"wind: the series covers {covered:g} s, shorter than the run ({duration:g} s), whose end "
                         "would hold its last value: give a longer series or a shorter duration")
    return wind_dt, wind_u


def event_rows(n):
    """Room for the slack events of a run of ``n`` output rows (a count of those beyond is kept)."""
    return 1000 + n // 10


def rhs_count(settings: RunSettings, n: int, h_max: float) -> float:
    """Right-hand sides a run of ``n`` output rows evaluates, at least: RK4's four per substep, or
    Dormand-Prince's six per step (its seventh is the next step's first) at its largest step
    ``h_max`` s and at least one step per output row, and one more per row for its channels."""
    if settings.method == "rk4":
        steps = (n - 1) * settings.rk4_substeps * 4.0
    else:
        steps = max(settings.duration / h_max, n - 1) * 6.0
    return steps + (n if settings.channels else 0)


def grid_spec(settings: RunSettings, grid: kin.GridSpec | None = None) -> kin.GridSpec:
    """The kinematics grid's resolution: ``grid`` (None: the defaults) with the settings' grid_dt
    and grid_reach over it."""
    return (grid or kin.GridSpec()).replace(**{k: v for k, v in (("dt", settings.grid_dt),
                                                                  ("reach", settings.grid_reach)) if v is not None})


def uses_grid(kinematics: str, components, record) -> bool:
    """Whether a run's wave field comes from a kinematics grid: asked for, or (auto) an irregular
    sea on bins with more than GRID_MIN_COMPONENTS components."""
    return kinematics == "grid" or (kinematics == "auto" and record is not None
                                    and len(components) > kin.GRID_MIN_COMPONENTS)


def check_run(model: CompiledModel, case: LoadCase, settings: RunSettings, sea=None,
              grid: kin.GridSpec | None = None):
    """What a run of ``model`` under ``case`` with ``settings`` needs, checked before anything is
    allocated or run: (output rows, the uncoupled natural periods s, run_components' (components,
    sea state, record length)). The output's and the kinematics grid's (``grid``: its resolution)
    memory is estimated (tlpgen.budget), dt must resolve the natural periods and the sea's
    shortest wave (a tenth of each), and the sea must be one Airy theory holds for (tlpgen.sea).
    Shared by :func:`simulate` and a sweep's check of its cases."""
    from .budget import Need, check_memory
    s, c = settings, contract()
    rows = s.duration / s.dt                       # inf for a dt at the float range's edge: refused below
    n = math.floor(min(rows, 2.0 ** 62) + 1e-9) + 1
    row_bytes = 8 * (7 + (len(c.channels) if s.channels else 0) + len(c.events) / 10)
    check_memory(Need(f"a run of {s.duration:g} s at dt = {s.dt:g} s ({rows + 1:.3g} output rows)", n * row_bytes,
                      "use a larger dt, a shorter duration" + (", or channels=False" if s.channels else "")))
    periods = model.natural_periods()      # they and the damping do not depend on the ramp
    if s.dt > periods.min() / 10:
        raise InputError(f"dt = {as_given(s.dt)} s: must be <= a tenth of the shortest natural period, i.e. <= "
                         f"{periods.min() / 10:.4g} s; {_shortest_mode(model, periods)}")
    components, sea_state, record = run_components(model.platform.site, case, s.duration, sea, s.force)
    if not np.all(np.isfinite(components[:, 0] ** 2)) or (len(components) and not np.sum(components[:, 0] ** 2) > 0):
        raise InputError("sea: its amplitudes are at the edge of the floating-point range (their squares are 0 or "
                         "overflow): not a sea")
    if not len(components) and case.heading != 0:
        raise InputError(f"heading = {case.heading:g} deg: the waves' direction to the forward leg; still water has none")
    if model.hydro is not None and len(components):
        top = model.hydro.band[1]
        above = float(np.sum(components[components[:, 1] > top, 0] ** 2) / np.sum(components[:, 0] ** 2))
        if above > WAVE_SHARE:
            what = ("the wave lies" if len(components) == 1 else
                    f"{100 * above:.3g} % of the sea's variance lies")
            warnings.warn(f"{what} above {top:.3g} rad/s, where the hull's coefficients end ({model.hydro.source}): "
                          f"{'it gets' if len(components) == 1 else 'those components get'} the strips' drag and no "
                          "potential-flow excitation or radiation damping", stacklevel=3)
    shortest = shortest_wave_period(components)
    if s.dt > shortest / 10:
        raise InputError(f"dt = {as_given(s.dt)} s: must be <= a tenth of the shortest wave period, {shortest:.4g} s, i.e. <= "
                         f"{shortest / 10:.4g} s, to resolve the wave" + (
                             f" (its components above {2 * math.pi / shortest:.4g} rad/s carry at most "
                             f"{100 * WAVE_SHARE:g} % of the sea's variance and are not counted)"
                             if len(components) > 1 else ""))
    if s.kinematics == "grid" and record is None:
        raise InputError("kinematics = 'grid': needs an irregular sea state (JONSWAP, a user spectrum or an .Elev "
                         "series), whose components lie on the bins of its record; use kinematics = 'direct'")
    if uses_grid(s.kinematics, components, record):      # its size does not depend on where it is centred
        comps = model_components(components, model.platform.diameter / 2, model.platform.hydro.cm, model.options.mcf)
        need = kin.memory_need(kin.memory_estimate(model, comps, record, sea_state.dt, grid_spec(s, grid)))
        check_memory(need)
        if need.nbytes > GRID_NOTE:
            import sys
            print(f"tlpgen: building a kinematics grid of {need.nbytes / 2 ** 30:.2g} GiB first (grid_dt, grid_reach "
                  "make it smaller)", file=sys.stderr, flush=True)
    elif s.grid_dt is not None or s.grid_reach is not None:
        warnings.warn(f"{'grid_dt' if s.grid_dt is not None else 'grid_reach'} = "
                      f"{s.grid_dt if s.grid_dt is not None else s.grid_reach:g}: the kinematics grid's, which this run "
                      "does not use (its sea is summed directly: a regular wave or few components)", stacklevel=3)
    return n, periods, (components, sea_state, record)


GRID_NOTE = 2 ** 30    # bytes: a kinematics grid larger than this is announced before it is built


WAVE_SHARE = 1e-3    # the share of a sea's variance its shortest components may carry unresolved by dt


def shortest_wave_period(components) -> float:
    """The period (s) of the shortest wave that matters: the components above its frequency carry
    at most WAVE_SHARE of the sea's variance (an FFT's leakage up to a record's Nyquist frequency,
    a spectrum's far tail, do not set the output step); inf for still water."""
    if not len(components):
        return math.inf
    order = np.argsort(components[:, 1])
    var = np.cumsum((components[order, 0] ** 2)[::-1])[::-1]       # variance at and above each frequency
    keep = var > WAVE_SHARE * var[0]
    return 2 * math.pi / float(components[order, 1][keep].max()) if np.any(keep) else math.inf


def _shortest_mode(model, periods):
    """The shortest natural period's mode, its mass and stiffness: what makes it short."""
    M0, K0 = model.rest_diagonals()
    i = int(np.argmin(periods))
    name, unit_m, unit_k = (("surge", "kg", "N/m"), ("heave", "kg", "N/m"), ("pitch", "kg m^2", "N m/rad"))[i]
    cause = {0: "the tethers' pretension over their length", 1: "the tethers' axial stiffness n_t EA / L",
             2: "the tethers' stiffness about the fairlead radius"}[i]
    return (f"the shortest is {name}'s, {periods[i]:.4g} s (mass {M0[i]:.4g} {unit_m}, stiffness {K0[i]:.4g} "
            f"{unit_k}, from {cause}: platform.tether_ea, the tendon length and the pretension set it)")


def rest_state(platform: Platform, options: ModelOptions, backend: str = "sympy"):
    """The state a run starts from: at rest in still water without wind, q = 0 for layer B (the
    paper's model takes it as balanced); layer C's own equilibrium, which differs from q = 0 when
    the tendons are given as built (platform.derived.imbalance), by millimetres for mit_nrel_tlp."""
    y0 = np.zeros(6)
    if starts_at_equilibrium(platform, options):
        from .linear import equilibrium
        y0[:3] = equilibrium(platform, None, backend=backend, options=options)
    return y0


def starts_at_equilibrium(platform: Platform, options: ModelOptions) -> bool:
    """Whether :func:`rest_state` is layer C's equilibrium (not q = 0): an imbalance of the
    tendons as built above the balance's rounding."""
    dv = platform.derived
    return options.layer == "C" and abs(dv.imbalance) > 1e-9 * dv.buoyancy


def largest_step(components, periods):
    """The integrator's largest step, s: an eighth of the period of the sea's most energetic
    component (the regular wave's period; assumption: the error control resolves the weaker,
    shorter components), or a quarter of the shortest natural period in still water."""
    if not len(components):
        return periods.min() / 4
    return 2 * math.pi / components[np.argmax(components[:, 0]), 1] / 8


def _kinematics_grid(model, platform, case, components, sea_state, record, kinematics, spec):
    """The precomputed kinematics of the run (None: the direct sum), centred on the mean surge
    under the case's mean wind (its memory checked by :func:`check_run`)."""
    if not uses_grid(kinematics, components, record):
        return None
    comps = model_components(components, platform.diameter / 2, platform.hydro.cm, model.options.mcf)
    offset = 0.0
    if case.wind_speed > 0:
        from .linear import equilibrium
        offset = float(equilibrium(platform, case, backend=model.lib.backend, options=model.options)[0])
    return kin.build(model, comps, record, sea_state.dt, spec, offset)
