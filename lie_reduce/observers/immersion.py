"""The fiber of a chart reduction immersed in a vector space where it is linear (thesis 4.3.2).

For a chart system reduced to ``r`` (the coordinates the projection depends on), the other
coordinates ``h`` (the fiber: ``y, z, alpha`` for the needle) evolve by
``dh/dt = F(r, h) + sum_i G_i(r, h) u_i``. Immersing each *angular* fiber coordinate ``a``
(one the chart element and the fields see only through ``sin a``, ``cos a``) as the pair
``(cos a, sin a)`` and keeping the others, ``hbar = phi(h)``, the derivation checks that the
fiber rates become affine in ``hbar``::

    d hbar / dt = A(r, u) hbar + b(r, u)          (thesis (4.8) with (4.12): A_h T)

with ``A`` and ``b`` free of the fiber; the measured entries of the spec's ``observer.
measurement`` that depend on the fiber must be ``C hbar`` with a constant ``C`` (4.9). The
inverse on phi(SE(2)) is ``a = atan2(sin, cos)`` (4.11). The thesis orders the pair as
``(-sin a, cos a)``; any fixed linear reordering gives the same observer.

Checking the thesis's (4.13): with ``T = diag(cos b, cos b, cos c / cos b, cos c / cos b)``
the rates are ``T A_h hbar`` (each row scaled), not ``A_h T hbar`` (each column scaled) as
printed; the derived ``A(r)`` here equals ``T A_h`` up to the ordering of the pair.

Example
-------
>>> import lie_reduce
>>> from lie_reduce.design import cached      # memoised: one design per file
>>> spec = lie_reduce.load_spec("derivations/needle_observer.yaml")
>>> im = derive_immersion(spec, cached("derivations/needle_observer.yaml").reduction)
>>> im.names, im.fiber
(('y', 'z', 'cos(alpha)', 'sin(alpha)'), ('y', 'z', 'alpha'))
>>> im.A[0, 3], im.A[2, 3]
(-cos(beta), -kappa*cos(gamma)/cos(beta))
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lie_reduce.errors import SpecError
from lie_reduce.expressions import parse_expression
from lie_reduce.mechanics import reduce
from lie_reduce.spec import group_environment
from lie_reduce.trig import only_through_trig

__all__ = ["FiberImmersion", "ImmersionError", "derive_immersion", "measurement_in_chart",
           "default_measurement"]


class ImmersionError(SpecError):
    """The fiber cannot be immersed linearly, or the measurement does not see it linearly."""


@dataclass(frozen=True)
class FiberImmersion:
    """``hbar = phi(h)`` with ``d hbar/dt = A(r, u) hbar + b(r, u)``; measurement ``C hbar``.

    Attributes
    ----------
    coordinates, reduced, fiber : chart coordinate names (all, reduced r, fiber h)
    angular : per fiber coordinate, True when it is immersed as (cos, sin)
    names : the immersed coordinates, e.g. ``('y', 'z', 'cos(alpha)', 'sin(alpha)')``
    symbols : sympy symbols standing for them in ``A`` and ``b``
    A, b : sympy matrices in the reduced coordinates, the inputs and the parameters
    inputs : the input symbols (effective inputs after ``time: insertion``)
    immersion : phi(h) as sympy expressions of the fiber coordinates
    measurement : the measured expressions in chart coordinates (observer.measurement)
    reduced_rows : indices of measured entries that are functions of r alone
    fiber_rows : indices of measured entries that are ``C hbar``
    C : the constant matrix of those rows (list of lists of sympy numbers)
    """

    coordinates: tuple
    reduced: tuple
    fiber: tuple
    angular: tuple
    names: tuple
    symbols: tuple
    A: sp.Matrix
    b: sp.Matrix
    inputs: tuple
    immersion: tuple
    measurement: tuple
    reduced_rows: tuple
    fiber_rows: tuple
    C: tuple

    def to_json(self) -> dict:
        return {"fiber": list(self.fiber), "immersed": list(self.names),
                "A": [[str(e) for e in self.A.row(i)] for i in range(self.A.rows)],
                "b": [str(e) for e in self.b], "C": [[str(e) for e in row] for row in self.C],
                "measurement": [str(e) for e in self.measurement]}


def measurement_in_chart(spec, expressions) -> tuple:
    """Each measured expression (in R, p) written in the chart coordinates."""
    env = spec.environment()
    g = spec.chart.element()
    _g, symbols = spec.group.symbolic_element("sympy")
    at_q = dict(zip(symbols.values(), spec.group.flatten(g)))
    return tuple(sp.simplify(e.to_sympy(env).xreplace(at_q)) for e in expressions)


def derive_immersion(spec, reduction=None, measurement=None) -> FiberImmersion:
    """Derive the linear immersion of ``spec``'s fiber (needs ``chart:``).

    ``measurement`` is a sequence of spec expressions (default: the position ``p``, the tip
    the imaging system sees); ``reduction`` saves recomputing ``lie_reduce.reduce(spec)``.
    """
    if spec.chart is None:
        raise ImmersionError("the fiber observer needs a chart ('chart:'), whose coordinates "
                             "outside the reduced ones are the fiber", file=spec.file,
                             field="chart")
    red = (reduction or reduce(spec)).chart
    q = spec.chart.symbols()
    names = red.coordinates
    reduced = [i for i, nm in enumerate(names) if nm in red.reduced_coordinates]
    fiber = [i for i in range(len(names)) if i not in reduced]
    if not fiber:
        raise ImmersionError("the reduction keeps every chart coordinate: there is no fiber "
                             "to observe", file=spec.file, field="chart")
    inputs = tuple(sp.Symbol(k, real=True) for k in red.full_inputs)
    rate = [red.full_drift[i] + sum((red.full_inputs[k][i] * u for k, u in
                                     zip(red.full_inputs, inputs)), sp.Integer(0))
            for i in range(len(names))]
    element = spec.chart.element()
    angular, imm_names, imm_exprs, imm_rates = [], [], [], []
    for i in fiber:
        a = q[i]
        is_angle = all(only_through_trig(e, a) for e in list(element) + rate) and \
            any(e.has(a) for e in element)
        angular.append(is_angle)
        if is_angle:
            imm_names += [f"cos({a})", f"sin({a})"]
            imm_exprs += [sp.cos(a), sp.sin(a)]
            imm_rates += [-sp.sin(a) * rate[i], sp.cos(a) * rate[i]]
        else:
            imm_names.append(str(a))
            imm_exprs.append(a)
            imm_rates.append(rate[i])
    Z = tuple(sp.Symbol(f"hbar{j}", real=True) for j in range(len(imm_names)))
    to_z = {}
    for i, is_angle in zip(fiber, angular):
        if is_angle:
            j = imm_exprs.index(sp.cos(q[i]))
            to_z.update({sp.cos(q[i]): Z[j], sp.sin(q[i]): Z[j + 1]})
        else:
            to_z[q[i]] = Z[imm_exprs.index(q[i])]

    def in_z(e):
        e = sp.expand(sp.expand_trig(sp.sympify(e)))
        trig = e.xreplace({k: v for k, v in to_z.items() if k.func in (sp.sin, sp.cos)})
        return trig.xreplace({k: v for k, v in to_z.items() if k.func not in (sp.sin, sp.cos)})

    fiber_syms = {q[i] for i in fiber}
    rows = []
    for j, r in enumerate(imm_rates):
        e = in_z(r)
        left = e.free_symbols & fiber_syms
        if left:
            raise ImmersionError(f"the rate of {imm_names[j]} = {sp.simplify(r)} depends on "
                                 f"{', '.join(sorted(map(str, left)))} other than through the "
                                 f"immersed coordinates", file=spec.file, field="chart")
        poly = sp.Poly(e, *Z)
        if poly.total_degree() > 1:
            raise ImmersionError(f"the rate of {imm_names[j]} = {sp.simplify(r)} is not affine "
                                 f"in the immersed fiber ({', '.join(imm_names)}): no linear "
                                 f"immersion of this kind", file=spec.file, field="chart")
        rows.append(e)
    A = sp.Matrix([[sp.simplify(sp.diff(e, z)) for z in Z] for e in rows])
    b = sp.Matrix([sp.simplify(e.xreplace({z: 0 for z in Z})) for e in rows])

    meas_exprs = measurement if measurement is not None else default_measurement(spec)
    meas = measurement_in_chart(spec, meas_exprs)
    red_rows, fib_rows, C = [], [], []
    reduced_syms = {q[i] for i in reduced}
    for k, m in enumerate(meas):
        if not (m.free_symbols & fiber_syms):
            red_rows.append(k)
            continue
        e = in_z(m)
        poly = sp.Poly(e, *Z) if not (e.free_symbols & fiber_syms) else None
        coeffs = [sp.diff(e, z) for z in Z] if poly is not None else None
        if poly is None or poly.total_degree() > 1 or \
                any(c.free_symbols & (reduced_syms | set(inputs)) for c in coeffs) or \
                sp.simplify(e - sum(c * z for c, z in zip(coeffs, Z))) != 0:
            raise ImmersionError(f"measurement entry {k} = {m} is not a constant linear "
                                 f"function of the immersed fiber ({', '.join(imm_names)})",
                                 file=spec.file, field="observer.measurement")
        fib_rows.append(k)
        C.append(tuple(coeffs))
    if not fib_rows:
        raise ImmersionError("no measured entry depends on the fiber: it cannot be observed "
                             "(measure the position p)", file=spec.file,
                             field="observer.measurement")
    return FiberImmersion(tuple(names), tuple(names[i] for i in reduced),
                          tuple(names[i] for i in fiber), tuple(angular), tuple(imm_names), Z,
                          A, b, inputs, tuple(imm_exprs), meas, tuple(red_rows),
                          tuple(fib_rows), tuple(C))


def default_measurement(spec) -> tuple:
    """The position ``p`` as spec expressions ``p[0], p[1], ...``: what the fiber observer
    measures when ``observer.measurement`` is not given (the tip the imaging system sees)."""
    if not spec.group.has_translation:
        raise ImmersionError(f"{spec.group.name} has no position to measure; give "
                             f"observer.measurement", file=spec.file,
                             field="observer.measurement")
    shapes = group_environment(spec.group)[1]
    return tuple(parse_expression(f"p[{i}]", shapes) for i in range(spec.group.space_dim))
