"""Errors that tlpgen raises for bad input and failed runs, each with one clear message."""
import math
import numbers


class InputError(ValueError):
    """Bad user input: the message names the field, the value and the allowed range."""


def check_number(name: str, value, allowed: str = "a number", ok=lambda v: True, unit: str = "") -> float:
    """``value`` as a float when it is a finite real number (NumPy's too; not a bool) for which
    ``ok`` holds, else one InputError naming the field: "name = value unit: must be allowed"."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or not ok(value):
        raise InputError(f"{name} = {value!r}{' ' + unit if unit else ''}: must be {allowed}")
    return float(value)


class BuildError(RuntimeError):
    """The generated C could not be compiled or loaded (the compiler's stderr is in the message)."""


class SimulationError(RuntimeError):
    """A run stopped early (non-finite state, step-size collapse); carries the time and the state."""

    def __init__(self, message, t=None, y=None, result=None):
        super().__init__(message)
        self.t = t
        self.y = y
        self.result = result
