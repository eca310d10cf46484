"""Extremes by a named method, each with its confidence interval: per case the Rayleigh most
probable maximum (mean + sigma sqrt(2 ln N), N the zero-up-crossings of x - mean in the window,
the narrow-band Gaussian answer); over seeds the mean of the seed maxima (IEC 61400-1 section 7.6.2:
the characteristic value of turbulent-wind DLCs), a Gumbel fit of the seed maxima
(scipy.stats.gumbel_r; its location is the most probable maximum) and peaks over threshold with
declustering and a generalised Pareto fit (scipy.stats.genpareto). Conversions from the window's
duration to another (1 h to 3 h) scale the number of peaks: N -> N T'/T (Rayleigh, POT) and the
Gumbel location by its scale: mu + beta ln(T'/T)."""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

METHODS = ("mean_of_maxima", "gumbel", "pot", "rayleigh", "raw")
CONFIDENCE = 0.90             # the confidence intervals' level
BOOTSTRAP = 200               # resamples behind the Gumbel interval
BOOTSTRAP_POT = 100           # and the POT one (a GPD fit is about 20 ms)
BOOTSTRAP_SEED = 20261217     # fixed: the same table gives the same intervals
POT_QUANTILE = 0.7            # the threshold: this quantile of the pooled cluster peaks
MIN_EXCEEDANCES = 10          # fewer exceedances and the GPD is not fitted
MAX_PEAKS = 1000              # cluster peaks above its threshold a case keeps for POT (the largest)


def cluster_peaks(x) -> np.ndarray:
    """Declustered peaks of a series: the largest value of x between successive up-crossings of
    its mean (one peak per cluster), sorted."""
    x = np.asarray(x, float)
    y = x - x.mean()
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0] + 1
    if len(up) < 2:
        return np.zeros(0)
    return np.sort(np.maximum.reduceat(x[up[0]:up[-1]], up[:-1] - up[0]))


def upper_peaks(x) -> dict:
    """What a case keeps of a series' cluster peaks for POT over seeds: its threshold (the
    POT_QUANTILE quantile of its peaks) and the peaks above it (at most MAX_PEAKS, the largest)."""
    peaks = cluster_peaks(x)
    if peaks.size == 0:
        return dict(threshold=None, peaks=[])
    u = float(np.quantile(peaks, POT_QUANTILE))
    return dict(threshold=u, peaks=peaks[peaks > u][-MAX_PEAKS:].tolist())


def rayleigh_mpm(x, span: float | None = None, target: float | None = None) -> dict:
    """Rayleigh most probable maximum of a series over ``target`` s (None: its own span ``span``):
    mean + sigma sqrt(2 ln N), N = its zero-up-crossings scaled to the target duration."""
    x = np.asarray(x, float)
    y = x - x.mean()
    n = int(np.count_nonzero((y[:-1] < 0) & (y[1:] >= 0)))
    if n < 2 or not x.std() > 0:
        return dict(value=float(x.max()), method="rayleigh", note="fewer than 2 up-crossings: the raw maximum")
    if target is not None and span:
        n = n * target / span
    return dict(value=rayleigh_level(x.mean(), x.std(), n), method="rayleigh", mean=float(x.mean()),
                sigma=float(x.std()), crossings=n)


def rayleigh_level(mean: float, sigma: float, crossings: float, ratio: float = 1.0) -> float:
    """The Rayleigh most probable maximum mean + sigma sqrt(2 ln N) of N = crossings x ratio
    up-crossings (ratio: the target duration over the window's)."""
    return float(mean + sigma * math.sqrt(2 * math.log(max(crossings * ratio, 1.0))))


