"""Files the tool reads and writes, through one layer that does not trust them:

- a file is read only if it is a regular file (not a FIFO, a device or a folder, which would hang
  a reader or never end), only up to a size limit, opened without blocking (:func:`read_bytes`);
- a file is written whole or not at all: into a temporary file beside it, created exclusively
  under an unpredictable name (a link planted at a temporary's name cannot redirect it), then
  renamed over the target, which replaces a link there rather than writing through it
  (:func:`atomic`); what a killed writer left is removed by the next (:func:`remove_stale`),
  never through a link;
- output folders are made and checked before any work (:func:`output_dir`), names made from
  user text stay inside them (:func:`safe_name`).
"""
from __future__ import annotations

import contextlib
import math
import os
import secrets
import stat
from pathlib import Path

from .errors import InputError, shown

READ_LIMIT = 64 * 2 ** 20      # bytes of an input file (a platform, a sweep, a spectrum, a record): 64 MiB


def safe_name(text, default: str = "run") -> str:
    """A file name made from user text (a platform's name, a sweep's): letters, digits, '-', '_'
    and '.' only, never a path, never hidden, at most 80 characters."""
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in str(text)).strip("._") or default
    return safe[:80]


NAME_MAX = 80   # characters of a sweep's or an optimisation's name (its folder's, safe_name's limit)


def check_name(value, where: str) -> str:
    """A sweep's or an optimisation's ``name``: a scalar (text, a number or a date as Python
    writes it) of at most NAME_MAX printable characters holding a letter or a digit (it names the
    output folder), else one InputError naming ``where``."""
    import datetime
    if isinstance(value, bool) or not isinstance(value, (str, int, float, datetime.date)) or \
            (isinstance(value, float) and not math.isfinite(value)):
        raise InputError(f"{where}.name = {shown(value)}: must be text (it names the output folder)")
    text = str(value)
    if len(text) > NAME_MAX or not text.isprintable():
        raise InputError(f"{where}.name = {shown(value)}: must be at most {NAME_MAX} printable characters (it names "
                         "the output folder)")
    if not any(c.isalnum() for c in text):
        raise InputError(f"{where}.name = {shown(value)}: must hold a letter or a digit (it names the output folder)")
    return text


def output_dir(path, option: str = "--out") -> Path:
    """An output folder made (with its parents) and checked writable before any work, by writing
    and removing a probe file in it (which, unlike a permission check, also holds for root and
    read-only file systems), or one message naming the option: no name, a file, a link that leads
    nowhere, it cannot be made, it cannot be written."""
    if not str(path).strip():
        raise InputError(f"{option} {str(path)!r}: must name a folder (an empty name would write into the current one)")
    path = Path(path)
    try:
        if path.is_symlink() and not path.exists():
            raise InputError(f"{option} {path}: is a symbolic link that leads nowhere (dangling, or a loop)")
        if path.exists() and not path.is_dir():
            raise InputError(f"{option} {path}: is a file, not a folder")
        path.mkdir(parents=True, exist_ok=True)
        probe = path / _temporary(Path("probe"))
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600))
        os.unlink(probe)
    except OSError as exc:
        raise InputError(f"{option} {path}: cannot be written ({exc.strerror or exc})") from None
    return path


def own_folder(path, what: str) -> Path:
    """A folder the tool makes inside an output folder (a sweep's cases/): made, and refused if it
    is a link (what is written or removed there would go elsewhere)."""
    path = Path(path)
    if path.is_symlink():
        raise InputError(f"{what} {path}: is a symbolic link; it must be a folder of its own (remove the link)")
    return output_dir(path, what)


