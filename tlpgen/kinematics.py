"""Precomputed wave kinematics for irregular seas (MODEL.md section 6.2).

The direct sum over the components costs about 20 ns per wet point and component at every
right-hand side, so an hour of a JONSWAP sea (some 2,000 components) would cost about a thousand
regular waves. Like OpenFAST's SeaState, the kinematics are computed once per run on a grid and
interpolated at the displaced points. The grid is four boxes:

- ``eta``: the free surface eta(x, t) on a line of x nodes that covers every wet point's reach;
- ``column``: u, w, du/dt, dw/dt (MacCamy-Fuchs' accelerations with ``mcf``) over the column
  axis's x reach and its stretched depth, on depth nodes graded towards the surface, where the
  short waves are;
- ``spokes``: u, w, du/dt, dw/dt in a band about the keel's depth over the spokes' x reach;
- ``disk``: du/dt, dw/dt and the dynamic pressure in the same band over the keel disk's.

Each box holds tensor-product B-spline coefficients: quintic in x for the surface and the column
(the short waves), cubic in x at the keel's depth (they have died out there), cubic in the mapped
depth s, and quintic in time t at twice the sea's WaveDT (as accurate as a cubic at WaveDT up to
about 2 rad/s at WaveDT 0.25 s, for half the memory and half the inverse FFTs), periodic over the
record (SeaState's d omega = 2 pi / WaveTMax makes the record repeat). The spline interpolates the
exact Airy field at the nodes and is C2, so the integrator's error control sees a smooth
right-hand side. Every field is a sum of components A D(z') e^(i(k x - omega t + phi)), so the
coefficients are found per component in closed form (x, t: a pure exponential's B-spline
coefficients are its samples over the spline's response, :func:`cubic_factor`,
:func:`quintic_factor`; z': a clamped spline solve in s, one small matrix for all components) and
summed over the components by inverse real FFTs along time (scipy.fft's pocketfft, single
precision, written straight into the time-major layout the driver reads). The driver interpolates
each box in time only over the x rows that the right-hand side's points need, then the points in
space, many at once. A point outside its box falls back to the exact direct sum; the run counts
such evaluations (``Result.stats["n_offgrid"]``) and warns of them.

Resolution and reach are :class:`GridSpec`'s; ``make bench`` measures the loads' error against the
direct sum, the memory and the set-up time (README, "Irregular seas").
"""
from __future__ import annotations

import ctypes
import math
import os
import time
from dataclasses import dataclass, replace as _replace

import numpy as np

from . import airy
from .contract import contract, manifest
from .errors import InputError, check_number

# A sea with more components than this uses the grid under kinematics="auto" (assumption: the
# direct sum costs about 1 us per component and right-hand side on model 1, the grid's
# interpolation about ten times that).
GRID_MIN_COMPONENTS = 10
PITCH_REACH = 0.1   # rad: the pitch the keel band's depth allows for (assumption: 5.7 deg; model 1 reaches 0.1 in LC2's sea)
# The grid's default time step over the sea's WaveDT (assumption, measured: the quintic time
# spline's interpolation error of a component is 1e-7 at a third of the top frequency and 7e-3 at
# 3.5 rad/s, where JONSWAP's amplitudes are 1.5 % of the peak's; make bench's load error holds it).
TIME_STEP_OVER_WAVE_DT = 2


MAX_NZ = 1000        # assumption: depth nodes of a box; 12 resolve the column (make bench), 1000 is past any use
MAX_THREADS = 1024   # the grid's set-up's FFT workers
MAX_DX = 10.0        # m; assumption: node spacings past 10 m cannot resolve a wave of the bands run (the defaults 0.5-3 m)


