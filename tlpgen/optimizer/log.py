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
    variables and bounds, objective, constraints, and with a sea its every field but the seed (which
    the spectral answer does not read) and the frequency grid (the start's); not its check."""
    import dataclasses
    from ..sweeps.spec import platform_record
    sea = spec.get("sea")
    what = dict(platform=platform_record(spec["platform"]), hydro=spec["options"].hydro_model, fields=spec["fields"],
                bounds=spec["bounds"], objective=spec["objective"], constraints=spec["constraints"],
                sea=None if sea is None else [type(sea).__name__, {k: v for k, v in dataclasses.asdict(sea).items()
                                                                   if k != "seed"}],
                grid=None if spec.get("omegas") is None else [float(w) for w in spec["omegas"]])
    return hashlib.sha256(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()[:16]


class Log:
    """The log of ``spec`` in ``folder``, begun afresh with the iterations ``rows`` (a resumed
    run's, kept); :meth:`write` adds one."""

    def __init__(self, folder, spec: dict, rows=()):
        from ..files import check_target
        self.path = check_target(Path(folder) / LOG)     # a folder, a FIFO or a device there refused
        if self.path.is_symlink():       # a new file, not what a link there points to
            self.path.unlink()
        with open(self.path, "w") as fh:
            fh.write(json.dumps({"optimisation": identity(spec), "name": spec["name"], "fields": spec["fields"]}) + "\n")
            for row in rows:
                fh.write(json.dumps(row) + "\n")

    def write(self, row: dict) -> None:
        with open(self.path, "a") as fh:
            fh.write(json.dumps(row) + "\n")


def _json(line: str):
    """A line's JSON value, or ValueError (a number past Python's digits or nesting too deep included)."""
    try:
        return json.loads(line)
    except (RecursionError, OverflowError) as exc:
        raise ValueError(str(exc)) from None


def _finite(v) -> bool:
    import math
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _row(line: str, index: int, spec: dict):
    """A logged iteration checked (its number, the design within the bounds, finite numbers: no
    strings, booleans or infinities), or None."""
    try:
        row = _json(line)
        x = row["x"]
        ok = (isinstance(row, dict) and set(row) == {"iteration", "objective", "worst_margin", "x"}
              and type(row["iteration"]) is int and row["iteration"] == index
              and isinstance(x, list) and len(x) == len(spec["fields"])
              and all(_finite(v) and lo - 1e-9 * (hi - lo) <= v <= hi + 1e-9 * (hi - lo)   # SLSQP's rounding
                      for v, (lo, hi) in zip(x, spec["bounds"]))
              and _finite(row["objective"]) and _finite(row["worst_margin"]))
    except (ValueError, KeyError, TypeError):
        return None
    return row if ok else None


def read(folder, spec: dict) -> list:
    """The iterations logged in ``folder`` by this optimisation (:func:`identity`), in order; a
    last line cut short (the run killed while writing it) is left out. One line of InputError
    when there is no log, or it is another optimisation's."""
    from ..files import read_text
    path = Path(folder) / LOG
    if not path.exists() and not path.is_symlink():
        raise InputError(f"--resume: {path} does not exist: no optimisation ran into {folder} (run without --resume)")
    if path.is_symlink() or not path.is_file():
        raise InputError(f"--resume: {path} is not a file tlpgen wrote (a folder, a link or a device): run without "
                         "--resume")
    lines = [line for line in read_text(path, "optimisation log", LOG_LIMIT).splitlines() if line.strip()]
    try:
        head = _json(lines[0]) if lines else None
    except ValueError:
        head = None
    if not isinstance(head, dict) or "optimisation" not in head:
        raise InputError(f"--resume: {path} is not an optimisation log tlpgen wrote: run without --resume")
    if head["optimisation"] != identity(spec):
        raise InputError(f"--resume: {path} is the log of another optimisation (the file's platform, variables, "
                         "bounds, objective, constraints or sea changed since, or with a sea the start, whose frequency grid it "
                         "keeps): run without --resume")
    rows = []
    for i, line in enumerate(lines[1:]):
        row = _row(line, i, spec)
        if row is None:
            try:
                _json(line)
            except ValueError:
                if i == len(lines) - 2:              # the last line, cut short as the run stopped
                    break
            raise InputError(f"--resume: {path} line {i + 2} is not an iteration tlpgen wrote: run without --resume")
        rows.append(row)
    if not rows:
        raise InputError(f"--resume: {path} holds no iteration yet: run without --resume")
    return rows
