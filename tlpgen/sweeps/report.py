"""`tlpgen sweep-report`: REPORT.md and plots of a sweep's table: each statistic against each swept
input, design variables included (its name and unit on the axes, pitch in degrees; one colour per
sea state, one marker per seed), and over seeds (the cases that differ in nothing else) the mean
of the seed maxima and, from 5 seeds, a Gumbel fit of them."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..display import counted
from ..errors import InputError
from ..files import atomic_write, figure, save_figure
from .store import read_table

# The statistics reported: column -> (what, unit shown, factor from the column's unit)
REPORT_STATS = {
    "surge_max_m": ("surge, max", "m", 1.0),
    "pitch_max_rad": ("pitch, max", "deg", 180 / math.pi),
    "tension_max_N": ("tether tension, max", "MN", 1e-6),
    "tension_min_N": ("tether tension, min", "MN", 1e-6),
    "slack_fraction": ("time a leg is slack", "%", 100.0),
    "max_horizontal_acceleration_nacelle_m_s2": ("nacelle acceleration, max", "m/s^2", 1.0),
}
# The inputs a sweep varies: column -> (what, unit)
INPUTS = {"wind_speed_m_s": ("wind speed at the hub", "m/s"), "heading_deg": ("wave heading", "deg"),
          "turbulence_intensity": ("turbulence intensity", "-"), "sea_WaveHs_m": ("WaveHs", "m"),
          "sea_WaveTp_s": ("WaveTp", "s"), "roughness_m": ("roughness length", "m")}
SEA_KEYS = ("sea_WaveMod", "sea_WaveHs_m", "sea_WaveTp_s")
MARKERS = "osD^v<>ph*"


def design_inputs(rows) -> dict:
    """The design variables of a sweep's rows (their design_<field> columns) as inputs: column ->
    (the field's name, its unit)."""
    from .design import unit_of
    keys = sorted({k for r in rows for k in r if k.startswith("design_")})
    return {k: (k[len("design_"):], unit_of(k[len("design_"):]) or "-") for k in keys}


def _sea_label(r):
    mod = {0: "still", 1: "regular", 2: "JONSWAP", 4: "spectrum", 5: "record"}.get(r.get("sea_WaveMod"), "sea")
    return f"{mod} {r.get('sea_WaveHs_m', '')} m / {r.get('sea_WaveTp_s', '')} s"


def report(out) -> list:
    """REPORT.md and a PNG per statistic in the sweep's folder ``out``; returns the files written."""
    from matplotlib import rcParams
    from matplotlib.lines import Line2D
    from scipy import stats as st
    out = Path(out)
    rows = [r for r in read_table(out) if r.get("status") == "ok"]
    for r in rows:        # a statistic that is not a finite number (a hand-made table) is left out
        for stat in REPORT_STATS:
            if stat in r and not (isinstance(r[stat], (int, float)) and math.isfinite(r[stat])):
                r.pop(stat)
    if not rows:
        raise InputError(f"{out}: no finished case to report")
    inputs = {**INPUTS, **design_inputs(rows)}
    swept = [k for k in inputs if len({json.dumps(r.get(k)) for r in rows}) > 1]
    seas = sorted({_sea_label(r) for r in rows})
    seeds = sorted({r.get("seed") for r in rows}, key=str)
    colours = rcParams["axes.prop_cycle"].by_key()["color"]
    if len(seas) > len(colours):            # one colour per sea state while there are colours for them
        from matplotlib import colormaps
        colours = list(colormaps["tab20"].colors)
    lines = [f"# Sweep report: {out}", "", f"{counted(len(rows), 'finished case')}; swept: "
             f"{', '.join(inputs[k][0] for k in swept) or 'only the sea states and seeds'}; "
             f"{counted(len(seas), 'sea state')}, {counted(len(seeds), 'seed')}.", ""]
    files = []
    for stat, (what, unit, factor) in REPORT_STATS.items():
        if not all(stat in r for r in rows):
            continue
        axes_keys = swept or ["sea"]
        fig, axes = figure(1, len(axes_keys), figsize=(4.2 * len(axes_keys), 3.4), squeeze=False)
        for ax, key in zip(axes[0], axes_keys):
            for r in rows:
                x = seas.index(_sea_label(r)) if key == "sea" else r.get(key)
                if x is None:               # a design that does not set this variable
                    continue
                ax.plot(x, r[stat] * factor, MARKERS[seeds.index(r.get("seed")) % len(MARKERS)],
                        color=colours[seas.index(_sea_label(r)) % len(colours)], ms=5, mfc="none")
            if key == "sea":
                ax.set_xticks(range(len(seas)), seas, rotation=20, fontsize=6)
                ax.set_xlabel("sea state", fontsize=8)
            else:
                ax.set_xlabel(f"{inputs[key][0]} ({inputs[key][1]})", fontsize=8)
            ax.set_ylabel(f"{what} ({unit})", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        handles = [Line2D([], [], color=colours[i % len(colours)], marker="o", ls="", mfc="none") for i in range(len(seas))]
        handles += [Line2D([], [], color="k", marker=MARKERS[i % len(MARKERS)], ls="", mfc="none") for i in range(len(seeds))]
        fig.legend(handles, seas + [f"seed {s}" for s in seeds], fontsize=6, loc="upper center", ncol=4, frameon=False)
        fig.tight_layout(rect=(0, 0, 1, 0.85))
        png = save_figure(fig, out / f"report_{stat}.png", dpi=100)
        files.append(png)
        lines.append(f"![{what} ({unit})]({png.name})")
    groups = {}
    for r in rows:        # over seeds: the cases that differ only in the seed
        key = json.dumps({k: r.get(k) for k in (*inputs, *SEA_KEYS, "platform")}, sort_keys=True)
        groups.setdefault(key, []).append(r)
    seeded = {k: g for k, g in groups.items() if len(g) > 1}
    if seeded:
        lines += ["", "## Extremes over seeds", "",
                  "| case (inputs) | seeds | statistic | mean of seed maxima | Gumbel location | Gumbel scale |",
                  "|---|---|---|---|---|---|"]
        for key, g in seeded.items():
            label = _sea_label(g[0]) + "".join(f", {inputs[k][0]} {g[0].get(k)} {inputs[k][1]}" for k in swept)
            for stat in ("surge_max_m", "pitch_max_rad", "tension_max_N"):
                what, unit, factor = REPORT_STATS[stat]
                if not all(stat in r for r in g):
                    continue
                maxima = np.array([r[stat] for r in g], float) * factor
                loc = scale = "-"
                if len(g) >= 5 and np.ptp(maxima) > 0:
                    loc, scale = (f"{v:.4g}" for v in st.gumbel_r.fit(maxima))
                lines.append(f"| {label} | {len(g)} | {what} ({unit}) | {maxima.mean():.4g} | {loc} | {scale} |")
        lines += ["", "Gumbel: scipy.stats.gumbel_r fitted to the seed maxima (5 or more seeds, and not all equal); "
                  "its location is the most probable maximum."]
    files.insert(0, atomic_write(out / "REPORT.md", ("\n".join(lines) + "\n").encode()))
    return files
