"""Mathematics for the reports as presentation MathML, rendered by the browser with no network.

Every expression the stages print is a string that ``sympy.sympify`` parses (the JSON contract
of ``reduce`` and ``design``); here it becomes a ``<math>`` element. The ``xmlns`` attribute is
left out on purpose: HTML5 knows ``<math>`` without it, and the report holds no URL at all.

>>> from lie_reduce.report.mathml import math_html
>>> math_html("kappa*sin(r3)")
'<math display="inline"><mrow><mi>&#954;</mi><mo>&InvisibleTimes;</mo><mrow><mi>sin</mi>...'
"""
from __future__ import annotations

import html
import re

import sympy as sp
from sympy.printing.mathml import mathml

__all__ = ["math_html", "parse", "math_vector", "math_matrix"]

_GREEK = {name: sp.Symbol(name) for name in (
    "alpha", "beta", "gamma", "delta", "epsilon", "kappa", "lambda", "mu", "nu", "rho",
    "sigma", "theta", "phi", "psi", "omega", "varrho")}


def parse(text) -> sp.Expr:
    """A sympy expression from a stage's string (or a number); symbols are plain, so that
    ``beta`` prints as the Greek letter and ``gamma``/``beta`` are not sympy's functions."""
    if isinstance(text, sp.Basic):
        return text
    if isinstance(text, (int, float)):
        return sp.sympify(text)
    names = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", str(text)))
    local = {n: sp.Symbol(n) for n in names if n not in _FUNCTIONS}
    local.update({n: s for n, s in _GREEK.items() if n in names})
    return sp.sympify(str(text), locals=local)


_FUNCTIONS = {"sin", "cos", "tan", "sqrt", "exp", "log", "atan2", "Abs", "abs", "sec", "csc",
              "cot", "asin", "acos", "atan", "sign", "Max", "Min", "pi", "E", "I",
              "Rational", "Integer", "Float", "oo", "Matrix"}


#: names the stages write in ASCII that read better as symbols (display only)
_DISPLAY = {sp.Symbol("lam"): sp.Symbol("lambda"), sp.Symbol("varrho"): sp.Symbol("varrho")}


def _display(e):
    return e.xreplace(_DISPLAY) if hasattr(e, "xreplace") else e


def _escaped(markup: str) -> str:
    """sympy writes relation operators raw (``<mo><</mo>``): escape them for HTML."""
    return (markup.replace("<mo><</mo>", "<mo>&lt;</mo>").replace("<mo>></mo>", "<mo>&gt;</mo>")
            .replace("<mo>&</mo>", "<mo>&amp;</mo>"))


def math_html(expr, display: str = "inline") -> str:
    """``<math>`` presentation MathML for ``expr`` (a string, number or sympy object).

    A string sympy cannot read is shown as escaped text, so a report never fails on it."""
    try:
        e = _display(parse(expr))
        body = _escaped(mathml(e, printer="presentation"))
    except (sp.SympifyError, SyntaxError, TypeError, ValueError):
        return f"<code>{html.escape(str(expr))}</code>"
    return f'<math display="{display}">{body}</math>'


def _row(cells) -> str:
    return "<mtr>" + "".join(f"<mtd>{c}</mtd>" for c in cells) + "</mtr>"


def _inner(expr) -> str:
    try:
        return _escaped(mathml(_display(parse(expr)), printer="presentation"))
    except (sp.SympifyError, SyntaxError, TypeError, ValueError):
        return f"<mtext>{html.escape(str(expr))}</mtext>"


def math_matrix(rows, display: str = "inline") -> str:
    """A bracketed matrix of expressions (a list of rows)."""
    table = "<mtable>" + "".join(_row([_inner(c) for c in r]) for r in rows) + "</mtable>"
    return (f'<math display="{display}"><mrow><mo>[</mo>{table}<mo>]</mo></mrow></math>')


def math_vector(entries, display: str = "inline") -> str:
    """A column vector of expressions."""
    return math_matrix([[e] for e in entries], display)
