"""The runtime's side of the contract with the generated library (``derivation/contract.py``,
recorded in ``generated/manifest.json``): the named slots of the accelerations, of an output
row's channels and of the info vector, the status codes, the methods, and ``ctypes`` mirrors of
the run structs. This is the one module that knows where a slot sits in a C array; everything
else asks it by name.
"""
from __future__ import annotations

import ctypes
import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import BuildError


def _generated() -> Path:
    """generated/: beside the package in a source tree, inside it (tlpgen/generated) in a wheel."""
    here = Path(__file__).resolve().parent
    for path in (here.parent / "generated", here / "generated"):
        if (path / "manifest.json").exists():
            return path
    return here.parent / "generated"


GENERATED = _generated()


@lru_cache(maxsize=None)
def manifest() -> dict:
    """generated/manifest.json: the contract between the derivation and the runtime."""
    path = GENERATED / "manifest.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise BuildError(f"{path} is missing: run `make derive`") from None
    except (OSError, ValueError) as exc:
        raise BuildError(f"{path} cannot be read ({exc}): run `make derive`") from None


class Slots:
    """Named positions in the last axis of a C output array, with each slot's kind and unit."""

    def __init__(self, rows):
        self.names = tuple(r["name"] for r in rows)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.kinds = {r["name"]: r.get("kind") for r in rows}
        self.units = {r["name"]: r.get("unit") for r in rows}

    def __len__(self):
        return len(self.names)

    def __getitem__(self, name) -> int:
        try:
            return self.index[name]
        except KeyError:
            raise KeyError(f"no slot {name!r}; slots: {', '.join(self.names)}") from None

    def take(self, array, *names):
        """The named slots of an array (the last axis), in the order asked."""
        return np.asarray(array)[..., [self[n] for n in names]]

    def get(self, array, name):
        """One named slot of an array (the last axis)."""
        return np.asarray(array)[..., self[name]]


_CTYPES = {"double": ctypes.c_double, "long": ctypes.c_long, "int": ctypes.c_int}
_DTYPES = {"double": np.float64, "float": np.float32, "long": np.dtype(ctypes.c_long)}


def _ctype(c_type):
    return ctypes.c_void_p if c_type.endswith("*") else _CTYPES[c_type]


class Contract:
    """The manifest's contract: slots, statuses, methods and the structs' ctypes classes."""

    def __init__(self, entry: dict):
        self.acc = Slots(entry["acc_slots"])
        self.channels = Slots(entry["channel_slots"])
        self.info = Slots(entry["info_slots"])
        self.events = Slots(entry["event_fields"])
        self.status_names = {s["code"]: s["name"] for s in entry["status"]}
        self.status_messages = {s["code"]: s["message"] for s in entry["status"]}
        self.status_codes = {s["name"]: s["code"] for s in entry["status"]}
        self.methods = dict(entry["methods"])
        self.n_legs = entry["n_legs"]
        self.struct_fields = {s["name"]: [(f["name"], f["type"]) for f in s["fields"]] for s in entry["structs"]}
        self.structs = {name: type(name, (ctypes.Structure,), {"_fields_": [(n, _ctype(t)) for n, t in fields]})
                        for name, fields in self.struct_fields.items()}

    def struct(self, name, **values):
        """An instance of struct ``name`` with every field given: pointer fields take NumPy arrays
        (C-contiguous, of the pointer's C type: double, float or long; kept alive by the
        instance), another struct of the contract or a ctypes array of them, or None (NULL);
        the others numbers."""
        fields = dict(self.struct_fields[name])
        missing = set(fields) - set(values)
        if missing:
            raise TypeError(f"{name}: fields {sorted(missing)} have no value")
        obj, keep = self.structs[name](), []
        for field, value in values.items():
            c_type = fields[field]
            if not c_type.endswith("*"):
                setattr(obj, field, value)
                continue
            base = c_type.replace("const", "").replace("*", "").strip()
            if value is None:
                setattr(obj, field, None)
            elif base in self.structs:
                cls = self.structs[base]
                if not (isinstance(value, cls) or (isinstance(value, ctypes.Array) and value._type_ is cls)):
                    raise TypeError(f"{name}.{field}: must be a {base} struct or an array of them")
                keep.append(value)
                setattr(obj, field, ctypes.addressof(value))
            else:
                arr = np.require(value, _DTYPES[base], ["C_CONTIGUOUS", "ALIGNED"])
                if not c_type.startswith("const") and not arr.flags.writeable:
                    raise ValueError(f"{name}.{field}: the array must be writeable")
                keep.append(arr)
                setattr(obj, field, arr.ctypes.data)
        obj._keep = keep
        return obj

    def layout(self):
        """The structs' layout as ctypes sees it, in the order of the library's struct_layout:
        per struct its size, then each field's offset."""
        out = []
        for name, cls in self.structs.items():
            out.append(ctypes.sizeof(cls))
            out += [getattr(cls, f).offset for f, _ in self.struct_fields[name]]
        return out


@lru_cache(maxsize=None)
def contract() -> Contract:
    """The contract of the generated library (read once from the manifest)."""
    return Contract(manifest()["contract"])
