"""``make hydro`` (``python -m tlpgen.hydro.presets``): the presets' hull coefficients, solved by
Capytaine at each hull's mesh (tlpgen.compiled.mesh_for: the default, the fine one for models 2 and 3)
and shipped in tlpgen/data/hydro (named by their hull's key,
tlpgen.hydro.coefficients.hull_key), so that potential-flow runs of the presets need no solve.
A BEM solve is not reproducible to the last digit across machines (its threads' rounding), so
these files are data, checked by the tests against a fresh solve within the mesh's convergence,
not by a hash of their bytes."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..params import Platform, _PRESETS
from .bem import solve
from ..compiled import mesh_for
from .store import SHIPPED, shipped_path

QUICK = (0.5, 1.0, 1.5, 2.0)     # rad/s: --quick's frequencies (a check that the target runs, not data to ship)


def main(names=None, into=None, quick=False):
    """Solve the presets' hulls (``names``, default all) into ``into`` (default tlpgen/data/hydro;
    with ``quick``, which is a check and not data, out/hydro-quick)."""
    into = Path(into) if into else Path("out/hydro-quick") if quick else SHIPPED
    into.mkdir(parents=True, exist_ok=True)
    done = {}
    for name in names or list(_PRESETS):
        platform = Platform.preset(name)
        mesh = mesh_for(platform)
        path = into / shipped_path(platform, mesh).name
        if path in done:
            print(f"{name}: the hull of {done[path]} ({path.name})")
            continue
        c = solve(platform, mesh, omegas=QUICK if quick else None, progress=True)
        c.save(path)
        done[path] = name
        conv = c.info["convergence"]
        print(f"{name}: {path.name}: {c.source}, {c.info['seconds']:.0f} s, largest change from half the mesh "
              f"{100 * conv['largest_change']:.2g} % ({conv['entry']})", flush=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(prog="python -m tlpgen.hydro.presets", description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="*", help="presets (default all)")
    ap.add_argument("--into", default=None, help="folder (default tlpgen/data/hydro, the shipped one; with --quick "
                                                 "out/hydro-quick)")
    ap.add_argument("--quick", action="store_true", help=f"only {len(QUICK)} frequencies (a check, not data)")
    a = ap.parse_args()
    main(a.names or None, a.into, a.quick)
