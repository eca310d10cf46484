"""WAMIT's numeric output files as OpenFAST's HydroDyn reads them (its WAMIT.f90 and its input
files' documentation), so that a user brings the coefficients OpenFAST uses, and tlpgen's can go
to OpenFAST:

- ``.1``: PER I J Abar [Bbar], A = rho L^k Abar, B = rho omega L^k Bbar, k = 3, 4, 5 for two, one
  or no translational modes; PER < 0 is omega = 0 (infinite period), PER = 0 is omega = infinity
  (zero period), both needed (HydroDyn stops without them);
- ``.3``: PER BETA I Mod Pha Re Im, X = rho g L^m (Re + i Im), m = 2 (forces), 3 (moments), the
  force Re(X e^(+i omega t)) against the incident wave's elevation at the origin (WAMIT's time
  convention: the conjugate of tlpgen's, tlpgen.hydro.coefficients);
- ``.hst``: I J Cbar, C = rho g L^k Cbar, k = 2, 3, 4.

Modes 1 surge, 3 heave, 5 pitch are read (the others are not the model's); the coefficients are
about WAMIT's origin, which must be the still-water point on the column's axis (HydroDyn's
PtfmRefzt = 0, its NBodyMod 1 default). L is WAMIT's ULEN (``hydro.wamit_ulen``).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .radiation import MIN_FREQUENCIES

MODES = (1, 3, 5)          # WAMIT's surge, heave, pitch
SAME_OMEGA = 1e-4          # relative: a .3 frequency must match a .1 one this closely
PERIODS = (0.05, 1e4)      # s: the periods a finite row may have (assumption: a wave's from 0.05 s to 3 hours)
MAX_VALUE = 1e12           # a nondimensional coefficient's largest magnitude (a model's are of order 1 to 1e4)


def _k(i, j, base=3):
    """The length exponent of a coefficient of modes i, j: ``base`` (3 for A and B, 2 for C) plus
    one for each rotational mode (4, 5, 6) among them."""
    return base + (i >= 4) + (j >= 4)


def _rows(path, what, width):
    from ..files import read_text
    rows = []
    for n, line in enumerate(read_text(path, what).splitlines(), 1):
        parts = line.replace("D", "E").replace("d", "e").split()
        if not parts:
            continue
        try:
            values = [float(v) for v in parts]
        except ValueError:
            raise InputError(f"{what} {path}, line {n}: expected numbers (PER I J ...)") from None
        if len(values) < width or not all(math.isfinite(v) for v in values):
            raise InputError(f"{what} {path}, line {n}: expected at least {width} finite numbers")
        if any(abs(v) > MAX_VALUE for v in values):
            raise InputError(f"{what} {path}, line {n}: a value past {MAX_VALUE:g}, no coefficient's (nondimensional: "
                             "of order 1 to 1e4)")
        rows.append(values)
    if not rows:
        raise InputError(f"{what} {path}: has no rows")
    return rows


def read(root, rho: float, g: float, ulen: float = 1.0):
    """The coefficients of WAMIT files ``root``.1, .3, .hst (tlpgen.hydro.HydroCoefficients about
    WAMIT's origin), or one message naming the file and what is wrong: missing limits, a .3 of
    other frequencies than the .1's, no heading 0, missing modes."""
    from .coefficients import HydroCoefficients
    root = str(root)
    idx = {m: a for a, m in enumerate(MODES)}
    finite, limits = {}, {"zero": {}, "inf": {}}
    for per, i, j, *ab in _rows(root + ".1", "WAMIT .1 file", 4):
        i, j = int(i), int(j)
        if i not in idx or j not in idx:
            continue
        scale = rho * ulen ** _k(i, j)
        if per <= 0:
            limits["zero" if per < 0 else "inf"][(i, j)] = ab[0] * scale
        elif not PERIODS[0] <= per <= PERIODS[1]:
            raise InputError(f"WAMIT .1 file {root}.1: period {per:g} s: a finite period must be from {PERIODS[0]:g} to "
                             f"{PERIODS[1]:g} s (PER < 0 is omega = 0, PER = 0 omega = infinity)")
        else:
            if len(ab) < 2:
                raise InputError(f"WAMIT .1 file {root}.1: period {per:g} s has no damping column")
            w = 2 * math.pi / per
            finite.setdefault(w, {})[(i, j)] = (ab[0] * scale, ab[1] * scale * w)
    for name, lim in limits.items():
        if (1, 1) not in lim or (5, 5) not in lim:
            raise InputError(f"WAMIT .1 file {root}.1: no {'zero' if name == 'zero' else 'infinite'}-frequency rows "
                             f"(PER {'< 0' if name == 'zero' else '= 0'}), which HydroDyn and tlpgen need")
    omegas = np.array(sorted(finite))
    if len(omegas) < MIN_FREQUENCIES:
        raise InputError(f"WAMIT .1 file {root}.1: {len(omegas)} finite periods of surge, heave or pitch; the radiation "
                         f"memory's fit needs {MIN_FREQUENCIES} or more")
    A, B = np.zeros((len(omegas), 3, 3)), np.zeros((len(omegas), 3, 3))
    for n, w in enumerate(omegas):
        for (i, j), (a, b) in finite[w].items():
            A[n, idx[i], idx[j]], B[n, idx[i], idx[j]] = a, b
        if not {(1, 1), (3, 3), (5, 5)} <= set(finite[w]):
            raise InputError(f"WAMIT .1 file {root}.1: period {2 * math.pi / w:.6g} s lacks surge, heave or pitch")
    lim = {name: np.zeros((3, 3)) for name in limits}
    for name, d in limits.items():
        for (i, j), a in d.items():
            lim[name][idx[i], idx[j]] = a
    X = np.full((len(omegas), 3), np.nan, complex)
    for per, beta, i, _mod, _pha, re, im, *_ in _rows(root + ".3", "WAMIT .3 file", 7):
        i = int(i)
        if i not in idx or abs(beta) > 1e-6 or per <= 0:
            continue
        w = 2 * math.pi / per
        n = int(np.argmin(np.abs(omegas - w)))
        if abs(omegas[n] / w - 1) > SAME_OMEGA:
            raise InputError(f"WAMIT .3 file {root}.3: period {per:.6g} s is not one of the .1 file's")
        X[n, idx[i]] = np.conj(complex(re, im)) * rho * g * ulen ** (2 + (i >= 4))
    if np.isnan(X).any():
        n = int(np.argwhere(np.isnan(X))[0][0])
        raise InputError(f"WAMIT .3 file {root}.3: no heading-0 excitation of surge, heave and pitch at period "
                         f"{2 * math.pi / omegas[n]:.6g} s (the model's waves run along its surge axis)")
    C = np.zeros((3, 3))
    for i, j, c, *_ in _rows(root + ".hst", "WAMIT .hst file", 3):
        i, j = int(i), int(j)
        if i in idx and j in idx:
            C[idx[i], idx[j]] = c * rho * g * ulen ** _k(i, j, 2)
    return HydroCoefficients(omega=omegas, A=A, B=B, X=X, A_inf=lim["inf"], A_0=lim["zero"], C=C, z_ref=0.0,
                             source=f"WAMIT files {Path(root).name}.1, .3, .hst (ULEN {ulen:g})",
                             info=dict(files=[root + e for e in (".1", ".3", ".hst")], ulen=ulen))


def write(coefficients, root, rho: float, g: float, ulen: float = 1.0):
    """``root``.1, .3, .hst of coefficients (moved to WAMIT's origin, z = 0, first), the limits
    first as HydroDyn expects; returns the three paths."""
    from ..files import atomic_write
    c = coefficients.about(0.0)
    lines = []
    for per, M in ((-1.0, c.A_0), (0.0, c.A_inf)):
        lines += [f"{per:14.6E} {i:5d} {j:5d} {M[a, b] / (rho * ulen ** _k(i, j)):14.6E}\n"
                  for a, i in enumerate(MODES) for b, j in enumerate(MODES)]
    for n, w in enumerate(c.omega):
        lines += [f"{2 * math.pi / w:14.6E} {i:5d} {j:5d} {c.A[n, a, b] / (rho * ulen ** _k(i, j)):14.6E} "
                  f"{c.B[n, a, b] / (rho * ulen ** _k(i, j) * w):14.6E}\n"
                  for a, i in enumerate(MODES) for b, j in enumerate(MODES)]
    three = []
    for n, w in enumerate(c.omega):
        for a, i in enumerate(MODES):
            x = np.conj(c.X[n, a]) / (rho * g * ulen ** (2 + (i >= 4)))
            three.append(f"{2 * math.pi / w:14.6E} {0.0:10.4f} {i:5d} {abs(x):14.6E} {math.degrees(np.angle(x)):12.4f} "
                         f"{x.real:14.6E} {x.imag:14.6E}\n")
    hst = [f"{i:5d} {j:5d} {c.C[a, b] / (rho * g * ulen ** _k(i, j, 2)):14.6E}\n"
           for a, i in enumerate(MODES) for b, j in enumerate(MODES)]
    root = str(root)
    return [atomic_write(Path(root + ext), "".join(text).encode()) for ext, text in
            ((".1", lines), (".3", three), (".hst", hst))]
