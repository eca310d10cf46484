"""Exact design gradients of layer C at rest (MODEL.md section 10.2): the still-water
equilibrium q* (m, m, rad), the legs' top tensions there (N) and the undamped natural periods
(s) of layer C's Morison model, with their derivatives with respect to platform fields.

Three exact pieces are chained. The parameter vector p of the generated model depends on the
fields through :class:`tlpgen.params.Derived` and :func:`tlpgen.inputs.parameter_values`,
evaluated once with dual numbers (tlpgen.dual: forward mode, every field at once). The model's
derivatives d/d[q, p] of the restoring force R, of the stiffness K = dR/dq, of the mass matrix M
and of the tensions T are generated to C by ``make derive`` (``restoring_c_qp``,
``stiffness_c_qp``, ``mass_qp``, ``tensions_qp``; SymPy's and CasADi's). The equilibrium
R(q*, p) = 0 moves by the implicit function theorem, dq* = -R_q^-1 R_p dp; a period T = 2 pi /
sqrt(lambda) of K phi = lambda M phi by the eigenvalue's derivative d lambda = psi^T (dK -
lambda dM) phi / psi^T M phi (psi the left eigenvector: K need not be symmetric about G).

A derivative is partial: the other fields stay as they are (a sweep's design rules, the ballast
that follows a pretension, are not applied). Potential-flow coefficients come from a BEM solve
of the hull's mesh, which CasADi cannot differentiate: their A_inf's derivatives are central
differences of solves at the perturbed hull (tlpgen.hydro.sensitivity, cached), the rest exact."""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from .compiled import CompiledModel
from .dual import Dual, field_scales, value_and_tangent
from .errors import InputError, check_number, shown
from .inputs import ADDED_MASS, parameter_values
from .linear import equilibrium, undamped_modes
from .options import ModelOptions
from .params import Derived, Platform, check_platform

# the platform fields a gradient may be taken along (those the parameter map reads as numbers)
FIELDS = ("diameter", "draft", "mass", "cg_z", "pitch_inertia", "spoke_length", "tether_ea", "fairlead_radius",
          "pretension", "tendon_length", "tendon_weight")
MORISON_C = ModelOptions(layer="C", hydro="morison")


class Seeded:
    """A platform read through, the seeded fields as Duals, its Derived computed from them."""

    def __init__(self, platform: Platform, seeds: dict):
        self._platform, self._seeds = platform, seeds
        self.derived = Derived.of(self)

    @classmethod
    def along(cls, platform: Platform, fields) -> "Seeded":
        """The platform with each of ``fields`` seeded: field i's tangent the i-th unit vector."""
        n = len(fields)
        return cls(platform, {f: Dual(getattr(platform, f), np.eye(n)[i]) for i, f in enumerate(fields)})

    def __getattr__(self, name):
        seeds = self.__dict__["_seeds"]
        return seeds[name] if name in seeds else getattr(self.__dict__["_platform"], name)


def check_fields(platform: Platform, fields, optional: bool = False) -> tuple:
    """The fields as a tuple (a name, or names in any sequence, a numpy array of them included),
    each one of :data:`FIELDS` that the platform (a tlpgen.Platform) gives as a number; with
    ``optional`` none (None or empty) is ()."""
    check_platform(platform)
    if optional and fields is None:
        return ()
    if isinstance(fields, (dict, set, frozenset, bytes)):
        raise InputError(f"fields = {shown(fields)}: a field's name or a list of them, in the order of the gradient's "
                         "columns (a mapping, a set or bytes is none)")
    try:
        fields = (fields,) if isinstance(fields, str) else tuple(fields)
    except TypeError:
        raise InputError(f"fields = {shown(fields)}: a field's name or a list of them (one of {', '.join(FIELDS)})") from None
    if not fields:
        if optional:
            return ()
        raise InputError("fields: give at least one platform field to differentiate along")
    for f in fields:
        if not isinstance(f, str):
            raise InputError(f"fields: {f!r} is not a field's name: one of {', '.join(FIELDS)}")
        if f not in FIELDS:
            raise InputError(f"fields: {f!r} is not a field a gradient is taken along: one of {', '.join(FIELDS)}")
        if getattr(platform, f) is None:
            raise InputError(f"fields: {platform.name}'s {f} is null (computed from its other fields): a gradient "
                             "along it needs it given" + (" (pretension and tendon_length each define the tendons)"
                                                          if f in ("pretension", "tendon_length") else ""))
    if len(set(fields)) != len(fields):
        raise InputError(f"fields: {', '.join(fields)}: each field once")
    return fields


