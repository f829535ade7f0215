"""The one place where symbolic expressions become numbers (outside generated code).

Derivations stay exact in sympy; simulation, tests and plots need fast numeric functions with
the spec's parameter values substituted. :func:`numeric_function` gives a numpy callable,
:func:`casadi_function` a CasADi ``Function`` (for Jacobians and code generation).

Example
-------
>>> import sympy as sp
>>> x, k = sp.symbols("x k")
>>> f = numeric_function([k * x**2, sp.sin(x)], [x], {k: 2})
>>> [round(float(v), 6) for v in f(1.0)]
[2.0, 0.841471]
"""
from __future__ import annotations

from typing import Callable, Mapping, Sequence

import casadi
import numpy as np
import sympy as sp


def _substituted(exprs, values: Mapping):
    values = {sp.Symbol(k, real=True) if isinstance(k, str) else k: v
              for k, v in (values or {}).items()}
    # sympify again: xreplace of a bare parameter returns the plain float itself
    return [sp.sympify(sp.sympify(e).xreplace(values)) for e in exprs]


def numeric_function(exprs: Sequence, args: Sequence, values: Mapping | None = None
                     ) -> Callable[..., np.ndarray]:
    """``f(*arg_values) -> np.ndarray`` of ``exprs`` with ``values`` substituted.

    Raises ``ValueError`` naming the symbols left free, so a missing parameter value is
    reported rather than turning into a NaN later.
    """
    exprs = _substituted(exprs, values)
    free = set().union(*(e.free_symbols for e in exprs)) - set(args) if exprs else set()
    if free:
        raise ValueError(f"no value for {sorted(map(str, free))}")
    f = sp.lambdify(list(args), exprs, modules="numpy", cse=True)

    def evaluate(*arg_values):
        out = f(*arg_values)
        if not out:
            return np.array([], dtype=float)
        # filling a preallocated array broadcasts constants far faster than broadcast_arrays
        result = np.empty((len(out),) + np.broadcast_shapes(*map(np.shape, out)), dtype=float)
        for i, value in enumerate(out):
            result[i] = value
        return result

    return evaluate


_CASADI = {"sin": casadi.sin, "cos": casadi.cos, "tan": casadi.tan, "sqrt": casadi.sqrt,
           "exp": casadi.exp, "log": casadi.log, "Abs": casadi.fabs, "atan2": casadi.atan2,
           "asin": casadi.asin, "acos": casadi.acos, "atan": casadi.atan, "sign": casadi.sign,
           "Max": casadi.fmax, "Min": casadi.fmin, "pi": np.pi}


def casadi_function(name: str, exprs: Sequence, args: Sequence, values: Mapping | None = None
                    ) -> casadi.Function:
    """A CasADi ``Function`` ``name(x) -> y`` with ``x`` the stacked ``args``."""
    exprs = _substituted(exprs, values)
    x = casadi.SX.sym("x", len(args))
    f = sp.lambdify(list(args), exprs, modules=[_CASADI, "math"])
    out = f(*[x[i] for i in range(len(args))])
    return casadi.Function(name, [x], [casadi.vertcat(*[casadi.SX(o) if not isinstance(
        o, casadi.SX) else o for o in out])])
