"""The compiled model of one platform, load case and options: the parameter vector packed in
the manifest's order (every value finite, checked), the generated functions bound to it, the
run struct the driver takes (:meth:`CompiledModel.run_config`), and persistent handles on it
(:class:`Handle`) for right-hand sides called from Python."""
from __future__ import annotations

import ctypes
import hashlib
import math
import threading
import weakref
from collections import OrderedDict

import numpy as np

from .build import load
from .contract import WAVE_LOADS, contract
from .errors import InputError, check_number, shown
from .inputs import parameter_values
from .options import ModelOptions, check_options
from .params import LoadCase, Platform, check_platform
from .sea import run_components
from .waves import maccamy_fuchs_diameter_derivatives, model_components, regular_components

NO_WIND = (1.0, np.zeros(1))
STATE_PART = "3 finite numbers (surge, heave, pitch)"   # q (m, m, rad) or its rates, as wave_loads takes them


def _numbers(name, value, shape, what):
    """value as a float array of ``shape`` (None: any), every entry finite; else one InputError:
    "name = value: must be what, got shape ..."."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} = {shown(value)}: must be {what}") from None
    if (shape is not None and arr.shape != shape) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name} = {shown(value)}: must be {what}, got shape {arr.shape}")
    return arr


MAX_RATE = 100.0     # m/s and rad/s: a given state's rates (assumption: a platform's are below 10; past 1e150 their
                     # squares overflow into NaN loads)
MAX_TIME = 1e9       # s: a time the model is evaluated at (assumption: 30 years; the waves' phases lose their digits)


def check_pose(name: str, q, platform: Platform) -> np.ndarray:
    """A pose given by the user (surge m, heave m, pitch rad): 3 finite numbers, the surge within
    the water depth (the tendons reach no further), the keel under water and above the seabed, the
    pitch inside the driver's runaway limit (TLP_RUNAWAY_PITCH, where a run stops); else one
    InputError naming ``name`` and the range."""
    q = _numbers(name, q, (3,), STATE_PART)
    depth, draft = platform.site.water_depth, platform.draft
    if not abs(q[0]) <= depth:
        raise InputError(f"{name}: a surge of {q[0]:g} m is past the water depth ({depth:g} m) the tendons span; give a "
                         f"surge from -{depth:g} to {depth:g} m")
    if not q[1] < draft:
        raise InputError(f"{name}: a heave of {q[1]:g} m lifts the keel ({draft:g} m draft) out of the water, "
                         "where the model does not hold")
    if not q[1] > draft - depth:
        raise InputError(f"{name}: a heave of {q[1]:g} m puts the keel ({draft:g} m draft) below the seabed ({depth:g} m "
                         f"deep); give a heave from {draft - depth:g} to {draft:g} m")
    limit = contract().limits["RUNAWAY_PITCH"]
    if not abs(q[2]) < limit:
        raise InputError(f"{name}: a pitch of {q[2]:g} rad is past the {limit:g} rad at which a run stops as a runaway "
                         f"(derivation/contract.py); give a pitch between -{limit:g} and {limit:g} rad")
    return q


def check_rates(name: str, qd) -> np.ndarray:
    """The pose's rates given by the user (m/s, m/s, rad/s): 3 finite numbers within MAX_RATE."""
    qd = _numbers(name, qd, (3,), STATE_PART)
    if not np.all(np.abs(qd) <= MAX_RATE):
        raise InputError(f"{name}: rates of {', '.join(f'{v:g}' for v in qd)} (m/s, m/s, rad/s): each must be within "
                         f"+-{MAX_RATE:g}")
    return qd


def check_state(name: str, y, platform: Platform) -> np.ndarray:
    """A 6-state given by the user (a run's y0, a linearisation's point): 6 finite numbers
    (surge m, heave m, pitch rad, and their rates), the pose as :func:`check_pose` takes it and
    the rates as :func:`check_rates`; else one InputError."""
    try:
        y = np.array(y, dtype=float)
    except (TypeError, ValueError, OverflowError):
        y = None
    if y is None or y.shape != (6,) or not np.all(np.isfinite(y)):
        raise InputError(f"{name}: must be 6 finite values (surge m, heave m, pitch rad, and their rates)")
    check_pose(name, y[:3], platform)
    check_rates(name, y[3:])
    return y


