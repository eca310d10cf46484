"""Data shipped with tlpgen: the presets' hull coefficients (hydro/, made by ``make hydro``)."""
