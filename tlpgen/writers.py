"""Time-history files: OpenFAST's text .out and binary .outb, and CSV, at disk speed.

The text writers format every value the same way, d.dddddddde+XX (9 significant digits; the
exponent in two digits), by integer arithmetic and table look-ups on whole NumPy arrays instead
of one Python format per value, which is what makes a 3-hour run's 216,001 rows take a second rather than a
minute. A value outside that form (a non-finite one, or |x| >= 1e99) sends its block through
Python's own formatting, so the file is right whatever it holds; values below 1e-99 in
magnitude are written as 0.

.out follows OpenFAST's layout as openfast-io reads it (``FASTOutputFile``): eight header lines,
the description on line 5, the channel names on line 7 and their units, in parentheses, on line
8, then tab-separated rows. .outb is OpenFAST's binary format with FileID 4
(FileFmtID_ChanLen_In): each channel packed into int16 with its own scale and offset, as
OpenFAST writes it, so a value comes back to within half a step of its channel's range / 65535.
Every file is written through a temporary file renamed over it (tlpgen.files.atomic).
"""
from __future__ import annotations

import datetime
import struct
from pathlib import Path

import numpy as np

from .contract import contract
from .files import atomic

FORMATS = ("out", "outb", "csv")
BLOCK = 50_000        # rows formatted at once (bounds the memory of the text)
INT16_MIN, INT16_MAX = -32768, 32767
POW10 = 10.0 ** np.arange(-100, 101)


def _words(strings):
    """4-byte strings as uint32 words (in the machine's byte order: written back, the same bytes)."""
    return np.frombuffer("".join(strings).encode(), dtype=np.uint32)


# A value is 16 bytes, four words: [sign, d0, ".", d1] [d2 .. d5] [d6 d7 d8 "e"] [sign, x1, x2, sep]
HEAD = _words([f"{s}{d // 10}.{d % 10}" for s in " -" for d in range(100)])    # sign, first two digits
MIDDLE = _words([f"{i:04d}" for i in range(10000)])
TAIL = _words([f"{i:03d}e" for i in range(1000)])


def _exponents(sep):
    """The exponent word per e = -99 .. 99, ending in sep."""
    return _words([f"{'-' if e < 0 else '+'}{abs(e):02d}{sep}" for e in range(-99, 100)])