class Handle:
    """A persistent handle on a run (the driver's tlp_open): the sea's per-component constants,
    the wet points and the tables are set up once and every right-hand side reuses them, through
    buffers checked once here (acados' capsule). One handle serves one thread at a time; it is
    closed when it is garbage (or by :meth:`close`). ``run``: a tlp_run struct, kept alive."""

    def __init__(self, lib, run):
        c = contract()
        self.lib, self.run = lib, run
        ptr = ctypes.c_void_p()
        status = lib.driver["tlp_open"](run, ptr)
        if status:
            if status == c.status_codes["nomem"]:
                raise MemoryError(f"{c.status_messages[status]} (a sea of {run.n_comp} wave components)")
            raise RuntimeError(c.status_messages[status])
        self._ptr = ptr.value
        self.n_state = 6 + int(run.n_rad)
        self._y, self._f, self._row = np.zeros(self.n_state), np.empty(self.n_state), np.empty(len(c.channels))
        self._addr = [a.ctypes.data for a in (self._y, self._f, self._row)]
        self._rhs = lib.driver["tlp_rhs"].raw
        self._close = weakref.finalize(self, lib.driver["tlp_close"].raw, self._ptr)

    def rhs(self, t, y):
        """(f(t, y), the channel row (TLP_NCHAN)) at time t (s) and state y: the body's 6 (the
        radiation states, if the run has them, at rest: 0) or all n_state; f as long as y."""
        n = np.size(y)
        try:
            if n not in (6, self.n_state) or np.ndim(y) != 1:
                raise ValueError
            if n == 6 and self.n_state > 6:
                self._y[6:] = 0.0
            self._y[:n] = y
        except (ValueError, TypeError):
            raise ValueError(f"state y must be {' or '.join(map(str, sorted({6, self.n_state})))} numbers, "
                             f"got shape {np.shape(y)}") from None
        status = self._rhs(self._ptr, float(t), self.n_state, *self._addr)
        if status:
            raise RuntimeError(contract().status_messages[status])
        return self._f[:n].copy(), self._row.copy()

    def rhs_many(self, t, y):
        """f at n times and states (t: n, y: n x n_state), n x n_state (the driver's tlp_rhs_many);
        on a handle with sensitivities (run.n_sens) the rows of y may go on with each direction's
        s (6), and f's then with its s' = f_y s + f_p dp."""
        t = np.ascontiguousarray(t, float).ravel()
        y = np.ascontiguousarray(y, float).reshape(len(t), -1)
        if y.shape[1] not in (self.n_state, self.n_state + 6 * int(self.run.n_sens)):
            raise ValueError(f"rhs_many: rows of {self.n_state} (or {self.n_state + 6 * int(self.run.n_sens)} with "
                             f"the sensitivities) numbers, got {y.shape[1]}")
        f = np.empty(y.shape)
        status = self.lib.driver["tlp_rhs_many"](self._ptr, len(t), y.shape[1], t, y, f)
        if status:
            raise RuntimeError(contract().status_messages[status])
        return f

    def close(self):
        self._close()


HANDLES = 16   # handles a model keeps open (per thread, sea and grid); the least recently used is closed


