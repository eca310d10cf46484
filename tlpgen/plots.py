"""Plots of a run (tlpgen.result.Result), for a person to read: angles in degrees, every axis with
its quantity and unit, every title naming the platform, the sea and the duration. Written whole
or not at all (tlpgen.files.save_figure)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .contract import contract
from .display import plotted
from .files import figure, fit_text, save_figure
from .params import DOF

PLOT_POINTS = 4000   # points per trace of a time-history plot: a longer run is drawn by its extremes
LEG_STYLES = ("-", "--", ":", "-.")


def title(res) -> str:
    """The platform, its sea and wind, the duration and the layer."""
    return res.describe().split("; status")[0]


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


def _symmetric(traces):
    """Pairs of traces of a panel that coincide (legs that a heading maps onto each other): each
    is drawn in its own line style and the legend says so."""
    scale = max([float(np.max(np.abs(v))) for _, v in traces] + [1.0])
    return [(a, b) for i, (a, va) in enumerate(traces) for b, vb in traces[i + 1:]
            if np.max(np.abs(va - vb)) <= 1e-9 * scale]


def panels(res):
    """The time-history plot's panels, from the contract (its states' and channels' panel
    column), in order: (label with unit, [(trace label, values shown)], the slot names); a
    channel panel that is zero throughout (the potential-flow loads of a run without potential
    flow, a still sea's elevation) is left out."""
    c = contract()
    tables = [(c.states, res.y)] + ([(c.channels, res.chan)] if res.has_channels else [])
    out = {}
    for slots, data in tables:
        for i, name in enumerate(slots.names):
            panel = slots.panels[name]
            if panel is None:
                continue
            values, unit = plotted(slots.kinds[name], slots.units[name], data[:, i])
            label = re.sub(r"^.*?leg(\d+)$", r"leg \1", name)
            out.setdefault(f"{panel} ({unit})", []).append((label, values, name))
    states = set(c.states.names)
    return [(label, [(t, v) for t, v, _ in traces], [n for _, _, n in traces]) for label, traces in out.items()
            if any(n in states for _, _, n in traces) or any(np.any(v != 0) for _, v, _ in traces)]


def time_histories(res, path, max_points: int = PLOT_POINTS) -> Path:
    """PNG of every quantity the contract gives a panel (surge, heave, pitch in deg, the wave
    elevation at x = 0, each leg's tether tension in MN, ...) against time, several traces of a
    panel each in its own line style (those that coincide named), the legs' slack (or, in model
    B, pushing) intervals shaded on their panel with the zero line. A long run is drawn by the
    extremes of max_points / 2 intervals, so that no peak is lost."""
    rows = panels(res)
    legs = set(contract().leg_channels)
    fig, axes = figure(len(rows), 1, figsize=(10, 2 + 1.7 * len(rows)), sharex=True)
    for ax, (label, traces, names) in zip(np.atleast_1d(axes), rows):
        for k, (trace, v) in enumerate(traces):
            t, y = decimate_extremes(res.t, v, max_points)
            ax.plot(t, y, lw=0.7, ls=LEG_STYLES[k % len(LEG_STYLES)] if len(traces) > 1 else "-",
                    label=trace if len(traces) > 1 else None)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        if res.ramp:
            ax.axvline(res.ramp, color="grey", ls=":", lw=0.8)
        if len(traces) > 1:
            pairs = _symmetric(traces)
            ax.legend(fontsize=7, ncol=4, loc="upper right", title_fontsize=7,
                      title=("; ".join(f"{a} and {b} coincide" for a, b in pairs) + " (symmetric)") if pairs else None)
        if legs & set(names):
            _shade_slack(ax, res)
    what = "pushing" if res.layer == "B" else "slack"
    notes = (["dotted: end of the wave ramp"] if res.ramp else ["a sudden start (no ramp)"]) + \
        ([f"shaded: a leg {what}"] if res.has_channels else [])
    np.atleast_1d(axes)[-1].set_xlabel("time (s); " + "; ".join(notes))
    np.atleast_1d(axes)[0].set_title(fit_text(title(res) + (f"\n{len(res.t)} rows drawn as the extremes of "
                                                            f"{max_points // 2} intervals" if len(res.t) > max_points
                                                            else ""), 0.9 * 10, 9), fontsize=9)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.93, bottom=0.07, hspace=0.12)   # no tight_layout's extra draw
    return save_figure(fig, Path(path), dpi=110)


