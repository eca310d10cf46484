"""Sea states after OpenFAST SeaState's inputs and conventions (MODEL.md section 6).

WaveMod 0 still water (:class:`Still`), 1 a regular wave (:class:`Regular`), 2 JONSWAP or
Pierson-Moskowitz (:class:`Jonswap`, IEC 61400-3 Annex B), 4 a user spectrum (:class:`UserSpectrum`,
a text file of omega, S), 5 a user wave-elevation series (:class:`ElevationSeries`, OpenFAST's
.Elev: time, elevation at (0, 0)). Each gives wave components (A m, omega rad/s, k 1/m, phase
rad) of eta(x, t) = sum A cos(k x - omega t + phase). The irregular ones are on SeaState's equal
frequency spacing d omega = 2 pi / WaveTMax, so the record repeats after WaveTMax; their phases
(and, with WaveNDAmp, their amplitudes) come from numpy's PCG64 generator seeded with the two
WaveSeeds, drawn in frequency order for every bin up to the Nyquist frequency pi / WaveDT, so a
changed cut-off does not reshuffle the other components. :func:`from_hydrodyn` reads SeaState's
names (WaveMod, WaveHs, WaveTp, WavePkShp, WvLowCOff, WvHiCOff, WaveTMax, WaveDT, WaveSeed,
WaveNDAmp, WvKinFile, WaveDir).
"""
from __future__ import annotations

import math
import numbers
import os
import warnings
import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, check_number, check_seed, finite
from .waves import component, wave_number, wave_numbers

DISPERSION_TOL = 1e-3        # a given component's k may differ this much (relative) from the dispersion relation's
BREAKING_STEEPNESS = 1 / 7    # H / wavelength above which Airy waves break (Michell's limit, 0.142)
BAND_REFUSE = 1e-3           # a spectral sea with less of its variance between its cut-offs is refused
BAND_WARN = 0.9              # ... and with less than this, warned of
RESOLUTION_REFUSE = 2.0      # a spectral sea whose bins hold more than this times (or less than 1/this) its variance
RESOLUTION_WARN = 0.1        # ... and one whose bins miss it by more than this share, warned of
BIN_BYTES = 112              # bytes a spectral sea's frequency bin takes while its components are drawn
MAX_SPECTRUM = 1e6           # m^2 s/rad: the largest S a spectrum file may hold
AMPLITUDE_FLOOR = 1e-9       # an .Elev record's Fourier amplitudes below this share of the largest are dropped (rounding)


def jonswap(omega, hs, tp, gamma):
    """The JONSWAP spectrum of IEC 61400-3 Annex B (HydroDyn's), m^2 s/rad, one-sided in omega:
    S = (1/2pi) (5/16) Hs^2 Tp (f Tp)^-5 exp(-5/4 (f Tp)^-4) (1 - 0.287 ln gamma) gamma^alpha,
    f = omega / 2pi, alpha = exp(-(f Tp - 1)^2 / (2 sigma^2)), sigma = 0.07 (f <= 1/Tp) or 0.09.
    gamma = 1 is Pierson-Moskowitz."""
    f = np.asarray(omega, float) / (2 * math.pi)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        ft = f * tp
        sigma = np.where(ft <= 1.0, 0.07, 0.09)
        alpha = np.exp(-((ft - 1.0) ** 2) / (2 * sigma ** 2))
        S = (5 / 16) * (hs * hs) * tp * ft ** -5 * np.exp(-1.25 * ft ** -4) * (1 - 0.287 * math.log(gamma)) * gamma ** alpha
    return np.where(f > 0, S / (2 * math.pi), 0.0)


def default_peak_shape(hs, tp):
    """WavePkShp DEFAULT (IEC 61400-3 Annex B): gamma = 5 for Tp/sqrt(Hs) <= 3.6, 1 for >= 5,
    exp(5.75 - 1.15 Tp/sqrt(Hs)) between."""
    r = tp / math.sqrt(hs)
    return 5.0 if r <= 3.6 else 1.0 if r >= 5.0 else math.exp(5.75 - 1.15 * r)


