"""Design variables of a sweep: a ``design:`` grid (every combination) and list over any platform
field by its YAML name (``diameter``, ``tether_ea``, ``pretension``, ``turbine.hub_height``,
``site.water_depth`` ...), applied on top of each of the sweep's platforms::

    design:
      grid: {pretension: [3.0e6, 3.5e6, 4.0e6], tether_ea: [1.0e9, 1.5e9]}
      list: [{diameter: 20.0, draft: 45.0}]

What follows a design value is what ``Platform`` computes from its fields (MODEL.md section 2):
the displacement, the system mass and CG, and, with ``pretension`` null, the pretension from the
static balance. Two rules make a design what a designer means by it:

- ``pretension`` and ``tendon_length`` each define the tendons at rest: a design that sets one
  clears the other (a preset's tendon as built, mit_nrel_tlp's, is replaced by the pretension);
- a design that sets ``pretension`` but not ``mass`` ballasts the hull: its mass takes the value
  that balances buoyancy, weight and the new pretension (F_b / g - n_t T0 / g - the turbine's mass), added at the hull's CG
  (cg_z and pitch_inertia are fields of their own: set them too if the ballast moves them).

A design no platform can have (slack at rest, hub below the tower top, a negative ballast, ...)
is kept as a row with status ``infeasible`` and the reason (Platform's own message)."""
from __future__ import annotations

import dataclasses
import itertools
import json
import math

from ..errors import InputError
from ..schema import checked

MAX_DESIGNS = 10_000      # designs a sweep may have (assumption: with its load cases, a day's work)


def _designable() -> dict:
    """Every platform field a design may set, by its YAML name -> (section or None, its
    dataclasses.Field, whose metadata holds its unit and range: tlpgen.schema.param)."""
    from ..params import Platform, Hydro, Site, Turbine
    out = {f.name: (None, f) for f in dataclasses.fields(Platform) if f.name not in ("name", "turbine", "hydro", "site")}
    for sec, klass in (("turbine", Turbine), ("hydro", Hydro), ("site", Site)):
        out.update({f"{sec}.{f.name}": (sec, f) for f in dataclasses.fields(klass) if f.name != "wamit"})
    return out


def fields_of() -> dict:
    """Every platform field a design may set, by its YAML name -> (section or None, field)."""
    return {key: (section, f.name) for key, (section, f) in _designable().items()}


def field_meta(key: str) -> dict | None:
    """A design field's schema by its YAML name (unit, range: tlpgen.schema.param), None for an
    unknown one."""
    field = _designable().get(key)
    return field[1].metadata if field else None


def unit_of(key: str) -> str | None:
    """The unit of a design field by its YAML name (its schema's), None for an unknown one."""
    return (field_meta(key) or {}).get("unit")


def axis_label(key: str) -> str:
    """A design field's name and unit for an axis or a table: 'pretension (N)'."""
    unit = unit_of(key)
    return f"{key} ({unit})" if unit and unit != "-" else key


