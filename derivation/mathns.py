"""A small math namespace over which the model is written once and built in two engines.

``SymPyMath`` builds SymPy expressions, ``CasadiMath`` builds CasADi SX graphs. The model
functions in :mod:`derivation.model` call only what is here.
"""
from __future__ import annotations

import math


class SymPyMath:
    """SymPy engine: exact symbols, Piecewise for branches."""
    name = "sympy"

    def __init__(self):
        import sympy as sp
        self.sp = sp
        self.pi = sp.pi
        self.sin, self.cos, self.sqrt = sp.sin, sp.cos, sp.sqrt
        self.exp, self.log, self.fabs = sp.exp, sp.log, sp.Abs
        self.cosh, self.sinh, self.tanh = sp.cosh, sp.sinh, sp.tanh

    def symbol(self, name):
        return self.sp.Symbol(name)

    def const(self, value):
        """A floating-point constant (Gauss nodes and weights): kept at full double precision."""
        return self.sp.Float(value, 17)

    def if_else(self, cond, a, b):
        return self.sp.Piecewise((a, cond), (b, True))

    def fmin(self, a, b):
        return self.sp.Min(a, b)

    def reciprocal(self, x):
        """1/x kept as a reciprocal (SymPy would turn 1/exp(a) into a second exp(-a))."""
        return 1 / self.sp.UnevaluatedExpr(x)

    def fmax(self, a, b):
        return self.sp.Max(a, b)

    def jacobian(self, exprs, vars_):
        """d exprs / d vars, row-major flat list."""
        return list(self.sp.Matrix(exprs).jacobian(vars_))

    def jacobian_at_zero(self, exprs, vars_):
        """d exprs / d vars evaluated at vars = 0 (list of rows)."""
        zero = {v: 0 for v in vars_}
        return [[self.sp.diff(e, v).subs(zero) for v in vars_] for e in exprs]


class CasadiMath:
    """CasADi engine: SX scalars."""
    name = "casadi"

    def __init__(self):
        import casadi as ca
        self.ca = ca
        self.pi = math.pi
        self.sin, self.cos, self.sqrt = ca.sin, ca.cos, ca.sqrt
        self.exp, self.log, self.fabs = ca.exp, ca.log, ca.fabs
        self.cosh, self.sinh, self.tanh = ca.cosh, ca.sinh, ca.tanh

    def symbol(self, name):
        return self.ca.SX.sym(name)

    def const(self, value):
        return float(value)

    def if_else(self, cond, a, b):
        return self.ca.if_else(cond, a, b)

    def fmin(self, a, b):
        return self.ca.fmin(a, b)

    def reciprocal(self, x):
        return 1 / x

    def fmax(self, a, b):
        return self.ca.fmax(a, b)

    def jacobian(self, exprs, vars_):
        """d exprs / d vars, row-major flat list."""
        J = self.ca.jacobian(self.ca.vertcat(*exprs), self.ca.vertcat(*vars_))
        return [J[i, j] for i in range(len(exprs)) for j in range(len(vars_))]

    def jacobian_at_zero(self, exprs, vars_):
        """d exprs / d vars evaluated at vars = 0 (list of rows)."""
        ca = self.ca
        x = ca.vertcat(*vars_)
        J = ca.substitute(ca.jacobian(ca.vertcat(*exprs), x), x, ca.DM.zeros(len(vars_)))
        return [[J[i, j] for j in range(len(vars_))] for i in range(len(exprs))]


def engine(name):
    """The math namespace by name: "sympy" or "casadi"."""
    return {"sympy": SymPyMath, "casadi": CasadiMath}[name]()