def _exponent_split(x):
    """(mantissa digits as an integer in [10^8, 10^9), decimal exponent) of x > 0: x = m 10^(e - 8)."""
    e = np.floor(np.log10(x)).astype(np.int64)
    m = np.rint(x / POW10[e + 100] * 1e8).astype(np.int64)
    low = m < 10 ** 8                              # log10 rounded up: one decade less
    e[low] -= 1
    high = m >= 10 ** 9                            # rounding reached the next decade (or log10 rounded down)
    e[high] += 1
    redo = low | high
    if np.any(redo):
        m[redo] = np.rint(x[redo] / POW10[e[redo] + 100] * 1e8).astype(np.int64)
        m = np.where(m >= 10 ** 9, m // 10, m)     # 9.999999995... rounded up at the boundary
    return m, e


def format_block(data, sep: str) -> bytes:
    """Rows of ``data`` (2-D float) as text, each value d.dddddddde+XX after a sign column (16
    characters with its separator ``sep``), one line per row: four table look-ups of 4-byte
    words per value."""
    a = np.asarray(data, dtype=float)
    if a.size == 0:
        return b""
    x = np.abs(a)
    if not np.all(np.isfinite(a)) or np.any(x >= 1e99):
        row = sep.join(["%.8e"] * a.shape[1]) + "\n"
        return "".join(row % tuple(r) for r in a.tolist()).encode()
    zero = x < 1e-99
    m, e = _exponent_split(np.where(zero, 1.0, x))
    m = np.where(zero, 0, m).astype(np.int32)
    e = np.where(zero, 0, e)
    q = m // 1000                                  # d0 .. d5
    top = q // 10000                               # d0 d1
    out = np.empty(a.shape + (4,), np.uint32)
    out[..., 0] = HEAD[np.where((a < 0) & ~zero, 100, 0) + top]
    out[..., 1] = MIDDLE[q - top * 10000]
    out[..., 2] = TAIL[m - q * 1000]
    out[..., :-1, 3] = _exponents(sep)[e[:, :-1] + 99]
    out[:, -1, 3] = _exponents("\n")[e[:, -1] + 99]
    return out.tobytes()


def _write_rows(fh, data, sep):
    for i in range(0, len(data), BLOCK):
        fh.write(format_block(data[i:i + BLOCK], sep))


def _columns(channels):
    names = [c[0] for c in channels]
    units = [c[1] for c in channels]
    data = np.column_stack([np.asarray(c[2], float) for c in channels])
    return names, units, data


def columns(res):
    """(name, "(unit)", values) of every column a run's files hold, from the contract: the time,
    the states, then every channel (contract().channels), under the names OpenFAST gives them
    where it has one; angles in degrees, as OpenFAST writes them; a leg's tension once per tether
    ("{tether}" in its name, numbered 1 to n_t)."""
    from .display import shown
    c = contract()
    out = [("Time", "(s)", res.t)]
    tables = [(c.states, res.y)] + ([(c.channels, res.chan)] if res.has_channels else [])
    for slots, data in tables:
        for i, name in enumerate(slots.names):
            values, unit = shown(slots.kinds[name], slots.units[name], data[:, i])
            file_name = slots.file_names[name]
            if "{tether}" not in file_name:
                out.append((file_name, f"({unit})", values))
                continue
            leg, per = int(name.rsplit("leg", 1)[1]), res.platform.n_tethers // c.n_legs
            out += [(file_name.format(tether=j), f"({unit})", values) for j in range((leg - 1) * per + 1, leg * per + 1)]
    return out


def write_result(res, stem, formats=("out", "csv")) -> list:
    """A run's files of ``formats`` (FORMATS) at ``stem`` plus each extension."""
    from .errors import InputError
    from .files import check_targets
    try:
        formats = (formats,) if isinstance(formats, str) else tuple(formats)
    except TypeError:
        formats = (formats,)
    bad = [f for f in formats if not isinstance(f, str) or f not in FORMATS]
    if bad:
        raise InputError(f"format {bad[0]!r}: must be among {', '.join(FORMATS)}")
    if not isinstance(stem, (str, Path)) or not Path(stem).name or str(stem).endswith(("/", "\\")):
        raise InputError(f"stem = {stem!r}: must be a path and a file name (the extensions are added)")
    paths = check_targets([Path(f"{stem}.{f}") for f in dict.fromkeys(formats)])   # all of them before the first
    cols, writer = columns(res), {"out": write_out, "outb": write_outb, "csv": lambda c, p, d: write_csv(c, p)}
    return [writer[p.suffix[1:]](cols, p, res.describe()) for p in paths]


def write_out(channels, path, description: str) -> Path:
    """OpenFAST's text output: 8 header lines (the description on line 5, names on line 7,
    units on line 8), then tab-separated rows. channels: (name, "(unit)", values) per column."""
    names, units, data = _columns(channels)
    from .version import version
    stamp = datetime.datetime.now().strftime("%d-%b-%Y at %H:%M:%S")
    head = ["", f"Predictions were generated on {stamp} using tlpgen {version()}",
            "linked with the tlpgen generated library (a 3-DOF TLP model; see MODEL.md)", "",
            description.replace("\n", " "), "", "\t".join(names), "\t".join(units)]
    path = Path(path)
    with atomic(path) as fh:
        fh.write(("\n".join(head) + "\n").encode())
        _write_rows(fh, data, "\t")
    return path


def write_csv(channels, path) -> Path:
    """CSV: a row of names, a row of units (without parentheses), then the rows."""
    names, units, data = _columns(channels)
    path = Path(path)
    with atomic(path) as fh:
        fh.write((",".join(names) + "\n" + ",".join(u.strip("()") for u in units) + "\n").encode())
        _write_rows(fh, data, ",")
    return path


def pack_int16(data):
    """OpenFAST's int16 packing of each column: scale = 65535 / (max - min) (1 for a constant
    column), offset = -32768 - scale min; packed = round(scale x + offset). Returns (packed
    int16, scale float32, offset float32); x comes back as (packed - offset) / scale."""
    lo, hi = data.min(axis=0), data.max(axis=0)
    span = hi - lo
    scale = np.where(span > 0, (INT16_MAX - INT16_MIN) / np.where(span > 0, span, 1.0), 1.0).astype(np.float32)
    offset = (INT16_MIN - scale.astype(float) * lo).astype(np.float32)
    packed = np.clip(np.rint(data * scale.astype(float) + offset.astype(float)), INT16_MIN, INT16_MAX).astype("<i2")
    return packed, scale, offset


def write_outb(channels, path, description: str) -> Path:
    """OpenFAST's binary output, FileID 4: the time as first time and increment (uniform), the
    other channels packed into int16 (:func:`pack_int16`)."""
    names, units, data = _columns(channels)
    if names[0] != "Time":
        raise ValueError("the first channel of an .outb is Time")
    t, values = data[:, 0], data[:, 1:]
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    packed, scale, offset = pack_int16(values)
    length = max(10, max(len(n) for n in names), max(len(u) for u in units))
    desc = description.encode("ascii", "replace")
    with atomic(path) as fh:
        fh.write(struct.pack("<hhii", 4, length, values.shape[1], len(t)))
        fh.write(struct.pack("<dd", float(t[0]) if len(t) else 0.0, dt))
        fh.write(scale.astype("<f4").tobytes() + offset.astype("<f4").tobytes())
        fh.write(struct.pack("<i", len(desc)) + desc)
        for text in names + units:
            fh.write(text.encode("ascii", "replace")[:length].ljust(length))
        fh.write(packed.tobytes())
    return Path(path)