def read_bytes(path, what: str, limit: int = READ_LIMIT) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, or one InputError naming ``what``
    and the file: missing, unreadable, not a regular file (a FIFO, a device, a folder), too large."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise InputError(f"{what} {path!r}: must be a file's path")
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise InputError(f"{what} {path}: cannot be read ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode) else \
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else "not a regular file"
            raise InputError(f"{what} {path}: is {kind}, not a regular file")
        if info.st_size > limit:
            raise InputError(f"{what} {path}: is {info.st_size / 2 ** 20:.3g} MiB, more than the {limit / 2 ** 20:g} MiB "
                             "such a file may be")
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:
            raise InputError(f"{what} {path}: grew past {limit / 2 ** 20:g} MiB while it was read")
        return b"".join(chunks)
    except OSError as exc:
        raise InputError(f"{what} {path}: cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def read_text(path, what: str, limit: int = READ_LIMIT) -> str:
    """:func:`read_bytes` as UTF-8 text (a file that is not text is refused, naming it)."""
    try:
        return read_bytes(path, what, limit).decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{what} {path}: is not a text file (not UTF-8)") from None


def _temporary(path: Path) -> str:
    return f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"


@contextlib.contextmanager
def atomic(path, mode: str = "wb"):
    """Open ``path`` for writing through a temporary file beside it, created exclusively (O_EXCL,
    no link followed) and renamed over the target when the block ends; an interrupted or failed
    write leaves the old file (or none), never half of one, and removes its temporary."""
    path = check_target(path)
    remove_stale(path.parent, path.name)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    tmp = path.with_name(_temporary(path))
    try:
        fd = os.open(tmp, flags, 0o644)
    except OSError as exc:         # named by the file it was for, not its temporary
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError) and not isinstance(exc, InterruptedError):
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise


def check_target(path) -> Path:
    """``path`` as a file tlpgen may write: a new name, a regular file, or a link (replaced, never
    written through); a folder, a device, a FIFO or a socket there is refused (renaming over it
    would destroy it: /dev/full is a device)."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise InputError(f"output file {path!r}: must be a path")
    path = Path(path)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    if stat.S_ISLNK(info.st_mode) or stat.S_ISREG(info.st_mode):
        return path
    kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode) else "a device" if (
        stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)) else "not a regular file"
    raise InputError(f"{path}: is {kind} where this file goes; tlpgen does not write over it (remove or rename it)")


def check_targets(paths):
    """Every file a command will write checked before the first is written (:func:`check_target`)."""
    return [check_target(p) for p in paths]


def remove_stale(folder, name: str = "*"):
    """Temporary files of :func:`atomic` in ``folder`` (of the file ``name``, or of any) left by
    processes that were killed while writing them; a live process's are left alone, and only
    regular files are removed (a link is not followed)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        if not (entry.name.startswith(".") and entry.name.endswith(".tmp")):
            continue
        if name != "*" and not entry.name.startswith(f".{name}."):
            continue
        try:
            pid = int(entry.name[:-len(".tmp")].rsplit(".", 2)[-2])
            if not entry.is_file(follow_symlinks=False):
                continue
            os.kill(pid, 0)                  # alive: its file, leave it
        except ProcessLookupError:
            with contextlib.suppress(OSError):
                os.unlink(entry.path)
        except (ValueError, IndexError, PermissionError, OSError):
            pass


def remove_files(folder, suffix: str):
    """The regular files of ``folder`` ending in ``suffix`` removed (never through a link: the
    folder must be the tool's own, :func:`own_folder`)."""
    with contextlib.suppress(FileNotFoundError):
        for entry in os.scandir(folder):
            if entry.name.endswith(suffix) and entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)


def remove_named(folder, names):
    """The regular files of ``folder`` with these names removed (a link of that name is left: it
    is not the tool's to remove, nor to follow)."""
    for name in names:
        path = Path(folder) / name
        if path.is_file() and not path.is_symlink():
            path.unlink()


def atomic_write(path, data: bytes) -> Path:
    """Write bytes whole or not at all (:func:`atomic`)."""
    with atomic(path) as fh:
        fh.write(data)
    return Path(path)


FIGURE_FORMATS = ("png", "pdf", "svg")