def _shade_slack(ax, res):
    """The zero line and each leg's slack (or pushing) intervals, one shaded band per leg."""
    from matplotlib import rcParams
    ax.axhline(0.0, color="k", lw=0.8)
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    episodes = res.slack_episodes()
    for leg in range(1, len(contract().leg_channels) + 1):   # a collection per leg, not a patch per episode
        mine = [(e["start_s"], e["end_s"] if e["end_s"] is not None else float(res.t[-1]))
                for e in episodes if e["leg"] == leg]
        if mine:
            edges = np.array(mine).ravel()
            ax.fill_between(np.repeat(edges, 2), 0, 1, where=np.tile([False, True, True, False], len(mine)),
                            color=colours[(leg - 1) % len(colours)], alpha=0.25, lw=0, transform=ax.get_xaxis_transform())


SPECTRUM_LABELS = {"wave_elevation": ("wave elevation at x = 0", "m^2 s/rad"), "surge": ("surge", "m^2 s/rad"),
                   "heave": ("heave", "m^2 s/rad"), "pitch": ("pitch", "deg^2 s/rad")}
SPECTRUM_DECADES = 8    # the y axis spans this many decades below the largest value drawn


def spectra(res, path, t_cut: float | None = None) -> Path:
    """PNG of the Welch spectra of the wave elevation (with the sea's target spectrum) and of
    surge, heave and pitch (deg^2 s/rad), each on a log axis spanning SPECTRUM_DECADES decades
    below its largest value (a target spectrum underflowing at low omega is not drawn down to
    1e-300)."""
    sp = res.spectra(t_cut)
    w = sp["omega"]
    target = res.sea.spectrum(w) if res.sea is not None else None
    target = None if target is None else np.asarray(target, float)
    names = [n for n in ("wave_elevation", *DOF) if n in sp]
    fig, axes = figure(len(names), 1, figsize=(9, 2.4 * len(names)), sharex=True)
    for ax, name in zip(np.atleast_1d(axes), names):
        values = sp[name][1:] * ((180 / np.pi) ** 2 if name == "pitch" else 1.0)
        ax.semilogy(w[1:], values, lw=0.8, label="time domain (Welch)")
        top = float(np.max(values)) if np.any(values > 0) else 1.0
        if name == "wave_elevation" and target is not None:
            ax.semilogy(w[1:], np.where(target[1:] > top * 10.0 ** -SPECTRUM_DECADES, target[1:], np.nan), "k--",
                        lw=0.8, label="target")
            top = max(top, float(np.max(target)))
            ax.legend(fontsize=8)
        ax.set_ylim(top * 10.0 ** -SPECTRUM_DECADES, top * 3)
        label, unit = SPECTRUM_LABELS[name]
        ax.set_ylabel(f"{label}\n({unit})", fontsize=8)
        ax.set_xlim(0, min(4.0, w[-1]))
        ax.grid(alpha=0.3, which="both")
    np.atleast_1d(axes)[0].set_title(fit_text(f"{title(res)}: one-sided spectra from t = "
                                              f"{res.default_cut() if t_cut is None else t_cut:g} s", 0.85 * 9, 9),
                                     fontsize=9)
    np.atleast_1d(axes)[-1].set_xlabel("omega (rad/s)")
    fig.subplots_adjust(left=0.13, right=0.98, top=0.94, bottom=0.08, hspace=0.15)
    return save_figure(fig, Path(path), dpi=110)
