"""The expression language: what it accepts, what it computes, and that nothing crashes it."""
import math

import casadi
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lie_reduce.errors import SpecError
from lie_reduce.expressions import CasadiAlgebra, SympyAlgebra, parse_expression

R = sp.ImmutableMatrix(3, 3, sp.symbols("R11:14 R21:24 R31:34", real=True))
P = sp.ImmutableMatrix(sp.symbols("p1:4", real=True))
KAPPA = sp.Symbol("kappa", real=True)
ENV = {"R": R, "p": P, "kappa": KAPPA,
       **{f"e{i + 1}": sp.ImmutableMatrix([int(i == j) for j in range(3)]) for i in range(3)}}
SHAPES = {k: (tuple(v.shape) if isinstance(v, sp.MatrixBase) else ()) for k, v in ENV.items()}


def sympy_value(text):
    return parse_expression(text, SHAPES).to_sympy(ENV)


@pytest.mark.parametrize("text, expected", [
    ("1 - e1.T @ R.T @ e1", 1 - R[0, 0]),
    ("0.5 * (e2.T @ p)**2", P[1] ** 2 / 2),
    ("R[0, 1] + p[2]", R[0, 1] + P[2]),
    ("dot(p, e3)", P[2]),
    ("norm(p)**2", sum(x ** 2 for x in P)),
    ("atan2(p[1], p[0])", sp.atan2(P[1], P[0])),
    ("kappa * 0.1", KAPPA / 10),
    ("-p[0] + +p[1]", -P[0] + P[1]),
    ("sqrt(abs(p[0]))", sp.sqrt(sp.Abs(P[0]))),
    ("(R.T @ p)[1]", (R.T * P)[1]),
    ("2**-1", sp.Rational(1, 2)),
    ("pi / 2", sp.pi / 2),
])
def test_scalar_values(text, expected):
    assert sp.simplify(sympy_value(text) - expected) == 0


@pytest.mark.parametrize("text, shape", [
    ("R.T @ p", (3, 1)), ("p.T", (1, 3)), ("R[:, 0]", (3, 1)), ("R[0]", (1, 3)),
    ("R @ R.T", (3, 3)), ("cross(e1, p)", (3, 1)), ("p * p", (3, 1)), ("e1.T @ p", ()),
])
def test_shapes(text, shape):
    assert parse_expression(text, SHAPES).shape == shape


def test_decimals_are_exact():
    assert sympy_value("0.1 + 0.2") == sp.Rational(3, 10)


def test_names_used_are_recorded():
    e = parse_expression("kappa * p[0] + sin(pi)", SHAPES)
    assert e.names == {"kappa", "p"}


def test_sympy_and_casadi_agree_numerically():
    text = "norm(R.T @ p - (2 * e1 + kappa * e2))**2 + atan2(p[1], p[0]) * cos(R[2, 1])"
    e = parse_expression(text, SHAPES)
    rng = np.random.default_rng(0)
    values = rng.normal(size=13)
    syms = list(R) + list(P) + [KAPPA]
    exact = float(e.to_sympy(ENV).subs(dict(zip(syms, values))))
    cR, cp, ck = casadi.SX.sym("R", 3, 3), casadi.SX.sym("p", 3), casadi.SX.sym("k")
    cenv = {"R": cR, "p": cp, "kappa": ck,
            **{f"e{i + 1}": casadi.SX(np.eye(3)[:, i]) for i in range(3)}}
    f = casadi.Function("f", [cR, cp, ck], [e.evaluate(CasadiAlgebra(), cenv)])
    numeric = float(f(values[:9].reshape(3, 3), values[9:12], values[12]))
    assert math.isclose(exact, numeric, rel_tol=1e-12)


def test_missing_value_at_evaluation_is_an_error():
    e = parse_expression("p[0]", SHAPES)
    with pytest.raises(SpecError, match=r"no value for \['p'\]"):
        e.evaluate(SympyAlgebra(), {})


@pytest.mark.parametrize("text, match", [
    ("open('/etc/passwd')", "unknown function 'open'"),
    ("().__class__", "attribute access"),
    ("p[0:2]", "only the full slice"),
    ("p[-1]", "out of range"),
    ("p[0.5]", "whole number"),
    ("sin", "without a call"),
    ("sin(1, 2)", "takes 1 argument"),
    ("sin(x=1)", "plain arguments"),
    ("cross(R[0], p)", "column vectors"),
    ("dot(p, p[:, 0][0])", "column vectors"),
    ("1e999", "finite"),
    ("p[0] and p[1]", "'and'/'or'"),
    ("p[0] // 2", "operator 'FloorDiv'"),
    ("~1", "not allowed"),
    ("", "empty"),
])
def test_rejections(text, match):
    with pytest.raises(SpecError, match=match):
        parse_expression(text, SHAPES)


def test_rejection_is_a_value_error():
    with pytest.raises(ValueError):
        parse_expression("q", SHAPES)


# Fuzzing: random text made of the language's own pieces and of arbitrary characters must
# either parse or raise SpecError, never anything else.
_TOKENS = ["R", "p", "e1", "e2", "e3", "kappa", "q", "0", "1", "2.5", "1e308", "99999999",
           "+", "-", "*", "/", "**", "@", ".T", ".x", "[", "]", "(", ")", ",", ":", "sin(",
           "norm(", "cross(", "dot(", "atan2(", "__import__(", "lambda:", "'s'", " ", "0]",
           "[0, 1]", "if", "else", "<", "==", "not"]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_TOKENS), min_size=1, max_size=25).map("".join))
def test_fuzz_tokens_never_crash(text):
    try:
        e = parse_expression(text, SHAPES)
    except SpecError:
        return
    e.to_sympy(ENV)   # whatever parses must also evaluate


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=60))
def test_fuzz_arbitrary_text_never_crashes(text):
    try:
        parse_expression(text, SHAPES)
    except SpecError:
        pass
