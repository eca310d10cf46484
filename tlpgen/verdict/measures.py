"""A case's measures for the verdict, from its run over the statistics window: the extremes the
criteria read (raw and the Rayleigh most probable maximum, tlpgen.verdict.extremes), the mean
tension, the largest snap, the tendons' fatigue (tlpgen.verdict.fatigue), and the cluster peaks
kept for peaks-over-threshold over seeds. Tension minima are extremes of -T: their MPM is
mean - sigma sqrt(2 ln N)."""
from __future__ import annotations

import numpy as np

from ..contract import contract
from .extremes import rayleigh_mpm, upper_peaks
from .fatigue import fatigue_row

# quantity -> (column stem, unit tag): the extremes the criteria read, each a series' maximum
EXTREMES = {"tension_max": "N", "tension_low": "N", "surge_abs": "m", "pitch_abs": "rad", "nacelle_acc": "m_s2"}


def series(res, sel) -> dict:
    """The window's series behind :data:`EXTREMES`: per leg tension (max over legs taken after),
    -tension (its maximum is minus the minimum), |surge|, |pitch|, |nacelle acceleration|."""
    legs = [res.channel(n)[sel] for n in contract().leg_channels]
    return {"tension_max": legs, "tension_low": [-x for x in legs], "surge_abs": [np.abs(res.q[sel, 0])],
            "pitch_abs": [np.abs(res.q[sel, 2])], "nacelle_acc": [np.abs(res.nacelle_acceleration()[sel])]}


def measures(res, t_cut: float, curve: dict | None = None):
    """(columns for the case's row, detail for its case file) of a run with channels: for each
    quantity of :data:`EXTREMES` ``<q>_raw_<unit>`` and ``<q>_mpm_<unit>`` (the largest over
    legs), tension_mean_N, snap_max_N and the share of snaps whose peak was found
    (snap_complete_share), the fatigue columns; detail: each quantity's cluster peaks (the
    series over all legs pooled: tlpgen.verdict.extremes.upper_peaks) and the window's span, s."""
    sel = res.t >= t_cut
    t = res.t[sel]
    span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    row, peaks = {}, {}
    for name, xs in series(res, sel).items():
        unit = EXTREMES[name]
        row[f"{name}_raw_{unit}"] = float(max(x.max() for x in xs))
        # |x| of an oscillation about zero is not Gaussian: the MPM of x and of -x, the larger
        if name in ("surge_abs", "pitch_abs", "nacelle_acc"):
            signed = {"surge_abs": res.q[sel, 0], "pitch_abs": res.q[sel, 2],
                      "nacelle_acc": res.nacelle_acceleration()[sel]}[name]
            xs_mpm = [signed, -signed]
        else:
            xs_mpm = xs
        row[f"{name}_mpm_{unit}"] = float(max(rayleigh_mpm(x)["value"] for x in xs_mpm))
        # one series for POT: the legs' (or the signed motion's) joined end to end
        peaks[name] = upper_peaks(np.concatenate(xs_mpm))
    legs = {k + 1: res.channel(n)[sel] for k, n in enumerate(contract().leg_channels)}
    row["tension_mean_N"] = float(np.mean([x.mean() for x in legs.values()]))
    snaps = [e for e in res.slack_episodes() if e["start_s"] >= t_cut and e["snap_peak_N"] is not None]
    row["snap_max_N"] = max((e["snap_peak_N"] for e in snaps), default=None)
    row["snap_complete_share"] = (sum(1 for e in snaps if e["snap_complete"]) / len(snaps)) if snaps else None
    row.update(fatigue_row(t, legs, curve))
    return row, {"peaks": peaks, "span_s": span}

