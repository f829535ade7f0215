"""Task-induced reduction written in a chart: the thesis's (3.2) -> (3.4) step, derived.

The body velocity in chart coordinates is ``g(q)^-1 dg/dt = J(q) dq/dt`` with the columns of
``J`` the twists ``vee(g^-1 dg/dq_j)``, so a left-invariant system (5.1) reads
``dq/dt = J(q)^-1 (xi_0 + sum_i xi_i u_i)`` (thesis (3.2)). The coordinates that the bundle
projection ``r = pi(g)`` depends on are the reduced coordinates; when their rates depend on
them alone, they are the reduced system (5.3) in the chart (thesis (3.4)).

Example
-------
>>> from lie_reduce.charts import get_chart
>>> from lie_reduce.groups import get_group
>>> from lie_reduce.reduction.chart import reduce_chart
>>> import sympy as sp
>>> G = get_group("SE2")
>>> _, s = G.symbolic_element()
>>> red = reduce_chart(G, get_chart("planar", "SE2"), sp.Matrix([1, 0, 0]),
...                    {"w": sp.Matrix([0, 0, 1])}, [s["R11"], s["R21"], s["p2"]])
>>> red.reduced_coordinates, red.drift, red.inputs["w"]
(('y', 'theta'), (sin(theta), 0), (0, 1))
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import sympy as sp
from sympy.polys.matrices import DomainMatrix

from lie_reduce.errors import SpecError
from lie_reduce.trig import TrigPolynomials

__all__ = ["ChartReduction", "reduce_chart"]

@dataclass(frozen=True)
class ChartReduction:
    """The chart form of a left-invariant system and of its reduced system.

    Attributes
    ----------
    coordinates : tuple of str
        All chart coordinates, in chart order.
    full_drift, full_inputs : tuple of sympy.Expr, mapping str -> tuple
        ``dq/dt = full_drift + sum_i full_inputs[i] u_i`` in all coordinates (thesis (3.2)).
    reduced_coordinates : tuple of str
        The coordinates the projection depends on, in chart order.
    drift, inputs : tuple of sympy.Expr, mapping str -> tuple
        The reduced system in ``reduced_coordinates`` (thesis (3.4) for the needle).
    singular_set : tuple of sympy.Expr
        Zeros of these are excluded for the reduced system: factors of ``det J`` in the reduced
        coordinates and denominators of the reduced fields (``cos(beta)`` for the needle).
    chart_singular_set : tuple of sympy.Expr
        Non-constant factors of ``det J`` over all coordinates: where the chart is singular.
    parameters : tuple of str
        Names of the parameter symbols the fields may contain.
    """

    coordinates: tuple
    full_drift: tuple
    full_inputs: Mapping[str, tuple]
    reduced_coordinates: tuple
    drift: tuple
    inputs: Mapping[str, tuple]
    singular_set: tuple
    chart_singular_set: tuple = ()
    parameters: tuple = ()

    def to_json(self) -> dict:
        """Plain-JSON form; each string is ``str(expr)``.

        Parse a string back with ``sympy.sympify(text, locals=...)`` mapping the coordinate
        and parameter names to symbols (``beta`` and ``gamma`` would otherwise be sympy's
        special functions).
        """
        return {"coordinates": list(self.coordinates),
                "reduced_coordinates": list(self.reduced_coordinates),
                "reduced": {"drift": [str(e) for e in self.drift],
                            "inputs": {k: [str(e) for e in v] for k, v in self.inputs.items()}},
                "singular_set": [str(e) for e in self.singular_set]}


def _column(twist, group, what: str) -> sp.Matrix:
    col = sp.Matrix(twist).reshape(len(twist), 1) if len(twist) else sp.Matrix([])
    if col.shape != (group.tangent_dim, 1):
        raise SpecError(f"{what} twist must have {group.tangent_dim} entries, got {len(twist)}",
                        field=f"system.{what}")
    return col


def reduce_chart(group, chart, drift, inputs: Mapping, projection: Sequence,
                 parameters: Sequence = ()) -> ChartReduction:
    """Write ``g^-1 dg/dt = drift + sum_i inputs[i] u_i`` in ``chart`` and reduce it by ``pi``.

    Parameters
    ----------
    group : MatrixLieGroup subclass
        The group, e.g. ``get_group("SE3")``.
    chart : lie_reduce.charts.Chart
        A chart on ``group``.
    drift : sympy column
        The drift twist (translation first), in the parameters only.
    inputs : dict
        Input name -> twist.
    projection : sequence of sympy.Expr
        ``r = pi(g)`` in the group symbols ``R11`` ... ``p1`` ... and the parameters.
    parameters : sequence of sympy.Symbol
        The parameter symbols the twists and the projection may use.

    Returns
    -------
    ChartReduction

    Raises
    ------
    SpecError
        ``field="chart"`` when ``J`` is singular everywhere or the coordinates the projection
        depends on do not evolve independently of the others; ``field="projection"`` for a
        projection with unknown symbols or that depends on no coordinate.

    Examples
    --------
    >>> from lie_reduce.spec import load_spec
    >>> spec = load_spec("derivations/needle_planar.yaml")
    >>> _, s = spec.group.symbolic_element()
    >>> xi0, xis = spec.effective_system()
    >>> red = reduce_chart(spec.group, spec.chart, xi0, xis,
    ...                    [s["R11"], s["R12"], s["R13"], s["p1"]],
    ...                    tuple(spec.parameter_symbols().values()))
    >>> red.reduced_coordinates, red.singular_set
    (('x', 'beta', 'gamma'), (cos(beta),))
    >>> red.drift, red.inputs["w"]
    ((sin(beta), kappa*sin(gamma), -kappa*cos(gamma)*tan(beta)), (0, 0, 1))
    """
    if chart.group != group.name:
        raise SpecError(f"chart '{chart.name}' is for {chart.group}, not {group.name}",
                        field="chart")
    q = chart.symbols()
    names = chart.coordinates
    alg = TrigPolynomials(q)
    twists = {"drift": _column(drift, group, "drift")}
    twists.update({k: _column(v, group, f"inputs.{k}") for k, v in inputs.items()})

    # J(q): column j is vee(g^-1 dg/dq_j); the closed-form inverse keeps it polynomial.
    g = chart.element()
    g_inv = group.inverse(g)
    J = sp.Matrix.hstack(*[group.vee(g_inv * g.diff(qj)) for qj in q]).applyfunc(alg.poly)
    dm = DomainMatrix.from_Matrix(J).to_field()
    det = alg.reduce(dm.domain.to_sympy(dm.det()))
    if alg.is_zero(det):
        raise SpecError(f"chart '{chart.name}' is singular everywhere on {group.name} "
                        "(det J = 0)", field="chart")
    J_inv = dm.inv().to_Matrix()
    # normal forms of dq/dt per twist; kept in S, C for the exact dependence checks below
    fields = {k: [alg.reduce(e) for e in J_inv * xi] for k, xi in twists.items()}
    chart_singular = tuple(dict.fromkeys(alg.factors(sp.fraction(det)[0])))

    r = _projection_in_chart(group, g, projection, parameters, alg)
    reduced = [i for i, qi in enumerate(q) if any(alg.depends_on(e, qi) for e in r)]
    if not reduced:
        raise SpecError("the projection depends on no chart coordinate", field="projection")
    fiber = [q[i] for i in range(len(q)) if i not in reduced]

    offending = []
    for k, col in fields.items():
        for i in reduced:
            deps = [qf.name for qf in fiber if alg.depends_on(col[i], qf)]
            if deps:
                where = "the drift" if k == "drift" else f"input {k}"
                offending.append(f"d{names[i]}/dt = {alg.trig(col[i])} ({where}) depends on "
                                 f"{', '.join(deps)}")
    if offending:
        raise SpecError(f"the chart coordinates {', '.join(names[i] for i in reduced)} that the "
                        "projection depends on do not evolve independently of the others: "
                        + "; ".join(offending), field="chart")

    def reduced_field(e):
        for qf in fiber:  # provably independent of qf, but the normal form may still show it
            if alg.mentions(e, qf):
                e = alg.drop(e, qf)
        return e

    red = {k: [reduced_field(col[i]) for i in reduced] for k, col in fields.items()}
    red_syms = {q[i] for i in reduced} | set(parameters)
    singular = [f for f in chart_singular if f.free_symbols <= red_syms]
    for col in red.values():
        for e in col:
            singular += alg.factors(sp.fraction(e)[1])

    def trig(cols):
        return {k: tuple(alg.trig(e) for e in col) for k, col in cols.items()}

    full, small = trig(fields), trig(red)
    return ChartReduction(
        coordinates=tuple(names),
        full_drift=full.pop("drift"), full_inputs=MappingProxyType(full),
        reduced_coordinates=tuple(names[i] for i in reduced),
        drift=small.pop("drift"), inputs=MappingProxyType(small),
        singular_set=tuple(dict.fromkeys(singular)), chart_singular_set=chart_singular,
        parameters=tuple(p.name for p in parameters))


def _projection_in_chart(group, g, projection, parameters, alg) -> list:
    """pi(g(q)) in normal form; unknown symbols in ``projection`` are a SpecError."""
    g_sym, symbols = group.symbolic_element("sympy")
    allowed = set(symbols.values()) | set(parameters)
    at_q = {g_sym[i, j]: g[i, j] for i in range(g.rows) for j in range(g.cols)
            if isinstance(g_sym[i, j], sp.Symbol)}
    out = []
    for k, expr in enumerate(projection):
        expr = sp.sympify(expr)
        unknown = expr.free_symbols - allowed
        if unknown:
            raise SpecError(f"projection entry {k} uses {', '.join(sorted(map(str, unknown)))}; "
                            f"allowed are {', '.join(symbols)} and the parameters",
                            field="projection")
        out.append(alg.poly(expr.xreplace(at_q)))
    return out