@dataclass(frozen=True)
class GridSpec:
    """Resolution and extent of the kinematics grid.

    dt: s between time samples (None: twice the sea's WaveDT, for the quintic time spline; the
    record is a whole number of them). reach: m, how far a wet point may move in x from its rest position about the mean
    surge under the mean wind, pitch included (None: 10 m + 2 Hs, Hs = 4 sigma of the elevation;
    assumption: a TLP's excursion in a storm, model 1 reaches 15 m in Hs 6.6 m). Node spacings
    (m) and depth node counts of the boxes; column_grade: the column's top depth spacing over
    its mean. The defaults keep the wave loads within 1e-3 of their standard deviation of the
    direct sum (make bench measures it). threads: of the set-up's inverse FFTs (None: the CPUs; a
    sweep gives each case 1, as it runs its cases side by side; the numbers do not depend on it)."""
    dt: float | None = None
    reach: float | None = None
    eta_dx: float = 0.5
    column_dx: float = 1.5
    column_nz: int = 12
    column_grade: float = 0.15
    keel_dx: float = 3.0
    keel_nz: int = 4
    threads: int | None = None

    def __post_init__(self):
        def check(name, value, allowed, ok):
            check_number(f"grid.{name}", value, allowed, ok)
        if self.dt is not None:
            check("dt", self.dt, "> 0 s and <= 1 s", lambda v: 0 < v <= 1)
        if self.reach is not None:
            check("reach", self.reach, "from 0 to 1000 m", lambda v: 0 <= v <= 1000)
        for name in ("eta_dx", "column_dx", "keel_dx"):
            check(name, getattr(self, name), f"> 0 m and <= {MAX_DX:g} m", lambda v: 0 < v <= MAX_DX)
        for name, least, most in (("column_nz", 4, MAX_NZ), ("keel_nz", 4, MAX_NZ), ("threads", 1, MAX_THREADS)):
            if name != "threads" or self.threads is not None:    # whole numbers as the schema takes them (12.0 is 12)
                check(name, getattr(self, name), f"an integer from {least} to {most}",
                      lambda v: least <= v <= most and int(v) == v)
                object.__setattr__(self, name, int(getattr(self, name)))
        check("column_grade", self.column_grade, "> 0 and <= 1", lambda v: 0 < v <= 1)

    def replace(self, **changes) -> "GridSpec":
        from .params import check_known
        check_known(self, changes, "grid")
        return _replace(self, **changes)


def cubic_factor(phase_step):
    """The cubic B-spline's response to e^(i theta n) sampled at unit steps: (4 + 2 cos theta) / 6."""
    return (4 + 2 * np.cos(phase_step)) / 6


def quintic_factor(phase_step):
    """The quintic B-spline's: (66 + 52 cos theta + 2 cos 2 theta) / 120."""
    return (66 + 52 * np.cos(phase_step) + 2 * np.cos(2 * phase_step)) / 120


@dataclass
class Depth:
    """A box's depth axis: z'(s) = z_top - depth (grade s + (1 - grade) s^2), s in [0, 1] on n nodes."""
    z_top: float
    depth: float
    grade: float
    n: int

    def z(self, s):
        return self.z_top - self.depth * (self.grade * s + (1 - self.grade) * s * s)

    def dz_ds(self, s):
        return -self.depth * (self.grade + 2 * (1 - self.grade) * s)

    def coefficients(self, f, df):
        """Clamped cubic spline coefficients c_-1 .. c_n in s of profiles (rows) sampled at the
        nodes (f) with their z' derivatives (df): (c_(i-1) + 4 c_i + c_(i+1)) / 6 = f_i and
        (c_(i+1) - c_(i-1)) / 2 = h f'(s_i) at the two ends, h = 1 / (n - 1)."""
        n, s = self.n, np.linspace(0.0, 1.0, self.n)
        A = np.zeros((n + 2, n + 2))
        for i in range(n):
            A[i, i:i + 3] = (1 / 6, 4 / 6, 1 / 6)
        A[n, [0, 2]] = (-0.5, 0.5)
        A[n + 1, [n - 1, n + 1]] = (-0.5, 0.5)
        h = 1.0 / (n - 1)
        ds = self.dz_ds(s[[0, -1]])
        rhs = np.concatenate([f, h * df[:, :1] * ds[0], h * df[:, -1:] * ds[1]], axis=1)
        return np.linalg.solve(A, rhs.T)               # (n + 2) x rows


def phasor(name, comps, rho_g):
    """(depth profile, complex factor G per component) of a field: field = Re(G profile(z')
    e^(i theta)), theta = k x - omega t + phi, G = A s g (tlpgen.airy.FIELDS, the model's own)."""
    profile, scale, g = airy.FIELDS[name]
    re, im = g(comps[:, 4], comps[:, 5])
    return profile, comps[:, 0] * scale(comps[:, 1], rho_g) * (re + 1j * np.asarray(im, float))