def parameter_tangents(model: CompiledModel, fields) -> np.ndarray:
    """dp/d fields (n_p x n) of the model's parameter vector, exact (dual numbers through the
    one parameter map). With potential flow, the hull's A_inf entries come from central
    differences of its coefficients (tlpgen.hydro.sensitivity: BEM solves along the diameter and
    the draft); the Rayleigh damping's c11, c33, c55 (which the map leaves to the model) from its
    generated derivative ``damping_p`` along the others."""
    n = len(fields)
    values = parameter_values(Seeded.along(model.platform, fields), model.case, model.options)
    P = np.array([value_and_tangent(values[name], n)[1] for name in model.lib.parameter_names])
    if model.hydro is not None:
        from .hydro.sensitivity import coefficient_tangents
        dA = coefficient_tangents(model.platform, fields, model.mesh)["A_inf"]
        for name, (i, j) in ADDED_MASS.items():
            P[model.index(name)] = dA[:, i, j]
    damping = [model.index(name) for name in ("c11", "c33", "c55")]
    P[damping] = model.lib.call("damping_p", model.p).reshape(3, -1) @ P
    return P


def _split(J, n_q=3):
    return J[:, :n_q], J[:, n_q:]


def _equilibrium(model: CompiledModel, fields, backend: str) -> tuple:
    """(q*, d q*/d field (3 x n), dp/d field) of a still-water model at rest: the equilibrium and
    its derivative by the implicit function theorem, R(q*, p) = 0 -> R_q dq* = -R_p dp (the
    generated restoring_c_qp)."""
    q = equilibrium(model.platform, None, options=model.options, backend=backend)
    if not fields:
        return q, None, None
    P = parameter_tangents(model, fields)
    Rq, Rp = _split(model.lib.call("restoring_c_qp", q, model.p).reshape(3, 3 + len(model.p)))
    return q, -np.linalg.solve(Rq, Rp @ P), P


def equilibrium_tangents(platform: Platform, fields, options: ModelOptions | None = None,
                         backend: str = "sympy") -> tuple:
    """Layer C's still-water equilibrium q* (m, m, rad) and its derivatives along ``fields``
    (3 x n, per unit of each field): :func:`at_rest`'s, without the tensions and the periods."""
    options = options or MORISON_C
    q, dq, _ = _equilibrium(CompiledModel(platform, None, options, 0.0, backend), check_fields(platform, fields), backend)
    return q, dq


def at_rest(platform: Platform, fields=(), options: ModelOptions | None = None, backend: str = "sympy") -> dict:
    """Layer C at rest and its derivatives along ``fields`` (:data:`FIELDS`): equilibrium q* (m,
    m, rad) and d q*/d field (3 x n), tension per leg (N) and its derivatives (legs x n), the
    undamped natural periods by mode name (s) and theirs (n each). ``options``: layer C with
    Morison, MacCamy-Fuchs or potential-flow hydrodynamics (default Morison; potential flow's
    hull coefficients' derivatives from BEM solves at the perturbed hull, :func:`parameter_tangents`)."""
    options = options or MORISON_C
    if not isinstance(options, ModelOptions) or options.layer != "C":
        raise InputError("gradients: layer C (the engineering model), with hydro = morison, mcf or potential")
    fields = check_fields(platform, fields, optional=True)
    model = CompiledModel(platform, None, options, 0.0, backend)
    lib, p = model.lib, model.p
    q, dq, P = _equilibrium(model, fields, backend)
    K, M = lib.call("stiffness_c", q, p).reshape(3, 3), model.mass(q)
    tension = lib.call("tensions", q, p)
    out = dict(fields=fields, equilibrium=q, tension=tension, backend=backend)
    modes = undamped_modes(K, M)
    out["periods"] = {m["name"]: m["period_s"] for m in modes}
    if not fields:
        return out
    n, n_p = len(fields), len(p)
    Tq, Tp = _split(lib.call("tensions_qp", q, p).reshape(-1, 3 + n_p))
    Kq, Kp = _split(lib.call("stiffness_c_qp", q, p).reshape(9, 3 + n_p))
    Mq, Mp = _split(lib.call("mass_qp", q, [0.0], p).reshape(9, 3 + n_p))
    dK = (Kq @ dq + Kp @ P).reshape(3, 3, n)
    dM = (Mq @ dq + Mp @ P).reshape(3, 3, n)
    lam, left, right = scipy.linalg.eig(K, M, left=True, right=True)
    d_periods = {}
    for mode in modes:
        i = int(np.argmin(np.abs(np.sqrt(lam.real.clip(0)) - mode["omega"])))
        psi, phi, li = left[:, i], right[:, i], lam[i].real
        dlam = np.real(np.einsum("i,ijk,j->k", psi.conj(), dK - li * dM, phi) / (psi.conj() @ M @ phi))
        d_periods[mode["name"]] = -math.pi * li ** -1.5 * dlam            # T = 2 pi lambda^-1/2
    out.update(field_values=[getattr(platform, f) for f in fields], d_equilibrium=dq, d_tension=Tq @ dq + Tp @ P,
               d_periods=d_periods, stiffness=K, mass=M, d_stiffness=dK, d_mass=dM)
    return out


