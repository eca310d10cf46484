"""Forward-mode dual numbers: a value and its tangents (d value / d each seed), carried through
plain arithmetic, so that the parameter map of :class:`tlpgen.params.Derived` and
:func:`tlpgen.inputs.parameter_values` gives its exact derivatives with respect to platform
fields (tlpgen.gradients) from the one code that computes its values. A Dual has no ``float()``:
a function outside this module's arithmetic (``math.sqrt``) refuses it instead of dropping the
tangents; :func:`sqrt` serves both."""
from __future__ import annotations

import math

import numpy as np


class Dual:
    """value + tangent . eps (tangent: an array, one entry per seed)."""
    __slots__ = ("value", "tangent")

    def __init__(self, value, tangent):
        self.value, self.tangent = float(value), np.asarray(tangent, float)

    @staticmethod
    def _parts(x):
        return (x.value, x.tangent) if isinstance(x, Dual) else (x, 0.0)

    def __add__(self, other):
        v, t = self._parts(other)
        return Dual(self.value + v, self.tangent + t)

    __radd__ = __add__

    def __sub__(self, other):
        v, t = self._parts(other)
        return Dual(self.value - v, self.tangent - t)

    def __rsub__(self, other):
        return Dual(other - self.value, -self.tangent)

    def __mul__(self, other):
        v, t = self._parts(other)
        return Dual(self.value * v, self.tangent * v + self.value * t)

    __rmul__ = __mul__

    def __truediv__(self, other):
        v, t = self._parts(other)
        return Dual(self.value / v, (self.tangent * v - self.value * t) / (v * v))

    def __rtruediv__(self, other):
        return Dual(other / self.value, -other * self.tangent / (self.value * self.value))

    def __pow__(self, n):
        if isinstance(n, Dual):
            raise TypeError("Dual ** Dual is not needed by the parameter map")
        return Dual(self.value ** n, n * self.value ** (n - 1) * self.tangent)

    def __neg__(self):
        return Dual(-self.value, -self.tangent)

    def __pos__(self):
        return self

    # a branch follows the value (the map is differentiated on the side it is evaluated)
    def __lt__(self, other):
        return self.value < self._parts(other)[0]

    def __le__(self, other):
        return self.value <= self._parts(other)[0]

    def __gt__(self, other):
        return self.value > self._parts(other)[0]

    def __ge__(self, other):
        return self.value >= self._parts(other)[0]

    def __format__(self, spec):       # an error message formats the value
        return format(self.value, spec)

    def __repr__(self):
        return f"Dual({self.value!r}, {self.tangent!r})"


def sqrt(x):
    """math.sqrt of a float, and of a Dual with its tangents (d sqrt(x) = dx / (2 sqrt(x)))."""
    if isinstance(x, Dual):
        r = math.sqrt(x.value)
        return Dual(r, x.tangent / (2 * r))
    return math.sqrt(x)


def field_scales(values) -> np.ndarray:
    """Each design field's scale, max(|value|, 1) in its unit: a relative change of a field is one
    of its scale (the tangents' directions, the differences' steps, the gradient checks' weights;
    a field at 0 still has a step)."""
    return np.maximum(np.abs(np.asarray(values, float)), 1.0)


def value_and_tangent(x, n: int):
    """(value, tangent of n entries) of a Dual or a plain number (whose tangent is 0)."""
    return (x.value, x.tangent) if isinstance(x, Dual) else (float(x), np.zeros(n))
