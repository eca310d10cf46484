"""The optimisation: SLSQP (scipy.optimize) over the variables scaled to [0, 1] by their bounds,
the objective and the constraints at rest with their exact gradients (tlpgen.gradients), one
evaluation per design; and the gradient check against central differences."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..dual import Dual, value_and_tangent
from ..errors import InputError
from ..gradients import (Seeded, at_rest, design_scales, design_steps, finite_differences, largest, reference_verdict,
                         relative_errors)
from ..params import DOF
from .. import time_gradients
from ..spectral_gradients import spectral
from .spec import CONSTRAINTS

MAX_ITER = 100      # SLSQP's iterations
GRADIENT_TOL = 1e-6        # the gradient check: the largest relative error that passes (issue 26's target)
TIME_GRADIENT_TOL = time_gradients.CHECK_TOL   # the same of the time domain's
MIN_STEP = 1e-6     # the gradient check's smallest relative step of differences (the equilibrium's and the drag
                    # fixed point's residuals, 1e-14 and 1e-13 relative, leave them 1e-8 and 1e-7 of noise there)
HEAVE_SHARE = 0.05  # the equilibrium's heave within this share of the draft (assumption: a hull more than 5 % of
                    # its draft off its design waterline is not the design; a TLP's set-down is centimetres)
E_STEEL = 2.1e11    # Pa: steel's Young's modulus (assumption: steel tendons; EA / E is their steel area)
FTOL = 1e-9         # SLSQP's tolerance on the scaled objective (1 at the start)


def platform_at(spec: dict, x) -> "Platform":
    """The platform with the variables at x (their units); a design no platform can have is bad
    input naming it."""
    values = dict(zip(spec["fields"], (float(v) for v in x)))
    try:
        return dataclasses.replace(spec["platform"], **values)
    except InputError as exc:
        raise InputError(f"the design {_label(values)} (the start, or a step of the optimiser) is none a platform can "
                         f"have: {exc}; narrow the bounds") from None


def _label(values: dict) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in values.items())


def evaluate(spec: dict, x, exact: bool = True) -> dict:
    """At the design x: the objective, each constraint's margin g (>= 0 where it holds, in its
    unit) and (``exact``) their gradients along the variables, the quantities at rest
    (tlpgen.gradients)."""
    platform = platform_at(spec, x)
    n, fields = len(spec["fields"]), spec["fields"] if exact else ()
    sea = None
    if spec.get("spectral"):                   # the sea's answer, and the state at rest it is taken at
        sea = spectral(platform, spec["sea"], fields, spec["options"], omegas=spec["omegas"])
        rest = sea["rest"]
    else:
        rest = at_rest(platform, fields, spec["options"])
    if not exact:      # zero tangents where a gradient would be
        rest = {**rest, "d_tension": np.zeros((len(rest["tension"]), n)), "d_equilibrium": np.zeros((3, n)),
                "d_periods": {k: np.zeros(n) for k in rest["periods"]}}
        if sea is not None:
            sea = {**sea, "d_sigma": np.zeros((3, n)), "d_tension_low": np.zeros((len(rest["tension"]), n))}
    named = quantities(Seeded.along(platform, spec["fields"]), rest, sea)
    f, df = 0.0, np.zeros(n)
    for name, weight in spec["objective"].items():
        value, tangent = value_and_tangent(named[name], n)
        f, df = f + weight * value, df + weight * tangent
    g, dg, names, scales = [], [], [], []
    for name, limit in spec["constraints"].items():
        _, what, side = CONSTRAINTS[name]
        if what in ("tension", "tension_low"):    # every leg's
            values, grads = (rest["tension"], rest["d_tension"]) if what == "tension" else \
                (sea["tension_low"], sea["d_tension_low"])
            labels = [f"{name} (leg {i + 1})" for i in range(len(values))]
        elif what in named:                       # a quantity of the sea's
            values, grads, labels = [named[what].value], [named[what].tangent], [name]
        else:
            values, grads, labels = [rest["periods"][what]], [rest["d_periods"][what]], [name]
        for v, d, label in zip(values, grads, labels):
            g.append(v - limit if side == "min" else limit - v)
            dg.append(np.asarray(d) if side == "min" else -np.asarray(d))
            names.append(label)
            scales.append(limit)
    # always: the hull at rest where it was designed, its heave within HEAVE_SHARE of its draft
    # (tendons as built far from the balance would pull it under or lift it out)
    draft = platform.draft
    d_draft = np.array([1.0 if f == "draft" else 0.0 for f in spec["fields"]])
    heave, d_heave = rest["equilibrium"][1], rest["d_equilibrium"][1]
    for sign, label in ((1.0, "heave_at_rest_min"), (-1.0, "heave_at_rest_max")):
        g.append(HEAVE_SHARE * draft + sign * heave)
        dg.append(HEAVE_SHARE * d_draft + sign * d_heave)
        names.append(label)
        scales.append(HEAVE_SHARE * draft)
    return dict(x=np.asarray(x, float), objective=f, d_objective=df, margins=np.array(g), d_margins=np.array(dg),
                names=names, scales=np.array(scales), rest=rest,
                quantities={k: value_and_tangent(v, n)[0] for k, v in named.items()})


def quantities(p, rest: dict, sea: dict | None = None) -> dict:
    """The objective's named quantities of a platform (its fields may be Duals: tlpgen.dual) and
    its state at rest (tlpgen.gradients.at_rest's): displacement V (m^3), pretension (N per
    tether: the legs' mean at the equilibrium, not the T0 at q = 0), hull_area pi D d + pi D^2 / 4
    (m^2: the wetted wall and the keel, a steel-mass proxy at a given wall thickness) and
    tendon_steel n_t L_u EA / E_STEEL (m^3: the tendons' steel, their EA over steel's modulus
    their area); with ``sea`` (tlpgen.spectral_gradients.spectral's) surge_sigma, heave_sigma (m)
    and pitch_sigma (rad), the response's standard deviations in the design sea state."""
    dv = p.derived
    out = dict(displacement=dv.V, pretension=Dual(float(np.mean(rest["tension"])), np.mean(rest["d_tension"], axis=0)),
               hull_area=math.pi * p.diameter * p.draft + dv.A_c, tendon_steel=p.n_tethers * dv.L_u * p.tether_ea / E_STEEL)
    if sea is not None:
        out.update({f"{dof}_sigma": Dual(sea["sigma"][i], sea["d_sigma"][i]) for i, dof in enumerate(DOF)})
    return out


def optimize(spec: dict, start=None, progress=print, gradients: str = "exact", log=None, resumed=()) -> dict:
    """Minimise the objective over the variables' box subject to the constraints, from ``start``
    (default the file's): dict(x, start, evaluations, history (one row per iteration, 0 the start:
    objective, the worst margin as a share of its limit), converged (and every margin >= 0 within 1e-6 of its limit),
    message, at_start, at_optimum, model_evaluations). The objective is scaled by its start value,
    each margin by its limit. ``gradients``: "exact" (tlpgen.gradients) or "differences"
    (scipy's forward differences of the values, for comparison: make bench). ``log``: a
    tlpgen.optimizer.log.Log that each iteration is written to as it ends; ``resumed``: the
    iterations of an interrupted run (its log's), continued from the last one's design (the
    history and the start are then the log's; evaluations, this run's; resumed_at: the iteration
    it went on from, else None)."""
    if gradients not in ("exact", "differences"):
        raise InputError(f"gradients = {gradients!r}: must be exact or differences")
    exact = gradients == "exact"
    from scipy.optimize import minimize
    lo, hi = (np.array(b, float) for b in zip(*spec["bounds"]))
    span = hi - lo
    resumed = list(resumed)
    x0 = np.clip(np.asarray(resumed[-1]["x"] if resumed else spec["start"] if start is None else start, float), lo, hi)
    first = evaluate(spec, x0)
    origin = evaluate(spec, resumed[0]["x"]) if resumed else first      # the report's start: the log's first
    for row, e in ((resumed[0], origin), (resumed[-1], first)) if resumed else ():
        if not abs(row["objective"] - e["objective"]) <= 1e-9 * abs(e["objective"]):
            raise InputError(f"--resume: the log's iteration {row['iteration']} says objective {row['objective']:.10g} "
                             f"where its design's is {e['objective']:.10g}: edited, or logged by another model; run "
                             "without --resume")
    resumed_at = len(resumed) - 1 if resumed else None
    f0 = abs(first["objective"]) or 1.0
    cache, history, count = {}, list(resumed), [0]

    def at(u):
        key = tuple(np.round(u, 15))
        if key not in cache:
            cache.clear()
            cache[key] = evaluate(spec, lo + span * np.asarray(u, float), exact)
            count[0] += 1
        return cache[key]

    def fun(u):
        e = at(u)
        return (e["objective"] / f0, e["d_objective"] * span / f0) if exact else e["objective"] / f0

    # each margin as a share of its limit
    constraints = [{"type": "ineq", "fun": lambda u, i=i: at(u)["margins"][i] / first["scales"][i],
                    **({"jac": lambda u, i=i: at(u)["d_margins"][i] * span / first["scales"][i]} if exact else {})}
                   for i in range(len(first["names"]))]

    def step(u, e=None):
        e = e or at(u)
        if history and history[-1]["x"] == [float(v) for v in e["x"]]:
            return                                      # SLSQP's last call, or a finished run resumed: no new iterate
        share = e["margins"] / e["scales"]
        worst = float(share.min()) if len(share) else math.inf
        history.append(dict(iteration=len(history), objective=e["objective"], worst_margin=worst,
                            x=[float(v) for v in e["x"]]))
        if log is not None:
            log.write(history[-1])
        if progress:
            progress(f"  iteration {len(history) - 1:3d}: objective {e['objective']:.6g}, worst margin "
                     f"{100 * worst:.3g} % of its limit" + (f" ({e['names'][int(np.argmin(share))]})" if len(share) else ""))
    if not resumed:
        step(None, first)                               # iteration 0: the start (a resumed run's: its log's last)
    res = minimize(fun, (x0 - lo) / span, jac=True if exact else "2-point", method="SLSQP", bounds=[(0.0, 1.0)] * len(x0),
                   constraints=constraints, callback=step, options=dict(maxiter=MAX_ITER, ftol=FTOL))
    x = lo + span * np.clip(res.x, 0.0, 1.0)
    final = evaluate(spec, x)
    share = final["margins"] / final["scales"]
    feasible = bool(np.all(share >= -1e-6))
    message = str(res.message)
    if not feasible:
        worst = int(np.argmin(share))
        message = (f"infeasible within the bounds: {final['names'][worst]} misses its limit by "
                   f"{-100 * share[worst]:.3g} % at the best design found (SLSQP: {res.message})")
    return dict(x=x, start=origin["x"], converged=bool(res.success) and feasible, message=message,
                evaluations=int(res.nfev), iterations=len(history) - 1, history=history, at_start=origin,
                at_optimum=final, model_evaluations=count[0] + 1, resumed_at=resumed_at)


def check_gradients(spec: dict, x=None) -> dict:
    """The gradients at x (default the start) against Richardson-extrapolated central differences
    (tlpgen.gradients.finite_differences, tlpgen.spectral_gradients.finite_differences): the
    largest relative error over the variables at rest and, with a design sea state, of the
    spectral answer and of a run's statistics in it (tlpgen.time_gradients.check; None without
    one, time_domain_note says why, or what was compared)."""
    from .. import spectral_gradients as sg
    platform = platform_at(spec, spec["start"] if x is None else x)
    values = [getattr(platform, f) for f in spec["fields"]]
    scales, steps = design_scales(values, spec["bounds"]), design_steps(values, spec["bounds"])
    weighed = dict(field_scales=scales, moving_scales=steps)     # tlpgen.gradients.weights reads them
    exact = {**at_rest(platform, spec["fields"], spec["options"]), **weighed}
    at_rest_error, at_rest_note, at_rest_referenced = against_differences(
        exact, lambda step: finite_differences(platform, spec["fields"], spec["options"], step=step, scales=steps),
        relative_errors, 1e-3)
    out = dict(at_rest=at_rest_error, at_rest_note=at_rest_note, at_rest_referenced=at_rest_referenced, spectral=None,
               spectral_note="", spectral_referenced=True, time_domain_referenced=True,
               variables=len(spec["fields"]), time_domain=None,
               time_domain_note="no design sea state: give sea: in the file")
    if spec.get("sea") is not None:
        exact = {**spectral(platform, spec["sea"], spec["fields"], spec["options"], omegas=spec["omegas"]), **weighed}
        out["spectral"], out["spectral_note"], out["spectral_referenced"] = against_differences(
            exact, lambda step: sg.finite_differences(platform, spec["sea"], spec["fields"], spec["omegas"],
                                                      spec["options"], step=step, scales=steps),
            sg.relative_errors, 1e-4)
        out["time_domain"], out["time_domain_note"], out["time_domain_referenced"] = time_gradients.check(
            platform, spec["sea"], spec["fields"], spec["options"], scales, steps)
    return out


def against_differences(exact, differences, entries, step):
    """(error, note, referenced) of a gradient against Richardson differences
    (tlpgen.gradients.reference_verdict: per derivative the closest of the references): at a
    relative ``step``, and while a derivative is farther than GRADIENT_TOL from all of them (or no
    number), at a tenth of the last step, down to MIN_STEP (the note then says so): near a slack
    tendon the quantities bend so sharply that Richardson's differences at the first step miss
    their derivative by more than the gradient does (model 1 at 1.178e7 kg, d T_surge / d mass:
    0.30 off at 1e-3, 1.4e-4 at 1e-4, 1.4e-8 at 1e-5), and the check is of the gradient, not of
    its reference. Each reference is an estimate of the same derivative of its own, so agreeing
    with one of them is no looser a check; where the differences never agree they are no
    reference, and ``referenced`` says so (a tendon EA of 1e11 N with the pretension given: the
    surge period along it barely moves, its differences are rounding)."""
    refs, steps = [differences(step)], [step]
    closest = entries(exact, refs[0])           # each derivative's, over the references so far
    while not largest(closest) <= GRADIENT_TOL and steps[-1] / 10 >= MIN_STEP * (1 - 1e-9):
        steps.append(steps[-1] / 10)
        refs.append(differences(steps[-1]))
        closest = np.fmin(closest, entries(exact, refs[-1]))
    error, referenced, why = reference_verdict(exact, refs, steps, entries, GRADIENT_TOL)
    note = why or ("" if len(steps) == 1 else
                   f"differences at relative steps from {step:g} down to {steps[-1]:g}, per derivative the closest")
    return error, note, referenced
