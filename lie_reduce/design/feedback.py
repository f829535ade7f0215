"""Lie-derivative feedback linearisation of a single-input system with an output (thesis 3.2.2).

For dq/dt = f(q) + g(q) u and y = h(q): the relative degree is the first k with
L_g L_f^(k-1) h != 0; the coordinates are s = (h, L_f h, ..., L_f^(k-1) h) (3.5) and the input
transform nu = L_f^k h + L_g L_f^(k-1) h u (3.6), giving the chain of integrators (A, B, C)
(3.7). The change of coordinates or of input fails where L_g L_f^(k-1) h = 0 or ds/dq is
singular: that is the singular set. Expressions in sin/cos of coordinates are reduced to an
exact normal form, so "is zero" is decided, not guessed.

Example
-------
>>> import sympy as sp
>>> x, v = sp.symbols("x v", real=True)
>>> fl = feedback_linearize((x, v), (v, 0), (0, 1), x)
>>> fl.relative_degree, fl.coordinates, fl.nu_terms
(2, (x, v), (0, 1))
"""
from __future__ import annotations

import random
from dataclasses import dataclass

import sympy as sp

from lie_reduce.trig import TrigPolynomials


class NotLinearizable(ValueError):
    """The output has no relative degree here, or more than one input is given."""


@dataclass(frozen=True)
class FeedbackLinearization:
    """s(q), nu = a(q) + b(q) u, the linear model, and where it all holds.

    Built by :func:`feedback_linearize`.

    Attributes
    ----------
    state : tuple of sympy.Symbol
        The coordinates q.
    output : sympy.Expr
        h(q).
    relative_degree : int
        k, the first k with L_g L_f^(k-1) h != 0.
    coordinates : tuple of sympy.Expr
        s_1 .. s_k = h, L_f h, .. as expressions in q (3.5).
    nu_terms : tuple (a, b)
        nu = a(q) + b(q) u (3.6).
    singular_set : tuple of sympy.Expr
        Expressions whose zeros the change of input or of coordinates excludes.
    A, B, C : sympy.Matrix
        The chain of integrators (3.7).
    controllable, observable : bool
        Ranks of the controllability and observability matrices of (A, B, C).
    inverse : tuple of sympy.Expr or None
        q in the symbols s1..sk (principal branch), when k = n and it could be solved.
    zero_dynamics : tuple or None
        (coordinates, field) on {s = 0} with u = -a/b, when k < n.

    Examples
    --------
    >>> import sympy as sp
    >>> x, th = sp.symbols("x theta", real=True)
    >>> fl = feedback_linearize((x, th), (sp.cos(th), 0), (0, 1), x)
    >>> fl.relative_degree, fl.nu_terms, fl.singular_set
    (2, (0, -sin(theta)), (sin(theta),))
    """

    state: tuple                 # q, sympy symbols
    output: sp.Expr
    relative_degree: int
    coordinates: tuple           # s_1..s_k as expressions in q
    nu_terms: tuple              # (a, b) with nu = a + b u
    singular_set: tuple          # expressions whose zeros are excluded
    A: sp.Matrix
    B: sp.Matrix
    C: sp.Matrix
    controllable: bool
    observable: bool
    inverse: tuple | None        # q as expressions in the symbols s1..sk (principal branch)
    zero_dynamics: tuple | None  # (coordinates, field) on {s = 0} with u = -a/b, if k < n

    @property
    def s_symbols(self) -> tuple:
        return tuple(sp.Symbol(f"s{i + 1}", real=True) for i in range(self.relative_degree))

    def input_from_nu(self, nu) -> sp.Expr:
        """u = (nu - a) / b, the inverse input transform.

        Parameters
        ----------
        nu : sympy.Expr or float
            The new input of the linear model.

        Returns
        -------
        sympy.Expr
            The input u that gives ``nu``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th, nu = sp.symbols("x theta nu", real=True)
        >>> feedback_linearize((x, th), (sp.cos(th), 0), (0, 1), x).input_from_nu(nu)
        -nu/sin(theta)
        """
        a, b = self.nu_terms
        return (nu - a) / b

    def to_json(self, input_name: str = "u") -> dict:
        """The linearisation as JSON-ready data (expressions as strings, numbers as floats).

        Parameters
        ----------
        input_name : str
            The input's name in the ``nu`` field.

        Returns
        -------
        dict
            ``output``, ``relative_degree``, ``state``, ``coordinates``, ``nu``, ``singular_set``,
            ``A``, ``B``, ``C``, ``controllable``, ``observable``, ``inverse``, ``zero_dynamics``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, v = sp.symbols("x v", real=True)
        >>> doc = feedback_linearize((x, v), (v, 0), (0, 1), x).to_json("w")
        >>> doc["nu"], doc["A"], doc["inverse"]
        ('w', [[0.0, 1.0], [0.0, 0.0]], ['s1', 's2'])
        """
        a, b = self.nu_terms
        return {"output": str(self.output), "relative_degree": self.relative_degree,
                "state": [str(q) for q in self.state],
                "coordinates": [str(s) for s in self.coordinates],
                "nu": str(a + b * sp.Symbol(input_name)),
                "singular_set": [str(e) for e in self.singular_set],
                "A": _matrix_json(self.A), "B": _matrix_json(self.B), "C": _matrix_json(self.C),
                "controllable": self.controllable, "observable": self.observable,
                "inverse": [str(e) for e in self.inverse] if self.inverse else None,
                "zero_dynamics": None if self.zero_dynamics is None else {
                    "coordinates": [str(c) for c in self.zero_dynamics[0]],
                    "field": [str(e) for e in self.zero_dynamics[1]]}}


