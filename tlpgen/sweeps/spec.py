"""A sweep file (YAML), read and checked before any run: its platforms and sea files read, its run
settings resolved (tlpgen.options, every key of theirs allowed), its cases expanded from a
Cartesian ``grid`` and an explicit ``list``, and each case's id (:func:`case_key`)::

    platforms: [model1]                 # presets or platform YAML files (relative to the sweep file)
    run: {duration: 300, dt: 0.1}       # any run setting or model option (tlpgen.options), by name
    grid:                               # every combination of these lists
      sea: [{WaveMod: 2, WaveHs: 2.0, WaveTp: 8.0}, {WaveMod: 1, WaveHs: 6.6, WaveTp: 9.5}]
      wind_speed: [0.0, 11.4]
      heading: [0.0, 45.0]
      seed: [1, 2]
    list:                               # and these cases (any of the case keys)
      - {sea: {WaveMod: 1, WaveHs: 3.3, WaveTp: 9.5}, wind_speed: 23.0}
    dlc: {metocean: table.yaml, cases: [{dlc: "1.2", seeds: 2}]}   # and IEC DLCs (tlpgen.sweeps.dlc)
    design: {grid: {pretension: [3.0e6, 3.5e6]}}                  # each case on each design (tlpgen.sweeps.design)
    criteria: {tendon_strength: {mbl: 1.5e7}}                     # the verdict's (tlpgen.verdict.criteria)
    outputs: [summary, timeseries]      # the table always; timeseries: an OpenFAST .out per case

A case's keys: ``platform`` (when the sweep has several), ``sea`` (SeaState's names: WaveMod,
WaveHs, WaveTp, ...; tlpgen.sea.from_hydrodyn), ``wind_speed`` (m/s), ``turbulence_intensity``,
``roughness`` (m), ``heading`` (deg; WaveDir in a sea is the same), ``seed`` (the turbulence's and,
unless the sea gives WaveSeed, the waves'), ``window`` (s of statistics after the ramp: the case's
duration is then the statistics start plus the window; DLC cases have one).

Each case's id is a hash of everything its numbers depend on: the resolved platform (every field,
not its name or path, after its design values), the design values, the case's inputs and the contents of any file they name, every run
setting and model option with its default filled in, and the generated model and driver
(tlpgen.build.model_identity).
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from pathlib import Path

from ..errors import InputError, check_number, check_seed
from ..files import check_name

TOP_KEYS = {"name", "platforms", "run", "grid", "list", "dlc", "design", "criteria", "outputs"}
CASE_KEYS = {"platform", "sea", "wind_speed", "turbulence_intensity", "roughness", "heading", "seed", "window"}
GENERATED_KEYS = {"dlc", "design"}     # what the dlc and design sections add to a case
OUTPUTS = {"summary", "timeseries"}
DEFAULT_DURATION = 600.0   # s, a case's run when the sweep file gives no duration
ROW_FORMAT = 4             # the row's columns (tlpgen.sweeps.runner.statistics): part of every case id, so that
                           # rows of an older tlpgen are run again, not mixed with new ones
MAX_CASES = 100_000        # cases a sweep may have (assumption: a day's work of 1-s cases on a few cores; split beyond)


def _fail(msg):
    raise InputError(msg)


def load(path) -> dict:
    """A sweep file, checked: every key known and every value of its type, before any run."""
    from ..yamlio import load_file
    data = load_file(path, "sweep file")          # checks that path is one first
    return parse(data, source=str(path), base=Path(path).parent)


def parse(data, source="sweep", base=Path(".")) -> dict:
    """A sweep definition (the YAML's mapping) checked and resolved: dict(name, platforms, run
    (the mapping), settings (RunSettings), options (ModelOptions), cases (in the sweep's order),
    records (each platform's fields by its spec), ids, outputs, hash (of the definition))."""
    from ..resolve import is_platform_file, settings_from_mapping
    if not isinstance(data, dict):
        _fail(f"{source}: must be a mapping with {', '.join(sorted(TOP_KEYS))}")
    for key in data:
        if key not in TOP_KEYS:
            _fail(f"{source}: unknown key {key!r}; allowed: {', '.join(sorted(TOP_KEYS))}")
    platforms = data.get("platforms", ["model1"])
    if isinstance(platforms, str):
        platforms = [platforms]
    if not isinstance(platforms, list) or not platforms or not all(isinstance(p, str) for p in platforms):
        _fail(f"{source}.platforms: must be a list of preset names or platform files")
    platforms = [str(base / p) if is_platform_file(p) and not Path(p).is_absolute() else p for p in platforms]
    run = data.get("run", {}) or {}
    settings, options = settings_from_mapping({"duration": DEFAULT_DURATION, **run} if isinstance(run, dict) else run,
                                              f"{source}.run")
    outputs = data.get("outputs", ["summary"])
    if isinstance(outputs, str):
        outputs = [outputs]
    if not isinstance(outputs, list) or any(not isinstance(o, str) or o not in OUTPUTS for o in outputs):
        _fail(f"{source}.outputs = {outputs!r}: must be a list of {', '.join(sorted(OUTPUTS))}")
    cases = []
    grid = data.get("grid")
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            _fail(f"{source}.grid: must be a mapping of case keys to non-empty lists")
        for key, values in grid.items():
            if key not in CASE_KEYS:
                _fail(f"{source}.grid: unknown key {key!r}; allowed: {', '.join(sorted(CASE_KEYS))}")
            if not isinstance(values, list) or not values:
                _fail(f"{source}.grid.{key}: must be a non-empty list")
        if len(platforms) > 1 and "platform" not in grid:      # every platform of the sweep, crossed with the rest
            grid = {"platform": list(platforms), **grid}
        keys = list(grid)
        count = math.prod(len(grid[k]) for k in keys)
        if count > MAX_CASES:
            _fail(f"{source}.grid: {' x '.join(str(len(grid[k])) for k in keys)} = {count:.3g} cases, more than the "
                  f"{MAX_CASES} a sweep may have: split it into several sweep files (each resumable), or thin the lists")
        cases += [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]
    listed = data.get("list")
    if listed is not None:
        if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
            _fail(f"{source}.list: must be a list of cases (mappings of case keys)")
        for i, c in enumerate(listed):
            for key in c:
                if key not in CASE_KEYS:
                    _fail(f"{source}.list case {i + 1}: unknown key {key!r}; allowed: {', '.join(sorted(CASE_KEYS))}")
            if len(platforms) > 1 and "platform" not in c:
                _fail(f"{source}.list case {i + 1}: the sweep has {len(platforms)} platforms; name this case's "
                      "(platform: ...)")
        cases += [dict(c) for c in listed]
    if data.get("dlc") is not None:
        from .dlc import expand
        generated = expand(data["dlc"], f"{source}.dlc", base)
        if len(platforms) > 1:
            generated = [{**c, "platform": p} for p in platforms for c in generated]
        cases += generated
    if not cases:
        _fail(f"{source}: no cases: give a grid, a list or a dlc section")
    from . import design as designs
    plan = designs.parse(data.get("design"), f"{source}.design")
    if plan != [{}]:
        cases = [{**c, "design": d} for d in plan for c in cases]
    from ..verdict.criteria import parse as parse_criteria
    criteria = parse_criteria(data.get("criteria"), f"{source}.criteria")
    if len(cases) > MAX_CASES:
        _fail(f"{source}: {len(cases)} cases, more than the {MAX_CASES} a sweep may have: split it into several files")
    resolved = [_check_case(case, f"{source} case {i + 1}", platforms, base) for i, case in enumerate(cases)]
    from ..resolve import platform
    given = {spec: platform_record(platform(spec)) for spec in dict.fromkeys([*platforms, *(c["platform"] for c in resolved)])}
    records, infeasible, built = {}, {}, {}
    for c in resolved:
        key = record_key(c)
        if key not in records and key not in infeasible:
            designed, why = designs.apply(given[c["platform"]], c.get("design") or {},
                                          f"platform {c['platform']}, design {designs.label(c.get('design') or {})}")
            if designed is None:
                infeasible[key] = why
            else:
                records[key], built[key] = platform_record(designed), designed
    run_key, model = {**dataclasses.asdict(settings), **dataclasses.asdict(options)}, model_identity()
    ids = []
    for i, c in enumerate(resolved):
        key = record_key(c)
        try:
            ids.append(key_id(infeasible_key(c, given[c["platform"]], run_key, model) if key in infeasible else
                              case_key(c, records[key], run_key, model, built[key])))
        except InputError as exc:     # the load case's ranges, named for the case
            raise InputError(f"{source} case {i + 1}: {exc}") from None
    first = {}
    for i, cid in enumerate(ids):
        if cid in first:
            _fail(f"{source}: case {i + 1} is the same case as case {first[cid] + 1} (the same platform, inputs and "
                  "run settings): remove one, or it would run twice and count twice")
        first[cid] = i
    name = check_name(data["name"], source) if data.get("name") is not None else Path(source).stem
    definition = json.dumps([name, resolved, run, sorted(outputs)], sort_keys=True, default=str)
    return dict(name=name, platforms=platforms, run=run, settings=settings, options=options, cases=resolved,
                outputs=outputs, records=records, infeasible=infeasible, criteria=criteria,
                criteria_section=data.get("criteria"), ids=ids,
                hash=hashlib.sha256(definition.encode()).hexdigest()[:16])


def record_key(case: dict) -> str:
    """The key of a case's platform record in a sweep's ``records``: its platform's spec, and its
    design values when it has some."""
    design = case.get("design")
    return case["platform"] if not design else f"{case['platform']} {json.dumps(design, sort_keys=True)}"


def infeasible_key(case: dict, record: dict, settings: dict, model: str) -> dict:
    """An infeasible design's case id: the platform as given, the design values and the case."""
    return {"infeasible": True, "platform": record, "design": case.get("design"),
            "case": json.loads(json.dumps({k: v for k, v in case.items() if k != "platform"}, default=str)),
            "run": settings, "model": model, "row_format": ROW_FORMAT}


def platform_record(platform) -> dict:
    """Every field of a platform as plain data (nested mappings), from which
    ``Platform.from_dict`` builds it again on any worker."""
    return dataclasses.asdict(platform)


def model_identity() -> str:
    """The generated model and the driver the cases run on (tlpgen.build.model_identity)."""
    from ..build import model_identity as identity
    return identity()


def case_key(case: dict, record: dict, settings: dict, model: str, platform=None) -> dict:
    """What a case's numbers depend on: its load case as the run resolves it (every field with
    its default filled in, numbers as numbers: 6 and 6.0, 0 and -0.0 are the same; the
    turbulence's seed, intensity and roughness only with wind), the platform by its fields (not
    its name or path), the contents of the files it names (a sea file, the hull's WAMIT files),
    every setting, and the model's identity."""
    from ..files import read_bytes
    files = {}
    path = (case.get("sea") or {}).get("WvKinFile")
    if path:
        files["WvKinFile"] = hashlib.sha256(read_bytes(path, "sea file")).hexdigest()
    wamit = (record.get("hydro") or {}).get("wamit")
    if wamit:
        for ext in (".1", ".3", ".hst"):
            files[f"wamit{ext}"] = hashlib.sha256(read_bytes(wamit + ext, f"WAMIT {ext} file")).hexdigest()
    _, load = build_case(case, record, platform)
    extra = {k: case[k] for k in ("window", "design", "dlc") if k in case}
    return {"case": _canonical(load), **json.loads(json.dumps(extra, default=float), parse_int=float), "platform": record,
            "files": files, "run": settings, "model": model, "row_format": ROW_FORMAT}


def _canonical(load) -> dict:
    """A load case as plain data for its id: every field that changes the run, floats for numbers."""
    out = {}
    for f in dataclasses.fields(load):
        value = getattr(load, f.name)
        if f.name == "number":
            continue
        if f.name == "sea":
            value = None if value is None else {"kind": type(value).__name__, **{
                k: v for k, v in dataclasses.asdict(value).items()}}
        out[f.name] = value
    if not load.wind_speed > 0:           # without wind the turbulence's inputs change nothing
        for name in ("seed", "turbulence_intensity", "roughness"):
            out.pop(name)
    return json.loads(json.dumps(out, default=list), parse_float=lambda v: float(v) + 0.0, parse_int=float)   # -0 is 0


def key_id(key: dict) -> str:
    """A case's id: the first 12 hex digits of the SHA-256 of its key as sorted JSON."""
    text = json.dumps(key, sort_keys=True, separators=(",", ":"), default=list)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _check_case(case, where, platforms, base):
    """One case's keys and values; the platform filled in (the first of the sweep's), files
    named relative to the sweep file."""
    from ..resolve import is_platform_file
    for key in case:
        if key not in CASE_KEYS | GENERATED_KEYS:
            _fail(f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(CASE_KEYS))}")
    out = dict(case)
    if "window" in out:
        out["window"] = check_number(f"{where}.window", out["window"], "from 60 s to 36000 s (10 h)",
                                     lambda v: 60 <= v <= 36000, "s")
    out.setdefault("platform", platforms[0])
    if out["platform"] not in platforms and not is_platform_file(out["platform"]):
        _fail(f"{where}.platform = {out['platform']!r}: must be one of the sweep's platforms ({', '.join(platforms)})")
    if is_platform_file(out["platform"]) and not Path(out["platform"]).is_absolute() and out["platform"] not in platforms:
        out["platform"] = str(base / out["platform"])
    for key in ("wind_speed", "turbulence_intensity", "roughness", "heading"):
        if key in out:
            out[key] = check_number(f"{where}.{key}", out[key])
    if "seed" in out:
        check_seed(f"{where}.seed", out["seed"])
    if "sea" in out:
        from ..sea import from_hydrodyn
        if not isinstance(out["sea"], dict):
            _fail(f"{where}.sea: must be a mapping of SeaState names (WaveMod, WaveHs, WaveTp, ...)")
        out["sea"] = dict(out["sea"])
        if "WaveDir" in out["sea"]:        # one heading: the case's (WaveDir is the same number)
            if "heading" in out:
                _fail(f"{where}: heading and sea.WaveDir are the same angle: give one of them")
            out["heading"] = check_number(f"{where}.sea.WaveDir", out["sea"].pop("WaveDir"))
        if isinstance(out["sea"].get("WaveSeed"), int) and not isinstance(out["sea"]["WaveSeed"], bool):
            out["sea"]["WaveSeed"] = [out["sea"]["WaveSeed"]]     # one seed is a list of one: the same case
        if isinstance(out["sea"].get("WvKinFile"), str) and not Path(out["sea"]["WvKinFile"]).is_absolute():
            out["sea"]["WvKinFile"] = str(base / out["sea"]["WvKinFile"])   # relative to the sweep file
        try:
            from_hydrodyn(out["sea"], f"{where}.sea")      # checked now, built again in the run
        except InputError as exc:
            msg = str(exc)
            raise InputError(msg if msg.startswith(where) else f"{where}.sea: {msg}") from None
    return out


def build_case(case: dict, record: dict, platform=None):
    """(platform, LoadCase) of a case definition and its platform's record (:func:`platform_record`;
    ``platform``: the one built from it already)."""
    from ..params import LoadCase, Platform
    from ..sea import Regular, from_hydrodyn
    if platform is None:
        platform = Platform.from_dict(record, source=f"platform {case['platform']}")
    fields = {k: case[k] for k in ("wind_speed", "turbulence_intensity", "roughness", "heading") if k in case}
    if "seed" in case:
        fields["seed"] = int(case["seed"])
    sea = None
    if "sea" in case:
        mapping = dict(case["sea"])
        if "seed" in case and "WaveSeed" not in mapping and mapping.get("WaveMod") in (2, 4):
            mapping["WaveSeed"] = [int(case["seed"])]
        sea, heading = from_hydrodyn(mapping, "sea")
        if heading is not None:
            fields["heading"] = float(heading)
    if isinstance(sea, Regular):
        fields.update(wave_height=sea.height, wave_period=sea.period)
        sea = None
    elif sea is not None:
        fields["wave_height"] = 0.0
    return platform, LoadCase(sea=sea, **fields)