def _as_floats(sea):
    """A sea's fields given as other real numbers (a Fraction, a Decimal, NumPy's) held as floats,
    as its checks, its messages and the runs take them (a Fraction has no :g format), converted
    as check_number converts them (tlpgen.errors.finite); what is no finite number is left for
    the field's check to name."""
    for f in dataclasses.fields(sea):
        v = getattr(sea, f.name)
        if not isinstance(v, (bool, numbers.Integral, float)) and (x := finite(v)) is not None:
            object.__setattr__(sea, f.name, x)


@dataclass(frozen=True)
class SeaState:
    """A sea state: its components for a run (:meth:`components`) and its spectrum if it has one."""
    wave_mod = None

    def components(self, site, duration=None):
        raise NotImplementedError

    def spectrum(self, omega):
        """The target one-sided spectrum S(omega), m^2 s/rad (None: a deterministic sea)."""
        return None

    def describe(self) -> str:
        """The sea in a few words, for titles and headers."""
        return type(self).__name__

    def record_length(self, duration=None):
        """The length (s) after which the sea repeats, on whose frequency bins its components lie
        (None: not an irregular sea on bins)."""
        return None

    def check(self, site, force=False):
        """Refuse a sea past the breaking steepness H / wavelength > 1/7 (outside Airy theory) or
        higher than 0.78 of the depth, unless forced, and a spectral sea whose cut-offs leave out
        its energy (still water: nothing to refuse)."""


@dataclass(frozen=True)
class Still(SeaState):
    """WaveMod 0: still water."""
    wave_mod = 0

    def components(self, site, duration=None):
        return np.zeros((0, 4))

    def describe(self):
        return "still water"


@dataclass(frozen=True)
class Regular(SeaState):
    """WaveMod 1: a regular Airy wave of height ``height`` m (crest to trough) and period
    ``period`` s; ``phase`` deg, 0 a crest at x = 0 at t = 0 (SeaState's 1P#)."""
    height: float
    period: float
    phase: float = 0.0
    wave_mod = 1

    def __post_init__(self):
        _as_floats(self)
        check_number("Regular.height (WaveHs)", self.height, ">= 1e-6 m and <= 1000 m", lambda v: 1e-6 <= v <= 1000, "m")
        check_number("Regular.period (WaveTp)", self.period, ">= 0.1 s and <= 1e4 s", lambda v: 0.1 <= v <= 1e4, "s")
        check_number("Regular.phase", self.phase, "finite (deg)", lambda v: True)

    def components(self, site, duration=None):
        return component(self.height / 2, 2 * math.pi / self.period, site, math.radians(self.phase))

    def check(self, site, force=False):
        _steepness(f"Regular wave H = {self.height:g} m, T = {self.period:g} s", self.height, self.period, site, force)

    def describe(self):
        return f"regular wave H {self.height:g} m, T {self.period:g} s"


def _spectral_steepness(what, omega, S, site, force):
    """:func:`_steepness` of a sea given by its one-sided spectrum S (m^2 s/rad) at omega (rad/s):
    Hs = 4 sqrt(m0), Tp = 2 pi / the spectrum's peak frequency."""
    omega, S = np.asarray(omega, float), np.asarray(S, float)
    if not len(S) or not np.any(S > 0):
        return
    m0 = float(np.sum(0.5 * (S[1:] + S[:-1]) * np.diff(omega))) if len(S) > 1 else 0.0
    hs, tp = 4.0 * math.sqrt(max(m0, 0.0)), 2 * math.pi / float(omega[np.argmax(S)])
    _steepness(f"{what} (Hs = {hs:.3g} m, Tp = {tp:.3g} s)", hs, tp, site, force)


def _steepness(what, height, period, site, force):
    k = wave_number(2 * math.pi / period, site.water_depth, site.g)
    steep = height * k / (2 * math.pi)
    if not force and steep > BREAKING_STEEPNESS:
        raise InputError(f"{what}: steepness H/wavelength = {steep:.3g} is past the breaking limit 1/7 = "
                         f"{BREAKING_STEEPNESS:.3f}, outside Airy theory (give force=True to run it anyway)")
    if not force and height > 0.78 * site.water_depth:
        raise InputError(f"{what}: H = {height:g} m is above 0.78 of the water depth ({0.78 * site.water_depth:g} m): "
                         "the wave breaks in this depth (give force=True to run it anyway)")