def _matrix_json(M) -> list:
    return [[float(x) if x.is_number else str(x) for x in row] for row in sp.Matrix(M).tolist()]


def lie_derivative(h, field, state, trig: TrigPolynomials | None = None):
    """L_field h in normal form (sin/cos of the state reduced exactly).

    Parameters
    ----------
    h : sympy.Expr
        A function of the state.
    field : sequence of sympy.Expr
        The vector field, one entry per coordinate.
    state : sequence of sympy.Symbol
        The coordinates.
    trig : TrigPolynomials, optional
        Normal forms for sin/cos of the state; without it, ``sympy.simplify``.

    Returns
    -------
    sympy.Expr
        ``sum_i dh/dq_i field_i``.

    Examples
    --------
    >>> import sympy as sp
    >>> x, v = sp.symbols("x v", real=True)
    >>> lie_derivative(x**2, (v, 0), (x, v))
    2*v*x
    """
    d = sum((sp.diff(h, q) * f for q, f in zip(state, field)), sp.Integer(0))
    return trig.trig(trig.poly(d)) if trig else sp.simplify(d)


def feedback_linearize(state, drift, input_field, output) -> FeedbackLinearization:
    """Feedback-linearise ``dq/dt = drift + input_field u``, ``y = output``.

    Parameters
    ----------
    state : sequence of sympy.Symbol
        The coordinates q.
    drift : sequence of sympy.Expr
        f(q).
    input_field : sequence of sympy.Expr
        g(q), the field of the single input.
    output : sympy.Expr
        h(q).

    Returns
    -------
    FeedbackLinearization
        s(q), nu = a + b u, (A, B, C), the singular set, the inverse or zero dynamics.

    Raises
    ------
    NotLinearizable
        When the output has no relative degree (L_g L_f^k h = 0 for every k < n).

    Examples
    --------
    >>> import sympy as sp
    >>> x, v = sp.symbols("x v", real=True)
    >>> fl = feedback_linearize((x, v), (v, 0), (0, 1), x)
    >>> fl.relative_degree, fl.coordinates, fl.nu_terms
    (2, (x, v), (0, 1))
    """
    state = tuple(state)
    trig = TrigPolynomials(state)
    n = len(state)
    s = [sp.sympify(output)]
    while True:
        b = lie_derivative(s[-1], input_field, state, trig)
        if not trig.is_zero(trig.poly(b)):
            break
        if len(s) > n:
            raise NotLinearizable(f"the output {output} has no relative degree: L_g L_f^k h "
                                  f"= 0 for k < {n}")
        s.append(lie_derivative(s[-1], drift, state, trig))
    k = len(s)
    a = lie_derivative(s[-1], drift, state, trig)
    A = sp.zeros(k)
    for i in range(k - 1):
        A[i, i + 1] = 1
    B = sp.zeros(k, 1)
    B[k - 1] = 1
    C = sp.zeros(1, k)
    C[0] = 1
    ctrb = sp.Matrix.hstack(*[A ** i * B for i in range(k)])
    obsv = sp.Matrix.vstack(*[C * A ** i for i in range(k)])
    jac = sp.Matrix(s).jacobian(state)
    singular = list(trig.factors(trig.poly(b)))
    if k == n:
        singular += trig.factors(sp.fraction(sp.together(trig.poly(jac.det())))[0])
    unique = []
    for f in singular:
        if not any(trig.is_zero(trig.poly(f - g)) or trig.is_zero(trig.poly(f + g))
                   for g in unique):
            unique.append(f)
    inverse = _invert(s, state) if k == n else None
    zero = None if k == n else _zero_dynamics(s, state, drift, input_field, a, b)
    return FeedbackLinearization(state, sp.sympify(output), k, tuple(s), (a, b), tuple(unique),
                                 A, B, C, ctrb.rank() == k, obsv.rank() == k, inverse, zero)


