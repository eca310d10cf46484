"""The runtime's side of the contract with the generated library (``derivation/contract.py``,
recorded in ``generated/manifest.json``): the named slots of the accelerations, of an output
row's channels and of the info vector, the status codes, the methods, the driver's limits and
exported functions, and ``ctypes`` mirrors of the run structs. This is the one module that knows
where a slot sits in a C array, and it checks every array that crosses the boundary against
the size the contract gives it: an output array must be exactly of the C type and contiguous
(the C side would otherwise write into a copy), every array long enough for the count that
bounds it. Everything else asks it by name.
"""
from __future__ import annotations

import ctypes
import json
import ast
import functools
from pathlib import Path

import numpy as np

from .errors import BuildError
from .lazy import once


def _generated() -> Path:
    """generated/: beside the package in a source tree, inside it (tlpgen/generated) in a wheel."""
    here = Path(__file__).resolve().parent
    for path in (here.parent / "generated", here / "generated"):
        if (path / "manifest.json").exists():
            return path
    return here.parent / "generated"


GENERATED = _generated()
# Channel slots the runtime reads as groups (derivation/contract.py: ACC_SLOTS)
QDD = ("qdd_surge", "qdd_heave", "qdd_pitch")
WAVE_LOADS = ("wave_fx", "wave_fz", "wave_my")
WIND_LOADS = ("wind_fx", "wind_fz", "wind_my")
OUT_OF_PLANE = ("wave_fy", "wave_mx", "wave_mz")


@once
def manifest() -> dict:
    """generated/manifest.json: the contract between the derivation and the runtime."""
    from .errors import InputError
    from .files import read_text
    path = GENERATED / "manifest.json"
    if not path.exists():
        raise BuildError(f"{path} is missing: run `make derive`")
    try:
        return json.loads(read_text(path, "the generated manifest"))
    except (InputError, ValueError) as exc:
        raise BuildError(f"{path} cannot be read ({exc}): run `make derive`") from None


class Slots:
    """Named positions in the last axis of a C output array, with each slot's kind of quantity
    (tlpgen.scaling.KINDS), SI unit, name in files and meaning, where the contract gives them."""

    def __init__(self, rows):
        self.names = tuple(r["name"] for r in rows)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.kinds = {r["name"]: r.get("kind") for r in rows}
        self.units = {r["name"]: r.get("unit") for r in rows}
        self.file_names = {r["name"]: r.get("file_name") for r in rows}
        self.meanings = {r["name"]: r.get("meaning") for r in rows}
        self.panels = {r["name"]: r.get("panel") for r in rows}        # the time-history plot's panel, or None
        self.in_table = tuple(r["name"] for r in rows if r.get("table"))   # max and min columns in a sweep's table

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
_DTYPES = {"double": np.dtype(np.float64), "float": np.dtype(np.float32), "long": np.dtype(ctypes.c_long),
           "int": np.dtype(ctypes.c_int)}


class ContractError(ValueError):
    """An argument that the C side cannot take as it is: the message names the struct field or
    the function argument, what it must be and what it was."""


def _ctype(c_type):
    return ctypes.c_void_p if c_type.endswith("*") else _CTYPES[c_type]


def base_type(c_type):
    """The pointed-to type of a pointer ("const double *" -> "double")."""
    return c_type.replace("const", "").replace("volatile", "").replace("*", "").strip()


_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
        ast.FloorDiv: lambda a, b: a // b}
_CMP = {ast.Eq: lambda a, b: a == b, ast.NotEq: lambda a, b: a != b, ast.Gt: lambda a, b: a > b,
        ast.GtE: lambda a, b: a >= b, ast.Lt: lambda a, b: a < b, ast.LtE: lambda a, b: a <= b}