def figure(*grid, figsize=None, margins=None, **subplots):
    """(a matplotlib Figure, its axes as ``Figure.subplots(*grid, **subplots)`` gives them),
    without pyplot: no GUI backend and no figure manager, so nothing to close and pyplot's import
    (about 0.4 s) saved; :func:`save_figure` draws it with the format's own canvas (Agg for PNG).
    ``margins``: (left, bottom, right, top, space between axes), inches, a fixed layout instead
    of ``tight_layout``'s (which draws the figure once more to measure it)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    if margins is not None:
        (w, h), (left, bottom, right, top, space) = fig.get_size_inches(), margins
        rows, cols = (tuple(grid) + (1, 1))[:2]
        # matplotlib's spaces are fractions of an axes' width and height
        width, height = (w - left - right - (cols - 1) * space) / cols, (h - bottom - top - (rows - 1) * space) / rows
        fig.subplots_adjust(left=left / w, bottom=bottom / h, right=1 - right / w, top=1 - top / h,
                            wspace=space / width, hspace=space / height)
    return fig, fig.subplots(*grid, **subplots)


def fit_text(text: str, width_in: float, fontsize: float) -> str:
    """``text`` wrapped at spaces to lines that fit ``width_in`` inches at ``fontsize`` points (a
    character about 0.55 of the size wide): a title on a fixed layout is not clipped at the edges."""
    import textwrap
    per_line = max(20, int(width_in * 72 / (0.55 * fontsize)))
    return "\n".join(textwrap.fill(line, per_line) for line in text.split("\n"))


def save_figure(fig, path, dpi: int = 100) -> Path:
    """A :func:`figure` saved whole or not at all (:func:`atomic`), as its name's suffix says
    (FIGURE_FORMATS)."""
    path = check_target(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"figure {path}: its name must end in .{', .'.join(FIGURE_FORMATS)}")
    with atomic(path) as fh:
        fig.savefig(fh, format=fmt, dpi=dpi)
    return Path(path)





class FigureProcess:
    """Figures drawn by other processes while this one goes on: one started (forked) first
    imports matplotlib (about 0.4 s) while the caller computes what to draw, then forks a second
    (matplotlib already imported: no second import to wait for); :meth:`submit` hands them in turn
    a module-level function and its arguments (pickled), :meth:`results` gives what the functions
    returned in the order submitted, or raises the first exception one raised. Where a fork is
    not safe (no fork on the platform, or threads running, which a fork would not copy) each
    function runs in this process when submitted: the same files either way. A context manager:
    the processes are ended on exit."""

    def __init__(self, processes: int = 2):
        import multiprocessing
        import threading
        self._conns, self._jobs, self._inline, self._proc = [], [], [], None
        if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
            ctx = multiprocessing.get_context("fork")
            pipes = [ctx.Pipe() for _ in range(processes)]
            self._conns = [mine for mine, _ in pipes]
            # the processes close their copies of this side's ends, or would never read the pipes' ends
            self._proc = ctx.Process(target=_figure_workers, args=([c for _, c in pipes], self._conns), daemon=True)
            self._proc.start()
            for _, child in pipes:
                child.close()

    def submit(self, fn, *args) -> None:
        if not self._conns:
            self._inline.append(fn(*args))
            return
        conn = self._conns[len(self._jobs) % len(self._conns)]
        conn.send((fn, args))
        self._jobs.append(conn)

    def results(self) -> list:
        if not self._conns:
            return self._inline
        answers = []
        for conn in self._jobs:
            try:
                answers.append(conn.recv())
            except EOFError:
                self._proc.join(5.0)
                code = self._proc.exitcode            # the first process's (the second is its child)
                raise RuntimeError("a figure process ended without an answer"
                                   + (f" (exit code {code})" if code is not None else "")) from None
        self._jobs = []
        for ok, value in answers:
            if not ok:
                raise value
        return [value for _, value in answers]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        for conn in self._conns:
            conn.close()                        # the processes, waiting for work, read the end and leave
        if self._proc is not None:
            self._proc.join(5.0)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join()
        return False


def _figure_workers(conns, parent_ends) -> None:
    """:class:`FigureProcess`'s processes: the caller's ends closed, matplotlib imported, one
    process forked per further pipe, and each serving its pipe: (function, arguments) run until
    the pipe ends, each one's value or exception sent back."""
    import pickle
    import signal
    from .interrupt import end_with_parent
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # an interrupt is the caller's: it ends the pipes
    end_with_parent(sig=signal.SIGKILL)               # a caller killed outright leaves nothing drawing
    for end in parent_ends:
        end.close()
    import matplotlib.backends.backend_agg  # noqa: F401  (the imports the drawing waits for, made now)
    import matplotlib.figure  # noqa: F401
    children, mine = [], conns[0]
    for conn in conns[1:]:
        pid = os.fork()
        if pid == 0:
            mine, children = conn, []
            end_with_parent(sig=signal.SIGKILL)
            break
        children.append(pid)
    for conn in conns:
        if conn is not mine:
            conn.close()
    while True:
        try:
            fn, args = mine.recv()
        except (EOFError, OSError):         # the caller is done, or gone
            break
        try:
            answer = (True, fn(*args))
        except BaseException as exc:        # sent back, to be raised there
            answer = (False, exc)
        try:
            try:
                mine.send(answer)
            except (pickle.PicklingError, TypeError, AttributeError):
                mine.send((False, RuntimeError(f"figure process: {answer[1]!r}")))
        except OSError:                     # the caller is gone (interrupted, killed): nothing to say
            break
    if mine is not conns[0]:
        os._exit(0)
    for pid in children:
        os.waitpid(pid, 0)