@dataclass(frozen=True, kw_only=True)
class _Spectral(SeaState):
    """A spectral sea (WaveMod 2 or 4) on d omega = 2 pi / WaveTMax. low_cutoff, high_cutoff
    (rad/s, WvLowCOff, WvHiCOff): the spectrum is zero outside; tmax (s, WaveTMax; None: the run's
    length); dt (s, WaveDT): the kinematics' time step and the Nyquist frequency pi/dt; seed (two
    integers, WaveSeed); nd_amp (WaveNDAmp): Rayleigh-distributed amplitudes (complex normal)."""
    low_cutoff: float = 0.1
    high_cutoff: float = 3.5
    tmax: float | None = None
    dt: float = 0.25
    seed: tuple = (1,)
    nd_amp: bool = False

    def _check_common(self, name):
        if isinstance(self.seed, numbers.Integral) and not isinstance(self.seed, bool):
            object.__setattr__(self, "seed", (int(self.seed),))
        check_number(f"{name}.low_cutoff (WvLowCOff)", self.low_cutoff, ">= 0.001 rad/s", lambda v: v >= 1e-3, "rad/s")
        check_number(f"{name}.high_cutoff (WvHiCOff)", self.high_cutoff,
                     f"> low_cutoff ({self.low_cutoff:g} rad/s) and <= 1000 rad/s", lambda v: self.low_cutoff < v <= 1e3,
                     "rad/s")
        if self.tmax is not None:
            check_number(f"{name}.tmax (WaveTMax)", self.tmax, ">= 1 s", lambda v: v >= 1, "s")
        check_number(f"{name}.dt (WaveDT)", self.dt, ">= 0.001 s and <= 1 s", lambda v: 1e-3 <= v <= 1, "s")
        if not isinstance(self.seed, (tuple, list)) or not 1 <= len(self.seed) <= 2:
            raise InputError(f"{name}.seed (WaveSeed) = {self.seed!r}: must be one or two integers")
        object.__setattr__(self, "seed", tuple(check_seed(f"{name}.seed (WaveSeed)", s) for s in self.seed))
        if not isinstance(self.nd_amp, (bool, np.bool_)):
            raise InputError(f"{name}.nd_amp (WaveNDAmp) = {self.nd_amp!r}: must be true or false")

    def _support(self):
        """(lo, hi) rad/s outside which the spectrum is (practically) zero."""
        raise NotImplementedError

    def _nodes(self):
        """Frequencies (rad/s) the spectrum is given at (a table's), which its integrals include."""
        return np.zeros(0)

    def variance(self, lo: float, hi: float) -> float:
        """The sea's variance (m^2) between lo and hi rad/s: its spectrum's integral (on 20001
        points and the frequencies it is given at)."""
        from numpy import trapezoid
        om = np.union1d(np.linspace(lo, hi, 20001), [w for w in self._nodes() if lo <= w <= hi])
        return float(trapezoid(np.asarray(self.spectrum(om), float), om))

    @property
    def band(self):
        """(lo, hi) rad/s where the components are: the cut-offs, the upper one at most the
        Nyquist frequency pi / WaveDT."""
        return self.low_cutoff, min(self.high_cutoff, math.pi / self.dt)

    def band_share(self) -> float:
        """The share of the spectrum's variance (m0) in its band (:attr:`band`), where the components are."""
        from numpy import trapezoid
        lo, hi = self.band
        if not hi > lo:
            return 0.0
        s_lo, s_hi = self._support()
        om = np.union1d(np.geomspace(max(min(s_lo, lo), 1e-12), max(s_hi, hi), 4001), self._nodes())
        band = np.geomspace(lo, hi, 4001)
        band = np.union1d(band, [w for w in self._nodes() if lo <= w <= hi])
        with np.errstate(over="ignore", invalid="ignore"):
            total = float(trapezoid(self.spectrum(om), om))
            inside = float(trapezoid(self.spectrum(band), band))
        if not (math.isfinite(total) and math.isfinite(inside)):
            raise InputError(f"{self.describe()}: its spectrum is not finite (its variance overflows): check its size")
        if not total > 0:
            raise InputError(f"{self.describe()}: its spectrum is zero everywhere (in floating point): no sea")
        return inside / total

    def check_band(self, what):
        """Refuse a sea whose band holds less than BAND_REFUSE of its variance (a run would be
        still water under another name), and warn below BAND_WARN."""
        share = self.band_share()
        lo, hi = self.band
        band = (f"the band {lo:g} to {hi:g} rad/s (WvLowCOff to " + ("WvHiCOff)" if hi == self.high_cutoff else
                f"pi / WaveDT, below WvHiCOff {self.high_cutoff:g})"))
        if share < BAND_REFUSE:
            raise InputError(f"{what}: {band} holds {share:.2g} of its variance, where its components are; it would "
                             "run as still water: widen the cut-offs WvLowCOff, WvHiCOff or "
                             "check the spectrum")
        if share < BAND_WARN:
            warnings.warn(f"{what}: {band} holds only {100 * share:.3g} % of its variance; the rest is left out",
                          stacklevel=3)

    def _check_resolution(self, binned, d_omega):
        """The variance on the bins (sum S d omega) against the spectrum's between the cut-offs: a
        record too short for the spectrum's peak is refused past a factor RESOLUTION_REFUSE, and
        warned of past RESOLUTION_WARN."""
        from numpy import trapezoid
        lo, hi = self.band
        band = np.union1d(np.geomspace(lo, hi, 4001), [w for w in self._nodes() if lo <= w <= hi])
        target = float(trapezoid(self.spectrum(band), band))
        ratio = binned / target if target > 0 else 0.0
        what = (f"{type(self).__name__}: its bins every {d_omega:.3g} rad/s (2 pi / WaveTMax) hold {ratio:.3g} times "
                "the spectrum's variance between the cut-offs")
        if not 1 / RESOLUTION_REFUSE <= ratio <= RESOLUTION_REFUSE:
            raise InputError(f"{what}: the record is too short to resolve the spectrum; lengthen WaveTMax")
        if abs(ratio - 1) > RESOLUTION_WARN:
            warnings.warn(f"{what}; a longer WaveTMax resolves it better", stacklevel=4)

    def record_length(self, duration=None):
        """The record length WaveTMax (s) of a run of ``duration`` s: given, or the run (a whole
        number of dt)."""
        if self.tmax is None:
            if duration is None:
                raise InputError(f"{type(self).__name__}.tmax (WaveTMax): give it, or the run's duration")
            return math.ceil(duration / self.dt - 1e-9) * self.dt
        return self.tmax

    def _frequencies(self, duration):
        """The frequency bins up to Nyquist and their spacing; a record shorter than the run
        repeats, and a warning says so."""
        if duration is not None:
            duration = check_number("duration", duration, "> 0 s", lambda v: v > 0, "s")
        T = self.record_length(duration)
        if duration is not None and T < duration - 1e-9:
            warnings.warn(f"WaveTMax = {T:g} s is shorter than the run ({duration:g} s): the wave record "
                          f"repeats every {T:g} s", stacklevel=4)
        d_omega = 2 * math.pi / T
        n_all = math.floor(min(math.pi / self.dt / d_omega, 2.0 ** 62) + 1e-9)   # every bin up to Nyquist
        from .budget import Need, check_memory
        check_memory(Need(f"{type(self).__name__}: its {n_all:.3g} frequency bins (WaveTMax {T:g} s over twice "
                          f"WaveDT {self.dt:g} s)", n_all * BIN_BYTES, "shorten WaveTMax or raise "
                          "WaveDT"))
        return d_omega * np.arange(1, n_all + 1), d_omega

    def _draw(self, n):
        """Per bin: (amplitude factor, phase): unit factor and uniform phase, or with nd_amp the
        modulus and angle of a complex normal (real and imaginary parts of variance 1/2)."""
        seeds = list(self.seed)
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seeds)))
        if self.nd_amp:
            z = rng.standard_normal((n, 2)) @ np.array([1.0, 1j]) / math.sqrt(2)
            return np.abs(z), np.angle(z)
        return np.ones(n), rng.uniform(0, 2 * math.pi, n)

    def components(self, site, duration=None):
        omega, d_omega = self._frequencies(duration)
        factor, phase = self._draw(len(omega))
        keep = (omega >= self.low_cutoff) & (omega <= self.high_cutoff)
        S = np.asarray(self.spectrum(omega[keep]), float)
        amp = np.sqrt(2 * S * d_omega) * factor[keep]
        om = omega[keep][amp > 0]
        if not len(om):
            raise InputError(f"{type(self).__name__}: none of its frequency bins (every {d_omega:.3g} rad/s, 2 pi / "
                             f"WaveTMax) with energy lies between the cut-offs {self.low_cutoff:g} and "
                             f"{self.high_cutoff:g} rad/s: lengthen WaveTMax or widen the cut-offs")
        self._check_resolution(float(np.sum(S) * d_omega), d_omega)
        return np.column_stack([amp[amp > 0], om, wave_numbers(om, site.water_depth, site.g), phase[keep][amp > 0]])