def finite_differences(platform: Platform, fields, options: ModelOptions | None = None, step: float = 1e-3,
                       backend: str = "sympy", scales=None) -> dict:
    """Central differences of :func:`at_rest`'s values along each field, Richardson-extrapolated
    (:func:`richardson`; at h = 1e-3 a plain central difference's h^2 alone is 1e-4 of surge's
    period derivative): d_equilibrium, d_tension, d_periods as :func:`at_rest` gives them, the
    reference of the tests and of the gradient check."""
    def values(p):
        v = at_rest(p, (), options, backend)
        return dict(equilibrium=v["equilibrium"], tension=v["tension"], **{f"period_{k}": t for k, t in v["periods"].items()})
    fields = check_fields(platform, fields)          # once: a generator is read once
    d = richardson(platform, fields, values, step, scales)
    return dict(fields=fields, d_equilibrium=d["equilibrium"], d_tension=d["tension"],
                d_periods={k[7:]: v for k, v in d.items() if k.startswith("period_")})


def richardson(platform: Platform, fields, values, step: float, scales=None) -> dict:
    """Central differences of ``values(platform)`` (a dict of numbers or arrays) along each field,
    each a new platform, Richardson-extrapolated over a relative ``step`` (of each field's scale,
    tlpgen.dual.field_scales, or of ``scales``: the gradient check's design_steps) and its half ((4 D(h/2)
    - D(h)) / 3: an error of order h^4): per value, its derivatives (its shape x the fields). A
    field within a step of a bound of its range (a tendon weight of 0, a mass at the buoyancy's
    limit, a tendon EA at 1e16 N) is differenced away from it, (2 D(h/2) - D(h)): an error of
    order h^2."""
    import dataclasses
    fields = check_fields(platform, fields)
    step = check_number("step", step, "> 0 and <= 0.01 (a relative change of each field)", lambda v: 0 < v <= 0.01)

    def at(f, x):
        return values(dataclasses.replace(platform, **{f: x}))

    def difference(f, h, side):
        x = getattr(platform, f)
        if side == 0:
            hi, lo = at(f, x + h), at(f, x - h)
            return {k: (np.asarray(hi[k]) - np.asarray(lo[k])) / (2 * h) for k in hi}
        there, here = at(f, x + side * h), at(f, x)
        return {k: (np.asarray(there[k]) - np.asarray(here[k])) / (side * h) for k in here}

    def valid(f, x):
        try:
            dataclasses.replace(platform, **{f: x})
            return True
        except InputError:
            return False
    cols = []
    if scales is not None:
        scales = np.asarray(scales, float)
        if scales.shape != (len(fields),) or not np.all(scales > 0):
            raise InputError(f"scales = {scales!r:.80}: one positive scale per field ({len(fields)})")
    for i, f in enumerate(fields):
        x = getattr(platform, f)
        h = step * (field_scales(x) if scales is None else scales[i])
        below, above = valid(f, x - h), valid(f, x + h)
        if not (below or above):
            raise InputError(f"{f} = {x:g}: neither {x - h:g} nor {x + h:g} (a relative step of {step:g}) is a platform "
                             "to difference it at; a smaller step")
        side = 0 if below and above else (1 if above else -1)    # at a bound of the range: away from it
        coarse, fine = difference(f, h, side), difference(f, h / 2, side)
        a = 4 if side == 0 else 2
        cols.append({k: (a * fine[k] - coarse[k]) / (a - 1) for k in fine})
    return {k: np.moveaxis(np.array([c[k] for c in cols]), 0, -1) for k in cols[0]}


