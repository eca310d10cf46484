"""A small math namespace over which the model is written once and built in two engines.

``SymPyMath`` builds SymPy expressions, ``CasadiMath`` builds CasADi SX graphs. The model
functions in :mod:`derivation.model` call only what is here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Dag:
    """Outputs written in terms of temporaries: ``temps`` [(symbol, expression)] in order, each
    using only earlier ones, and ``outputs`` (expressions of the arguments and the temporaries)."""
    temps: list
    outputs: list


def _sympy_extrema():
    """fmax, fmin and fabs as SymPy functions that stay unevaluated (SymPy's Max and Min query the
    arguments' assumptions on every construction and substitution, which dominated the
    derivation's time; its Abs differentiates as of a complex argument), print as C's fmax, fmin,
    fabs (branch-free), differentiate to a select, and lambdify to numpy's."""
    import sympy as sp

    class _Extremum(sp.Function):
        nargs = 2

        @classmethod
        def eval(cls, a, b):
            if a.is_Number and b.is_Number:
                return cls._pick(a, b)

        def fdiff(self, argindex=1):
            a, b = self.args
            first = self._first(a, b)
            return sp.Piecewise((1, first), (0, True)) if argindex == 1 else sp.Piecewise((0, first), (1, True))

    class fmax(_Extremum):
        _pick = staticmethod(lambda a, b: sp.Max(a, b))
        _first = staticmethod(lambda a, b: a >= b)

    class fmin(_Extremum):
        _pick = staticmethod(lambda a, b: sp.Min(a, b))
        _first = staticmethod(lambda a, b: a <= b)

    class fabs(sp.Function):
        """|x| of a real x, whose derivative is the sign (SymPy's Abs takes x complex: re and im)."""
        nargs = 1

        @classmethod
        def eval(cls, x):
            if x.is_Number:
                return abs(x)

        def fdiff(self, argindex=1):
            return sp.Piecewise((1, self.args[0] >= 0), (-1, True))
    return fmax, fmin, fabs


class SymPyMath:
    """SymPy engine: exact symbols, Piecewise for branches."""
    name = "sympy"
    _fmax = _fmin = _fabs = None

    def __init__(self):
        import sympy as sp
        self.sp = sp
        if SymPyMath._fmax is None:   # one class of each for every namespace: expressions stay comparable
            SymPyMath._fmax, SymPyMath._fmin, SymPyMath._fabs = _sympy_extrema()
        self.pi = sp.pi
        self.sin, self.cos, self.sqrt = sp.sin, sp.cos, sp.sqrt
        self.exp, self.log, self.fabs = sp.exp, sp.log, SymPyMath._fabs

    def symbol(self, name):
        return self.sp.Symbol(name)

    def const(self, value):
        """A floating-point constant (Gauss nodes and weights): kept at full double precision."""
        return self.sp.Float(value, 17)

    def if_else(self, cond, a, b):
        return self.sp.Piecewise((a, cond), (b, True))

    def fmin(self, a, b):
        return SymPyMath._fmin(a, b)

    def reciprocal(self, x):
        """1/x kept as a reciprocal (SymPy would turn 1/exp(a) into a second exp(-a))."""
        return 1 / self.sp.UnevaluatedExpr(x)

    def fmax(self, a, b):
        return SymPyMath._fmax(a, b)

    def jacobian_dag(self, exprs, vars_):
        """d exprs / d vars (row-major) as a :class:`Dag`: SymPy's derivatives of each common
        subexpression of exprs, chained in forward mode (a temporary's derivative is the sum of
        its partial derivatives times its arguments' derivatives). Its size grows with the graph,
        where differentiating the whole trees and then eliminating common subexpressions took
        minutes for the still-water right-hand side."""
        sp = self.sp
        temps, reduced = sp.cse([sp.sympify(e) for e in exprs], symbols=sp.numbered_symbols("c_"), order="none")
        index = {v: j for j, v in enumerate(vars_)}
        deriv, out, names = {}, list(temps), sp.numbered_symbols("d_")

        def grad(e):
            used = [s for s in e.free_symbols if s in index or s in deriv]
            partial = {s: self._diff(e, s) for s in used}
            rows = []
            for j in range(len(vars_)):
                terms = [partial[s] for s in used if index.get(s) == j]
                terms += [partial[s] * deriv[s][j] for s in used if s in deriv and deriv[s][j] is not None]
                rows.append(sp.Add(*terms) if terms else None)
            return rows
        for s, e in temps:
            syms = []
            for g in grad(e):
                if g is None or g == 0:
                    syms.append(None)
                else:
                    d = next(names)
                    out.append((d, g))
                    syms.append(d)
            deriv[s] = syms
        return Dag(out, [g if g is not None else sp.Integer(0) for e in reduced for g in grad(e)])

    def jvp_dag(self, exprs, vars_, tangents):
        """sum_j d exprs / d vars_j tangents_j (the derivative along a direction) as a :class:`Dag`:
        :meth:`jacobian_dag`'s forward mode with one tangent, so it grows with the graph alone."""
        sp = self.sp
        temps, reduced = sp.cse([sp.sympify(e) for e in exprs], symbols=sp.numbered_symbols("c_"), order="none")
        seed = dict(zip(vars_, tangents))
        deriv, out, names = {}, list(temps), sp.numbered_symbols("d_")

        def grad(e):
            terms = [self._diff(e, s) * (seed[s] if s in seed else deriv[s]) for s in e.free_symbols
                     if s in seed or deriv.get(s) is not None]
            return sp.Add(*terms) if terms else sp.Integer(0)
        for s, e in temps:
            g = grad(e)
            if g == 0:
                deriv[s] = None
            else:
                d = next(names)
                out.append((d, g))
                deriv[s] = d
        return Dag(out, [grad(e) for e in reduced])

    def derivatives(self, exprs, vars_):
        """d exprs / d vars (row-major) as plain expressions, to be differentiated again."""
        return [self._diff(e, v) for e in exprs for v in vars_]

    def _diff(self, e, v):
        """d e / d v, a branch's condition taken as constant: a flag parameter or the slack
        switch selects a branch, its own derivative is none (SymPy leaves Derivative(flag > 0.5)),
        and the argument of a reciprocal kept unevaluated differentiated (SymPy leaves it)."""
        sp = self.sp
        d = sp.diff(e, v)
        if not d.has(sp.Derivative):
            return d
        # a branch's condition has none; a kept reciprocal's (1 / UnevaluatedExpr(x)) argument is
        # left as Derivative(x): taken now
        return d.replace(lambda x: isinstance(x, sp.Derivative) and x.expr.is_Relational, lambda x: sp.Integer(0)) \
            .replace(lambda x: isinstance(x, sp.Derivative) and not x.expr.is_Relational,
                     lambda x: self._diff(x.expr.args[0] if isinstance(x.expr, sp.UnevaluatedExpr) else x.expr, v))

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

    def jacobian_dag(self, exprs, vars_):
        """d exprs / d vars, row-major flat list (CasADi's algorithmic derivative is already a graph)."""
        J = self.ca.jacobian(self.ca.vertcat(*exprs), self.ca.vertcat(*vars_))
        return [J[i, j] for i in range(len(exprs)) for j in range(len(vars_))]

    derivatives = jacobian_dag       # CasADi's derivatives are expressions already

    def jvp_dag(self, exprs, vars_, tangents):
        """sum_j d exprs / d vars_j tangents_j: CasADi's forward mode (jtimes)."""
        ca = self.ca
        J = ca.jtimes(ca.vertcat(*exprs), ca.vertcat(*vars_), ca.vertcat(*tangents))
        return [J[i] for i in range(len(exprs))]

    def jacobian_at_zero(self, exprs, vars_):
        """d exprs / d vars evaluated at vars = 0 (list of rows)."""
        ca = self.ca
        x = ca.vertcat(*vars_)
        J = ca.substitute(ca.jacobian(ca.vertcat(*exprs), x), x, ca.DM.zeros(len(vars_)))
        return [[J[i, j] for j in range(len(vars_))] for i in range(len(exprs))]


def engine(name):
    """The math namespace by name: "sympy" or "casadi"."""
    return {"sympy": SymPyMath, "casadi": CasadiMath}[name]()
