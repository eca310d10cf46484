"""What a job will take, estimated before any of it is spent: memory from every large array it
will allocate (:func:`check_memory`, called where the arrays are made: a run's output rows, a sea's
frequency bins, a turbulence record, a kinematics grid), and a run's work from the right-hand
sides it must evaluate at this machine's measured cost of one (:func:`run_work`). Each estimate
names what drives it and the option that lowers it; a need past the limit is refused before
anything is allocated or run, a long run is announced."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass

from .errors import InputError

MEMORY_SHARE = 0.8          # the largest share of the available memory a job may ask for
WORK_NOTE = 60.0            # s: a run estimated to take longer says so first (on stderr, with progress)
WORK_LIMIT = 24 * 3600.0    # s: a run estimated to take longer is refused (assumption: a day; split it)


@dataclass(frozen=True)
class Need:
    """An allocation a job will make: what it holds, its bytes, and the option that makes it smaller."""
    what: str
    nbytes: float
    remedy: str


def available_memory():
    """Bytes of memory available to a new allocation (Linux: MemAvailable, or the address space
    left under an RLIMIT_AS limit if that is smaller; else None)."""
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        import resource
        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as fh:
                used = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            avail = max(0, soft - used) if avail is None else min(avail, max(0, soft - used))
    except (ImportError, OSError, ValueError):
        pass
    return avail


def check_memory(*needs: Need):
    """Refuse a job whose allocations together exceed MEMORY_SHARE of the available memory, with
    one message: the largest need, what drives it, and the option that lowers it."""
    total = float(sum(n.nbytes for n in needs))
    avail = available_memory()
    if avail is not None and not total <= MEMORY_SHARE * avail:     # NaN or infinite needs are refused too
        big = max(needs, key=lambda n: n.nbytes)
        also = f" (with the rest, {total / 2 ** 30:.3g} GiB)" if len(needs) > 1 and big.nbytes < total else ""
        raise InputError(f"{big.what}: needs {big.nbytes / 2 ** 30:.3g} GiB{also}, more than {MEMORY_SHARE:.0%} of "
                         f"the {avail / 2 ** 30:.3g} GiB available; {big.remedy}")


def rhs_cost(handle) -> float:
    """Seconds one right-hand side of a run takes on this machine: timed on the run's own handle
    (its sea, kinematics and tables), over enough evaluations to take a millisecond."""
    import numpy as np
    n, elapsed = 8, 0.0
    while True:
        t, y = np.linspace(0.0, 1.0, n), np.zeros((n, handle.n_state))
        t0 = time.perf_counter()
        handle.rhs_many(t, y)
        elapsed = time.perf_counter() - t0
        if elapsed > 1e-3 or n >= 4096:
            return elapsed / n
        n *= 8


def run_work(n_rhs: float, cost: float, what: str, remedy: str, announce: bool = False) -> float:
    """A run's work: ``n_rhs`` right-hand sides (a lower bound for an adaptive step) of ``cost`` s
    each. Refused past WORK_LIMIT with ``remedy``; with ``announce``, a run past WORK_NOTE says so
    on stderr before it starts. Returns the estimate, s."""
    seconds = n_rhs * cost
    if not seconds <= WORK_LIMIT:
        raise InputError(f"{what}: would take at least {duration_text(seconds)} on this machine ({n_rhs:.3g} right-hand "
                         f"sides of {cost * 1e6:.3g} us), more than the {duration_text(WORK_LIMIT)} a run may; {remedy}")
    if announce and seconds > WORK_NOTE:
        import sys
        print(f"tlpgen: {what}: at least {duration_text(seconds)} of integration ahead ({n_rhs:.3g} right-hand sides); "
              "Ctrl-C stops it", file=sys.stderr, flush=True)
    return seconds


def duration_text(seconds: float) -> str:
    """A duration as people say it: s, min, h or days."""
    if seconds < 10:
        return f"{seconds:.2g} s"          # a short run's fraction of a second, not "0 s"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"
