"""The optimisation's log, optimize_log.jsonl in its folder: a header naming the optimisation
(a hash of what its file defines) and one line per iteration (the design x in the variables'
units, the objective, the worst margin as a share of its limit), each written as its iteration
ends, so that an interrupted optimisation resumes from its last iterate (`tlpgen optimize FILE
--resume`; SLSQP starts afresh there, its curvature estimate is not kept)."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..errors import InputError

LOG = "optimize_log.jsonl"
LOG_LIMIT = 64 * 2 ** 20      # bytes: far above what an optimisation writes


def identity(spec: dict) -> str:
    """What the optimisation is, hashed: its platform (the record a sweep keys on), hydrodynamics,
    variables and bounds, objective, constraints and sea; not its start or its check."""
    from ..sweeps.spec import platform_record
    what = dict(platform=platform_record(spec["platform"]), hydro=spec["options"].hydro_model, fields=spec["fields"],
                bounds=spec["bounds"], objective=spec["objective"], constraints=spec["constraints"],
                sea=spec["sea"].describe() if spec.get("sea") is not None else None)
    return hashlib.sha256(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()[:16]


class Log:
    """The log of ``spec`` in ``folder``, begun afresh with the iterations ``rows`` (a resumed
    run's, kept); :meth:`write` adds one."""

    def __init__(self, folder, spec: dict, rows=()):
        self.path = Path(folder) / LOG
        with open(self.path, "w") as fh:
            fh.write(json.dumps({"optimisation": identity(spec), "name": spec["name"], "fields": spec["fields"]}) + "\n")
            for row in rows:
                fh.write(json.dumps(row) + "\n")

    def write(self, row: dict) -> None:
        with open(self.path, "a") as fh:
            fh.write(json.dumps(row) + "\n")


def read(folder, spec: dict) -> list:
    """The iterations logged in ``folder`` by this optimisation (:func:`identity`), in order; a
    last line cut short (the run killed while writing it) is left out. One line of InputError
    when there is no log, or it is another optimisation's."""
    from ..files import read_text
    path = Path(folder) / LOG
    if not path.is_file():
        raise InputError(f"--resume: {path} does not exist: no optimisation ran into {folder} (run without --resume)")
    lines = read_text(path, "optimisation log", LOG_LIMIT).splitlines()
    try:
        head = json.loads(lines[0]) if lines else None
    except ValueError:
        head = None
    if not isinstance(head, dict) or head.get("optimisation") != identity(spec):
        raise InputError(f"--resume: {path} is the log of another optimisation (the file's platform, variables, "
                         "bounds, objective, constraints or sea changed since): run without --resume")
    rows = []
    for i, line in enumerate(lines[1:], 2):
        try:
            row = json.loads(line)
            x = [float(v) for v in row["x"]]
            # within the bounds (SLSQP's steps may leave them by rounding: 1e-9 of the box)
            ok = len(x) == len(spec["fields"]) and all(lo - 1e-9 * (hi - lo) <= v <= hi + 1e-9 * (hi - lo)
                                                       for v, (lo, hi) in zip(x, spec["bounds"]))
        except (ValueError, KeyError, TypeError):
            ok = False
        if not ok:
            if i == len(lines):                  # cut short as the run stopped
                break
            raise InputError(f"--resume: {path} line {i} is not one tlpgen wrote: run without --resume")
        rows.append(row)
    if not rows:
        raise InputError(f"--resume: {path} holds no iteration yet: run without --resume")
    return rows
