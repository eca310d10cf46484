"""Compile the generated C (one backend) and the driver into a shared library, cached by
content hash, and load it with ctypes, with every signature set once from the manifest.

The cache is ``$TLPGEN_CACHE`` or ``~/.cache/tlpgen``. A library is compiled to a temporary
name and renamed into place, so two processes building at once both end with the same
complete file.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from numpy.ctypeslib import ndpointer

from .contract import GENERATED, base_type, contract, manifest, size_of
from .errors import BuildError, InputError
from .lazy import once
from .options import BACKENDS     # the run setting's choices: the backends a library is built from

ROOT = Path(__file__).resolve().parent.parent
DRIVER = Path(__file__).resolve().parent / "csrc" / "driver.c"
# -fopenmp-simd: the generated point loops carry `#pragma omp simd` (no OpenMP runtime);
# -fno-math-errno: sqrt and friends inline and vectorise (nothing reads errno);
# -ffp-contract=fast: a*b + c as one fused multiply-add where the CPU has it (-std=c99 alone
# turns contraction off; rounding differs by an ulp, the right-hand side is 8 % faster here).
CFLAGS = ["-O3", "-fPIC", "-shared", "-std=c99", "-fno-semantic-interposition", "-fopenmp-simd", "-fno-math-errno",
          "-ffp-contract=fast"]


def cache_dir() -> Path:
    """The compiled libraries' cache: $TLPGEN_CACHE, else ~/.cache/tlpgen; made if missing, and
    one message naming the variable if it is empty or cannot be written."""
    value = os.environ.get("TLPGEN_CACHE")
    if value is not None and not value.strip():
        raise BuildError("TLPGEN_CACHE is set but empty: unset it (the cache is then ~/.cache/tlpgen) "
                         "or name a writable folder")
    path = Path(value) if value is not None else Path.home() / ".cache" / "tlpgen"
    where = f"TLPGEN_CACHE = {path}" if value is not None else f"the cache folder {path} (set TLPGEN_CACHE to move it)"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BuildError(f"{where}: cannot be created ({exc.strerror or exc})") from None
    if not path.is_dir() or not os.access(path, os.W_OK | os.X_OK):
        raise BuildError(f"{where}: is not a writable folder")
    return path


LIBRARY_LIMIT = 256 * 2 ** 20     # bytes a cached library may be (it is about 1 MiB)


def _digest(path: Path) -> str:
    """sha256 of a regular file of at most LIBRARY_LIMIT bytes (a FIFO, a device or a folder at
    the library's name is not read: tlpgen.files.read_bytes)."""
    from .files import read_bytes
    return hashlib.sha256(read_bytes(path, "cached library", LIBRARY_LIMIT)).hexdigest()


def _digest_path(target: Path) -> Path:
    return target.with_name(target.name + ".sha256")


def verified(target: Path) -> bool:
    """A cached library is trusted only if its digest, written beside it when it was built,
    matches its bytes (a truncated or overwritten file would crash the process when loaded)."""
    from .files import read_text
    try:
        return read_text(_digest_path(target), "library digest", 1024).strip() == _digest(target)
    except (OSError, InputError):
        return False


def compiler() -> str:
    """The C compiler: $CC if set, else cc, gcc or clang on the PATH."""
    if os.environ.get("CC"):
        cc = shutil.which(os.environ["CC"])
        if not cc:
            raise BuildError(f"CC = {os.environ['CC']!r} is not an executable compiler: fix CC or unset it")
        return cc
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if not cc:
        raise BuildError("no C compiler found: install gcc (e.g. `apt-get install gcc`) or set CC")
    return cc


def vector_math_flags() -> tuple[list[str], list[str]]:
    """Compile and link flags for glibc's vector math library (libmvec) on x86-64 Linux, so that
    the point loops evaluate exp, cos, sin and log 4 (AVX2) or 2 (SSE2) points at a time, and
    for this CPU's instruction set (-march=native: 10 % faster here than -mavx2 -mfma, measured);
    none elsewhere, or with TLPGEN_VECTOR_MATH=0. The cache key includes
    this CPU's model and flags, so a shared cache never hands one CPU another's library."""
    if os.environ.get("TLPGEN_VECTOR_MATH") == "0" or not (
            sys.platform.startswith("linux") and platform.machine() == "x86_64" and platform.libc_ver()[0] == "glibc"):
        return [], []
    # keep sin and cos apart (gcc would fuse them into sincos, which has no vector variant)
    return ["-DTLP_VECTOR_MATH", "-fno-builtin-sin", "-fno-builtin-cos", "-march=native"], ["-lmvec"]


def _cpu_identity() -> str:
    """This CPU's model name and feature flags (what -march=native compiles for)."""
    try:
        with open("/proc/cpuinfo") as f:
            return "".join(line for line in f if line.startswith(("model name", "flags")))
    except OSError:
        return platform.processor()


def check_backend(backend) -> str:
    """A backend's name (BACKENDS), else one InputError (a list, a misspelt name)."""
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise InputError(f"backend = {backend!r}: must be one of {', '.join(BACKENDS)}")
    return backend


def _sources(backend: str, man: dict):
    """The backend's generated source (included by the driver) and the driver."""
    check_backend(backend)
    return [GENERATED / man["backends"][backend], DRIVER]


@once
def model_identity() -> str:
    """What a run's numbers depend on besides its inputs: the generated model (the manifest's
    source hash) and the driver's source, as 16 hex digits (a sweep's case ids include it)."""
    h = hashlib.sha256(manifest()["source_hash"].encode())
    h.update(DRIVER.read_bytes())
    return h.hexdigest()[:16]


def library_path(backend: str = "sympy") -> Path:
    """Build (if not cached) and return the shared library of a backend."""
    man = manifest()
    sources = _sources(backend, man)
    cc = compiler()
    h = hashlib.sha256()
    for part in [GENERATED / man["header"], GENERATED / man["stages"], *sources]:
        h.update(part.read_bytes())
    vec_flags, vec_libs = vector_math_flags()
    h.update(" ".join([cc, *CFLAGS, *vec_flags, *vec_libs, sys.platform]).encode())
    if "-march=native" in vec_flags:
        h.update(_cpu_identity().encode())
    target = cache_dir() / f"libtlp_{backend}_{h.hexdigest()[:16]}.so"
    if verified(target):
        return target
    if target.exists() or target.is_symlink():
        print(f"tlpgen: the cached library {target} does not match its digest (damaged or half-written); "
              "rebuilding it", file=sys.stderr, flush=True)
    else:
        print(f"tlpgen: compiling the {backend} library once (about 20 s; 60 s on a busy machine) into {target}",
              file=sys.stderr, flush=True)
    return _compile(cc, vec_flags, vec_libs, sources, backend, target)


def _compile(cc, vec_flags, vec_libs, sources, backend, target: Path) -> Path:
    """Compile into a temporary file, write its digest beside the target, then rename both into
    place (a concurrent build writes an identical pair)."""
    fd, tmp = tempfile.mkstemp(prefix=target.stem + ".", suffix=".tmp.so", dir=target.parent)
    os.close(fd)
    cmd = [cc, *CFLAGS, *vec_flags, "-I", str(GENERATED), f'-DTLP_BACKEND_SOURCE="{sources[0].name}"', "-o", tmp,
           str(DRIVER), *vec_libs, "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=str(ROOT))
        if proc.returncode != 0:
            raise BuildError(f"compiling the {backend} library failed ({' '.join(cmd)}):\n{proc.stderr}")
        digest_tmp = Path(tmp + ".sha256")
        digest_tmp.write_text(_digest(Path(tmp)) + "\n")
        try:
            os.replace(tmp, target)   # atomic: a concurrent build replaces it with an identical file
            os.replace(digest_tmp, _digest_path(target))
        except OSError as exc:        # a folder or a foreign file at the library's name
            raise BuildError(f"{target}: the library cannot be put in place ({exc.strerror or exc}); remove what is "
                             f"there, or set TLPGEN_CACHE to another folder") from None
    finally:
        for leftover in (tmp, tmp + ".sha256"):
            if os.path.exists(leftover):
                os.unlink(leftover)
    return target


_DOUBLES = ndpointer(np.float64, flags="C_CONTIGUOUS")
_SCALARS = {"double": ctypes.c_double, "long": ctypes.c_long, "int": ctypes.c_int}


class DriverFunction:
    """One of the driver's exported functions (the contract's FUNCTIONS), typed once from the
    contract: calling it checks every argument first (a struct of this process's contract; every
    array of the C type and long enough for its size, an output array exactly so:
    tlpgen.contract.Contract.array), then calls the C function. ``raw`` is the bare ctypes
    function, for callers whose buffers were checked once (tlpgen.compiled.Handle)."""

    def __init__(self, lib, spec: dict, con):
        self.name, self.spec, self.contract = spec["name"], spec, con
        self.raw = fn = getattr(lib, spec["name"])
        fn.argtypes = [self._argtype(a["type"]) for a in spec["args"]]
        fn.restype = None if spec["returns"] == "void" else _SCALARS[spec["returns"]]

    def _argtype(self, c_type):
        base = base_type(c_type)
        if base in self.contract.structs:
            return ctypes.POINTER(self.contract.structs[base])
        if c_type == "void **":
            return ctypes.POINTER(ctypes.c_void_p)
        return ctypes.c_void_p if c_type.endswith("*") else _SCALARS[c_type]

    def __call__(self, *args):
        from .contract import ContractError
        spec = self.spec["args"]
        if len(args) != len(spec):
            raise TypeError(f"{self.name} takes {len(spec)} arguments ({', '.join(a['name'] for a in spec)})")
        con, env, keep, call = self.contract, dict(self.contract.constants), [], []
        for value, a in zip(args, spec):
            base = base_type(a["type"])
            if base in con.structs:
                if not isinstance(value, con.structs[base]):
                    raise ContractError(f"{self.name}: argument {a['name']} must be a {base} struct of this process's "
                                        f"contract (tlpgen.contract.contract().struct), got {type(value).__name__}")
                env[a["name"]] = {f: getattr(value, f) for f, t, _ in con.struct_fields[base] if "*" not in t}
            elif "*" not in a["type"]:
                env[a["name"]] = value
        for value, a in zip(args, spec):
            base = base_type(a["type"])
            if a["size"] is not None:
                arr = con.array(f"{self.name}: argument {a['name']}", value, a["type"], size_of(a["size"], env))
                keep.append(arr)
                call.append(arr.ctypes.data)
            elif base in con.structs or a["type"] == "void **":
                if a["type"] == "void **" and not isinstance(value, ctypes.c_void_p):
                    raise ContractError(f"{self.name}: argument {a['name']} must be a ctypes.c_void_p to receive the handle")
                call.append(ctypes.byref(value))
            else:
                call.append(value)
        return self.raw(*call)


class Library:
    """A loaded backend: the generated functions (checked against the manifest) and the driver.
    A library whose source hash or struct layout is not the manifest's is refused."""

    def __init__(self, backend: str = "sympy"):
        self.backend = backend
        self.manifest = man = manifest()
        self.path = library_path(backend)
        try:
            self.lib = ctypes.CDLL(str(self.path))
        except OSError as exc:       # verified yet not loadable (another machine's, a bad linker): once more
            print(f"tlpgen: the cached library {self.path} cannot be loaded ({exc}); rebuilding it", file=sys.stderr)
            for f in (self.path, _digest_path(self.path)):
                f.unlink(missing_ok=True)
            self.path = library_path(backend)
            try:
                self.lib = ctypes.CDLL(str(self.path))
            except OSError as exc2:
                raise BuildError(f"{self.path}: the library built here cannot be loaded ({exc2})") from None
        self._check(man)
        self.parameter_names = [p["name"] for p in man["parameters"]]
        self.n_wet = man["strips"]["n_wet"]
        self.functions, self._raw = {}, {}
        for name, entry in man["functions"].items():
            fn = getattr(self.lib, f"{man['prefix']}_{name}")
            fn.argtypes = [_DOUBLES] * (len(entry["args"]) + 1)
            fn.restype = None
            self.functions[name] = (fn, [(a["name"], a["size"]) for a in entry["args"]], entry["out_size"])
            raw = self.lib[f"{man['prefix']}_{name}"]          # a second prototype, of addresses: call_rows
            raw.argtypes, raw.restype = [ctypes.c_void_p] * (len(entry["args"]) + 1), None
            self._raw[name] = raw
        self.point_functions = {}
        for name, entry in man["point_functions"].items():
            fn = getattr(self.lib, f"{man['prefix']}_{name}")
            fn.argtypes = [_DOUBLES] * len(entry["args"]) + [ctypes.c_long] + [_DOUBLES] * (len(entry["points"]) + 1)
            fn.restype = None
            self.point_functions[name] = (fn, entry)
        con = contract()
        self.driver = {f["name"]: DriverFunction(self.lib, f, con) for f in con.functions.values()}

    def _check(self, man):
        """The library's source hash and its structs' layout against the manifest's."""
        prefix = man["prefix"]
        digest = (ctypes.c_char * (len(man["source_hash"]) + 1)).in_dll(self.lib, f"{prefix}_source_hash").value
        if digest.decode() != man["source_hash"]:
            raise BuildError(f"{self.path} was generated from sources {digest.decode()}, the manifest is "
                             f"{man['source_hash']}: delete it (or the cache) and run again")
        want = contract().layout()
        got = np.zeros(len(want) + 8, dtype=np.int64)
        fn = getattr(self.lib, f"{prefix}_struct_layout")
        fn.argtypes, fn.restype = [ndpointer(np.int64, flags="C_CONTIGUOUS")], ctypes.c_long
        n = fn(got)
        if n != len(want) or [int(v) for v in got[:n]] != want:
            raise BuildError(f"{self.path}: its structs' layout {[int(v) for v in got[:n]]} (sizes and offsets) "
                             f"is not the manifest's {want}: run `make derive`")

    def call(self, name, *args):
        """Evaluate a generated function; each argument's shape is checked against the manifest."""
        fn, spec, n_out = self.functions[name]
        if len(args) != len(spec):
            raise TypeError(f"{name} takes {len(spec)} arguments ({', '.join(a for a, _ in spec)})")
        arrays = []
        for value, (arg, size) in zip(args, spec):
            a = np.ascontiguousarray(value, dtype=np.float64).ravel()
            if a.size != size:
                raise ValueError(f"{name}: argument {arg} has {a.size} values, the manifest says {size}")
            arrays.append(a)
        out = np.empty(n_out)
        fn(*arrays, out)
        return out

    def call_rows(self, name, *args):
        """A generated function at each of n rows of its arguments: an argument of the manifest's
        size is every row's, one of n x size gives each row its own. Returns n x the output.
        The shapes are checked once, not per row (a loop of :meth:`call` pays that every time)."""
        fn, spec, n_out = self.functions[name]
        if len(args) != len(spec):
            raise TypeError(f"{name} takes {len(spec)} arguments ({', '.join(a for a, _ in spec)})")
        arrays, rows = [], None
        for value, (arg, size) in zip(args, spec):
            a = np.ascontiguousarray(value, dtype=np.float64)
            a = a.reshape(1, -1) if a.size == size else a.reshape(-1, size) if a.ndim == 2 and a.shape[1] == size else None
            if a is None:
                raise ValueError(f"{name}: argument {arg} must have {size} values, or rows of them")
            if a.shape[0] > 1:
                if rows not in (None, a.shape[0]):
                    raise ValueError(f"{name}: argument {arg} has {a.shape[0]} rows, another {rows}")
                rows = a.shape[0]
            arrays.append(a)
        rows = rows or 1
        out = np.empty((rows, n_out))
        base = [(a.ctypes.data, a.shape[1] * 8 if a.shape[0] > 1 else 0) for a in arrays]
        raw, o = self._raw[name], out.ctypes.data
        for r in range(rows):
            raw(*[b + r * step for b, step in base], o + r * n_out * 8)
        return out

    def call_points(self, name, *args, **points):
        """A generated point function (a C loop over n points) at arrays of its per-point
        arguments (keywords, by the manifest's names): its outputs, (n_outputs, n) (kind "set" or
        "each", from zero) or (n_outputs,) (kind "sum")."""
        fn, entry = self.point_functions[name]
        scalars = [np.ascontiguousarray(a, dtype=np.float64).ravel() for a in args]
        for a, spec in zip(scalars, entry["args"]):
            if a.size != spec["size"]:
                raise ValueError(f"{name}: argument {spec['name']} has {a.size} values, the manifest says {spec['size']}")
        if sorted(points) != sorted(entry["points"]):
            raise TypeError(f"{name} takes the per-point arguments {', '.join(entry['points'])}")
        cols = [np.ascontiguousarray(points[n], dtype=np.float64).ravel() for n in entry["points"]]
        n = cols[0].size
        if any(c.size != n for c in cols):
            raise ValueError(f"{name}: the per-point arguments must have one value per point")
        out = np.zeros(entry["out_size"] * (1 if entry["kind"] == "sum" else n))
        fn(*scalars, n, *cols, out)
        return out if entry["kind"] == "sum" else out.reshape(entry["out_size"], n)


def load(backend: str = "sympy") -> Library:
    """The loaded library of a backend (built on first use, then shared by every thread); a
    backend that is none is one InputError (:func:`check_backend`, before the cache's key)."""
    return _load(check_backend(backend))


@once
def _load(backend: str) -> Library:
    return Library(backend)
