"""Cheaper CasADi SX functions for code generation: the same numbers to rounding.

gcc at ``-O2`` (without ``-ffast-math``, which the generated code must not need) keeps every
libm call and every division it is given. :func:`cheapen` rewrites the expression graph of a
scalar (SX) :class:`casadi.Function` instead, then merges common subexpressions:

* ``tan(x)`` becomes ``sin(x) / cos(x)``, so it shares the sine and cosine that the graph
  usually computes anyway (a model and its Jacobian both need them), and gcc fuses the pair
  into one ``sincos`` call;
* divisions by one denominator ``d`` used two or more times (counting ``x / sq(d)``, which
  the derivative of tan gives) become one reciprocal ``r = 1/d`` and products (``x * r``,
  ``x * sq(r)``): a division costs a dozen or more cycles, a product four;
* a division by a nonzero constant becomes a product with the constant's reciprocal.

Each rewrite changes a result by at most a few units in the last place (a product with a
rounded reciprocal instead of a division); NaN and infinity propagate as before (``1/0`` is
``inf`` and ``x * inf`` is what ``x / 0`` was; ``0/0`` and ``0 * inf`` are both NaN). Only
where ``1/d`` or ``d^2`` leaves the range of normal doubles (``|d|`` beyond about 1e154 or
below 1e-154) can the two differ by more (an overflow, underflow or subnormal on one side
only): far outside the ranges a controller's divisors (variances, cosines) take. A function with an operation the rewriter does not know
(or an MX function) is returned unchanged.

Example
-------
>>> import casadi
>>> x = casadi.SX.sym("x", 2)
>>> f = casadi.Function("f", [x], [casadi.vertcat(casadi.tan(x[0]) + casadi.cos(x[0]),
...                                               x[1] / casadi.sin(x[0]), 1 / casadi.sin(x[0]))])
>>> g = cheapen(f)
>>> float(casadi.norm_inf(g([0.3, 2.0]) - f([0.3, 2.0]))) < 1e-15
True
>>> operation_counts(f)["tan"], operation_counts(g)["tan"], operation_counts(g)["div"]
(1, 0, 2)
"""
from __future__ import annotations

from collections import Counter
from contextlib import contextmanager

import casadi

__all__ = ["cheapen", "operation_counts"]

_NAMES = {casadi.OP_SIN: "sin", casadi.OP_COS: "cos", casadi.OP_TAN: "tan",
          casadi.OP_SQRT: "sqrt", casadi.OP_DIV: "div", casadi.OP_FMIN: "fmin",
          casadi.OP_FMAX: "fmax", casadi.OP_ATAN2: "atan2", casadi.OP_ASIN: "asin",
          casadi.OP_ACOS: "acos", casadi.OP_ATAN: "atan", casadi.OP_EXP: "exp",
          casadi.OP_LOG: "log"}


#: the scalar operations (and the input, output, constant nodes) that _rebuild re-creates
_SCALAR = set(range(casadi.OP_CONST)) | {casadi.OP_CONST, casadi.OP_INPUT, casadi.OP_OUTPUT}


def operation_counts(function: casadi.Function) -> Counter:
    """How many of each costly operation (``sin``, ``div``, ...) an SX function evaluates.

    Parameters
    ----------
    function : casadi.Function
        An SX function.

    Returns
    -------
    collections.Counter
        Operation name (``sin``, ``cos``, ``tan``, ``div``, ...) -> how many instructions of
        that kind the function has (0 for those it has none of).

    Examples
    --------
    >>> import casadi
    >>> x, y = casadi.SX.sym("x"), casadi.SX.sym("y")
    >>> f = casadi.Function("f", [x, y], [casadi.tan(x) + y / x, 2 / x])
    >>> {k: v for k, v in operation_counts(f).items() if v}
    {'tan': 1, 'div': 2}
    """
    counts = Counter({name: 0 for name in _NAMES.values()})
    for k in range(function.n_instructions()):
        name = _NAMES.get(function.instruction_id(k))
        if name:
            counts[name] += 1
    return counts


def _graph(function):
    """The instructions as (op, operand instruction numbers, extra): SSA, work slots resolved."""
    producer, instructions = {}, []
    for k in range(function.n_instructions()):
        op = function.instruction_id(k)
        ins, outs = function.instruction_input(k), function.instruction_output(k)
        if op == casadi.OP_INPUT:
            extra, operands = tuple(ins), ()
        elif op == casadi.OP_OUTPUT:
            extra, operands = tuple(outs), (producer[ins[0]],)
        elif op == casadi.OP_CONST:
            extra, operands = function.instruction_constant(k), ()
        else:
            extra, operands = None, tuple(producer[i] for i in ins)
        instructions.append((op, operands, extra))
        if op != casadi.OP_OUTPUT:
            producer[outs[0]] = k
    return instructions