def airy_profiles(k, z, h):
    """The Airy depth profiles (tlpgen.airy.depth_profiles) of components of wave numbers k (rows)
    at the stretched depths z' (columns), with their z' derivatives."""
    k = np.asarray(k, float)[:, None]
    return airy.depth_profiles(np.exp, np.reciprocal, k, z, airy.depth_constants(np.exp, k, h))


class Box:
    """One box: its nodes, its B-spline coefficients (float32, time slowest: (n_t + 5) x
    (nx + x_order - 1) x (nz + 2, or 1) x nf) and its tlp_box struct."""

    def __init__(self, name, fields, x_lo, x_hi, dx, x_order, depth: Depth | None = None):
        self.name, self.fields, self.x_order, self.depth = name, fields, x_order, depth
        self.nx = max(4, int(math.ceil((x_hi - x_lo) / dx - 1e-9)) + 1)
        self.x0, self.dx = x_lo, (x_hi - x_lo) / (self.nx - 1)
        self.nf = 1 if depth is None else contract().limits["BOX_FIELDS"]   # the driver's gather width
        self.coef = None

    @property
    def ghosts(self):
        """Coefficient nodes beyond each end in x: 1 (cubic) or 2 (quintic)."""
        return (self.x_order - 1) // 2

    def shape(self, n_t):
        return (n_t + 5, self.nx + 2 * self.ghosts) + ((self.depth.n + 2, self.nf) if self.depth else ())

    def nbytes(self, n_t):
        line = (n_t + 5) * (self.nx + 2 * self.ghosts) if self.depth else 0
        return 4 * (int(np.prod(self.shape(n_t))) + line)

    def fill(self, comps, bins, n_t, dt, h, rho_g, work, workers=1):
        """The coefficients for components ``comps`` (n x 6) on frequency ``bins`` j (omega =
        j 2 pi / (n_t dt)): per node and field, the components' closed-form coefficients summed
        by inverse real FFTs over the record (time-major, as the driver reads them); a wet-point
        box's free surface too, on its x nodes. ``work``: the spectra's workspace (:func:`_series`)."""
        k, om, phi = comps[:, 2], comps[:, 1], comps[:, 3]
        x = self.x0 + self.dx * np.arange(-self.ghosts, self.nx + self.ghosts)
        response = quintic_factor if self.x_order == 5 else cubic_factor
        # e^(i (k x + phi)) on the x nodes (components by x), by the recurrence e^(i k dx) along x
        ex = np.empty((len(k), len(x)), complex)
        ex[:, 0] = np.exp(1j * (k * x[0] + phi))
        ex[:, 1:] = np.exp(1j * k * self.dx)[:, None]
        np.cumprod(ex, axis=1, out=ex)
        ex /= response(k * self.dx)[:, None]
        ex *= ((n_t / 2) / quintic_factor(om * dt))[:, None]   # irfft's scale (X_j = conj(Z_j) n_t / 2), the time spline's
        ex = np.conj(ex.T).astype(np.complex64)               # x by components: the spectra are conjugates
        line = np.empty((n_t + 5, len(x)), np.float32)
        amp = comps[:, 0].astype(np.float32)
        _series(line, lambda x0, x1, out: np.multiply(ex[x0:x1], amp, out=out), bins, n_t, work, workers)
        if not self.depth:
            self.coef, self.eta_coef = line, None
            return
        z = self.depth.z(np.linspace(0.0, 1.0, self.depth.n))
        profiles = {p: self.depth.coefficients(f, df).astype(np.complex64) for p, (f, df) in airy_profiles(k, z, h).items()}
        fields = [(profiles[prof], np.conj(G).astype(np.complex64)) for prof, G in (phasor(name, comps, rho_g)
                                                                                    for name in self.fields)]

        def spectrum(x0, x1, out):
            """out[x, z, f, c] = conj(Z G profile) at x nodes x0 .. x1 - 1, depth nodes, fields, components."""
            for f, (prof, Gc) in enumerate(fields):
                np.multiply((ex[x0:x1] * Gc)[:, None, :], prof[None], out=out[:, :, f])
            out[:, :, len(fields):] = 0.0
        self.coef = np.empty(self.shape(n_t), np.float32)
        _series(self.coef, spectrum, bins, n_t, work, workers)
        self.eta_coef = line

    def struct(self, n_t, into=None):
        """The tlp_box of this box over a record of n_t samples (filled into ``into``, an element
        of a ctypes array, if given)."""
        kin = manifest()["kin_fields"]
        # the surface box's one field goes to its output (stride 1), the others to their kinematics slot
        slots = [0] if self.depth is None else [kin.index(n) for n in self.fields]
        self._slots = np.array(slots + [-1] * (self.nf - len(slots)), dtype=np.dtype(ctypes.c_long))
        d = self.depth or Depth(0.0, 1.0, 1.0, 1)
        st = contract().struct("tlp_box", nx=self.nx, ns=d.n, nf=self.nf, x_order=self.x_order, n_t=n_t, x0=self.x0,
                               dx=self.dx, z_top=d.z_top, depth=d.depth, grade=d.grade, slot=self._slots,
                               coef=self.coef, eta_coef=self.eta_coef)
        if into is not None:
            ctypes.memmove(ctypes.addressof(into), ctypes.addressof(st), ctypes.sizeof(st))
        self._struct = st
        return st


