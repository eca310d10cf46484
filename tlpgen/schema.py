"""One schema for everything a user sets: a field's type, unit, allowed range or choices, default
and meaning, written once as a dataclass field (:func:`param`), and everything else derived from
it: validation with one message naming the field and the range (:func:`check`), the command
line's flags (:func:`add_arguments`, :func:`from_arguments`), a YAML or sweep file's keys
(:func:`from_mapping`), and the README's tables (:func:`markdown_table`).

The platform's fields (tlpgen.params), the model options and the run settings (tlpgen.options)
are all written with it.
"""
from __future__ import annotations

import dataclasses
import math
import numbers

from .errors import InputError, as_given, finite, shown

_BOOL_WORDS = {"true": True, "false": False, "yes": True, "no": False, "1": True, "0": False}


def param(default, unit, source, *, gt=None, ge=None, lt=None, le=None, integer=False, optional=False, omit=False,
          choices=None, many=False, pair=False, text=False, flag=True, model_param=None):
    """A dataclass field whose metadata carries its unit, its source or meaning and what it may be:

    - a number in the range ``gt``/``ge``/``lt``/``le`` (``integer``: a whole number);
    - a bool, when the default is one;
    - one of ``choices`` (strings), or with ``many`` a tuple of them (each at most once);
    - with ``pair``, two numbers, each in the range; with ``text``, a file's path (or None);
    - ``optional``: None allowed (derived from the others, or "not given"); ``omit``: may be left
      out of a platform file (its default holds);
    - ``flag``: offered on the command line (as --name-with-dashes);
    - ``model_param``: the model parameter (derivation/model.py: PARAMETERS) it sets, by
      :func:`model_parameters` (a pair's: two names; a list of choices': a switch per choice).
    """
    kind = ("choices" if many else "choice") if choices is not None else "pair" if pair else "text" if text else \
        "bool" if isinstance(default, bool) else "number"
    return dataclasses.field(default=default, metadata=dict(
        unit=unit, source=source, gt=gt, ge=ge, lt=lt, le=le, integer=integer, optional=optional,
        omit=omit or optional, kind=kind, choices=tuple(choices) if choices is not None else None, flag=flag,
        model_param=model_param))


def fields(cls):
    """The schema's fields of a dataclass (those made by :func:`param`), in order."""
    return [f for f in dataclasses.fields(cls) if "kind" in f.metadata]


def model_parameters(obj) -> dict:
    """The model parameters an instance's fields set (their ``model_param``), as numbers: a bool
    1 or 0, a number itself (None: 0), a choice its position among the choices, a pair its two
    numbers, a list of choices a 1 or 0 for each choice's switch."""
    out = {}
    for f in fields(obj):
        name, meta, value = f.metadata["model_param"], f.metadata, getattr(obj, f.name)
        if name is None:
            continue
        if meta["kind"] == "pair":
            out.update(zip(name, map(float, value)))
        elif meta["kind"] == "choices":
            out.update({switch: float(choice in value) for choice, switch in name.items()})
        elif meta["kind"] == "choice":
            out[name] = float(meta["choices"].index(value))
        else:
            out[name] = float(value or 0.0)
    return out


def range_text(meta) -> str:
    """What a field may be, in words: "> 0 and <= 1", "one of dopri5, rk4", ..."""
    if meta["kind"] in ("choice", "choices"):
        text = ("one of " if meta["kind"] == "choice" else "a list of ") + ", ".join(map(str, meta["choices"]))
        return text + (" (or null)" if meta.get("optional") else "")
    if meta["kind"] == "bool":
        return "true or false"
    if meta["kind"] == "text":
        return "a file's path" + (" (or null)" if meta.get("optional") else "")
    parts = [f"{sym} {int(meta[key]) if meta.get('integer') else format(meta[key], 'g')}"
             for key, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")) if meta.get(key) is not None]
    text = " and ".join(parts) if parts else "any finite number"
    text = ("an integer " + text) if meta.get("integer") else text
    if meta["kind"] == "pair":
        text = f"two numbers, each {text}"
    return text + (" (or null)" if meta.get("optional") else "")


def _unit(meta):
    return f" {meta['unit']}" if meta["unit"] not in ("-", "") else ""


def _number(name, value, meta):
    """A number of the field's range, else one InputError naming the field."""
    unit, allowed = _unit(meta), range_text({**meta, "kind": "number", "optional": False})
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} = {shown(value)}: must be a number ({allowed}{unit})")
    if finite(value) is None:
        raise InputError(f"{name} = {shown(value)}: must be finite ({allowed}{unit})")
    value = value if isinstance(value, numbers.Integral) else finite(value)
    if meta.get("integer") and int(value) != value:
        raise InputError(f"{name} = {shown(value)}: must be {allowed}")
    bad = ((meta["gt"] is not None and not value > meta["gt"]) or (meta["ge"] is not None and not value >= meta["ge"])
           or (meta["lt"] is not None and not value < meta["lt"]) or (meta["le"] is not None and not value <= meta["le"]))
    if bad:
        raise InputError(f"{name} = {as_given(value)}{unit}: must be {allowed}{unit}")
    return int(value) if meta.get("integer") else float(value)