@dataclass(frozen=True, kw_only=True)
class Jonswap(_Spectral):
    """WaveMod 2: JONSWAP (IEC 61400-3) of significant height ``hs`` m (WaveHs) and peak period
    ``tp`` s (WaveTp); ``gamma`` (WavePkShp): a number >= 1, 1 for Pierson-Moskowitz, or "DEFAULT"."""
    hs: float = 1.0
    tp: float = 10.0
    gamma: object = "DEFAULT"
    wave_mod = 2

    def __post_init__(self):
        _as_floats(self)
        check_number("JONSWAP.hs (WaveHs)", self.hs, "> 0 m and <= 1000 m", lambda v: 0 < v <= 1000, "m")
        check_number("JONSWAP.tp (WaveTp)", self.tp, ">= 0.1 s", lambda v: v >= 0.1, "s")
        if not (isinstance(self.gamma, str) and self.gamma.upper() == "DEFAULT"):
            check_number("JONSWAP.gamma (WavePkShp)", self.gamma, '>= 1 and <= 7, or "DEFAULT"', lambda v: 1 <= v <= 7)
        self._check_common("JONSWAP")

    @property
    def peak_shape(self):
        """gamma as used: the given one, or IEC's DEFAULT from Tp / sqrt(Hs)."""
        return default_peak_shape(self.hs, self.tp) if isinstance(self.gamma, str) else float(self.gamma)

    def spectrum(self, omega):
        return jonswap(omega, self.hs, self.tp, self.peak_shape)

    def _support(self):
        wp = 2 * math.pi / self.tp
        return wp / 50, wp * 50      # below, exp(-5/4 (f Tp)^-4) < 1e-8; above, (f Tp)^-5 < 1e-8

    def check(self, site, force=False):
        what = f"JONSWAP Hs = {self.hs:g} m, Tp = {self.tp:g} s"
        self.check_band(what)
        _steepness(what, self.hs, self.tp, site, force)

    def describe(self):
        name = "Pierson-Moskowitz" if self.peak_shape == 1.0 else f"JONSWAP (gamma {self.peak_shape:.3g})"
        return f"{name} Hs {self.hs:g} m, Tp {self.tp:g} s, seed {' '.join(map(str, self.seed))}"


