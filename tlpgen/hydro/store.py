"""Where a platform's potential-flow coefficients come from, in this order: its WAMIT files
(``hydro.wamit`` in the platform file: OpenFAST users bring their own), the coefficients shipped
with tlpgen for the presets' hulls (tlpgen/data/hydro, made by ``make hydro``), the cache of
hulls solved before (``$TLPGEN_CACHE/hydro``), or a Capytaine solve, cached (announced on
stderr: it takes a minute or more). Each is checked against the platform
(tlpgen.hydro.coefficients.HydroCoefficients.check) and moved to its G. A hull's mesh is the
default one unless the default does not resolve its pitch resonance (tlpgen.compiled.mesh_for).
A cached file that cannot be read (a truncated or foreign file) is solved again, not trusted.
"""
from __future__ import annotations

import threading
from pathlib import Path

from .coefficients import HydroCoefficients, hull_key

SHIPPED = Path(__file__).resolve().parent.parent / "data" / "hydro"
_memo, _lock = {}, threading.Lock()


def cache_path(platform, mesh: str = "default") -> Path:
    """The cache file of a hull's coefficients (solved by this machine)."""
    from ..build import cache_dir
    return cache_dir() / "hydro" / f"{hull_key(platform, mesh)}.npz"


def shipped_path(platform, mesh: str = "default") -> Path:
    """The shipped file of a preset hull's coefficients at a mesh (tlpgen/data/hydro; the one its
    runs use: tlpgen.compiled.mesh_for)."""
    return SHIPPED / f"{hull_key(platform, mesh)}.npz"


def coefficients(platform, mesh: str = "default", progress: bool = False) -> HydroCoefficients:
    """The platform's hull coefficients about its G (tlpgen.hydro.HydroCoefficients), from the
    first source that has them (this module's docstring), solved with Capytaine at ``mesh`` if
    none has (runs ask for tlpgen.compiled.mesh_for's; WAMIT files have no mesh)."""
    wamit = platform.hydro.wamit
    mesh = "default" if wamit else mesh
    s = platform.site
    key = ("wamit", wamit, platform.hydro.wamit_ulen, s.rho_water, s.g) if wamit else ("hull", hull_key(platform, mesh))
    with _lock:
        raw = _memo.get(key)
    if raw is None:
        raw = _find(platform, mesh, progress)
        with _lock:
            _memo[key] = raw
    raw.check(platform)
    return raw.about(platform.derived.z_G)


def _find(platform, mesh, progress):
    if platform.hydro.wamit:
        from .wamit import read
        s = platform.site
        return read(platform.hydro.wamit, s.rho_water, s.g, platform.hydro.wamit_ulen)
    import sys
    from ..errors import InputError
    shipped, cached = shipped_path(platform, mesh), cache_path(platform, mesh)
    if shipped.exists():
        return HydroCoefficients.load(shipped)
    if cached.exists() or cached.is_symlink():
        try:
            return HydroCoefficients.load(cached)
        except InputError as exc:         # truncated or foreign: solved again, never trusted
            print(f"tlpgen: warning: {exc}; solving the hull again", file=sys.stderr, flush=True)
    from .bem import solve
    if not progress:
        print(f"tlpgen: {platform.name}'s hull has no potential-flow coefficients yet: solving it with Capytaine "
              f"({mesh} mesh, a minute or more, once; then cached in {cached.parent})", file=sys.stderr, flush=True)
    return save_cached(platform, mesh, solve(platform, mesh, progress=progress))


def save_cached(platform, mesh: str, coefficients: HydroCoefficients) -> HydroCoefficients:
    """A hull's solved coefficients written into the cache (its folder made), returned."""
    path = cache_path(platform, mesh)
    path.parent.mkdir(parents=True, exist_ok=True)
    coefficients.save(path)
    return coefficients
