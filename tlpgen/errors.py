"""Errors that tlpgen raises for bad input and failed runs, each with one clear message."""


class InputError(ValueError):
    """Bad user input: the message names the field, the value and the allowed range."""


class BuildError(RuntimeError):
    """The generated C could not be compiled or loaded (the compiler's stderr is in the message)."""


class SimulationError(RuntimeError):
    """A run stopped early (non-finite state, step-size collapse); carries the time and the state."""

    def __init__(self, message, t=None, y=None, result=None):
        super().__init__(message)
        self.t = t
        self.y = y
        self.result = result
