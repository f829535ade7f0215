"""A robust normal form: chain coordinates that do not depend on an uncertain parameter (3.10).

The Lie-derivative chain s = (h, L_f h, ...) carries the uncertain parameter p in its
coordinates (s3 = kappa cos(beta) sin(gamma) for the needle), so a controller built on it needs
p. Instead, split each L_f sbar_j by powers of p: the parts that are constant combinations of
the coordinates so far go into a p-dependent matrix A(p); the one remaining part (with its p
factor moved into A) is the next coordinate. The last step leaves nubar = (p-free) * u. Then
the closed loop with nubar = -K sbar is linear with A(p) - B K, as (3.11), and its
characteristic polynomial (3.12) holds the gains and p symbolically.

Example
-------
>>> import sympy as sp
>>> x, v, p = sp.symbols("x v p", real=True)
>>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
>>> form.A
Matrix([
[ 0, 1],
[-p, 0]])
"""
from __future__ import annotations

import random
from dataclasses import dataclass

import sympy as sp

from lie_reduce.design.feedback import NotLinearizable, lie_derivative
from lie_reduce.trig import TrigPolynomials


@dataclass(frozen=True)
class RobustForm:
    """The robust normal form (3.10)-(3.12) from :func:`robust_normal_form`.

    Attributes
    ----------
    parameter : sympy.Symbol
        The uncertain parameter p.
    coordinates : tuple of sympy.Expr
        sbar(q), free of p.
    A, B, C : sympy.Matrix
        The linear model of sbar; A depends on p.
    nu : sympy.Expr
        nubar = b(q) u with b free of p.
    gains : tuple of sympy.Symbol
        K1..Kk.
    polynomial : sympy.Expr
        The closed-loop characteristic polynomial det(lam I - (A - B K)) (3.12).
    variable : sympy.Symbol
        Its variable, ``lam``.

    Examples
    --------
    >>> import sympy as sp
    >>> x, v, p = sp.symbols("x v p", real=True)
    >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
    >>> form.coordinates, form.polynomial
    ((x, v), K1 + K2*lam + lam**2 + p)
    """
    parameter: sp.Symbol
    coordinates: tuple           # sbar(q), free of the parameter
    A: sp.Matrix                 # depends on the parameter
    B: sp.Matrix
    C: sp.Matrix
    nu: sp.Expr                  # nubar = b(q) u, b free of the parameter
    gains: tuple                 # K1..Kk symbols
    polynomial: sp.Expr          # det(lambda I - (A - B K))
    variable: sp.Symbol

    def to_json(self) -> dict:
        """The form as JSON-ready data (expressions as strings).

        Returns
        -------
        dict
            ``parameter``, ``coordinates``, ``A``, ``nu``, ``polynomial``, ``variable``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, v, p = sp.symbols("x v p", real=True)
        >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
        >>> form.to_json()["A"]
        [['0', '1'], ['-p', '0']]
        """
        return {"parameter": str(self.parameter),
                "coordinates": [str(c) for c in self.coordinates],
                "A": [[str(x) for x in row] for row in self.A.tolist()],
                "nu": str(self.nu), "polynomial": str(self.polynomial),
                "variable": str(self.variable)}


def _in_span(expr, basis, state, trig):
    """Constant coefficients c with expr = sum c_i basis_i, proven; or None."""
    if not basis:
        return [] if trig.is_zero(trig.poly(expr)) else None
    rng = random.Random(5)
    rows, rhs = [], []
    for _ in range(len(basis) + 4):
        point = {q: sp.Rational(rng.randint(-60, 60), 97) for q in state}
        rows.append([b.xreplace(point) for b in basis])
        rhs.append(expr.xreplace(point))
    M, y = sp.Matrix(rows).evalf(30), sp.Matrix(rhs).evalf(30)
    try:
        c = (M.T * M).LUsolve(M.T * y)
    except (ValueError, ZeroDivisionError):
        return None
    c = [sp.nsimplify(ci, rational=True, tolerance=1e-20) for ci in c]
    if trig.is_zero(trig.poly(expr - sum(ci * b for ci, b in zip(c, basis)))):
        return c
    return None


def robust_normal_form(state, drift, input_field, output, parameter) -> RobustForm:
    """Chain coordinates free of ``parameter`` and the closed-loop polynomial in the gains.

    Parameters
    ----------
    state : sequence of sympy.Symbol
        The coordinates q.
    drift : sequence of sympy.Expr
        f(q), holding the parameter.
    input_field : sequence of sympy.Expr
        g(q) of the single input.
    output : sympy.Expr
        h(q), the first coordinate.
    parameter : sympy.Symbol
        The uncertain parameter to keep out of the coordinates.

    Returns
    -------
    RobustForm
        The coordinates, A(p), B, C, nubar and the polynomial (3.12) in the gains.

    Raises
    ------
    NotLinearizable
        When a Lie derivative does not split into the chain and one p-free coordinate, the
        input gain depends on p, or there is no relative degree.

    Examples
    --------
    >>> import sympy as sp
    >>> x, v, p = sp.symbols("x v p", real=True)
    >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
    >>> form.gains, form.nu
    ((K1, K2), u)
    """
    state = tuple(state)
    trig = TrigPolynomials(state)
    sbar = [sp.sympify(output)]
    rows = []                        # row j of A(p): d sbar_j / dt = sum A_ji sbar_i (+ nubar)
    while True:
        L = sp.expand(lie_derivative(sbar[-1], drift, state, trig))
        b = lie_derivative(sbar[-1], input_field, state, trig)
        last = not trig.is_zero(trig.poly(b))
        coeffs = [sp.Integer(0)] * (len(sbar) + 1)
        new = None
        for power, part in sp.Poly(L, parameter).as_dict().items():
            part = sp.sympify(part)
            c = _in_span(part, sbar, state, trig)
            if c is not None:
                for i, ci in enumerate(c):
                    coeffs[i] += ci * parameter ** power[0]
            elif new is None and not last:
                new = part
                coeffs[-1] = parameter ** power[0]
            else:
                raise NotLinearizable(f"L_f {sbar[-1]} = {L} does not split into the chain "
                                      f"and one new coordinate free of {parameter}")
        if last:
            if b.has(parameter):
                raise NotLinearizable(f"the input gain {b} depends on {parameter}")
            rows.append(coeffs[:-1])
            break
        if new is None:
            raise NotLinearizable(f"the chain stops at {sbar[-1]} before the input acts")
        rows.append(coeffs)
        sbar.append(new)
        if len(sbar) > len(state):
            raise NotLinearizable("no relative degree")
    k = len(sbar)
    A = sp.zeros(k)
    for j, row in enumerate(rows):
        for i, c in enumerate(row[:k]):
            A[j, i] = c
    B = sp.zeros(k, 1)
    B[k - 1] = 1
    C = sp.zeros(1, k)
    C[0] = 1
    gains = tuple(sp.Symbol(f"K{i + 1}", real=True) for i in range(k))
    lam = sp.Symbol("lam")   # not "lambda": a Python keyword, which sympy.sympify rejects
    K = sp.Matrix([list(gains)])
    poly = sp.expand((lam * sp.eye(k) - (A - B * K)).det())
    return RobustForm(parameter, tuple(sbar), A, B, C, b * sp.Symbol("u"), gains, poly, lam)
