"""The optimum judged in the time domain: the optimisation's check sweep (a sweep file, its
cases, run settings and criteria) run on the optimum's design and judged by `design-check`
(tlpgen.verdict), into ``OUT/check``."""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError


def optimum_values(spec: dict, x) -> dict:
    """The optimum's design, each value to 6 significant digits (what the report shows, and the
    check runs)."""
    return {f: float(f"{v:.6g}") for f, v in zip(spec["fields"], x)}


def _same_platform(given, spec: dict, base: Path) -> bool:
    """Whether a check sweep's platform names the optimisation's: its preset name, its name, or
    its file (relative to the check sweep's folder)."""
    from ..resolve import is_platform_file
    given = str(given)
    if is_platform_file(given):
        path = Path(given) if Path(given).is_absolute() else base / given
        return str(path.resolve()) == spec["platform_spec"]
    return given in (spec["platform_spec"], spec["platform"].name)


def check_sweep(spec: dict, x) -> dict:
    """The check sweep (tlpgen.sweeps.parse's) for the design x: the file's own platforms, if it
    names any, must be the optimisation's (which replaces them), its layer C, and it must have no
    design section (the optimum's values are its design list of one)."""
    from ..sweeps import parse
    from ..yamlio import load_file
    path = Path(spec["check"])
    data = load_file(path, "sweep file")
    if not isinstance(data, dict):
        raise InputError(f"{path}: must be a mapping (a sweep file)")
    if data.get("design") is not None:
        raise InputError(f"{path}: the check sweep's design is the optimum's: leave its design section out")
    own = data.get("platforms")
    if own is not None and not (isinstance(own, list) and len(own) == 1 and _same_platform(own[0], spec, path.parent)):
        raise InputError(f"{path}: platforms = {own!r}: the check sweep runs the optimisation's platform "
                         f"({spec['platform'].name}); name it or leave platforms out")
    data = {**data, "platforms": [spec["platform_spec"]], "design": {"list": [optimum_values(spec, x)]}}
    sweep = parse(data, source=str(path), base=path.parent)
    if sweep["options"].layer != "C":
        raise InputError(f"{path}: run.layer = {sweep['options'].layer}: the check judges layer C (the optimisation's "
                         "model; give layer: C)")
    return sweep


def check_optimum(spec: dict, x, out: Path, workers: int | None = None, progress: bool = True) -> tuple:
    """(the verdict, the files it wrote) of the check sweep (:func:`check_sweep`) on the design x,
    run and judged into ``out/check``."""
    from ..sweeps import run_sweep
    from ..verdict import check, report
    sweep = check_sweep(spec, x)
    folder = Path(out) / "check"
    run_sweep(sweep, folder, workers=workers, force=True, progress=progress)   # the folder is the optimisation's own
    verdict = check.check(folder)
    return verdict, report.write(verdict, folder)