SPECTRUM_CHUNK = 32 * 2 ** 20   # bytes of spectrum transformed at once (assumption: bounds the set-up's memory)


def spectrum_workspace(n_t, boxes):
    """One complex64 workspace for every box's spectra: SPECTRUM_CHUNK bytes, or one x node of
    the largest box. Its pages are touched once for the whole grid, not once per box."""
    per_x = max(int(np.prod(b.shape(n_t)[2:], dtype=np.int64)) for b in boxes) * (n_t // 2 + 1)
    return np.empty(max(SPECTRUM_CHUNK // 8, per_x), np.complex64)


def _series(out, spectrum, bins, n_t, work, workers):
    """out (time-major (n_t + 5) x nodes x ...: row m + 2 the time coefficient m, periodic, so rows
    0, 1 repeat n_t, n_t + 1 and rows n_t + 2 .. n_t + 4 repeat 2 .. 4) = Re sum_c S[node, c]
    e^(i omega_c t_m), by inverse real FFTs along time of the spectra S, a few x nodes at a time
    in ``work`` (:func:`spectrum_workspace`): spectrum(x0, x1, into) writes those of x nodes
    x0 .. x1 - 1 (x x ... x components, carrying the scale) into ``into``."""
    nodes, n_f = out.shape[1:], n_t // 2 + 1
    per_x = n_f * int(np.prod(nodes[1:], dtype=np.int64))
    step = max(1, min(nodes[0], len(work) // per_x))
    spectra = work[:step * per_x].reshape((step,) + nodes[1:] + (n_f,))
    j0, j1 = int(bins[0]), int(bins[-1]) + 1
    where = slice(j0, j1) if j1 - j0 == len(bins) and np.all(np.diff(bins) == 1) else bins
    if isinstance(where, slice):
        spectra[..., :j0] = 0.0
        spectra[..., j1:] = 0.0
        rows = None
    else:
        spectra[...] = 0.0
        rows = np.empty((step,) + nodes[1:] + (len(bins),), np.complex64)
    for x0 in range(0, nodes[0], step):
        x1 = min(x0 + step, nodes[0])
        w = spectra[:x1 - x0]
        if rows is None:
            spectrum(x0, x1, w[..., where])
        else:
            spectrum(x0, x1, rows[:x1 - x0])
            w[..., where] = rows[:x1 - x0]
        irfft_into(w, n_t, np.moveaxis(out[2:n_t + 2, x0:x1], 0, -1), workers)
    out[:2] = out[n_t:n_t + 2]
    out[n_t + 2:] = out[2:5]


def irfft_into(spectrum, n_t, out, workers):
    """out[..., :] = the inverse real FFT (n_t points, 1/n_t scaled, as numpy's irfft) of each
    spectrum[..., :] along the last axis. ``out`` may be any strided view: SciPy's pocketfft
    writes into it directly (the record's transposition to time-major done in its copy-out);
    where its low-level entry point is not there, the public scipy.fft.irfft and a copy."""
    try:
        from scipy.fft._pocketfft import pypocketfft
        pypocketfft.c2r(spectrum, (spectrum.ndim - 1,), n_t, False, 2, out, workers)
    except (ImportError, AttributeError, TypeError, ValueError):
        import scipy.fft
        out[...] = scipy.fft.irfft(spectrum, n=n_t, axis=-1, workers=workers)


class KinematicsGrid:
    """The boxes of a run over a record of n_t samples of dt s, which wet point uses which box,
    and what building them cost."""

    def __init__(self, n_t, dt, eta, boxes, point_box, reach, offset, n_comp):
        self.n_t, self.dt, self.eta, self.boxes = n_t, dt, eta, boxes
        self.point_box, self.reach, self.offset, self.n_comp = point_box, reach, offset, n_comp
        self.setup_time = 0.0

    @property
    def nbytes(self):
        return sum(b.nbytes(self.n_t) for b in [self.eta, *self.boxes])

    def run_fields(self):
        """The tlp_run fields of the grid (the structs are kept alive by this object)."""
        cls = contract().structs["tlp_box"]
        self._array = (cls * len(self.boxes))()
        for b, slot in zip(self.boxes, self._array):
            b.struct(self.n_t, into=slot)
        self._point_box = np.ascontiguousarray(self.point_box, dtype=np.dtype(ctypes.c_long))
        return dict(kin_n_t=self.n_t, kin_dt=self.dt, eta_box=self.eta.struct(self.n_t), n_boxes=len(self.boxes),
                    boxes=self._array, point_box=self._point_box)

    def describe(self):
        parts = [f"{b.name} {b.nx}x{b.depth.n if b.depth else 1}" for b in [self.eta, *self.boxes]]
        return (f"kinematics grid: {self.n_comp} components on {self.n_t} samples of {self.dt:g} s; boxes "
                f"(x by depth nodes) {', '.join(parts)}; reach {self.reach:.1f} m about x = {self.offset:.2f} m; "
                f"{self.nbytes / 2 ** 20:.0f} MiB, built in {self.setup_time:.2f} s")


def frequency_bins(comps, record):
    """Each component's bin j = omega / (2 pi / record), which must be a whole number, one per bin."""
    d_omega = 2 * math.pi / record
    j = comps[:, 1] / d_omega
    bins = np.rint(j).astype(np.int64)
    if not len(comps) or np.max(np.abs(j - bins)) > 1e-6 or bins.min() < 1:
        raise InputError("kinematics = 'grid': the components' frequencies are not whole multiples of "
                         f"2 pi / WaveTMax = {d_omega:.6g} rad/s (use kinematics = 'direct')")
    if len(np.unique(bins)) != len(bins):
        raise InputError("kinematics = 'grid': two components share a frequency bin (use kinematics = 'direct')")
    return bins


def significant_height(comps):
    """4 sigma of the elevation of a sum of components: 4 sqrt(sum A^2 / 2), m."""
    return 4.0 * math.sqrt(0.5 * float(np.sum(comps[:, 0] ** 2))) if len(comps) else 0.0


def _stretched(model, z, eta):
    """z' of a point at z (m) under a surface eta (m): the model's generated stretching
    (derivation/model.py: stretched_z, of the model's stretch option)."""
    return float(model.lib.call_points("stretch", model.p, z=[z], eta=[eta])[0, 0])


def plan(model, comps, record, dt, spec: GridSpec, offset=0.0, eta_max=0.0):
    """The grid's boxes for a model's wet points and a sea (components n x 6 on the bins of
    2 pi / record, s), before any coefficient is computed. The column and keel boxes' depths
    allow a surface elevation up to ``eta_max`` (m) in the stretching."""
    bins = frequency_bins(comps, record)
    n_t = int(math.ceil(record / (spec.dt or TIME_STEP_OVER_WAVE_DT * dt) - 1e-9))
    n_t += n_t % 2
    n_t = max(n_t, 2 * int(bins.max()) + 2)     # every component below the grid's Nyquist frequency (n_t even)
    P = dict(zip(model.lib.parameter_names, model.p))
    h, d = P["h"], P["d"]
    reach = spec.reach if spec.reach is not None else 10.0 + 2.0 * significant_height(comps)
    names, g = manifest()["body_fields"], manifest()["strips"]
    xi = model.lib.call("body_points", model.p).reshape(len(names), -1)[names.index("xi")]
    spokes, disk = xi[g["n_column"]:g["n_line"]], xi[g["n_line"]:]
    setdown = P["L"] - math.sqrt(max(P["L"] ** 2 - reach ** 2, 0.0))   # heave on the tethers' circle at the reach
    eta = Box("eta", ("eta",), offset + min(xi.min(), 0.0) - reach, offset + max(xi.max(), 0.0) + reach, spec.eta_dx, 5)
    # the column's axis: from the surface to below the keel (heave, set-down, the pitch's lever)
    zs_low = _stretched(model, -d - 1.0 - setdown - PITCH_REACH * d, eta_max)
    col_fields = ("ku", "kw", "kax_c", "kaz_c") if P["mcf"] > 0.5 else ("ku", "kw", "kax", "kaz")
    column = Box("column", col_fields, offset - reach, offset + reach, spec.column_dx, 5,
                 Depth(0.0, -zs_low, spec.column_grade, spec.column_nz))
    # the spokes and the keel disk: a band about the keel's depth
    lever = PITCH_REACH * float(np.max(np.abs(xi)))
    zs_lo = _stretched(model, -d - 1.0 - setdown - lever, eta_max)
    zs_hi = min(_stretched(model, -d + 1.0 + lever, -min(eta_max, 0.9 * h)), 0.0)
    band = Depth(zs_hi, zs_hi - zs_lo, 1.0, spec.keel_nz)
    boxes = [column, Box("spokes", ("ku", "kw", "kax", "kaz"), offset + spokes.min() - reach,
                         offset + spokes.max() + reach, spec.keel_dx, 3, band),
             Box("disk", ("kax", "kaz", "kp"), offset + disk.min() - reach, offset + disk.max() + reach,
                 spec.keel_dx, 3, band)]
    point_box = np.repeat([0, 1, 2], [g["n_column"], g["n_line"] - g["n_column"], g["n_wet"] - g["n_line"]])
    return KinematicsGrid(n_t, record / n_t, eta, boxes, point_box, reach, offset, len(comps)), bins


def build(model, comps, record, dt, spec: GridSpec | None = None, offset=0.0):
    """The kinematics grid of a run: components (n x 6, on the bins of 2 pi / record), the sea's
    WaveDT ``dt`` (s), the mean surge ``offset`` (m) the boxes are centred on, the inverse FFTs
    on ``spec.threads``. The surface box comes first: its largest coefficient bounds the
    spline's elevation (its weights are convex), which sets the depths the others cover."""
    spec = spec or GridSpec()
    workers = int(spec.threads or os.cpu_count() or 1)
    t0 = time.perf_counter()
    grid, bins = plan(model, comps, record, dt, spec, offset)
    P = dict(zip(model.lib.parameter_names, model.p))
    h, rho_g = P["h"], P["rho_w"] * P["g"]
    work = spectrum_workspace(grid.n_t, [grid.eta, *grid.boxes])
    grid.eta.fill(comps, bins, grid.n_t, grid.dt, h, rho_g, work, workers)
    eta_max = 1.05 * float(np.max(np.abs(grid.eta.coef))) + 0.1
    eta = grid.eta
    grid, _ = plan(model, comps, record, dt, spec, offset, eta_max)
    grid.eta = eta
    for box in grid.boxes:
        box.fill(comps, bins, grid.n_t, grid.dt, h, rho_g, work, workers)
    grid.setup_time = time.perf_counter() - t0
    return grid


def memory_estimate(model, comps, record, dt, spec: GridSpec | None = None, offset=0.0):
    """Bytes the grid of a run will take (its coefficients), before building it."""
    return plan(model, comps, record, dt, spec or GridSpec(), offset)[0].nbytes


def memory_need(nbytes):
    """The grid's allocation as a tlpgen.budget.Need, naming what makes it smaller."""
    from .budget import Need
    return Need("kinematics grid", nbytes, "coarsen it (grid_dt = ..., grid_reach = ...: GridSpec's dt, reach), "
                "shorten WaveTMax or raise WaveDT, or use kinematics = 'direct'")