class CompiledModel:
    """Model B (or layer C) of a platform through a compiled backend ("sympy" or "casadi")."""

    def __init__(self, platform: Platform, case: LoadCase | None = None, options: ModelOptions | None = None,
                 ramp: float = 0.0, backend: str = "sympy"):
        check_platform(platform)
        if case is not None and not isinstance(case, LoadCase):
            raise InputError(f"case = {case!r}: must be a tlpgen.LoadCase or None")
        check_options(options)
        self.platform, self.options = platform, options or ModelOptions()
        self.case = case or LoadCase(wave_height=0.0, wind_speed=0.0)
        self.lib = load(backend)
        self.hydro = self.radiation = self.mesh = None
        if self.options.hydro_model == "potential":     # the hull's coefficients about G, and its memory's states
            from .hydro.radiation import fitted
            from .hydro.store import coefficients
            self.mesh = mesh_for(platform)
            self.hydro = coefficients(platform, self.mesh)
            self.radiation = fitted(self.hydro)
        values = parameter_values(platform, self.case, self.options, ramp=ramp, hydro=self.hydro)
        missing = [n for n in self.lib.parameter_names if n not in values]
        if missing:
            raise InputError(f"parameters {missing} of the generated model have no value: run `make derive`")
        for name, v in values.items():
            if not math.isfinite(v):
                raise InputError(f"parameter {name} = {v!r}: must be finite")
        self.p = np.array([float(values[n]) for n in self.lib.parameter_names])
        self.p[self.index("c11"):self.index("c55") + 1] = self.lib.call("damping", self.p)
        if not np.all(np.isfinite(self.p)):
            raise InputError("the Rayleigh damping (Eq. 21) is not finite: check damping_omega (two different "
                             "frequencies), or rayleigh_alpha and rayleigh_beta")
        self._handles, self._handles_lock = OrderedDict(), threading.Lock()

    def set_parameter(self, name, value):
        """Change one parameter (the ramp's T_ramp, say): the handles opened on the old vector close."""
        self.p[self.index(name)] = value
        with self._handles_lock:
            for h in self._handles.values():
                h.close()
            self._handles.clear()

    def index(self, name):
        return self.lib.parameter_names.index(name)

    def sea(self):
        """The load case's regular wave as a component array (n x 4)."""
        if self.case.wave_height == 0:
            return np.zeros((0, 4))
        return regular_components(self.case, self.platform.site)

    def run_config(self, sea=None, wind=NO_WIND, **fields):
        """The driver's tlp_run struct (derivation/contract.py: RUN_CONFIG): this model's
        parameters, the sea (components n x 4, default the load case's; each gets its MacCamy-Fuchs
        factor here), the turbulence (dt s, u'(t) m/s) and the struct's other fields by name (a
        run's integration settings, a kinematics grid's: KinematicsGrid.run_fields); the fields not
        given are 0 or NULL, which is what a handle for right-hand sides alone needs."""
        comps = model_components(self.sea() if sea is None else sea, self.platform.diameter / 2,
                                 self.platform.hydro.cm, self.options.mcf)
        wind_dt, wind_u = wind
        wind_u = np.ascontiguousarray(wind_u, float)
        return contract().struct("tlp_run", fill=True, p=self.p, n_comp=len(comps), comps=comps.ravel(),
                                 n_wind=len(wind_u), wind_dt=float(wind_dt or 1.0), wind=wind_u,
                                 **self.hydro_fields(comps), **fields)

    @property
    def n_state(self) -> int:
        """The state's length: the body's 6 and the radiation memory's states."""
        return 6 + (self.radiation.n_states if self.radiation is not None else 0)

    def hydro_fields(self, comps) -> dict:
        """The run's potential-flow fields (derivation/contract.py: hydro, exc, n_rad, rad_a, rad_b,
        rad_c): each component's excitation per m at its frequency, and the radiation states;
        none without potential flow."""
        if self.hydro is None:
            return {}
        from .hydro.excitation import per_component
        r = self.radiation
        return dict(hydro=1, exc=per_component(self.hydro, comps).ravel() if len(comps) else None,
                    n_rad=r.n_states, rad_a=r.Ar.ravel(), rad_b=r.Br.ravel(), rad_c=r.Cr.ravel())

    # -- the compiled pieces ----------------------------------------------------------------
    def restoring(self, q):
        """R(q) of model B (Eqs. 1-14): N, N, N m."""
        return self.lib.call("restoring", q, self.p)

    def mass(self, q, eta_c=0.0):
        """M(q) with added mass (Eqs. 15-20), 3 x 3."""
        return self.lib.call("mass", q, [eta_c], self.p).reshape(3, 3)

    def tensions(self, q):
        """Tension of each of the n_t tethers from the exact geometry, N (a leg's tethers are equal)."""
        return contract().per_tether(self.lib.call("tensions", q, self.p), self.platform.n_tethers)

    def rest_diagonals(self):
        """Diagonals of M0 and of the tangent stiffness K0 at rest (Eq. 21's)."""
        d = self.lib.call("rest_diagonals", self.p)
        return d[:3], d[3:]

    def natural_periods(self):
        """Uncoupled natural periods 2 pi sqrt(M0_ii / K0_ii), s (surge, heave, pitch)."""
        M0, K0 = self.rest_diagonals()
        return 2 * math.pi * np.sqrt(M0 / K0)

    def handle(self, sea=None, wind=NO_WIND, grid=None) -> Handle:
        """A persistent handle on this model with a sea (components n x 4; None: the load case's),
        a turbulence (dt s, u'(t) m/s) and a kinematics grid of the sea (or None): opened once
        per thread, sea and turbulence and kept (the HANDLES most recently used); with a grid,
        whose arrays the caller may change, a new one each time."""
        if grid is not None:
            h = Handle(self.lib, self.run_config(sea, wind, **grid.run_fields()))
            h.grid = grid                      # its boxes outlive the handle
            return h
        key = hashlib.sha256(b"" if sea is None else np.ascontiguousarray(sea, float).tobytes())
        key.update(np.ascontiguousarray(wind[1], float).tobytes() + repr(float(wind[0] or 1.0)).encode())
        key = (threading.get_ident(), sea is None, key.hexdigest())
        with self._handles_lock:
            h = self._handles.get(key)
            if h is not None:
                self._handles.move_to_end(key)
                return h
        h = Handle(self.lib, self.run_config(sea, wind))
        with self._handles_lock:
            self._handles[key] = h
            while len(self._handles) > HANDLES:
                self._handles.popitem(last=False)[1].close()
        return h

    def rhs(self, t, y, sea=None, wind=NO_WIND, grid=None):
        """f(t, y) (6) and the channel row there (TLP_NCHAN: read it by name with
        ``tlpgen.contract.contract().channels``); ``grid``: a KinematicsGrid of the sea. Through
        a persistent handle (:meth:`handle`)."""
        return self.handle(sea, wind, grid).rhs(t, y)

    def diameter_derivatives(self, sea=None):
        """Each component's MacCamy-Fuchs factor along the column's diameter (n x 2, 1/m; zeros
        without mcf), as a run's sensitivities take it (tlpgen.waves.maccamy_fuchs_diameter_derivatives)."""
        return maccamy_fuchs_diameter_derivatives(self.sea() if sea is None else sea, self.platform.diameter / 2,
                                                  self.platform.hydro.cm, self.options.mcf)

    def sensitivity_fields(self, dp, sea=None, grid=None, what: str = "tangents") -> dict:
        """The driver's fields for forward sensitivities along the directions dp (n x TLP_NP):
        n_sens, sens_p and sens_dcomp (:meth:`diameter_derivatives` of the sea's components, n x 4,
        default the case's); checked: 1 to MAX_SENS finite directions, no potential flow, and with
        MacCamy-Fuchs on a kinematics ``grid`` no direction that moves the diameter (the grid holds
        the field, not its derivative along the factors). ``what`` names the input in errors."""
        limit = contract().limits["MAX_SENS"]
        dp = np.asarray(dp, float)
        if dp.ndim != 2 or dp.shape[1] != len(self.p) or not 1 <= len(dp) <= limit:
            raise InputError(f"{what}: dp of 1 to {limit} directions, n x {len(self.p)}, not shape {np.shape(dp)}")
        if not np.all(np.isfinite(dp)):
            raise InputError(f"{what}: dp must be finite")
        if self.radiation is not None:
            raise InputError(f"{what}: forward sensitivities need no potential flow (hydro = morison or mcf, not "
                             "potential: its coefficients come from a BEM solve)")
        if grid is not None and self.options.mcf and np.any(dp[:, self.index("D")] != 0):
            raise InputError(f"{what}: MacCamy-Fuchs's factors move with the column's diameter, and the kinematics "
                             "grid holds the field, not its derivative along them: kinematics = 'direct' for a "
                             "direction that moves the diameter with hydro = mcf")
        return dict(n_sens=len(dp), sens_p=np.ascontiguousarray(dp), sens_dcomp=self.diameter_derivatives(sea).ravel())

    def rhs_tangents(self, t, y, s, dp, sea=None, grid=None):
        """(f(t, y) (6), s' = f_y s + f_p dp (n x 6)) along n directions: the states' tangents s
        (n x 6) and the parameters' dp (n x TLP_NP), by the stages in tangent mode (MODEL.md
        section 10.4); sea: components (n x 4, default the load case's); ``grid``: a
        KinematicsGrid of that sea (its B-splines' derivatives)."""
        t = check_number("t", t, "a finite time, s")
        y = _numbers("y", y, (6,), "the state's 6 finite numbers (surge m, heave m, pitch rad, their rates)")
        dp = np.atleast_2d(_numbers("dp", dp, None, f"n x {len(self.p)} finite numbers"))
        s = np.atleast_2d(_numbers("s", s, None, "n x 6 finite numbers"))
        if s.shape != (len(dp), 6):
            raise InputError(f"rhs_tangents: s must be {len(dp)} x 6 (a state tangent per direction of dp), not "
                             f"shape {s.shape}")
        if sea is not None:
            sea = _numbers("sea", sea, None, "components n x 4 (A m, omega rad/s, k 1/m, phase rad), finite")
            if sea.ndim > 2 or sea.size % 4:
                raise InputError(f"rhs_tangents: sea must be components n x 4, not shape {sea.shape}")
            sea = sea.reshape(-1, 4)
        if grid is not None and (sea is None or len(sea) != grid.n_comp):
            raise InputError(f"rhs_tangents: grid is of a sea of {grid.n_comp} components: give them as sea")
        fields = self.sensitivity_fields(dp, sea, grid, "rhs_tangents")
        h = Handle(self.lib, self.run_config(sea, **(grid.run_fields() if grid is not None else {}), **fields))
        h.grid = grid                      # its boxes outlive the handle
        yy = np.zeros(h.n_state + 6 * len(dp))
        yy[:6], yy[h.n_state:] = y, s.ravel()
        f = h.rhs_many([t], yy)[0]
        return f[:6], f[h.n_state:].reshape(len(dp), 6)

    def wave_loads(self, t, y, sea=None):
        """The wave loads (F_x N, F_z N, M_y N m) at (t, y) for a sea of components (default the case's)."""
        return contract().channels.take(self.rhs(t, y, sea)[1], *WAVE_LOADS)


