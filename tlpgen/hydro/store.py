"""Where a platform's potential-flow coefficients come from, in this order: its WAMIT files
(``hydro.wamit`` in the platform file: OpenFAST users bring their own), the coefficients shipped
with tlpgen for the presets' hulls (tlpgen/data/hydro, made by ``make hydro``), the cache of
hulls solved before (``$TLPGEN_CACHE/hydro``), or a Capytaine solve, cached. Each is checked
against the platform (tlpgen.hydro.coefficients.HydroCoefficients.check) and moved to its G.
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
    return SHIPPED / f"{hull_key(platform, mesh)}.npz"


def coefficients(platform, mesh: str = "default", progress: bool = False) -> HydroCoefficients:
    """The platform's hull coefficients about its G (tlpgen.hydro.HydroCoefficients), from the
    first source that has them (this module's docstring), solved with Capytaine if none has."""
    wamit = platform.hydro.wamit
    key = ("wamit", wamit, platform.hydro.wamit_ulen) if wamit else ("hull", hull_key(platform, mesh))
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
    for path in (shipped_path(platform, mesh), cache_path(platform, mesh)):
        if path.exists():
            return HydroCoefficients.load(path)
    from .bem import solve
    coefficients = solve(platform, mesh, progress=progress)
    coefficients.save(cache_path(platform, mesh))
    return coefficients