def size_of(expr: str, env: dict) -> int:
    """The value of a contract size expression (derivation/contract.py: + - * //, comparisons,
    "a if c else b", names and run.field) over ``env`` (names, and dicts for dotted names)."""
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return node.value
        if isinstance(node, ast.Name):
            return env[node.id]
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            return env[node.value.id][node.attr]
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.IfExp):
            return ev(node.body) if ev(node.test) else ev(node.orelse)
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _CMP:
            return _CMP[type(node.ops[0])](ev(node.left), ev(node.comparators[0]))
        raise BuildError(f"contract size {expr!r}: {ast.dump(node)} is not a size expression: run `make derive`")
    return int(ev(_parsed(expr)))


@functools.lru_cache(maxsize=None)
def _parsed(expr: str):
    """A size expression's syntax tree, parsed once (a struct is built for every handle)."""
    return ast.parse(expr, mode="eval")


class Contract:
    """The manifest's contract: slots, statuses, methods, limits, the driver's functions and the
    structs' ctypes classes (one set of classes per process: :func:`contract`)."""

    def __init__(self, entry: dict, constants: dict):
        self.states = Slots(entry["state_slots"])
        self.acc = Slots(entry["acc_slots"])
        self.channels = Slots(entry["channel_slots"])
        self.info = Slots(entry["info_slots"])
        self.events = Slots(entry["event_fields"])
        self.status_names = {s["code"]: s["name"] for s in entry["status"]}
        self.status_messages = {s["code"]: s["message"] for s in entry["status"]}
        self.status_codes = {s["name"]: s["code"] for s in entry["status"]}
        self.methods = dict(entry["methods"])
        self.n_legs = entry["n_legs"]
        self.limits = {lim["name"]: lim["value"] for lim in entry["limits"]}
        self.constants = {**constants, "NCHAN": len(self.channels), "NINFO": len(self.info),
                          "NEVENT": len(self.events), "NACC": len(self.acc), "NLEGS": self.n_legs,
                          **self.limits}
        self.struct_fields = {s["name"]: [(f["name"], f["type"], f["size"]) for f in s["fields"]]
                              for s in entry["structs"]}
        self.structs = {name: type(name, (ctypes.Structure,), {"_fields_": [(n, _ctype(t)) for n, t, _ in fields]})
                        for name, fields in self.struct_fields.items()}
        self.functions = {f["name"]: f for f in entry["functions"]}
        # the legs' tension channels, leg 1 first (the stage table's outputs: tension_leg1 ...)
        self.leg_channels = tuple(f"tension_leg{k + 1}" for k in range(self.n_legs))

    def per_tether(self, legs, n_tethers: int):
        """Tensions of the n_tethers tethers from their legs' (the last axis: the legs, a leg's tethers
        equal; tethers numbered leg by leg)."""
        return np.repeat(legs, n_tethers // self.n_legs, axis=-1)

    def struct(self, name, context: dict | None = None, fill: bool = False, **values):
        """An instance of struct ``name`` with every field given: scalars numbers; pointer fields
        NumPy arrays of the pointer's C type (double, float or long), another struct of the
        contract or a ctypes array of them, or None (NULL, where the size is 0). ``context``:
        the other structs a size refers to (tlp_out's: {"run": a tlp_run}); ``fill``: fields not
        given are 0 (scalars) or NULL (pointers, which the sizes then must allow). An input (const)
        array is converted if it must be; an output array is refused unless it is exactly of
        the C type, C-contiguous and writeable; every array must hold at least its size
        (:func:`size_of`). The instance keeps its arrays alive."""
        fields = self.struct_fields[name]
        if fill:
            values = {**{f: (None if "*" in t else 0) for f, t, _ in fields}, **values}
        missing = {f for f, _, _ in fields} - set(values)
        extra = set(values) - {f for f, _, _ in fields}
        if missing or extra:
            raise TypeError(f"{name}: fields {sorted(missing)} have no value" if missing
                            else f"{name}: no fields {sorted(extra)}")
        obj, keep = self.structs[name](), []
        env = dict(self.constants)
        for key, other in (context or {}).items():
            env[key] = {f: getattr(other, f) for f, t, _ in self.struct_fields[type(other).__name__] if "*" not in t}
        for field, c_type, _ in fields:
            if "*" not in c_type:
                try:
                    setattr(obj, field, values[field])
                except TypeError:
                    raise ContractError(f"{name}.{field} = {values[field]!r}: must be a {c_type}") from None
                env[field] = getattr(obj, field)
        for field, c_type, size in fields:
            if "*" not in c_type:
                continue
            need = size_of(size, env)
            value, base, where = values[field], base_type(c_type), f"{name}.{field}"
            if need < 0:
                raise ContractError(f"{where}: its size {size} is {need}: a count is negative")
            if value is None:
                if need:
                    raise ContractError(f"{where}: must not be NULL (it holds {size} = {need} values)")
                setattr(obj, field, None)
            elif base in self.structs:
                keep.append(self._struct_pointer(where, value, base, need))
                setattr(obj, field, ctypes.addressof(value))
            else:
                arr = self.array(where, value, c_type, need)
                keep.append(arr)
                setattr(obj, field, arr.ctypes.data)
        obj._keep = keep
        return obj

    def _struct_pointer(self, where, value, base, need):
        cls = self.structs[base]
        count = 1 if isinstance(value, cls) else len(value) if isinstance(value, ctypes.Array) and value._type_ is cls else None
        if count is None:
            raise ContractError(f"{where}: must be a {base} struct of this process's contract, or an array of them "
                                f"(got {type(value).__name__})")
        if count < need:
            raise ContractError(f"{where}: holds {count} {base}, needs {need}")
        return value

    def array(self, where, value, c_type, need):
        """A NumPy array for a pointer of ``c_type`` that must hold ``need`` values: an input is
        converted to C-contiguous of the type (a copy if it must be); an output must be exactly
        that already, else ContractError (writing into a copy would leave the caller's array as
        it was)."""
        dtype = _DTYPES[base_type(c_type)]
        if need < 0:
            raise ContractError(f"{where}: its size is {need}: a count is negative")
        if c_type.startswith("const") and "volatile" not in c_type:   # a volatile one is shared while the call runs
            try:
                arr = np.ascontiguousarray(value, dtype=dtype)
            except (TypeError, ValueError):
                raise ContractError(f"{where}: must be an array of {base_type(c_type)} (got {type(value).__name__})") from None
        else:
            arr = value
            if not (isinstance(arr, np.ndarray) and arr.dtype == dtype and arr.flags.c_contiguous
                    and arr.flags.writeable and arr.flags.aligned):
                got = (f"{arr.dtype}, shape {arr.shape}, {'C-contiguous' if arr.flags.c_contiguous else 'not contiguous'}"
                       f"{'' if arr.flags.writeable else ', read-only'}" if isinstance(arr, np.ndarray)
                       else type(arr).__name__)
                raise ContractError(f"{where}: an output array must be a writeable, C-contiguous NumPy array of "
                                    f"{dtype} (got {got}): the C side would write into a copy")
        if arr.size < need:
            raise ContractError(f"{where}: holds {arr.size} values, needs {need}")
        return arr

    def layout(self):
        """The structs' layout as ctypes sees it, in the order of the library's struct_layout:
        per struct its size, then each field's offset."""
        out = []
        for name, cls in self.structs.items():
            out.append(ctypes.sizeof(cls))
            out += [getattr(cls, f).offset for f, _, _ in self.struct_fields[name]]
        return out


@once
def contract() -> Contract:
    """The contract of the generated library (read once from the manifest; one instance and one
    set of ctypes classes per process, whichever thread asks first)."""
    man = manifest()
    constants = {"NP": len(man["parameters"]), "NWAVE": man["sizes"]["n_wave"], "NWET": man["strips"]["n_wet"]}
    return Contract(man["contract"], constants)