def wave_loads(platform: Platform, sea, t: float, q, qd, backend: str = "sympy", options=None):
    """Compiled wave loads (F_x N, F_z N, M_y N m) at time t (s) and state (q, qd), Eqs. 37-39.

    sea: a LoadCase (its regular wave, no ramp) or components (n x 4: A m, omega rad/s, k 1/m, phase)."""
    check_platform(platform)
    is_case = isinstance(sea, LoadCase)
    q, qd = check_pose("q", q, platform), check_rates("qd", qd)
    t = check_number("t", t, f"a time from -{MAX_TIME:g} to {MAX_TIME:g} s", lambda v: abs(v) <= MAX_TIME)
    if not is_case:
        sea = run_components(platform.site, LoadCase(wave_height=0.0), 1.0, sea)[0]
    model = CompiledModel(platform, sea if is_case else None, options, 0.0, backend)
    return model.wave_loads(float(t), np.concatenate([q, qd]), None if is_case else sea)


def restoring(platform: Platform, q, backend: str = "sympy"):
    """Compiled model-B restoring force R(q) (N, N, N m), Eqs. 1-14."""
    check_platform(platform)
    return CompiledModel(platform, backend=backend).restoring(check_pose("q", q, platform))


RESONANCE_MARGIN = 1.1    # a hull's BEM mesh resolves 1.1 x its pitch frequency