def checked(name, value, meta):
    """``value`` as the field ``meta`` allows it (numbers as float or int, lists as tuples), or one
    InputError: "name = value unit: must be <range> unit"."""
    kind = meta["kind"]
    if value is None and meta.get("optional"):
        return None
    if kind == "number":
        return _number(name, value, meta)
    if kind == "text":
        if not isinstance(value, str) or not value.strip() or len(value) > 4096:
            raise InputError(f"{name} = {shown(value)}: must be {range_text(meta)}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise InputError(f"{name} = {shown(value)}: must be true or false")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in meta["choices"]:
            raise InputError(f"{name} = {shown(value)}: must be {range_text(meta)}")
        return value
    if kind == "choices":
        items = (value,) if isinstance(value, str) else value
        if not isinstance(items, (list, tuple)) or any(v not in meta["choices"] for v in items):
            raise InputError(f"{name} = {shown(value)}: must be {range_text(meta)}")
        if len(set(items)) != len(items):
            raise InputError(f"{name} = {shown(value)}: each of {', '.join(meta['choices'])} at most once")
        return tuple(items)
    try:
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise InputError("")
        return tuple(_number(name, v, meta) for v in value)
    except InputError:
        raise InputError(f"{name} = {shown(value)}: must be {range_text({**meta, 'optional': False})}{_unit(meta)}") from None


def check(obj, prefix: str):
    """Check every schema field of a (frozen) dataclass instance against its metadata and store
    the normalised value (a list as a tuple, a NumPy number as a float): called by __post_init__."""
    for f in fields(obj):
        value = checked(f"{prefix}.{f.name}" if prefix else f.name, getattr(obj, f.name), f.metadata)
        object.__setattr__(obj, f.name, value)


def from_mapping(cls, mapping, source: str, prefix: str = ""):
    """An instance of ``cls`` from a mapping of its field names (a sweep's run section, a YAML
    file's): an unknown key is refused with the allowed ones, every value checked."""
    if mapping is None:
        mapping = {}
    if not isinstance(mapping, dict):
        raise InputError(f"{source}: must be a mapping of {', '.join(f.name for f in fields(cls))}")
    names = {f.name for f in fields(cls)}
    for key in mapping:
        if key not in names:
            raise InputError(f"{source}: unknown key {key!r}; allowed: {', '.join(sorted(names))}")
    return cls(**{k: checked(f"{source}.{k}", v, dict(cls.__dataclass_fields__[k].metadata)) for k, v in mapping.items()})


def split(mapping: dict, *classes, source: str = "a setting"):
    """A mapping of field names split by the class whose field each is (one dict per class, in
    order); a name of none of them is refused, naming ``source`` and the allowed ones."""
    out = [{} for _ in classes]
    for key, value in mapping.items():
        for i, cls in enumerate(classes):
            if key in {f.name for f in fields(cls)}:
                out[i][key] = value
                break
        else:
            allowed = sorted(f.name for cls in classes for f in fields(cls))
            raise InputError(f"{source}: unknown key {key!r}; allowed: {', '.join(allowed)}")
    return out


def flag_name(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_arguments(parser, cls, skip=()):
    """Command-line flags for ``cls``'s schema fields (those with ``flag``, not in ``skip``): each
    with its type, choices, and help text from the field's meaning, unit, range and default. The
    values are left None when not given, so that the dataclass's defaults hold."""
    group = parser.add_argument_group(f"{cls.__name__} ({(cls.__doc__ or '').strip().splitlines()[0].rstrip('.')})")
    for f in fields(cls):
        meta = f.metadata
        if not meta["flag"] or f.name in skip:
            continue
        default = f.default if f.default is not dataclasses.MISSING else None
        default_text = "none" if default is None else default if not isinstance(default, tuple) else " ".join(map(str, default))
        text = f"{meta['source']} [{meta['unit']}; {range_text(meta)}; default {default_text}]".replace("%", "%%")
        kw = dict(default=None, dest=f.name, help=text)
        if meta["kind"] == "bool":
            kw.update(type=_bool, nargs="?", const=True, metavar="BOOL")
        elif meta["kind"] == "choice":
            kw.update(choices=meta["choices"])
        elif meta["kind"] == "choices":
            kw.update(choices=meta["choices"], nargs="*")
        elif meta["kind"] == "pair":
            kw.update(type=number, nargs=2, metavar=("A", "B"))
        else:
            kw.update(type=number if not meta["integer"] else integer)
        group.add_argument(flag_name(f.name), **kw)


def from_arguments(cls, args, **extra):
    """An instance of ``cls`` from parsed flags (:func:`add_arguments`; a flag not given keeps
    the default) and ``extra`` field values; a bad value is refused naming the flag."""
    values = dict(extra)
    for f in fields(cls):
        value = getattr(args, f.name, None)
        if value is not None:
            values[f.name] = checked(flag_name(f.name), value, f.metadata)
    return cls(**values)


def _bool(text):
    try:
        return _BOOL_WORDS[text.lower()]
    except KeyError:
        import argparse
        raise argparse.ArgumentTypeError(f"{text!r}: must be true or false") from None


def number(text):
    """A flag's number (argparse names this function in its message: "invalid number value")."""
    return float(text)


def integer(text):
    """A flag's integer, written as one (3, 1e3); anything else is left for the range check."""
    value = float(text)
    return int(value) if math.isfinite(value) and value == int(value) else value


def markdown_table(cls) -> list:
    """The README's table of ``cls``'s fields: name (and flag), meaning, unit, allowed, default."""
    rows = ["| setting (flag) | meaning | unit | allowed | default |", "|---|---|---|---|---|"]
    for f in fields(cls):
        meta = f.metadata
        default = f.default if f.default is not dataclasses.MISSING else ""
        flag = f" (`{flag_name(f.name)}`)" if meta["flag"] else ""
        rows.append(f"| `{f.name}`{flag} | {meta['source']} | {meta['unit']} | {range_text(meta)} | "
                    f"{'none' if default is None else default} |")
    return rows