def over_seeds(maxima, method: str, ratio: float = 1.0, kept=None, span: float | None = None) -> dict:
    """The extreme of a case over its seeds by ``method`` (:data:`METHODS`): value, method, the
    90 % confidence interval (ci: (low, high) or None), seeds, note. ``maxima``: the seed maxima;
    ``ratio``: the target duration over the window (3 for 1 h to 3 h); ``kept``: each seed's
    :func:`upper_peaks`, for POT (the common threshold: the highest of theirs), over ``span`` s of
    record in all."""
    m = np.asarray(maxima, float)
    if method not in METHODS:
        raise InputError(f"extremes.method = {method!r}: must be one of {', '.join(METHODS)}")
    out = dict(method=method, seeds=len(m), ci=None)
    if method == "raw":
        return {**out, "value": float(m.max())}
    if method == "mean_of_maxima":
        ci = None
        if len(m) > 1:
            from scipy.special import stdtrit     # Student's t quantile (scipy.stats's t.ppf, without its import)
            half = stdtrit(len(m) - 1, 0.5 + CONFIDENCE / 2) * m.std(ddof=1) / math.sqrt(len(m))
            ci = (float(m.mean() - half), float(m.mean() + half))
        note = "" if ratio == 1.0 else "duration ratio not applied (the seeds' own maxima)"
        return {**out, "value": float(m.mean()), "ci": ci, "note": note}
    if method == "gumbel":
        return _gumbel(m, ratio, out)
    if method == "pot":
        return _pot(kept or [], span, ratio, out, m)
    raise InputError("extremes: rayleigh is a per-case method (rayleigh_mpm)")


def _gumbel(m, ratio, out):
    if len(m) < 5 or not np.ptp(m) > 0:
        return {**out, "value": float(m.mean()), "method": "mean_of_maxima",
                "note": "Gumbel needs 5 or more seeds with different maxima: the mean of the maxima"}
    from scipy import stats
    loc, scale = stats.gumbel_r.fit(m)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    boot = []
    for _ in range(BOOTSTRAP):
        s = rng.choice(m, len(m))
        if np.ptp(s) > 0:
            lo, sc = stats.gumbel_r.fit(s)
            boot.append(lo + sc * math.log(ratio))
    ci = tuple(float(v) for v in np.quantile(boot, [(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2])) if boot else None
    return {**out, "value": float(loc + scale * math.log(ratio)), "ci": ci, "location": float(loc),
            "scale": float(scale)}


def _pot_level(exc, u, rate, duration):
    """The most probable largest exceedance over ``duration`` s of a GPD fitted to the
    exceedances exc over u at ``rate`` per s: the level exceeded once on average."""
    from scipy import stats
    c, _, scale = stats.genpareto.fit(exc, floc=0.0)
    n = rate * duration
    return float(u + stats.genpareto.isf(1.0 / max(n, 1.0), c, 0.0, scale)), c, scale


def _pot(kept, span, ratio, out, maxima):
    thresholds = [k["threshold"] for k in kept if k.get("threshold") is not None]
    if not thresholds or not span:
        return {**out, "value": float(maxima.mean()), "method": "mean_of_maxima", "note": "no cluster peaks kept"}
    u = max(thresholds)
    peaks = np.concatenate([np.asarray(k["peaks"], float) for k in kept])
    exc = peaks[peaks > u] - u
    if exc.size < MIN_EXCEEDANCES:
        return {**out, "value": float(maxima.mean()), "method": "mean_of_maxima",
                "note": f"{exc.size} exceedances, fewer than the {MIN_EXCEEDANCES} a GPD fit needs"}
    rate = exc.size / span
    duration = ratio * span / max(len(maxima), 1)        # one seed's window, scaled
    value, c, scale = _pot_level(exc, u, rate, duration)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    boot = [_pot_level(rng.choice(exc, exc.size), u, rate, duration)[0] for _ in range(BOOTSTRAP_POT)]
    ci = tuple(float(v) for v in np.quantile(boot, [(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2]))
    return {**out, "value": value, "ci": ci, "threshold": u, "exceedances": int(exc.size), "shape": float(c),
            "scale": float(scale)}
