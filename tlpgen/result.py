"""A simulation's time histories, their summary statistics and the writers (.out, CSV, PNG)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .compiled import OUT_OF_PLANE, QDD, WAVE_LOADS, WIND_LOADS, leg_channels, per_tether
from .contract import contract
from .params import DOF
from .files import save_figure

PLOT_POINTS = 4000   # points per trace of a time-history plot: a longer run is drawn by its extremes


@dataclass
class Result:
    """Time histories at the output times t (s). y: (n, 6) surge m, heave m, pitch rad and
    rates; chan: (n, TLP_NCHAN) the channels of every output row, read by name with
    :meth:`channel` (q'', the wave, wind and out-of-plane loads, the free surface at the column,
    the legs' tensions, the turbulence; ``tlpgen.contract.contract().channels`` lists them).
    A run with ``channels=False`` has the states only: chan is None."""
    t: np.ndarray
    y: np.ndarray
    status: int
    message: str
    stats: dict
    wall_time: float
    chan: np.ndarray | None = None
    events: np.ndarray | None = None     # the driver's slack events (t s, leg 1-4, kind +1 slack / -1 taut)
    events_lost: int = 0                 # events past the buffer's room (counted, not kept)
    layer: str = "B"
    platform: object = None
    case: object = None
    ramp: float = 0.0
    method: str = "dopri5"
    backend: str = "sympy"
    omega: float = 0.0                   # the regular wave's frequency, rad/s (0: none, or an irregular sea)
    sea: object = None                   # the sea state run (tlpgen.sea; None: raw components)
    kinematics: dict | None = None       # how the wave field was evaluated: mode, grid, its cost

    @property
    def ok(self):
        return self.status == 0

    def check(self) -> "Result":
        """This result, or SimulationError (with the time, the last state and this partial result)
        when the run stopped early."""
        if not self.ok:
            from .errors import SimulationError
            raise SimulationError(self.message, t=float(self.t[-1]) if len(self.t) else 0.0,
                                  y=self.y[-1] if len(self.y) else None, result=self)
        return self

    @property
    def q(self):
        return self.y[:, :3]

    @property
    def qd(self):
        return self.y[:, 3:]

    @property
    def has_channels(self):
        """False for a run that kept the states only (simulate(..., channels=False))."""
        return self.chan is not None

    def channel(self, *names):
        """Channels by slot name: one name gives (n,), several (n, len(names))."""
        if not self.has_channels:
            from .errors import InputError
            raise InputError(f"{', '.join(names)}: this run kept the states only; simulate with channels=True")
        slots = contract().channels
        return slots.get(self.chan, names[0]) if len(names) == 1 else slots.take(self.chan, *names)

    @property
    def qdd(self):
        return self.channel(*QDD)

    @property
    def loads(self):
        """Generalised loads: wave and wind (F_x N, F_z N, M_y N m), out-of-plane (F_y, M_x, M_z)."""
        return {"wave": self.channel(*WAVE_LOADS), "wind": self.channel(*WIND_LOADS),
                "out_of_plane": self.channel(*OUT_OF_PLANE)}

    @property
    def eta(self):
        """Free surface where the column axis crosses z = 0, m."""
        return self.channel("eta_column")

    @property
    def wave_elevation(self):
        """Free surface at the fixed reference point x = 0 (OpenFAST's Wave1Elev), m."""
        return self.channel("eta_ref")

    @property
    def tension(self):
        """Tension of each of the n_t tethers (n, n_t), N (a leg's tethers are equal)."""
        return per_tether(self.channel(*leg_channels()), self.platform.n_tethers)

    @property
    def wind_speed(self):
        """Hub wind speed: the load case's mean plus the turbulence, m/s."""
        return self.case.wind_speed + self.channel("wind_u")

    def nacelle_acceleration(self):
        """Horizontal acceleration at the hub, m/s^2: x1'' + r (x5'' cos x5 - x5'^2 sin x5), r = z_hub - z_G."""
        r = self.platform.turbine.hub_height - self.platform.derived.z_G
        x5, v5, a5 = self.q[:, 2], self.qd[:, 2], self.qdd[:, 2]
        return self.qdd[:, 0] + r * (a5 * np.cos(x5) - v5 ** 2 * np.sin(x5))

    def default_cut(self):
        """Statistics start at 100 s (the paper) or the end of the ramp, whichever is later."""
        return max(100.0, self.ramp)

    def summary(self, t_cut: float | None = None) -> dict:
        """Per DOF: max, min, mean, std, amplitude (max - min)/2, signed peak (largest |x|) and
        harmonic (first-harmonic amplitude at the wave frequency, least squares); maximum
        horizontal acceleration at G and at the nacelle (m/s^2); tension max/min (N) and slack events."""
        t_cut = self.default_cut() if t_cut is None else float(t_cut)
        sel = self.t >= t_cut
        out = {"t_cut_s": t_cut, "status": "ok" if self.ok else self.message}
        if not np.any(sel):
            out["warning"] = f"no output after t_cut = {t_cut:g} s (the run has {self.t[-1] if len(self.t) else 0:g} s)"
            return out
        t = self.t[sel]
        for i, name in enumerate(DOF):
            x = self.q[sel, i]
            out[name] = dict(max=float(x.max()), min=float(x.min()), mean=float(x.mean()), std=float(x.std()),
                             amplitude=float((x.max() - x.min()) / 2), peak=float(x[np.argmax(np.abs(x))]),
                             harmonic=harmonic_amplitude(t, x, self.omega), significant=4.0 * float(x.std()),
                             tz=zero_upcrossing_period(t, x))
        if not self.has_channels:
            out["channels"] = "states only: no accelerations or tensions"
            return out
        eta = self.wave_elevation[sel]
        out["wave_elevation"] = dict(max=float(eta.max()), min=float(eta.min()), std=float(eta.std()),
                                     significant=4.0 * float(eta.std()), tz=zero_upcrossing_period(t, eta))
        out["max_horizontal_acceleration"] = float(np.max(np.abs(self.qdd[sel, 0])))
        out["max_horizontal_acceleration_nacelle"] = float(np.max(np.abs(self.nacelle_acceleration()[sel])))
        out["tension"] = self.tension_summary(t_cut)
        return out

    # -- slack ------------------------------------------------------------------------------
    def slack_episodes(self, snap_window: float = 1.0):
        """Each leg's slack episodes (layer C: tethers slack; model B: tethers pushing), from the
        driver's events: dicts of leg (1-4), tethers (their numbers), start_s, end_s (None if it
        lasts to the end), duration_s, and the snap: the peak tension of the leg's tethers in the
        first ``snap_window`` s after it is taut again (snap_peak_N, snap_t_s; None without
        channels or an end)."""
        per_leg = self.platform.n_tethers // 4
        open_, episodes = {}, []
        for t, leg, kind in ([] if self.events is None else self.events):
            if kind > 0:
                open_.setdefault(int(leg), float(t))
            elif int(leg) in open_:
                episodes.append((int(leg), open_.pop(int(leg)), float(t)))
        episodes += [(leg, t0, None) for leg, t0 in open_.items()]
        out = []
        legs = {leg: self.channel(f"tension_leg{leg}") for leg in range(1, 5)} if self.has_channels else {}
        for leg, t0, t1 in sorted(episodes, key=lambda e: e[1]):
            e = dict(leg=leg, tethers=list(range((leg - 1) * per_leg + 1, leg * per_leg + 1)), start_s=t0, end_s=t1,
                     duration_s=(t1 if t1 is not None else float(self.t[-1])) - t0, snap_peak_N=None, snap_t_s=None)
            if t1 is not None and legs:
                lo = int(np.searchsorted(self.t, t1, side="left"))
                hi = int(np.searchsorted(self.t, t1 + snap_window, side="right"))
                if hi > lo:
                    i = lo + int(np.argmax(legs[leg][lo:hi]))
                    e.update(snap_peak_N=float(legs[leg][i]), snap_t_s=float(self.t[i]))
            out.append(e)
        return out

    def tension_summary(self, t_cut: float):
        """Tensions over the statistics window (t >= t_cut): max and min of every tether (N), and
        per leg and per tether the slack episodes that start in it, the fraction of the window they
        are slack, and the largest snap (layer C; in model B the episodes are the tethers pushing)."""
        sel = self.t >= t_cut
        t_end, window = float(self.t[-1]), float(self.t[-1]) - t_cut
        ten = self.tension[sel]
        episodes = self.slack_episodes()
        per_leg = self.platform.n_tethers // 4
        legs = []
        for leg in range(1, 5):
            mine = [e for e in episodes if e["leg"] == leg]
            slack_time = sum(max(0.0, min(e["end_s"] if e["end_s"] is not None else t_end, t_end) - max(e["start_s"], t_cut))
                             for e in mine)
            counted = [e for e in mine if e["start_s"] >= t_cut]
            snaps = [e["snap_peak_N"] for e in counted if e["snap_peak_N"] is not None]
            legs.append(dict(leg=leg, slack_events=len(counted), slack_fraction=slack_time / window if window > 0 else 0.0,
                             max_snap_N=max(snaps) if snaps else None))
        n_legs = sum(g["slack_events"] for g in legs)
        out = dict(max=float(ten.max()), min=float(ten.min()), legs=legs, slack_events_legs=n_legs,
                   slack_events_tethers=n_legs * per_leg,
                   slack_fraction=max(g["slack_fraction"] for g in legs),
                   episodes=[e for e in episodes if e["start_s"] >= t_cut][:100])
        if self.events_lost:
            out["warning"] = f"{self.events_lost} slack events past the buffer were counted but not kept"
        if self.layer == "B" and out["min"] < 0:
            out["note"] = ("model B's tethers push here (tension < 0: the paper's linear tethers); layer C "
                           "(layer='C', --layer C) models slack tethers and their snap")
        return out

    # -- spectra ----------------------------------------------------------------------------
    def spectra(self, t_cut: float | None = None, segment: float | None = None) -> dict:
        """Welch spectra over the statistics window, one-sided in omega: omega (rad/s), and
        S of the wave elevation at the reference point (m^2 s/rad; with channels) and of surge,
        heave (m^2 s/rad) and pitch (rad^2 s/rad). segment: the Welch segment, s (None: a
        quarter of the window, at most 600 s), Hann windows overlapping by half."""
        from scipy.signal import welch
        t_cut = self.default_cut() if t_cut is None else float(t_cut)
        sel = self.t >= t_cut
        if np.count_nonzero(sel) < 16:
            from .errors import InputError
            raise InputError(f"spectra: too few output rows after t_cut = {t_cut:g} s")
        dt = float(self.t[1] - self.t[0])
        window = float(self.t[sel][-1] - self.t[sel][0])
        segment = segment or min(600.0, window / 4)
        nper = max(16, min(int(segment / dt), int(np.count_nonzero(sel))))
        series = {name: self.q[sel, i] for i, name in enumerate(DOF)}
        if self.has_channels:
            series = {"wave_elevation": self.wave_elevation[sel], **series}
        out = {}
        for name, x in series.items():
            f, Sf = welch(x, fs=1.0 / dt, nperseg=nper, detrend="constant")
            out["omega"], out[name] = 2 * np.pi * f, Sf / (2 * np.pi)
        return out

    def plot_spectra(self, path, t_cut: float | None = None) -> Path:
        """PNG of the Welch spectra of the wave elevation (with the sea's target spectrum) and of
        surge, heave and pitch."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        sp = self.spectra(t_cut)
        w = sp["omega"]
        target = self.sea.spectrum(w) if self.sea is not None else None
        names = [n for n in ("wave_elevation", *DOF) if n in sp]
        units = {"wave_elevation": "m^2 s/rad", "surge": "m^2 s/rad", "heave": "m^2 s/rad", "pitch": "rad^2 s/rad"}
        fig, axes = plt.subplots(len(names), 1, figsize=(9, 2.4 * len(names)), sharex=True)
        for ax, name in zip(np.atleast_1d(axes), names):
            ax.semilogy(w[1:], sp[name][1:], lw=0.8, label="time domain (Welch)")
            if name == "wave_elevation" and target is not None:
                ax.semilogy(w[1:], np.asarray(target)[1:], "k--", lw=0.8, label="target")
                ax.legend(fontsize=8)
            ax.set_ylabel(f"{name} ({units[name]})", fontsize=8)
            ax.set_xlim(0, min(4.0, w[-1]))
            ax.grid(alpha=0.3, which="both")
        np.atleast_1d(axes)[-1].set_xlabel("omega (rad/s)")
        fig.subplots_adjust(left=0.12, right=0.98, top=0.97, bottom=0.08, hspace=0.15)
        path = Path(path)
        save_figure(fig, path, dpi=110)
        return path

    # -- writers ----------------------------------------------------------------------------
    def channels(self):
        """(name, unit, values) of every output channel, OpenFAST names where they exist."""
        ch = [("Time", "(s)", self.t), ("PtfmSurge", "(m)", self.q[:, 0]), ("PtfmHeave", "(m)", self.q[:, 1]),
              ("PtfmPitch", "(deg)", np.degrees(self.q[:, 2])), ("PtfmTVxi", "(m/s)", self.qd[:, 0]),
              ("PtfmTVzi", "(m/s)", self.qd[:, 1]), ("PtfmRVyi", "(deg/s)", np.degrees(self.qd[:, 2]))]
        if not self.has_channels:
            return ch
        ch += [("PtfmTAxi", "(m/s^2)", self.qdd[:, 0]), ("PtfmTAzi", "(m/s^2)", self.qdd[:, 1]),
              ("PtfmRAyi", "(deg/s^2)", np.degrees(self.qdd[:, 2])), ("Wave1Elev", "(m)", self.wave_elevation),
              ("ColWaveElev", "(m)", self.eta),
              ("HydroFxi", "(N)", self.channel("wave_fx")), ("HydroFzi", "(N)", self.channel("wave_fz")),
              ("HydroMyi", "(N-m)", self.channel("wave_my")), ("WindFxi", "(N)", self.channel("wind_fx")),
              ("WindMyi", "(N-m)", self.channel("wind_my")), ("HorWndVx", "(m/s)", self.wind_speed)]
        ch += [(f"T{j + 1}Ten", "(N)", self.tension[:, j]) for j in range(self.tension.shape[1])]
        return ch

    def description(self) -> str:
        """One line: platform, load case, sea, layer, method, status (the .out's description)."""
        sea = type(self.sea).__name__ if self.sea is not None else "raw components"
        return (f"tlpgen simulation: {getattr(self.platform, 'name', '')}, load case {getattr(self.case, 'number', '')}, "
                f"sea {sea}, layer {self.layer}, {self.method}, backend {self.backend}; status: {self.message}")

    def write_out(self, path) -> Path:
        """OpenFAST's text output (tlpgen.writers.write_out)."""
        from .writers import write_out
        return write_out(self.channels(), path, self.description())

    def write_outb(self, path) -> Path:
        """OpenFAST's binary output, FileID 4 (tlpgen.writers.write_outb)."""
        from .writers import write_outb
        return write_outb(self.channels(), path, self.description())

    def write_csv(self, path) -> Path:
        """CSV with a header row of names and a second row of units (tlpgen.writers.write_csv)."""
        from .writers import write_csv
        return write_csv(self.channels(), path)

    def write(self, stem, formats=("out", "csv")) -> list:
        """The files of ``formats`` (tlpgen.writers.FORMATS) at ``stem`` plus each extension."""
        from .errors import InputError
        from .writers import FORMATS
        bad = [f for f in formats if f not in FORMATS]
        if bad:
            raise InputError(f"format {bad[0]!r}: must be among {', '.join(FORMATS)}")
        writer = {"out": self.write_out, "outb": self.write_outb, "csv": self.write_csv}
        return [writer[f](Path(f"{stem}.{f}")) for f in dict.fromkeys(formats)]

    def plot(self, path, max_points: int = PLOT_POINTS) -> Path:
        """PNG of surge, heave, pitch, the wave elevation at x = 0 and every leg's tension (with
        the zero line and each leg's slack, or in model B pushing, intervals shaded) against
        time. A long run is drawn decimated to ``max_points`` per trace, each interval by its
        minimum and maximum, so that no peak is lost."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        rows = [("surge (m)", [self.q[:, 0]]), ("heave (m)", [self.q[:, 1]]), ("pitch (deg)", [np.degrees(self.q[:, 2])])]
        if self.has_channels:
            rows += [("wave elevation at x = 0 (m)", [self.wave_elevation]),
                     ("tension per tether (MN)", [self.channel(n) / 1e6 for n in leg_channels()])]
        fig, axes = plt.subplots(len(rows), 1, figsize=(10, 2 + 1.7 * len(rows)), sharex=True)
        for ax, (label, traces) in zip(axes, rows):
            for k, v in enumerate(traces):
                t, y = decimate_extremes(self.t, v, max_points)
                ax.plot(t, y, lw=0.6, label=f"leg {k + 1}" if len(traces) > 1 else None)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
            if self.ramp:
                ax.axvline(self.ramp, color="grey", ls=":", lw=0.8)
        if self.has_channels:
            ax = axes[-1]
            ax.axhline(0.0, color="k", lw=0.8)
            colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
            episodes = self.slack_episodes()
            for leg in range(1, 5):     # one shaded band per leg (a collection, not a patch per episode)
                mine = [(e["start_s"], e["end_s"] if e["end_s"] is not None else float(self.t[-1]))
                        for e in episodes if e["leg"] == leg]
                if mine:
                    edges = np.array(mine).ravel()
                    ax.fill_between(np.repeat(edges, 2), 0, 1, where=np.tile([False, True, True, False], len(mine)),
                                    color=colours[(leg - 1) % len(colours)], alpha=0.25, lw=0,
                                    transform=ax.get_xaxis_transform())
            ax.legend(fontsize=7, ncol=4, loc="upper right")
        what = "pushing" if self.layer == "B" else "slack"
        axes[-1].set_xlabel(f"time (s); dotted: end of the wave ramp; shaded: a leg {what}")
        axes[0].set_title(f"{getattr(self.platform, 'name', '')}, load case {getattr(self.case, 'number', '')}, "
                          f"layer {self.layer}" + (f", {len(self.t)} rows drawn as extremes of {max_points // 2} intervals"
                                                  if len(self.t) > max_points else ""), fontsize=9)
        fig.subplots_adjust(left=0.08, right=0.98, top=0.95, bottom=0.07, hspace=0.12)   # no tight_layout's extra draw
        path = Path(path)
        save_figure(fig, path, dpi=110)
        return path


def decimate_extremes(t, y, max_points: int = PLOT_POINTS):
    """(t, y) with at most max_points points: the series cut into max_points / 2 intervals,
    each drawn by its minimum and its maximum, in time order (unchanged if short enough)."""
    n = len(t)
    if n <= max_points:
        return t, y
    edges = np.linspace(0, n, max_points // 2 + 1).astype(int)
    idx = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        seg = y[lo:hi]
        i, j = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        idx += sorted((i, j))
    idx = np.array(idx)
    return t[idx], y[idx]


def zero_upcrossing_period(t, x):
    """The mean zero-up-crossing period of x - mean(x), s (None: fewer than two up-crossings)."""
    y = np.asarray(x) - np.mean(x)
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if len(up) < 2:
        return None
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])   # linear interpolation to the crossing
    return float((tc[-1] - tc[0]) / (len(tc) - 1))


def harmonic_amplitude(t, x, omega):
    """Amplitude of the omega component of x(t) by least squares on (1, cos, sin), same units as x
    (None without a regular wave's omega)."""
    if omega <= 0 or len(t) < 4:
        return None
    A = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(math.hypot(coef[1], coef[2]))