def _invert(s, state):
    """Solve s = s(q) for q one coordinate at a time (triangular), principal branch at q = 0."""
    S = [sp.Symbol(f"s{i + 1}", real=True) for i in range(len(s))]
    known: dict = {}
    for expr, target in zip(s, S):
        unknown = [q for q in state if q in expr.free_symbols and q not in known]
        if len(unknown) != 1:
            return None
        q = unknown[0]
        equation = sp.Eq(expr.xreplace(known), target)
        try:
            # unchecked and unsimplified first: solve's own checks and simplification were
            # most of the design's time; the branch taken is checked below, and simplified
            # once at the end
            sols = sp.solve(equation, q, check=False, simplify=False)
        except NotImplementedError:
            return None
        branch = next((sol for sol in _at_zero(sols, S, state)
                       if _solves(equation, q, sol, S)), None)
        if branch is None:
            try:    # the checked solve, as before: it may find what the fast one missed
                branch = next(iter(_at_zero(sp.solve(equation, q), S, state)), None)
            except NotImplementedError:
                return None
        if branch is None:
            return None
        known[q] = branch
    return tuple(sp.simplify(known[q]) for q in state) if len(known) == len(state) else None


def _at_zero(sols, S, state) -> list:
    """The solutions that map s = 0 (the task) to q = 0, where the chart is centred."""
    return [sol for sol in sols
            if sp.simplify(sp.sympify(sol).subs({t: 0 for t in S}).subs(
                {p: 0 for p in state})) == 0]


def _solves(equation, q, sol, S, points: int = 3) -> bool:
    """``sol`` satisfies ``equation`` at ``points`` random points near s = 0 (where the branch
    is defined), parameters positive: the check that drops spurious roots of an unchecked
    solve. False when it cannot be evaluated there (then the checked solve decides)."""
    residual = sp.sympify(equation.lhs - equation.rhs).xreplace({q: sol})
    others = sorted(residual.free_symbols - set(S), key=str)
    rng = random.Random(0)
    for _ in range(points):
        at = {t: sp.Rational(rng.randint(-300, 300), 1000) for t in S}
        at.update({p: sp.Rational(rng.randint(500, 1500), 1000) for p in others})
        value = residual.evalf(30, subs=at)
        if not value.is_number or value.has(sp.nan, sp.zoo) or not abs(value) < 1e-20:
            return False
    return True


def _zero_dynamics(s, state, drift, input_field, a, b):
    """The field on {s = 0} with u = -a/b, written in the state (dimension n - k)."""
    u = -a / b
    field = tuple(sp.simplify(f + g * u) for f, g in zip(drift, input_field))
    return tuple(state), field
