"""A second controller construction on B: feedback linearisation of the spec's output.

When phi_B is not a control Lyapunov function (for the planar needle its rate r3 r4 - r2 u is
positive at r2 = 0 whatever u), the damping construction cannot work. If the output has full
relative degree on B, the coordinates s = (h, L_f h, ..., L_f^{n-1} h) and the input
nu = L_f^n h + L_g L_f^{n-1} h u turn the reduced system into a chain of integrators (thesis
(3.5)-(3.7)); nu = -c.s with all poles at -k, and V = s^T P s (A_cl^T P + P A_cl = -I, solved
exactly) has dV/dt = -|s|^2 wherever the change of input is defined (L_g L_f^{n-1} h != 0).
"""
from __future__ import annotations

import sympy as sp

from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.brockett import brockett_notes
from lie_reduce.reduction.controller import Controller, NoController, lie_derivative
from lie_reduce.reduction.invariant_set import classify, describe_set
from lie_reduce.reduction.dynamics import ReducedSystem


def linearizing_controller(base: BaseSpace, reduced: ReducedSystem, output, gain: sp.Symbol,
                           values: dict) -> Controller:
    """Controller from the feedback linearisation of ``output`` (an expression in r)."""
    coords = base.coordinates
    if len(reduced.inputs) != 1:
        raise NoController("feedback linearisation here needs exactly one input")
    (name, f1), = reduced.inputs.items()
    f0 = reduced.drift
    s = [sp.expand(output)]
    while True:
        b = base.simplify(lie_derivative(s[-1], f1, coords))
        if not base.vanishes(b):
            break
        if len(s) >= base.dim:
            raise NoController(f"the output {output} has no relative degree on B")
        s.append(base.simplify(lie_derivative(s[-1], f0, coords)))
    degree = len(s)
    if degree < base.dim:
        raise NoController(f"the output {output} has relative degree {degree} < dim B = "
                           f"{base.dim}: the zero dynamics would need an analysis of their own")
    a = base.simplify(lie_derivative(s[-1], f0, coords))
    lam = sp.Symbol("lambda")
    c = sp.Poly(sp.expand((lam + gain) ** degree), lam).all_coeffs()[::-1][:degree]
    S = sp.Matrix(s)
    nu = -sum(ci * si for ci, si in zip(c, s))
    u = base.simplify((nu - a) / b)
    A = sp.zeros(degree)
    for i in range(degree - 1):
        A[i, i + 1] = 1
    A[degree - 1, :] = sp.Matrix([[-ci for ci in c]])
    P = _lyapunov_matrix(A)
    V = sp.expand((S.T * P * S)[0])
    closed = reduced.field({name: u})
    rate = base.simplify(lie_derivative(V, closed, coords))
    certified = base.vanishes(rate + (S.T * S)[0])
    if certified:
        rate = -sum(si ** 2 for si in s)
    # constant factors (kappa) do not vanish: the singular set is where the rest does
    singular = sp.Mul(*[f ** m for f, m in sp.factor_list(b)[1] if f.free_symbols & set(coords)])
    # V = s^T P s and dV/dt = -|s|^2 vanish exactly where s = 0: the target and the
    # invariant set at once
    target = describe_set(s, base, values, closed)
    points = list(target.points)
    listed = ", ".join(str(tuple(float(x) for x in p)) for p in points)
    where = (f"at the points {listed}" if target.dimension == 0 else
             f"on {{s = 0}}, a set of dimension {target.dimension} ({target.evidence})"
             + (f" with the isolated points {listed}" if points else ""))
    equilibria = tuple(classify(p, closed, base, values, V) for p in points)
    argument = (f"phi_B is not a control Lyapunov function (its rate cannot be made <= 0 "
                f"where L_g phi_B = 0), so the output h = {output} is linearised instead: "
                f"s = {tuple(s)}, nu = {a} + ({b}) {name}, the chain of {degree} integrators "
                f"with nu = {nu} (poles at -k). V = s^T P s with A_cl^T P + P A_cl = -I has "
                f"dV/dt = -|s|^2 < 0 for s != 0, on the region {singular} != 0 where the input "
                f"transform is defined. V = 0 exactly {where}, which attract "
                f"every trajectory that stays in that region (the region of attraction is "
                f"estimated by 'design').")
    notes = brockett_notes(base, reduced, points, values, what="target point (s = 0)",
                           target_dim=target.dimension)
    return Controller(gain, {name: u}, V, rate, certified, target, equilibria, argument,
                      method="feedback linearisation", singular_set=(singular,), notes=notes)


def _lyapunov_matrix(A: sp.Matrix) -> sp.Matrix:
    """The exact symmetric P with A^T P + P A = -I (A Hurwitz for k > 0)."""
    n = A.shape[0]
    unknowns = sp.symbols(f"P0:{n * (n + 1) // 2}")
    P = sp.zeros(n)
    it = iter(unknowns)
    for i in range(n):
        for j in range(i, n):
            P[i, j] = P[j, i] = next(it)
    equations = list(A.T * P + P * A + sp.eye(n))
    solution = sp.solve(equations, unknowns, dict=True)[0]
    return P.xreplace(solution).applyfunc(sp.factor)
