"""Ctrl-C (and SIGTERM) during a long integration: the C call runs in a worker thread while the
main thread waits in short slices, so that Python's signal handling still runs; on an interrupt
it raises the process's stop flag, which every running integration reads at each step
(tlp_out.stop: derivation/contract.py), waits the step out and re-raises. The run's files are
then never started, so nothing is half-written."""
from __future__ import annotations

import os
import signal
import sys
import threading
import time

import numpy as np

STOP = np.zeros(1, dtype=np.intc)   # the process's stop flag, shared by every run's tlp_out.stop
WAIT = 0.1                          # s between the main thread's looks at the worker (and the signals)
QUIET = 2.0                         # s of a run before its progress is shown


def call(fn, *args, progress=None):
    """fn(*args) (a C integration), interruptible from the main thread: on KeyboardInterrupt the
    stop flag is raised until fn returns, then the interrupt goes on. ``progress``: (a
    one-element array the run writes its time into, the run's duration s, what to call it), shown
    on stderr (tlpgen.progress) once the run has taken QUIET s."""
    if threading.current_thread() is not threading.main_thread():
        return fn(*args)                  # a sweep's worker: the main thread holds the interrupt
    out, failure, phase, lock, finished = [], [], ["new"], threading.Lock(), threading.Event()

    def work():
        with lock:                        # the main thread may have given up before this thread began
            if phase[0] == "cancelled":
                return
            phase[0] = "running"
        try:
            out.append(fn(*args))
        except BaseException as exc:      # handed to the main thread
            failure.append(exc)
        finally:
            finished.set()
    worker = threading.Thread(target=work, daemon=True)
    t0, bar = time.perf_counter(), None
    try:
        worker.start()
        while not finished.wait(WAIT):
            if progress is not None and time.perf_counter() - t0 > QUIET:
                reached, total, what = progress
                if bar is None:
                    from .progress import Progress
                    bar = Progress(int(total), what, tick=max(1, int(total) // 20))
                bar.to(int(reached[0]))
    except KeyboardInterrupt:
        STOP[0] = 1
        raise
    finally:
        with lock:
            began = phase[0] == "running"
            phase[0] = "cancelled" if not began else phase[0]
        if began:                         # never leave while C still works on the caller's arrays
            _wait_out(finished)
        STOP[0] = 0
        if bar is not None:
            bar.close()
    if failure:
        raise failure[0]
    return out[0]


def _wait_out(finished):
    """Wait for a running integration to return, whatever interrupts come meanwhile: each one
    raises the stop flag again."""
    while not finished.is_set():
        try:
            finished.wait()
        except KeyboardInterrupt:
            STOP[0] = 1


class stopping:
    """A block (a sweep's wait for its cases) that, when interrupted, raises the stop flag for
    every run still going until the block has been left and its runs have returned."""

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if kind is not None and issubclass(kind, KeyboardInterrupt):
            STOP[0] = 1
        return False

    @staticmethod
    def done():
        """The interrupted runs have all returned: the flag down again for the runs that follow."""
        STOP[0] = 0


def end_with_parent(parent: int | None = None, sig: int = signal.SIGTERM) -> None:
    """Linux: this (child) process gets ``sig`` when its parent dies (prctl PR_SET_PDEATHSIG), so
    that a SIGKILLed command leaves no orphan working on (a BEM solve, a figure being drawn);
    ``parent``: the pid it was started by, and if that is already gone, exit now (it died before
    the call). Elsewhere nothing: the child ends at its pipe's end or finishes."""
    if sys.platform.startswith("linux"):
        import ctypes
        PR_SET_PDEATHSIG = 1
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if parent is not None and os.getppid() != parent:
        sys.exit(1)