def parse(data, source: str) -> list:
    """The design section's designs: a list of mappings field -> value (the grid's combinations,
    then the list's), each field known and each value a number (or null where the field may be
    null); [{}] without a section (the platforms as they are)."""
    if data is None:
        return [{}]
    if not isinstance(data, dict) or not data or set(data) - {"grid", "list"}:
        raise InputError(f"{source}: must be a mapping with grid and/or list (of platform fields to values)")
    known = fields_of()
    designs = []
    grid = data.get("grid")
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            raise InputError(f"{source}.grid: must be a mapping of platform fields to non-empty lists")
        for key, values in grid.items():
            _field(key, known, f"{source}.grid")
            if not isinstance(values, list) or not values:
                raise InputError(f"{source}.grid.{key}: must be a non-empty list of values")
        count = math.prod(len(v) for v in grid.values())
        if count > MAX_DESIGNS:
            raise InputError(f"{source}.grid: {count:.3g} designs, more than the {MAX_DESIGNS} a sweep may have: "
                             "thin the lists")
        designs += [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    listed = data.get("list")
    if listed is not None:
        if not isinstance(listed, list) or not all(isinstance(d, dict) and d for d in listed):
            raise InputError(f"{source}.list: must be a list of designs (non-empty mappings of platform fields)")
        for i, d in enumerate(listed):
            for key in d:
                _field(key, known, f"{source}.list design {i + 1}")
        designs += [dict(d) for d in listed]
    metas = {key: f.metadata for key, (_, f) in _designable().items()}
    for i, d in enumerate(designs):
        for key, value in d.items():
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise InputError(f"{source}: design {i + 1}: {key} = {value!r}: must be a number (or null)")
            meta = metas[key]
            if value is None and not meta.get("optional"):
                raise InputError(f"{source}: design {i + 1}: {key} = null: the field has no default to derive; give a "
                                 "number")
            if value is not None and meta.get("kind") == "number":
                # a value outside the field's own range is a typo, refused now (exit 2); a value in range
                # that no platform can have is an infeasible design, a row with the reason
                checked(f"{source}: design {i + 1}: {key}", value, meta)
    seen = {}
    for i, d in enumerate(designs):
        text = json.dumps(d, sort_keys=True)
        if text in seen:
            raise InputError(f"{source}: design {i + 1} is the same as design {seen[text] + 1}: remove one")
        seen[text] = i
    return designs or [{}]


def _field(key, known, where):
    if key not in known:
        raise InputError(f"{where}: unknown platform field {key!r}; allowed: {', '.join(sorted(known))}")


def apply(record: dict, design: dict, source: str = "design"):
    """(the designed Platform, None) or (None, the reason it is infeasible): ``record`` a
    platform's fields (tlpgen.sweeps.spec.platform_record), ``design`` field -> value, with the
    module's two rules (tendons at rest, ballast)."""
    from ..params import Platform
    if not design:
        return Platform.from_dict(record, source=source), None
    data = json.loads(json.dumps(record))
    fields = fields_of()
    for key, value in design.items():
        section, name = fields[key]
        (data if section is None else data[section])[name] = value
    if "pretension" in design and "tendon_length" not in design:
        data["tendon_length"] = None
    if "tendon_length" in design and "pretension" not in design:
        data["pretension"] = None
    try:
        if data.get("pretension") is not None and "pretension" in design and "mass" not in design:
            data["mass"] = _ballast(data)
        platform = Platform.from_dict(data, source=source)
    except InputError as exc:
        return None, str(exc)
    return platform, None


def _ballast(data) -> float:
    """The hull mass that balances buoyancy, weight and the design's pretension T0, kg:
    F_b / g - n_t T0 / g - the turbine's mass (MODEL.md section 2's balance)."""
    from ..params import Platform
    if not isinstance(data.get("pretension"), (int, float)) or isinstance(data.get("pretension"), bool):
        raise InputError(f"design: pretension = {data.get('pretension')!r}: must be a number, N")
    hull = Platform.from_dict({**data, "pretension": None, "tendon_length": None, "mass": 1.0},
                              source="design (the hull before its ballast)")
    g, n_t = hull.site.g, hull.n_tethers
    mass = (hull.derived.buoyancy - n_t * data["pretension"]) / g - hull.turbine.mass
    if not mass > 0:
        raise InputError(f"design: pretension = {data['pretension']:g} N: its {n_t} tethers would carry "
                         f"{n_t * data['pretension']:.4g} N, more than the hull's buoyancy less the turbine's "
                         f"weight ({hull.derived.buoyancy - hull.turbine.mass * g:.4g} N), even with no hull mass: "
                         "a larger hull, or a smaller pretension")
    return mass


def label(design: dict) -> str:
    """A design as short text: 'pretension=3.5e+06, tether_ea=1.5e+09' ('as given' when empty),
    each number in the fewest digits (4 or more) that give it back exactly, so that two designs
    have two labels."""
    def number(v):
        return next(t for t in (f"{v:.{n}g}" for n in range(4, 18)) if float(t) == v)
    return ", ".join(f"{k}={number(v)}" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{k}={v}"
                     for k, v in design.items()) or "as given"