def mesh_for(platform) -> str:
    """The mesh a hull's coefficients are solved with: "default", or "fine" when the default's
    highest resolved frequency (tlpgen.hydro.bem.resolved_frequency) is below RESONANCE_MARGIN x
    its uncoupled pitch frequency (layer C with the strips' added mass, heavier than the BEM's:
    the frequency lower). Model 2's wide, shallow hull (D 34 m, d 10.8 m) needs the fine one.
    A TLP's heave resonates higher (1.9 to 2.3 s): above the band the hull's heave has its A_inf,
    and no radiation damping or excitation (for a column of draft d, e^(-k d) of the surface's)."""
    from .hydro.bem import resolved_frequency
    periods = CompiledModel(platform, None, ModelOptions(layer="C", hydro="morison")).natural_periods()
    need = RESONANCE_MARGIN * 2 * math.pi / float(periods[2])
    if resolved_frequency(platform, "default") >= need:
        return "default"
    if resolved_frequency(platform, "fine") < need:
        import warnings
        warnings.warn(f"{platform.name}: even the fine BEM mesh resolves waves only up to "
                      f"{resolved_frequency(platform, 'fine'):.3g} rad/s, below {need:.3g} rad/s ({RESONANCE_MARGIN:g} x "
                      "the pitch frequency): above it the hull has its A_inf and no radiation damping or excitation",
                      stacklevel=2)
    return "fine"
