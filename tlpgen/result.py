"""A simulation's time histories as data: the states, every channel of the contract by name, the
slack events, and what the run was. Its statistics are in tlpgen.statistics, its plots in
tlpgen.plots, its files in tlpgen.writers; the methods here only hand the result to them."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contract import OUT_OF_PLANE, QDD, WAVE_LOADS, WIND_LOADS, contract


@dataclass
class Result:
    """Time histories at the output times t (s). y: (n, 6) the states (the contract's state slots:
    surge m, heave m, pitch rad and their rates); chan: (n, TLP_NCHAN) every channel of every
    output row, read by name with :meth:`channel` (``tlpgen.contract.contract().channels`` lists
    them, with units and meanings), None for a run that kept the states only. SI units, angles in
    radians. settings and options: what the run was (its ramp resolved)."""
    t: np.ndarray
    y: np.ndarray
    status: int
    message: str
    stats: dict
    wall_time: float
    chan: np.ndarray | None = None
    events: np.ndarray | None = None     # the driver's slack events (t s, leg 1-4, kind +1 slack / -1 taut)
    events_lost: int = 0                 # events past the buffer's room (counted, not kept)
    platform: object = None
    case: object = None
    settings: object = None              # tlpgen.options.RunSettings, the ramp resolved
    options: object = None               # tlpgen.options.ModelOptions
    omega: float = 0.0                   # the regular wave's frequency, rad/s (0: none, or an irregular sea)
    sea: object = None                   # the sea state run (tlpgen.sea; None: raw components)
    kinematics: dict | None = None       # how the wave field was evaluated: mode, grid, its cost
    hydro: dict | None = None            # the hull's hydrodynamics: model, and with potential flow its source and memory
    sens: np.ndarray | None = None       # (n, directions, 6): the states' forward sensitivities (simulate's tangents)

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

    # -- what the run was ------------------------------------------------------------------------
    @property
    def layer(self):
        return self.options.layer

    @property
    def ramp(self):
        """The wave start-up ramp, s (0: a sudden start)."""
        return self.settings.ramp

    @property
    def method(self):
        return self.settings.method

    @property
    def backend(self):
        return self.settings.backend

    def describe(self) -> str:
        """One line: the platform, the sea and wind, the duration, layer, method and status."""
        if self.sea is None:
            sea = "raw wave components"
        else:
            sea = self.case.describe_sea() if self.case is not None and self.sea == self.case.sea_state else self.sea.describe()
        wind = f", {self.case.describe_wind()}" if self.case is not None and self.case.wind_speed > 0 else ""
        hydro = f" ({self.hydro['model']} hydrodynamics)" if self.hydro and self.layer == "C" else ""
        return (f"{getattr(self.platform, 'name', '')}: {sea}{wind}, {self.settings.duration:g} s, layer {self.layer}"
                f"{hydro}, {self.method}, backend {self.backend}; status: {self.message}")

    # -- the time histories --------------------------------------------------------------------
    @property
    def q(self):
        return self.y[:, :3]

    @property
    def qd(self):
        return self.y[:, 3:]

    def state(self, name):
        """One state by its slot name (contract().states: surge, ..., pitch_rate), (n,)."""
        slots = contract().states
        if not isinstance(name, str) or name not in slots.index:
            from .errors import InputError
            raise InputError(f"state {name!r}: must be one of {', '.join(slots.names)}")
        return slots.get(self.y, name)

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
        unknown = [n for n in names if not isinstance(n, str) or n not in slots.index]
        if unknown:
            from .errors import InputError
            raise InputError(f"channel {unknown[0]!r}: must be one of {', '.join(slots.names)}")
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
        c = contract()
        return c.per_tether(self.channel(*c.leg_channels), self.platform.n_tethers)

    @property
    def wind_speed(self):
        """Hub wind speed: the load case's mean plus the turbulence, m/s."""
        return self.channel("wind_hub")

    def nacelle_acceleration(self):
        """Horizontal acceleration at the hub, m/s^2: x1'' + r (x5'' cos x5 - x5'^2 sin x5), r = z_hub - z_G."""
        r = self.platform.turbine.hub_height - self.platform.derived.z_G
        x5, v5, a5 = self.q[:, 2], self.qd[:, 2], self.qdd[:, 2]
        return self.qdd[:, 0] + r * (a5 * np.cos(x5) - v5 ** 2 * np.sin(x5))

    def default_cut(self):
        """Statistics start at 100 s (the paper) or the end of the ramp, whichever is later."""
        from .statistics import statistics_start
        return statistics_start(self.ramp)

    # -- handed to the modules that do each job --------------------------------------------------
    def summary(self, t_cut: float | None = None) -> dict:
        """tlpgen.statistics.summary of this run."""
        from .statistics import summary
        return summary(self, _cut(t_cut))

    def slack_episodes(self):
        """tlpgen.statistics.slack_episodes of this run."""
        from .statistics import slack_episodes
        return slack_episodes(self)

    def spectra(self, t_cut: float | None = None, segment: float | None = None) -> dict:
        """tlpgen.statistics.spectra of this run."""
        from .statistics import spectra
        return spectra(self, _cut(t_cut), segment)

    def write(self, stem, formats=("out", "csv")) -> list:
        """The files of ``formats`` (tlpgen.writers.FORMATS) at ``stem`` plus each extension."""
        from .writers import write_result
        return write_result(self, stem, formats)

    def plot(self, path, **kw):
        """tlpgen.plots.time_histories of this run, as a PNG."""
        from .files import check_target
        from .plots import time_histories
        return time_histories(self, check_target(path), **kw)

    def plot_spectra(self, path, t_cut: float | None = None):
        """tlpgen.plots.spectra of this run, as a PNG."""
        from .files import check_target
        from .plots import spectra
        return spectra(self, check_target(path), _cut(t_cut))


def _cut(t_cut):
    """A statistics window's start: None (the default) or a finite time >= 0, s."""
    if t_cut is None:
        return None
    from .errors import check_number
    return check_number("t_cut", t_cut, "a time >= 0 s (or None: the later of 100 s and the ramp)", lambda v: v >= 0, "s")