@contextmanager
def _as_written():
    """CasADi's on-the-fly simplification off: it folds ``x * (1/d)`` back into ``x / d``."""
    simplify = casadi.GlobalOptions.getSimplificationOnTheFly()
    casadi.GlobalOptions.setSimplificationOnTheFly(False)
    try:
        yield
    finally:
        casadi.GlobalOptions.setSimplificationOnTheFly(simplify)


def _rebuild(function, instructions, inputs, rewrite):
    """Evaluate ``instructions`` on SX ``inputs``; the outputs' nonzeros.

    ``rewrite(op, operands, value)`` returns the value of an instruction (operand
    instruction numbers ``operands``; ``value`` maps an instruction number to its value so
    far), or None to keep the operation.
    """
    value = {}
    outputs = [[casadi.SX(0)] * function.nnz_out(i) for i in range(function.n_out())]
    for k, (op, operands, extra) in enumerate(instructions):
        args = [value[j] for j in operands]
        if op == casadi.OP_INPUT:
            value[k] = inputs[extra[0]].nz[extra[1]]
        elif op == casadi.OP_CONST:
            value[k] = casadi.SX(extra)
        elif op == casadi.OP_OUTPUT:
            outputs[extra[0]][extra[1]] = args[0]
        else:
            new = rewrite(op, operands, value)
            if new is not None:
                value[k] = new
            elif len(args) == 1:
                value[k] = casadi.SX.unary(op, args[0])
            else:
                value[k] = casadi.SX.binary(op, args[0], args[1])
    return outputs


def _tangents(instructions):
    """tan(x) -> sin(x) / cos(x)."""
    def rewrite(op, operands, value):
        if op != casadi.OP_TAN:
            return None
        x = value[operands[0]]
        return casadi.sin(x) / casadi.cos(x)
    return rewrite


def _divisions(instructions):
    """Shared denominators -> one reciprocal and products.

    ``d`` counts as shared when the graph divides by it, or by ``sq(d)``, two or more times;
    then ``x / d -> x * r`` and ``x / sq(d) -> x * sq(r)`` with ``r = 1 / d`` computed once.
    A constant ``c`` gives ``x * (1/c)`` (the reciprocal folded into a constant).
    """
    def root(j):   # the d of a denominator sq(d), else the denominator itself
        op, operands, _ = instructions[j]
        return (operands[0], True) if op == casadi.OP_SQ else (j, False)

    uses = Counter(root(operands[1])[0] for op, operands, _ in instructions
                   if op == casadi.OP_DIV)
    reciprocal = {}

    def rewrite(op, operands, value):
        if op != casadi.OP_DIV:
            return None
        x, d, squared = value[operands[0]], *root(operands[1])
        divisor = value[operands[1]]
        if divisor.is_constant():
            if float(divisor) == 0.0:        # x / 0 stays: no 1/0 to fold
                return None
            return x * casadi.SX(1.0 / float(divisor))
        if uses[d] < 2:
            return None
        if d not in reciprocal:
            reciprocal[d] = 1 / value[d]
        r = casadi.SX.unary(casadi.OP_SQ, reciprocal[d]) if squared else reciprocal[d]
        return r if x.is_constant() and float(x) == 1.0 else x * r
    return rewrite


def cheapen(function: casadi.Function) -> casadi.Function:
    """``function`` (SX) with the rewrites of this module and common subexpressions merged.

    Same name, inputs, outputs and sparsity; the values agree to rounding. A function that is
    not SX, or that holds an operation outside the scalar ones (e.g. a call node), is
    returned unchanged.

    Parameters
    ----------
    function : casadi.Function
        The function to rewrite (an SX function; anything else is returned as it is).

    Returns
    -------
    casadi.Function
        The cheaper function.

    Examples
    --------
    >>> import casadi
    >>> x, y = casadi.SX.sym("x"), casadi.SX.sym("y")
    >>> f = casadi.Function("f", [x, y], [casadi.tan(x) + y / x, 2 / x])
    >>> {k: v for k, v in operation_counts(cheapen(f)).items() if v}
    {'sin': 1, 'cos': 1, 'div': 2}
    """
    if not function.is_a("SXFunction"):
        return function
    try:
        instructions = _graph(function)
    except (KeyError, RuntimeError):     # an operation with operands we do not map
        return function
    if any(op not in _SCALAR for op, _, _ in instructions):
        return function
    for rule in (_tangents, _divisions):
        function = _pass(function, rule)
    return function


def _pass(function, rule):
    """One rewrite ``rule`` over the whole graph, then common subexpressions merged."""
    instructions = _graph(function)
    inputs = function.sx_in()
    with _as_written():   # every other node as it was: the graph was simplified when built
        outputs = _rebuild(function, instructions, inputs, rule(instructions))
        merged = casadi.cse([casadi.SX(function.sparsity_out(i), casadi.vertcat(*nz))
                             if nz else casadi.SX(function.sparsity_out(i))
                             for i, nz in enumerate(outputs)])
        return casadi.Function(function.name(), inputs, merged, function.name_in(),
                               function.name_out())