# what a gradient check calls zero: a quantity's change per unit relative change of a field
# below 1e-9 of its value, or, for the equilibrium (whose surge and pitch at rest are 0 by
# symmetry, their derivatives on both sides rounding noise), below 1e-4 m or rad (1 um for a 1 %
# change of the field); a run's tension statistic below 1 N (0.01 N for a 1 % change: 2.6e-9 of
# model 1's pretension; whole runs' differences of a leg's tension sigma of 0.007 N in a sea of
# 1e-6 m, 2e-9 of its mean, agree with each other only to 3e-3)
NEGLIGIBLE, NEGLIGIBLE_POSITION, NEGLIGIBLE_TENSION = 1e-9, 1e-4, 1.0


def relative_error(exact: dict, fd: dict) -> float:
    """The largest difference of two gradients (:func:`at_rest`'s with its values, and another's),
    each quantity's (a DOF of the equilibrium, a leg's tension, a period) relative to its largest
    change per unit relative change of a field, x df/dx, or to :data:`NEGLIGIBLE` of its value
    (:data:`NEGLIGIBLE_POSITION` for the equilibrium); x is the field's scale (tlpgen.dual.field_scales)."""
    return largest(relative_errors(exact, fd))


def relative_errors(exact: dict, fd: dict) -> np.ndarray:
    """:func:`relative_error`'s differences one by one, a quantity's along each field (:func:`relative_entries`)."""
    check_pair("gradients", exact, (fd,), ("d_equilibrium", "d_tension", "d_periods"))
    rows = [(exact["d_equilibrium"][i], fd["d_equilibrium"][i], NEGLIGIBLE_POSITION / NEGLIGIBLE) for i in range(3)]
    rows += [(exact["d_tension"][i], fd["d_tension"][i], exact["tension"][i]) for i in range(len(exact["tension"]))]
    rows += [(exact["d_periods"][k], fd["d_periods"][k], exact["periods"][k]) for k in exact["d_periods"]]
    return relative_entries(rows, *weights(exact))


def weights(exact: dict) -> tuple:
    """(the fields' scales a comparison of gradients weighs by, those it tells a quantity that does
    not move by): ``exact``'s field_scales where it holds them (a run's; the gradient check's,
    :func:`design_scales`), else tlpgen.dual.field_scales of its field values; and its
    moving_scales (the check's :func:`design_steps`), else the same."""
    x = np.asarray(exact["field_scales"], float) if "field_scales" in exact else field_scales(exact["field_values"])
    return x, np.asarray(exact.get("moving_scales", x), float)


def design_scales(values, bounds) -> np.ndarray:
    """A gradient check's weights of its design variables (:func:`weights`): the largest magnitude
    each can take, max(|value|, |lower|, |upper|, 1) in its unit, so that a derivative along a
    variable far below its range's top (a tendon weight of 0 to 10 of [0, 1000] N/m beside an
    18 m diameter) is weighed by what it can change, not by its value (by that, a quantity's
    change along the weight was a millionth of its change along the diameter and wrong derivatives
    along it passed). Its differences step by :func:`design_steps`."""
    return np.maximum(field_scales(values), np.max(np.abs(np.asarray(bounds, float)), axis=1))


def design_steps(values, bounds) -> np.ndarray:
    """A gradient check's scales of its differences' steps: a variable's own (tlpgen.dual.field_scales,
    a relative step of its value) unless it is within one unit of 0, where that floor of one unit
    means nothing and it steps by its range (:func:`design_scales`: a tendon weight at 0 of [0, 1000]
    N/m by 1 N/m at a relative step of 1e-3, not 1e-3 N/m, which only rounds). A value's own step
    stays where bounds far wider than it would step it past itself (a tendon EA of 1.5e9 N in
    [1e8, 1e16])."""
    values = np.asarray(values, float)
    return np.where(np.abs(values) >= 1.0, field_scales(values), design_scales(values, bounds))


def check_pair(module: str, exact, refs, keys) -> None:
    """Refuse (InputError) a comparison of gradients that is not ``module``'s result with fields
    against references (its finite_differences) of the same fields, each holding ``keys``."""
    ok = isinstance(exact, dict) and all(k in exact for k in ("fields", "field_values", *keys)) and refs and all(
        isinstance(f, dict) and tuple(f.get("fields", ())) == tuple(exact["fields"]) and all(k in f for k in keys)
        for f in refs)
    if not ok:
        raise InputError(f"relative_error: give a gradient of tlpgen.{module} (with its fields), then its finite_differences of "
                         "the same fields in the same order")


