"""A simulation's time histories, their summary statistics and the writers (.out, CSV, PNG)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DOF = ("surge", "heave", "pitch")


@dataclass
class Result:
    """Time histories at the output times t (s). y: (n, 6) surge m, heave m, pitch rad and
    rates; acc: (n, 12) q'' (3), wave force (3), wind force (3), out-of-plane wave loads (3);
    eta: free surface at the column, m; tension: (n, n_t) N; wind_speed: hub speed, m/s.
    A run with ``channels=False`` has the states only: acc, eta, tension, wind_speed are None."""
    t: np.ndarray
    y: np.ndarray
    status: int
    message: str
    stats: dict
    wall_time: float
    acc: np.ndarray | None = None
    eta: np.ndarray | None = None
    tension: np.ndarray | None = None
    wind_speed: np.ndarray | None = None
    platform: object = None
    case: object = None
    ramp: float = 0.0
    method: str = "dopri5"
    backend: str = "sympy"
    omega: float = 0.0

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
        return self.acc is not None

    def _channel(self, what):
        if not self.has_channels:
            from .errors import InputError
            raise InputError(f"{what}: this run kept the states only; simulate with channels=True")
        return self.acc

    @property
    def qdd(self):
        return self._channel("q''")[:, :3]

    @property
    def loads(self):
        """Generalised loads: wave and wind (F_x N, F_z N, M_y N m), out-of-plane (F_y, M_x, M_z)."""
        acc = self._channel("loads")
        return {"wave": acc[:, 3:6], "wind": acc[:, 6:9], "out_of_plane": acc[:, 9:12]}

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
                             harmonic=harmonic_amplitude(t, x, self.omega))
        if not self.has_channels:
            out["channels"] = "states only: no accelerations or tensions"
            return out
        out["max_horizontal_acceleration"] = float(np.max(np.abs(self.qdd[sel, 0])))
        out["max_horizontal_acceleration_nacelle"] = float(np.max(np.abs(self.nacelle_acceleration()[sel])))
        ten = self.tension[sel]
        slack = np.argwhere(self.tension <= 0)
        out["tension"] = dict(max=float(ten.max()), min=float(ten.min()), slack_count=int(len(slack)),
                              slack_events=[{"t_s": float(self.t[i]), "tether": int(j) + 1} for i, j in slack[:100]])
        return out

    # -- writers ----------------------------------------------------------------------------
    def channels(self):
        """(name, unit, values) of every output channel, OpenFAST names where they exist."""
        ch = [("Time", "(s)", self.t), ("PtfmSurge", "(m)", self.q[:, 0]), ("PtfmHeave", "(m)", self.q[:, 1]),
              ("PtfmPitch", "(deg)", np.degrees(self.q[:, 2])), ("PtfmTVxi", "(m/s)", self.qd[:, 0]),
              ("PtfmTVzi", "(m/s)", self.qd[:, 1]), ("PtfmRVyi", "(deg/s)", np.degrees(self.qd[:, 2]))]
        if not self.has_channels:
            return ch
        ch += [("PtfmTAxi", "(m/s^2)", self.qdd[:, 0]), ("PtfmTAzi", "(m/s^2)", self.qdd[:, 1]),
              ("PtfmRAyi", "(deg/s^2)", np.degrees(self.qdd[:, 2])), ("Wave1Elev", "(m)", self.eta),
              ("HydroFxi", "(N)", self.acc[:, 3]), ("HydroFzi", "(N)", self.acc[:, 4]),
              ("HydroMyi", "(N-m)", self.acc[:, 5]), ("WindFxi", "(N)", self.acc[:, 6]),
              ("WindMyi", "(N-m)", self.acc[:, 8]), ("HorWndVx", "(m/s)", self.wind_speed)]
        ch += [(f"T{j + 1}Ten", "(N)", self.tension[:, j]) for j in range(self.tension.shape[1])]
        return ch

    def write_out(self, path) -> Path:
        """OpenFAST-style text output: header lines, tab-separated names, units, rows."""
        path = Path(path)
        ch = self.channels()
        head = [f"tlpgen simulation: {getattr(self.platform, 'name', '')}, load case "
                f"{getattr(self.case, 'number', '')}, {self.method}, backend {self.backend}",
                f"status: {self.message}", "", ""]
        data = np.column_stack([c[2] for c in ch])
        with open(path, "w") as fh:
            fh.write("\n".join(head) + "\n")
            fh.write("\t".join(c[0] for c in ch) + "\n" + "\t".join(c[1] for c in ch) + "\n")
            np.savetxt(fh, data, fmt="%.8e", delimiter="\t")
        return path

    def write_csv(self, path) -> Path:
        """CSV with a header row of names and a second row of units."""
        path = Path(path)
        ch = self.channels()
        with open(path, "w") as fh:
            fh.write(",".join(c[0] for c in ch) + "\n" + ",".join(c[1].strip("()") for c in ch) + "\n")
            np.savetxt(fh, np.column_stack([c[2] for c in ch]), fmt="%.8e", delimiter=",")
        return path

    def plot(self, path) -> Path:
        """PNG of surge, heave, pitch, wave elevation and forward-leg tension against time."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        rows = [("surge (m)", self.q[:, 0]), ("heave (m)", self.q[:, 1]), ("pitch (deg)", np.degrees(self.q[:, 2]))]
        if self.has_channels:
            rows += [("wave elevation (m)", self.eta), ("forward-leg tension (MN)", self.tension[:, 0] / 1e6)]
        fig, axes = plt.subplots(len(rows), 1, figsize=(10, 9), sharex=True)
        for ax, (label, v) in zip(axes, rows):
            ax.plot(self.t, v, lw=0.7)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
            if self.ramp:
                ax.axvline(self.ramp, color="grey", ls=":", lw=0.8)
        axes[-1].set_xlabel("time (s)")
        axes[0].set_title(f"{getattr(self.platform, 'name', '')}, load case {getattr(self.case, 'number', '')}"
                          f" (dotted: end of the wave ramp)")
        fig.tight_layout()
        path = Path(path)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return path


def harmonic_amplitude(t, x, omega):
    """Amplitude of the omega component of x(t) by least squares on (1, cos, sin), same units as x."""
    if omega <= 0 or len(t) < 4:
        return 0.0
    A = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(math.hypot(coef[1], coef[2]))
