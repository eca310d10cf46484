"""A case's measures for the verdict, from its run over the statistics window: the extremes the
criteria read (raw and the Rayleigh most probable maximum, tlpgen.verdict.extremes), the mean
tension, the largest snap, the tendons' fatigue (tlpgen.verdict.fatigue), and the cluster peaks
kept for peaks-over-threshold over seeds. Tension minima are extremes of -T: their MPM is
mean - sigma sqrt(2 ln N).

The tension maxima are the top (fairlead) tension's, where it is largest. The minima are the
bottom (anchor) tension's, where a tendon goes slack first: the top tension less the tendon's
submerged weight w L_u (exact for the straight chord of MODEL.md section 3.2 while taut end to
end; 0 once it is slack in layer C, whose fairlead then carries the suspended tendon's weight, so
that a slack tendon reads 0 and not w L_u)."""
from __future__ import annotations

import numpy as np

from ..contract import contract
from .extremes import rayleigh_mpm, upper_peaks
from .fatigue import fatigue_row

# quantity -> (column stem, unit tag): the extremes the criteria read, each a series' maximum
EXTREMES = {"tension_max": "N", "tension_low": "N", "surge_abs": "m", "pitch_abs": "rad", "nacelle_acc": "m_s2"}


def tendon_weight(platform) -> float:
    """A tendon's submerged weight w L_u, N: its top tension less its bottom one while taut (of a
    platform read through dual numbers, tlpgen.gradients.Seeded, a Dual)."""
    return platform.tendon_weight * platform.derived.L_u


def bottom_tension(res, top):
    """A leg's bottom (anchor) tension from its top tension (N): top - w L_u, not below 0 in layer
    C (a tendon cannot push); model B's tethers push, so its values below 0 stay."""
    bottom = top - tendon_weight(res.platform)
    return np.maximum(bottom, 0.0) if getattr(res.options, "layer", "B") == "C" else bottom


def series(res, sel) -> tuple:
    """The window's series behind :data:`EXTREMES` (per leg top tension, the max over legs taken
    after; minus the bottom tension, whose maximum is minus the minimum; |surge|, |pitch|,
    |nacelle acceleration|), and the motions' signed series (surge, pitch, nacelle acceleration)
    by the same names."""
    legs = [res.channel(n)[sel] for n in contract().leg_channels]
    signed = {"surge_abs": res.q[sel, 0], "pitch_abs": res.q[sel, 2], "nacelle_acc": res.nacelle_acceleration()[sel]}
    out = {"tension_max": legs, "tension_low": [-bottom_tension(res, x) for x in legs]}
    out.update({name: [np.abs(x)] for name, x in signed.items()})
    return out, signed


def measures(res, t_cut: float):
    """(columns for the case's row, detail for its case file) of a run with channels: for each
    quantity of :data:`EXTREMES` ``<q>_raw_<unit>`` and ``<q>_mpm_<unit>`` (the largest over
    legs), tension_mean_N (top, over the legs), tendon_weight_N (w L_u), snap_max_N and the share
    of snaps whose peak was found (snap_complete_share), the fatigue columns (the DELs); detail: each
    quantity's cluster peaks (the series over all legs pooled: tlpgen.verdict.extremes.upper_peaks),
    the Rayleigh terms of its MPM (mean, sigma, up-crossings: another duration's MPM), each leg's
    binned rainflow cycles (the damage is design-check's, on the criteria's S-N curve) and the
    window's span, s."""
    sel = res.t >= t_cut
    t = res.t[sel]
    span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    row, peaks, mpm = {}, {}, {}
    extremes, signed = series(res, sel)
    for name, xs in extremes.items():
        unit = EXTREMES[name]
        row[f"{name}_raw_{unit}"] = float(max(x.max() for x in xs))
        # |x| of an oscillation about zero is not Gaussian: the MPM of x and of -x, the larger
        xs_mpm = [signed[name], -signed[name]] if name in signed else xs
        best = max((rayleigh_mpm(x) for x in xs_mpm), key=lambda m: m["value"])
        row[f"{name}_mpm_{unit}"] = best["value"]
        mpm[name] = {k: best[k] for k in ("mean", "sigma", "crossings") if k in best}
        # one series for POT: the legs' (or the signed motion's) joined end to end
        peaks[name] = upper_peaks(np.concatenate(xs_mpm))
    legs = {k + 1: res.channel(n)[sel] for k, n in enumerate(contract().leg_channels)}
    row["tension_mean_N"] = float(np.mean([x.mean() for x in legs.values()]))
    row["tendon_weight_N"] = float(tendon_weight(res.platform))
    snaps = [e for e in res.slack_episodes() if e["start_s"] >= t_cut and e["snap_peak_N"] is not None]
    row["snap_max_N"] = max((e["snap_peak_N"] for e in snaps), default=None)
    row["snap_complete_share"] = (sum(1 for e in snaps if e["snap_complete"]) / len(snaps)) if snaps else None
    fatigue, cycles = fatigue_row(t, legs)
    row.update(fatigue)
    return row, {"peaks": peaks, "mpm": mpm, "cycles": cycles, "span_s": span}

