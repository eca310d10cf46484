"""Module-level functions for tlpgen.files.FigureProcess's test (a forked process runs them by
name): tests/test_verdict.py."""
import os

from tlpgen import InputError


def pid_and(x):
    return os.getpid(), x


def refuse(x):
    raise InputError(f"figure: {x}")


def die(x):
    os._exit(3)