def relative_entries(rows, x, x_moves=None) -> np.ndarray:
    """|a - b| x / max(max |b| x, NEGLIGIBLE |v|) over rows (a, b, v), one per row and field, in
    order: a quantity's two gradients along the fields (of scales x) and its value; where both
    gradients are below NEGLIGIBLE |v| per unit of ``x_moves`` (default x) the field's entry agrees
    (0: both say the quantity does not move along it, a difference's rounding is no error of the
    gradient; the check weighs by a variable's range and tells this by its step), and a row with a
    gradient that is no number agrees with nothing (NaN)."""
    x_moves = x if x_moves is None else x_moves

    def one(a, b, v):
        shape = np.broadcast(a, b, x).shape
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            return np.full(shape, math.nan)
        floor = NEGLIGIBLE * abs(v)
        still = np.broadcast_to((np.abs(a) * x_moves < floor) & (np.abs(b) * x_moves < floor), shape)
        if np.all(still):
            return np.zeros(shape)
        return np.where(still, 0.0, np.broadcast_to(np.abs(a - b) * x / max(np.max(np.abs(b) * x), floor), shape))
    entries = [np.ravel(one(np.asarray(a, float), np.asarray(b, float), v)) for a, b, v in rows]
    return np.concatenate(entries) if entries else np.zeros(0)


SCATTER = 10.0   # a gradient farther than this many times its differences' spread from the closest is wrong
                 # (assumption: their rounding at successive steps is correlated, so the spread understates it;
                 # seen: model 1's pitch period along a tendon weight of 0, 4.3e-5 from the closest of
                 # differences that are rounding, those at 1e-3 and 1e-4 3.9e-5 apart)


def reference_verdict(exact: dict, refs, steps, entries, tol) -> tuple:
    """(error, referenced, why) of a gradient against references (differences at ``steps``), each
    derivative (``entries(exact, ref)``, one relative difference per quantity and field) against
    its closest reference: error the largest of those, and where it is above ``tol`` whether the
    gradient is wrong (referenced True) or its references are none (False, and why). A derivative
    off by more than ``tol`` is wrong if the gradient is no number there, or if two of its
    references at successive steps agree within ``tol``, or if it is more than SCATTER times their
    spread from the closest; else its differences never agree and it lies within their scatter:
    they are rounding (or a kink), no reference for it. The error given is of the derivatives the
    verdict is on (the wrong ones, else those not checked)."""
    own = entries(exact, exact)                               # NaN where the gradient is no number
    off = np.fmin.reduce([entries(exact, r) for r in refs])   # each derivative's closest reference
    as_exact = lambda r: {**exact, **{k: v for k, v in r.items() if k.startswith("d_")}}
    spread = (np.fmin.reduce([entries(as_exact(a), b) for a, b in zip(refs, refs[1:])]) if len(refs) > 1
              else np.full(own.shape, math.nan))
    bad = ~(off <= tol)
    if not bad.any():
        return largest(off), True, ""
    if np.isnan(own).any():
        return math.nan, True, f"the gradient is no number in {int(np.isnan(own).sum())} of {own.size} derivatives"
    wrong = bad & ((spread <= tol) | (off > SCATTER * spread))
    if wrong.any():
        return float(np.nanmax(off[wrong])), True, ""
    error = largest(off[bad])
    worst = int(np.flatnonzero(bad)[np.nanargmax(np.where(np.isnan(off[bad]), -1.0, off[bad]))])
    scatter = ("are no numbers" if math.isnan(off[worst]) else
               f"never agree within {tol:g} (the worst derivative {off[worst]:.2e} off the closest, its differences "
               f"{spread[worst]:.2e} apart)")
    return error, False, (f"no reference for {int(bad.sum())} of {bad.size} derivatives: their differences at relative "
                          f"steps from {steps[0]:g} down to {steps[-1]:g} {scatter}, and the gradient is within "
                          f"{SCATTER:g} times their spread of them: rounding (or a kink)")


def largest(values) -> float:
    """The largest of errors, NaN if any is NaN (Python's max keeps a NaN only when it comes first)."""
    v = np.asarray(list(values), float)
    return float(np.max(v)) if v.size else 0.0