def _read_columns(path, what, names):
    """Rows of numbers from a text file (whitespace or commas): header lines (not starting with a
    number) before the data are skipped, a non-number or NaN in the data is refused with its line."""
    from .files import read_text
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InputError(f"{what}: path = {path!r}: must name a file")
    path = Path(path)
    lines = read_text(path, what).splitlines()
    rows, started = [], False
    for i, line in enumerate(lines, 1):
        parts = line.replace(",", " ").split()
        if not parts:
            continue
        try:
            vals = [float(v) for v in parts]
        except ValueError:
            if started:
                raise InputError(f"{what} {path}, line {i}: expected {len(names)} numbers ({', '.join(names)})") from None
            continue
        if len(vals) != len(names) or not all(math.isfinite(v) for v in vals):
            raise InputError(f"{what} {path}, line {i}: expected {len(names)} finite numbers ({', '.join(names)})")
        started = True
        rows.append(vals)
    if len(rows) < 2:
        raise InputError(f"{what} {path}: needs at least two rows of {', '.join(names)}")
    return np.array(rows)


@dataclass(frozen=True, kw_only=True)
class UserSpectrum(_Spectral):
    """WaveMod 4: a user spectrum, a text file ``path`` of omega (rad/s, increasing) and S
    (m^2 s/rad, >= 0), linearly interpolated and zero outside its range."""
    path: str = ""
    wave_mod = 4

    def __post_init__(self):
        _as_floats(self)
        self._check_common("spectrum")
        data = _read_columns(self.path, "spectrum file", ("omega rad/s", "S m^2 s/rad"))
        if np.any(np.diff(data[:, 0]) <= 0) or data[0, 0] < 0 or np.any(data[:, 1] < 0) or data[-1, 0] > 1e3:
            raise InputError(f"spectrum file {self.path}: omega must be >= 0, increasing and at most 1000 rad/s, S >= 0")
        if data[:, 1].max() > MAX_SPECTRUM:
            raise InputError(f"spectrum file {self.path}: S reaches {data[:, 1].max():.4g} m^2 s/rad, past the "
                             f"{MAX_SPECTRUM:g} a sea's spectrum has (Hs of tens of metres peaks near 1e3)")
        object.__setattr__(self, "_table", data)

    def _nodes(self):
        return self._table[:, 0]

    def spectrum(self, omega):
        om, S = self._table.T
        return np.interp(omega, om, S, left=0.0, right=0.0)

    def describe(self):
        return f"user spectrum {Path(self.path).name}, seed {' '.join(map(str, self.seed))}"

    def _support(self):
        return max(float(self._table[0, 0]), 1e-6), float(self._table[-1, 0])

    def check(self, site, force=False):
        if not np.any(self._table[:, 1] > 0):
            raise InputError(f"spectrum file {self.path}: S is zero everywhere: no sea")
        self.check_band(f"spectrum file {self.path}")
        om = np.union1d(self._table[:, 0], np.linspace(self.low_cutoff, self.high_cutoff, 2001))
        om = om[(om >= self.low_cutoff) & (om <= self.high_cutoff)]
        _spectral_steepness(f"spectrum file {self.path}", om, self.spectrum(om), site, force)


