"""What makes the cold design quick, checked for giving the same results as the slow way.

* ``reduce_base(spec)`` (what ``design`` uses) leaves the section, reconstruction, reduced
  task and controller to ``complete()``, which gives the same reduction as ``reduce``;
* the inverse map's branches come from an unchecked solve verified at random points: the
  same branch as sympy's checked solve, and a wrong candidate is refused;
* ``design`` for the simulator needs no python-control (its import costs seconds).
"""
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

import lie_reduce
from lie_reduce.design.feedback import _invert, _solves
from lie_reduce.mechanics import reduce_base
from lie_reduce.reduction import BaseReduction

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["cart_line", "cart_circle", "diffdrive_circle"])
def test_base_reduction_completes_to_the_reduction(name):
    spec = lie_reduce.load_spec(ROOT / "derivations" / f"{name}.yaml")
    first = reduce_base(spec)
    assert isinstance(first, BaseReduction)
    assert not {"controller", "subgroup", "notes"} & set(vars(first))       # not derived yet
    eager = lie_reduce.reduce(spec)
    whole = first.complete()
    assert whole.to_json() == eager.to_json()
    assert (first.base, first.reduced, first.chart) == (whole.base, whole.reduced, whole.chart)
    assert whole.controller.inputs == eager.controller.inputs
    assert whole.notes == eager.notes
    assert whole.subgroup.finite_error == eager.subgroup.finite_error


def _checked_invert(s, state):
    """The inverse as before the speed-up: sympy's checked, simplified solve per step."""
    S = [sp.Symbol(f"s{i + 1}", real=True) for i in range(len(s))]
    known = {}
    for expr, target in zip(s, S):
        q, = [q for q in state if q in expr.free_symbols and q not in known]
        sols = sp.solve(sp.Eq(expr.xreplace(known), target), q)
        known[q] = next(sol for sol in sols if sp.simplify(
            sp.sympify(sol).subs({t: 0 for t in S}).subs({p: 0 for p in state})) == 0)
    return tuple(sp.simplify(known[q]) for q in state)


x, b, g, k = sp.symbols("x beta gamma kappa", real=True)


@pytest.mark.parametrize("chain", [
    (x, sp.sin(b), k * sp.sin(g) * sp.cos(b)),          # the planar needle (3.5)
    (x, sp.tan(b), k * sp.sin(g) / sp.cos(b)),
    (x, sp.sin(b) + x, sp.sin(g) * k),
    (x, k * b + x),                                      # linear, through the first
    (x, sp.exp(b) - 1),
])
def test_inverse_branch_is_the_checked_solve(chain):
    state = (x, b, g)[:len(chain)]
    fast = _invert(chain, state)
    assert fast is not None
    assert [sp.simplify(a - c) for a, c in zip(fast, _checked_invert(chain, state))] == \
        [0] * len(chain)


def test_unchecked_branch_is_refused_when_wrong():
    s2 = sp.Symbol("s2", real=True)
    equation = sp.Eq(sp.sin(b), s2)
    assert _solves(equation, b, sp.asin(s2), [s2])
    assert _solves(equation, b, sp.pi - sp.asin(s2), [s2])
    assert not _solves(equation, b, sp.asin(2 * s2), [s2])
    assert not _solves(equation, b, sp.acos(s2), [s2])


def test_design_for_the_simulator_imports_no_python_control():
    code = ("import sys, lie_reduce; "
            "d = lie_reduce.design('derivations/needle_planar.yaml', regions=False); "
            "print(d.K.shape, 'control' in sys.modules, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out[-2:] == ["False", "False"]


def test_polynomial_normal_form_is_the_rational_one():
    # TrigPolynomials.reduce skips together/cancel for polynomials: the same normal form
    from lie_reduce.trig import TrigPolynomials
    spec = lie_reduce.load_spec(ROOT / "derivations" / "needle_planar.yaml")
    q = spec.chart.symbols()
    alg = TrigPolynomials(q)
    g = spec.chart.element()
    J = sp.Matrix.hstack(*[spec.group.vee(spec.group.inverse(g) * g.diff(qj)) for qj in q[3:]])
    entries = [sp.expand_trig(e).xreplace(alg.forward) for e in J]
    S, C = alg.S[q[4]], alg.C[q[4]]
    entries += [S**3 * C / 2 + sp.Rational(3, 7) * S * C**2 - k * S, (S**2 + C**2 - 1) * k]
    assert all(e.is_polynomial() for e in entries)
    assert [alg.reduce(e) for e in entries] == [alg._reduce_rational(e) for e in entries]
    assert alg.reduce(entries[-1]) == 0
