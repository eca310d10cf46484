"""Code generation (placeholder until the generated-C issue): the manifest only."""
from __future__ import annotations

from . import model as m


def generate(digest, written):
    return {"source_hash": digest, "parameters": [{"name": n, "unit": u, "meaning": d} for n, u, d in m.PARAMETERS]}
