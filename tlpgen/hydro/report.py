"""`tlpgen hydro`: a hull's potential-flow coefficients at the platform's natural frequencies
(layer C with potential flow), beside the strip theories' (Morison with C_m, MacCamy-Fuchs),
the radiation memory's fit, and with --out a plot against omega and the WAMIT files."""
from __future__ import annotations

import numpy as np

from . import radiation

NOISE = 1e-3    # a BEM excitation below this share of its largest is its numerical noise (heave at high omega)


def report(platform, coefficients, out=None):
    """(lines to print, files written into ``out``)."""
    from ..linear import linearize, natural_modes
    from ..options import ModelOptions
    from ..rao import excitations
    potential = ModelOptions(layer="C", hydro="potential")
    lin = linearize(platform, options=potential)
    modes = natural_modes(lin, coefficients)
    fit = radiation.fitted(coefficients)
    info = coefficients.info
    lines = [f"{platform.name}: {coefficients.source}, about G (z = {coefficients.z_ref:.3f} m), "
             f"{len(coefficients.omega)} frequencies {coefficients.band[0]:g} to {coefficients.band[1]:g} rad/s"]
    if "convergence" in info:
        c = info["convergence"]
        lines.append(f"mesh convergence: the largest change from half the mesh is {100 * c['largest_change']:.2g} % "
                     f"({c['entry']}, at {', '.join(f'{w:.3g}' for w in c['omegas'])} rad/s); the solve took "
                     f"{info.get('seconds', 0):.0f} s when it was made (shipped or cached sets are loaded, not solved "
                     f"again); {info.get('solver', '')}")
    above = [m for m in modes if m["omega"] > coefficients.band[1]]
    for m in above:
        lines.append(f"note: the {m['name']} mode ({m['omega']:.3g} rad/s) is above the band: there the hull has "
                     "its A_inf and no radiation damping or excitation")
    at = [m["omega"] for m in modes]      # the strips' excitation against the BEM hull's with the spokes' strips
    strip = {h: excitations(platform, at, options=ModelOptions(layer="C", hydro=h)) for h in ("morison", "mcf")}
    total = excitations(platform, at, options=potential)
    lines.append(f"{'mode':7}{'period s':>10}{'A_ii(w)':>12}{'B_ii(w)':>12}{'rad. zeta':>10}{'|X_i|':>12}"
                 f"{'Morison/BEM':>13}{'MCF/BEM':>9}")
    for k, m in enumerate(modes):
        i = ("surge", "heave", "pitch").index(m["name"])
        A, B, X = (v[0] for v in coefficients.at([m["omega"]]))
        Xi, Ti = abs(X[i]), abs(total[k][i])
        ratio = lambda h: f"{abs(strip[h][k][i]) / Ti:.3g}" if Xi > NOISE * np.abs(coefficients.X[:, i]).max() else "-"
        lines.append(f"{m['name']:7}{m['period_s']:10.3f}{A[i, i]:12.4g}{B[i, i]:12.4g}"
                     f"{100 * m['radiation_damping_ratio']:9.2f}%{Xi:12.4g}{ratio('morison'):>13}{ratio('mcf'):>9}")
    lines.append("units: A kg (pitch kg m^2), B N s/m (pitch N m s), X per m of wave amplitude N/m (pitch N m/m); "
                 "Morison/BEM and MCF/BEM: the strip theories' excitation over the BEM hull's (the spokes' strips "
                 "in both) at the mode's frequency; -: the BEM's |X| there is below its noise")
    lines.append(fit.describe())
    files = []
    if out is not None:
        from ..files import safe_name
        from .wamit import write
        stem = out / f"hydro_{safe_name(platform.name)}"
        s = platform.site
        files += write(coefficients, stem, s.rho_water, s.g)
        files.append(plot(coefficients, fit, strip_curves(platform, coefficients), f"{stem}.png", platform.name))
    return lines, files


def strip_curves(platform, coefficients):
    """The strip theories' excitation on the coefficients' frequencies (n x 3 each)."""
    from ..options import ModelOptions
    from ..rao import excitations
    return {h: excitations(platform, coefficients.omega, options=ModelOptions(layer="C", hydro=h))
            for h in ("morison", "mcf")}


def plot(coefficients, fit, strips, path, title):
    """PNG: A, B and |X| of surge and pitch against omega, the radiation fit's A and B, the strip
    theories' |X|."""
    from ..files import figure, save_figure
    w = coefficients.omega
    K = fit.K(w)
    fig, axes = figure(3, 2, figsize=(10, 9), sharex=True)
    for col, (i, name, unit_a, unit_b, unit_x) in enumerate(((0, "surge", "kg", "N s/m", "N/m"),
                                                              (2, "pitch", "kg m^2", "N m s", "N m/m"))):
        a, b, x = axes[0, col], axes[1, col], axes[2, col]
        a.plot(w, coefficients.A[:, i, i], "k-", label="BEM")
        a.plot(w, coefficients.A_inf[i, i] + K[:, i, i].imag / w, "r--", label="radiation fit")
        a.axhline(coefficients.A_inf[i, i], color="grey", ls=":", label="A_inf")
        b.plot(w, coefficients.B[:, i, i], "k-", label="BEM")
        b.plot(w, K[:, i, i].real, "r--", label="radiation fit")
        x.plot(w, np.abs(coefficients.X[:, i]), "k-", label="BEM")
        for h, style in (("morison", "b:"), ("mcf", "g-.")):
            x.plot(w, np.abs(strips[h][:, i]), style, label={"morison": "Morison (C_m)", "mcf": "MacCamy-Fuchs"}[h])
        a.set_ylabel(f"A {name} ({unit_a})")
        b.set_ylabel(f"B {name} ({unit_b})")
        x.set_ylabel(f"|X| {name} ({unit_x})")
        x.set_xlabel("omega (rad/s)")
        for ax in (a, b, x):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle(f"{title}: {coefficients.source}", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)
