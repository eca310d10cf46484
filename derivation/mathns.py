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


@dataclass
class Tangent:
    """The derivative of ``outputs`` along ``seed`` ({symbol: its tangent symbol}), for a point
    loop's printer to take by :meth:`SymPyMath.forward` once it has split the loop at its
    parameter switches (derivation/codegen.py)."""
    outputs: list
    seed: dict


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
        """d exprs / d vars (row-major) as a :class:`Dag`: :meth:`forward` with a unit tangent per
        variable, over the expressions' common subexpressions. Its size grows with the graph,
        where differentiating the whole trees and then eliminating common subexpressions took
        minutes for the still-water right-hand side."""
        one = [[self.sp.Integer(int(j == k)) for k in range(len(vars_))] for j in range(len(vars_))]
        temps, rows = self.forward(*self._cse(exprs), dict(zip(vars_, one)))
        return Dag(temps, [d for row in rows for d in row])

    def jvp_dag(self, exprs, vars_, tangents):
        """sum_j d exprs / d vars_j tangents_j (the derivative along a direction) as a :class:`Dag`:
        :meth:`forward` over the expressions' common subexpressions, so it grows with the graph alone."""
        temps, rows = self.forward(*self._cse(exprs), {v: [t] for v, t in zip(vars_, tangents)})
        return Dag(temps, [row[0] for row in rows])

    def _cse(self, exprs):
        sp = self.sp
        return sp.cse([sp.sympify(e) for e in exprs], symbols=sp.numbered_symbols("c_"), order="none")

    def forward(self, temps, exprs, seed):
        """Forward mode over one temporary per operation: every node of ``temps`` [(symbol,
        expression)] and ``exprs`` (shared nodes once) becomes a temporary of atoms, and its
        tangent along each direction the sum of its partial derivatives times its arguments'
        tangents (``seed``: the inputs' {symbol: [tangent along each direction]}), so the tangent
        is a small multiple of the graph's size where differentiating whole trees repeats their
        subexpressions in every partial. A branch's condition is kept (its derivative is none).
        Returns (temporaries, [d expr along each direction] for each of exprs)."""
        sp = self.sp
        names, dnames = sp.numbered_symbols("s_"), sp.numbered_symbols("t_")
        out, memo, dot = [], {}, dict(seed)
        zero = [sp.Integer(0)] * (len(next(iter(seed.values()))) if seed else 0)
        logical = (sp.core.relational.Relational, sp.logic.boolalg.BooleanFunction)

        def condition(c):           # a condition stays one expression (of atoms), not a temporary
            if isinstance(c, sp.core.relational.Relational):
                return c.func(atom(c.lhs), atom(c.rhs))
            return c.func(*[condition(a) for a in c.args]) if c.args else memo.get(c, c)

        def tangents(node):
            if isinstance(node, sp.Piecewise):     # (one whose branches became one temporary is none)
                parts = [(dot.get(v, zero), c) for v, c in node.args]
                return [sp.Integer(0) if all(d[k] == 0 for d, _ in parts) else sp.Piecewise(*[(d[k], c) for d, c in parts])
                        for k in range(len(zero))]
            partial = {a: self._diff(node, a) for a in node.free_symbols if a in dot}
            return [sp.Add(*[partial[a] * dot[a][k] for a in partial if dot[a][k] != 0]) for k in range(len(zero))]

        def atom(e):
            if e.is_Atom or not e.free_symbols:     # a constant (pi / 4) stays in its expression
                return memo.get(e, e)
            if isinstance(e, logical):
                return condition(e)
            if e not in memo:
                if isinstance(e, sp.UnevaluatedExpr):
                    memo[e] = atom(e.args[0])
                    return memo[e]
                if isinstance(e, sp.Piecewise):
                    node = sp.Piecewise(*[(atom(v), condition(c)) for v, c in e.args])
                else:   # a product of many factors as products of two: a tangent of two terms each
                    args = (sp.Mul(*e.args[:-1]), e.args[-1]) if isinstance(e, sp.Mul) and len(e.args) > 2 else e.args
                    node = e.func(*[atom(a) for a in args])
                sym = next(names)
                out.append((sym, node))
                d = tangents(node)
                if any(v != 0 for v in d):
                    dot[sym] = []
                    for v in d:
                        dot[sym].append(v if v == 0 else next(dnames))
                        if v != 0:
                            out.append((dot[sym][-1], v))
                memo[e] = sym
            return memo[e]
        for t, v in temps:
            memo[t] = atom(v)
        return out, [dot.get(atom(e), zero) for e in exprs]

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
