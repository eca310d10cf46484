"""Errors that tlpgen raises for bad input and failed runs, each with one clear message."""
import decimal
import math
import numbers


MESSAGE_MAX = 600     # characters of a message: a value quoted whole (a long array's repr) is cut in its middle


class InputError(ValueError):
    """Bad user input: the message names the field, the value and the allowed range, on one line
    of at most MESSAGE_MAX characters whatever value it quotes."""

    def __init__(self, message="", *args):
        if isinstance(message, str):
            message = " ".join(message.split()) if "\n" in message else message
            if len(message) > MESSAGE_MAX:
                message = message[:MESSAGE_MAX - 200] + " ... " + message[-195:]
        super().__init__(message, *args)


def finite(value):
    """``value`` as a float if it is a real number (NumPy's, a Fraction, a Decimal too; not a
    bool) inside the float range, else None: an integer too large for a float (10**400) is not
    finite here."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, decimal.Decimal)):
        return None
    try:
        # a single-precision number as it was written (np.float32(0.1) is 0.1, not 0.100000001)
        v = float(str(value)) if getattr(value, "dtype", None) is not None and value.dtype.itemsize < 8 else float(value)
    except (OverflowError, ValueError):
        return None
    return v if math.isfinite(v) else None


def check_number(name: str, value, allowed: str = "a number", ok=lambda v: True, unit: str = "") -> float:
    """``value`` as a float when it is a finite real number (:func:`finite`) for which ``ok``
    holds, else one InputError naming the field: "name = value unit: must be allowed"."""
    v = finite(value)
    if v is None or not ok(v):
        if v is None and not allowed.startswith(("a ", "an ")) and not any(w in allowed for w in ("number", "integer")):
            # the kind first ('18', true, null given for "from 16 to 24")
            allowed = f"a number, {allowed}"
        raise InputError(f"{name} = {shown(value)}{' ' + unit if unit else ''}: must be {allowed}")
    return v


def as_given(value: float) -> str:
    """A number as short as %g writes it when that is the number, else all its digits (180.0000001
    past a bound of 180 is not shown as 180)."""
    text = f"{value:g}"
    return text if float(text) == value else repr(float(value))


def shown(value) -> str:
    """A value as a message shows it: its repr, cut short (a 10**400 or a long list is not printed whole)."""
    text = " ".join(repr(value).split())          # an array's repr on one line
    return text if len(text) <= 60 else text[:40] + " ... " + text[-10:]


SEED_MAX = 2 ** 32 - 1    # seeds are 32-bit unsigned integers (numpy's SeedSequence takes more: refused, not wrapped)


def check_integer(name: str, value, lo: int, hi: int, what: str = "") -> int:
    """``value`` as an int when it is an integer (NumPy's too; not a bool, not 2.0) from lo to hi,
    else one InputError naming the field: "name = value: must be an integer from lo to hi (what)"."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not lo <= value <= hi:
        raise InputError(f"{name} = {shown(value)}: must be an integer from {lo} to {hi}" + (f" ({what})" if what else ""))
    return int(value)


def check_seed(name: str, value) -> int:
    """``value`` as a seed, an integer from 0 to SEED_MAX, else one InputError naming the field."""
    return check_integer(name, value, 0, SEED_MAX)


class BuildError(RuntimeError):
    """The generated C could not be compiled or loaded (the compiler's stderr is in the message)."""


class SimulationError(RuntimeError):
    """A run stopped early (non-finite state, step-size collapse); carries the time and the state."""

    def __init__(self, message, t=None, y=None, result=None):
        super().__init__(message)
        self.t = t
        self.y = y
        self.result = result


def check_keys(where: str, mapping: dict, allowed) -> dict:
    """A mapping whose keys are all among ``allowed``: the first unknown one refused, naming the
    allowed keys."""
    for key in mapping:
        if key not in allowed:
            raise InputError(f"{where}: unknown key {key!r}; allowed: {', '.join(sorted(allowed))}")
    return mapping


def check_records(where: str, value, allowed, what: str) -> list:
    """A non-empty list of mappings (``what`` says of what), each with keys among ``allowed``."""
    if not isinstance(value, list) or not value or not all(isinstance(v, dict) for v in value):
        raise InputError(f"{where}: must be a non-empty list of {what}")
    for i, v in enumerate(value):
        check_keys(f"{where}[{i + 1}]", v, allowed)
    return value
