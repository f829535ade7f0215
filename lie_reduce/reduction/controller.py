"""A smooth Lyapunov controller on B for the reduced task, and its LaSalle argument, automated.

With V = phi_B(r) the rate along dr/dt = f0 + sum_i f_i u_i is L0 + sum_i L_i u_i, where
L_i = L_{f_i} V. When the drift term lies in the ideal of the L_i (L0 = sum_i a_i L_i on B,
found by polynomial division modulo the constraints of B) the smooth feedback
u_i = -a_i - k L_i gives dV/dt = -k sum_i L_i^2 <= 0. LaSalle: on E = {dV/dt = 0} all L_i
vanish; the largest invariant subset of E is cut out by the L_i and their derivatives along
the closed loop. When sympy's exact solve gives finitely many real points, those are the
equilibria, classified by the eigenvalues of the linearisation restricted to the tangent space
of B (a local chart). Otherwise the set's dimension is measured at real points found
numerically, and a set of positive dimension is described by its equations, not by points.
At the task points the controller also tests Brockett's necessary condition for smooth static
stabilisation (:func:`brockett_notes`).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lie_reduce.reduction.base_space import BaseSpace
from lie_reduce.reduction.brockett import brockett_notes, short_number
from lie_reduce.reduction.invariant_set import (InvariantSet, classify, describe_set,
                                                drop_redundant, task_points)
from lie_reduce.reduction.dynamics import ReducedSystem
from lie_reduce.reduction.fractions import NOT_RATIONAL
from lie_reduce.reduction.quotient_ring import CoordinateRing

@dataclass(frozen=True)
class Controller:
    """u(r) with its Lyapunov function, rate, and the LaSalle conclusion."""

    gain: sp.Symbol
    inputs: dict                 # input name -> expression in r, parameters and k
    lyapunov: sp.Expr            # phi_B
    lyapunov_rate: sp.Expr       # along the closed loop, simplified on B
    certified: bool              # the rate is proven <= 0 on B
    invariant_set: InvariantSet  # the largest invariant set in E = {dV/dt = 0}
    equilibria: tuple            # of Equilibrium: the isolated points of invariant_set
    argument: str                # the LaSalle argument in words
    method: str = "damping"      # how u was constructed
    singular_set: tuple = ()     # expressions whose zeros the feedback excludes
    notes: tuple = ()            # strings, e.g. Brockett's condition at the task points

    def to_json(self) -> dict:
        return {"method": self.method, "gain": str(self.gain),
                "inputs": {n: str(e) for n, e in self.inputs.items()},
                "lyapunov": str(self.lyapunov), "lyapunov_rate": str(self.lyapunov_rate),
                "certified": self.certified,
                "invariant_set": self.invariant_set.to_json(),
                "equilibria": [e.to_json() for e in self.equilibria],
                "singular_set": [f"{e} = 0" for e in self.singular_set],
                "argument": self.argument, "notes": list(self.notes)}


class NoController(ValueError):
    """The construction does not apply: say why, so the user can change the task."""


def lie_derivative(V, field, coords):
    return sp.expand(sum(sp.diff(V, r) * f for r, f in zip(coords, field)))


def _divide(L0, Ls, base: BaseSpace):
    """Smooth a_i with L0 = sum a_i L_i on B, or None."""
    coords = base.coordinates
    nonzero = [(i, L) for i, L in enumerate(Ls) if not base.vanishes(L)]
    if base.vanishes(L0):
        return [sp.Integer(0)] * len(Ls)
    if not nonzero:
        return None
    if len(nonzero) == 1:            # exact division, e.g. L0 / L1 = 1/rho for the circle
        i, L = nonzero[0]
        q = sp.cancel(L0 / L)
        if sp.denom(q).free_symbols.isdisjoint(coords):
            a = [sp.Integer(0)] * len(Ls)
            a[i] = q
            return a
    divisors = [L for _, L in nonzero] + list(base.constraints)
    if not all(sp.sympify(x).is_polynomial(*coords) for x in [L0, *divisors]):
        return None             # rational rates (a task with norms in a quotient): no division
    quotients, remainder = sp.reduced(L0, divisors, *coords)
    if base.vanishes(remainder):
        a = [sp.Integer(0)] * len(Ls)
        for (i, _L), q in zip(nonzero, quotients):
            a[i] = sp.expand(q)
        return a
    return None


def design_controller(base: BaseSpace, reduced: ReducedSystem, phi_B, gain: sp.Symbol,
                      values: dict) -> Controller:
    """The controller and certificate; ``values`` are exact parameter values (incl. the gain)."""
    coords = base.coordinates
    L0 = lie_derivative(phi_B, reduced.drift, coords)
    Ls = [lie_derivative(phi_B, f, coords) for f in reduced.inputs.values()]
    a = _divide(L0, Ls, base)
    if a is None:
        raise NoController(f"the drift's rate L_f0 phi_B = {base.simplify(L0)} is not a "
                           f"combination of the inputs' rates {[base.simplify(L) for L in Ls]} "
                           f"on B, so no smooth feedback here makes phi_B decrease")
    controls = {name: base.simplify(-ai - gain * Li)
                for name, ai, Li in zip(reduced.inputs, a, Ls)}
    closed = reduced.field(controls)
    rate = base.simplify(lie_derivative(phi_B, closed, coords))
    expected = -gain * sum(base.simplify(L) ** 2 for L in Ls)
    certified = base.vanishes(rate - expected)
    if certified:
        rate = expected        # the rate as a sum of squares shows the sign at a glance
    polys = _lasalle_polynomials(base, reduced, a, Ls)
    # sympy's solve gets the full list: on SO(3) it takes 3x longer on the shorter one
    invariant = describe_set(drop_redundant(polys, base, values), base, values, closed,
                             solve_with=polys)
    equilibria = tuple(classify(p, closed, base, values, phi_B) for p in invariant.points)
    targets, target_dim = task_points(invariant, polys, base, values, phi_B, closed)
    notes = brockett_notes(base, reduced, targets, values, target_dim=target_dim)
    argument = _argument(phi_B, rate, Ls, invariant, equilibria, base, certified, targets)
    return Controller(gain, controls, phi_B, rate, certified, invariant, equilibria,
                      argument, notes=notes)


def _lasalle_polynomials(base, reduced, a, Ls) -> list:
    """Polynomials cutting out the largest invariant set in E = {L_i = 0}: the L_i and their
    derivatives along the closed loop (u = -a on E) vanish.

    The derivatives are taken in B's coordinate ring (sympy's sparse polynomials, reduced by
    the constraints as they are formed): on Expr they cost tens of seconds on SE(3).
    Rational rates or fields (a task with a norm in a quotient) keep the Expr path.
    """
    coords = base.coordinates
    on_E = list(reduced.field({n: -ai for n, ai in zip(reduced.inputs, a)}))   # u = -a on E
    polys = [L for L in Ls if not base.vanishes(L)]
    try:
        ring = CoordinateRing(base, on_E + polys)
        field = [ring.of(f) for f in on_E]
        frontier = [ring.of(P) for P in polys]
    except (sp.PolynomialError, *NOT_RATIONAL):
        return _lasalle_polynomials_expr(base, on_E, polys)
    for _ in range(len(coords)):
        frontier = [ring.normal_form(sum((P.diff(x) * f for x, f in zip(ring.gens, field)),
                                         ring.ring.zero)) for P in frontier]
        frontier = [P for P in frontier if P]
        exprs = [ring.expr(P) for P in frontier]
        if any(len(sp.Add.make_args(P)) > MAX_LASALLE_TERMS for P in exprs):
            # each derivative squares the size; the equations so far cut out a superset of
            # the invariant set, which is still where LaSalle says trajectories converge
            break
        polys += exprs
    return polys


def _lasalle_polynomials_expr(base, on_E, polys) -> list:
    """:func:`_lasalle_polynomials` on Expr (any rational rates)."""
    coords = base.coordinates
    polys = list(polys)
    frontier = list(polys)
    for _ in range(len(coords)):
        frontier = [base.normal_form(lie_derivative(P, on_E, coords)) for P in frontier]
        frontier = [P for P in frontier if P != 0]
        if any(len(sp.Add.make_args(P)) > MAX_LASALLE_TERMS for P in frontier):
            break               # as above
        polys += frontier
    return polys


#: derivatives along the closed loop with more terms than this are not added (see above)
MAX_LASALLE_TERMS = 120


# ----------------------------------------------------------------------------- the argument
def _argument(phi_B, rate, Ls, invariant: InvariantSet, equilibria, base, certified,
              targets=()) -> str:
    pts = ", ".join(f"({', '.join(f'{x:.6g}' for x in e.point)}) {e.stability}"
                    for e in equilibria) or "none found"
    rates = ", ".join(f"{base.simplify(L)} = 0" for L in Ls if not base.vanishes(L))
    head = (f"V = phi_B = {phi_B} >= 0 is zero exactly on the task. Along the closed loop "
            f"dV/dt = {rate}" + (" <= 0 (proven on B). " if certified else ". ")
            + f"E = {{dV/dt = 0}} = {{{rates}}}. ")
    lasalle = ("By LaSalle's invariance principle every trajectory that stays bounded (in "
               "particular every one in a bounded sublevel set of V, which is positively "
               "invariant) converges to ")
    if invariant.dimension == 0:
        return head + (f"The largest invariant subset of E contains only the points {pts}. "
                       if invariant.exact else
                       f"sympy's exact solve gives no finite list of real points; numerically "
                       f"({invariant.evidence}) it is made of the isolated points {pts}, and "
                       f"parts that no search reached are not listed. ") \
            + lasalle + "them; only the stable ones attract an open set."
    eqs = ", ".join(f"{e} = 0" for e in invariant.equations)
    task = ", ".join(f"({', '.join(short_number(x) for x in p)})" for p in targets) or "none found"
    where = (f"{{{eqs}}}" + (" on B" if base.constraints else "")) if eqs else "all of B"
    return (head + f"The largest invariant subset of E is {where}"
            + f", a set of dimension {invariant.dimension} ({invariant.evidence}); "
            + ("each point found on its part of positive dimension is an equilibrium of the "
               "closed loop" if invariant.stationary else
               "the closed loop moves along its part of positive dimension (not all of it "
               "is equilibria)")
            + "; those points are not isolated, so none is classified by linearisation"
            + (f"; besides, it has the isolated points {pts}" if equilibria else "") + ". "
            + lasalle + f"this set, not necessarily to a point of it; the task points in it "
              f"are {task}, so this shows convergence to the task only where the set lies in "
              f"{{phi_B = 0}}.")