@dataclass(frozen=True, kw_only=True)
class ElevationSeries(SeaState):
    """WaveMod 5: the wave elevation at (0, 0), a text file ``path`` of time (s, from 0, one step)
    and elevation (m), OpenFAST's .Elev. Its discrete Fourier transform gives the components; the
    record repeats after its length, which must cover the run."""
    path: str = ""
    wave_mod = 5

    def __post_init__(self):
        _as_floats(self)
        data = _read_columns(self.path, "wave elevation file", ("time s", "elevation m"))
        t = data[:, 0]
        dt = np.diff(t)
        if t[0] != 0:
            raise InputError(f"wave elevation file {self.path}: times must start at 0 (the first is {t[0]:g} s)")
        if np.any(dt <= 0) or np.max(np.abs(dt - dt[0])) > 1e-6 * dt[0]:
            raise InputError(f"wave elevation file {self.path}: times must increase by one step "
                             f"(found steps from {dt.min():g} to {dt.max():g} s)")
        if not 1e-3 <= dt[0] <= 1:
            raise InputError(f"wave elevation file {self.path}: its step {dt[0]:g} s must be >= 0.001 s and <= 1 s "
                             "(WaveDT's range: a wave record samples its waves)")
        if np.max(np.abs(data[:, 1])) > 1000:
            raise InputError(f"wave elevation file {self.path}: its elevation reaches {np.max(np.abs(data[:, 1])):.4g} "
                             "m, past the 1000 m a sea has")
        object.__setattr__(self, "_series", data)

    @property
    def dt(self):
        return float(self._series[1, 0] - self._series[0, 0])

    @property
    def tmax(self):
        """The record length: its samples times its step, s."""
        return len(self._series) * self.dt

    def record_length(self, duration=None):
        return self.tmax

    def _fourier(self, every: bool = False):
        """(amplitude m, omega rad/s, phase rad) of the record's discrete Fourier components (with
        ``every``, the lines below the rounding floor too, at amplitude 0)."""
        eta = self._series[:, 1]
        n = len(eta)
        X = np.fft.rfft(eta)
        j = np.arange(1, (n - 1) // 2 + 1)             # below Nyquist: 2|X|/n; the mean is dropped
        amp = 2 * np.abs(X[j]) / n
        if n % 2 == 0:                                  # the Nyquist bin, real: |X|/n
            j = np.append(j, n // 2)
            amp = np.append(amp, abs(X[n // 2]) / n)
        phase = -np.angle(X[j])                         # cos(omega t + arg X) = cos(-omega t + phase)
        keep = amp > AMPLITUDE_FLOOR * max(float(amp.max(initial=0.0)), 1e-300)   # the FFT's rounding is not a wave
        if every:
            return np.where(keep, amp, 0.0), 2 * math.pi * j / self.tmax, phase
        return amp[keep], 2 * math.pi * j[keep] / self.tmax, phase[keep]

    def components(self, site, duration=None):
        if duration is not None and duration > self.tmax + 1e-9:
            raise InputError(f"wave elevation file {self.path}: its record ({self.tmax:g} s) is shorter than the run "
                             f"({duration:g} s); WaveMod 5 must cover the run")
        amp, om, phase = self._fourier()
        return np.column_stack([amp, om, wave_numbers(om, site.water_depth, site.g), phase])

    def spectrum(self, omega):
        """The record's line spectrum A^2 / (2 d omega) at its Fourier lines, linear between them (every
        line: between two of a few sinusoids it falls to zero, its integral their variance)."""
        amp, om, _ = self._fourier(every=True)
        return np.interp(omega, om, amp ** 2 / (2 * (2 * math.pi / self.tmax)), left=0.0, right=0.0)

    def variance(self, lo: float, hi: float) -> float:
        """The record's variance (m^2) between lo and hi rad/s: its Fourier lines' (A^2 / 2 each)."""
        amp, om, _ = self._fourier()
        return float(0.5 * np.sum(amp[(om >= lo) & (om <= hi)] ** 2))

    def describe(self):
        return f"wave record {Path(self.path).name}"

    def check(self, site, force=False):
        amp, om, _ = self._fourier()
        if not len(amp):
            raise InputError(f"wave elevation file {self.path}: no wave in it (its elevation is constant)")
        hs, tp = 4.0 * math.sqrt(0.5 * float(np.sum(amp ** 2))), 2 * math.pi / float(om[np.argmax(amp)])
        _steepness(f"wave elevation file {self.path} (Hs = {hs:.3g} m, Tp = {tp:.3g} s)", hs, tp, site, force)


def run_components(site, case, duration: float, sea=None, force: bool = False):
    """A run's sea: (components n x 4: A m, omega rad/s, k 1/m, phase rad; the sea state, or None
    for raw components; its record length s, or None). ``sea``: a sea state, components, or None
    (the load case's sea state). A sea past the breaking steepness is refused unless forced."""
    if sea is None:
        sea = case.sea_state
    if isinstance(sea, SeaState):
        sea.check(site, force)
        return sea.components(site, duration), sea, sea.record_length(duration)
    try:
        comps = np.array(sea, dtype=float, ndmin=2) if np.size(sea) else np.zeros((0, 4))
    except (TypeError, ValueError, OverflowError):
        raise InputError("sea: must be a sea state (tlpgen.sea) or wave components, n x 4 numbers") from None
    if comps.ndim != 2 or comps.shape[1] != 4:
        raise InputError(f"sea: wave components must be n x 4 (amplitude m, omega rad/s, k 1/m, phase rad), "
                         f"got shape {np.shape(sea)}")
    if not np.all(np.isfinite(comps)):
        raise InputError("sea: wave components must be finite")
    if len(comps) and (np.any(comps[:, 0] < 0) or np.any(comps[:, 1] <= 0) or np.any(comps[:, 2] <= 0)):
        raise InputError("sea: every component needs amplitude >= 0 m, omega > 0 rad/s and k > 0 1/m")
    if len(comps):
        k = wave_numbers(comps[:, 1], site.water_depth, site.g)
        off = np.abs(comps[:, 2] / k - 1)
        if off.max() > DISPERSION_TOL:
            i = int(np.argmax(off))
            raise InputError(f"sea: component {i + 1}: k = {comps[i, 2]:.6g} 1/m is not the wave number of omega = "
                             f"{comps[i, 1]:.6g} rad/s in {site.water_depth:g} m of water ({k[i]:.6g} 1/m by Airy's "
                             "dispersion relation): give k from tlpgen.waves.wave_numbers")
    return np.ascontiguousarray(comps), None, None


WAVE_MODS = {cls.wave_mod: cls for cls in (Still, Regular, Jonswap, UserSpectrum, ElevationSeries)}
_HYDRODYN = {"WaveHs": "hs", "WaveTp": "tp", "WavePkShp": "gamma", "WvLowCOff": "low_cutoff",
             "WvHiCOff": "high_cutoff", "WaveTMax": "tmax", "WaveDT": "dt", "WaveSeed": "seed", "WaveNDAmp": "nd_amp",
             "WvKinFile": "path"}


def from_hydrodyn(mapping: dict, source: str = "sea"):
    """A sea state from SeaState's input names: (sea, heading deg or None from WaveDir). WaveMod
    0, 1 (WaveHs = height, WaveTp = period), 2, 4 (WvKinFile = the spectrum file) or 5
    (WvKinFile = the .Elev file)."""
    if not isinstance(mapping, dict):
        raise InputError(f"{source}: must be a mapping of SeaState names (WaveMod, WaveHs, ...)")
    allowed = {"WaveMod", "WaveDir", *_HYDRODYN}
    for key in mapping:
        if key not in allowed:
            raise InputError(f"{source}: unknown field {key!r}; allowed: {', '.join(sorted(allowed))}")
    mod = mapping.get("WaveMod")
    if isinstance(mod, bool) or not isinstance(mod, numbers.Integral) or mod not in WAVE_MODS:
        raise InputError(f"{source}.WaveMod = {mod!r}: must be 0, 1, 2, 4 or 5")
    missing = [k for k in {1: ("WaveHs", "WaveTp"), 2: ("WaveHs", "WaveTp"), 4: ("WvKinFile",),
                           5: ("WvKinFile",)}.get(mod, ()) if k not in mapping]
    if missing:
        raise InputError(f"{source}: WaveMod {mod} needs {' and '.join(missing)}")
    heading = mapping.get("WaveDir")
    if heading is not None:
        heading = check_number(f"{source}.WaveDir", heading, "> -180 and <= 180 deg", lambda v: -180 < v <= 180, "deg")
    kwargs = {_HYDRODYN[k]: v for k, v in mapping.items() if k in _HYDRODYN}
    if "seed" in kwargs:
        seed = kwargs["seed"]
        kwargs["seed"] = tuple(seed) if isinstance(seed, (list, tuple)) else (seed,)
    if mod == 1:
        kwargs = {"height": kwargs.pop("hs", None), "period": kwargs.pop("tp", None), **kwargs}
    cls = WAVE_MODS[mod]
    names = set(cls.__dataclass_fields__)
    extra = set(kwargs) - names
    if extra:
        back = {v: k for k, v in _HYDRODYN.items()}
        raise InputError(f"{source}: {', '.join(sorted(back.get(e, e) for e in extra))} not used with WaveMod {mod}")
    try:
        return cls(**kwargs), heading
    except TypeError as exc:
        raise InputError(f"{source}: WaveMod {mod}: {exc}") from None
