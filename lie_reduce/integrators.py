"""Fixed-step integrators of ``dx/dt = rhs(x)``, written once for numpy and CasADi alike.

Base layer: imports nothing of the package. The one-step methods use only ``+`` and ``*`` by
a float, so the same code steps a numpy array (the mechanics plant, batched), a CasADi
``SX`` expression (the EKF's model, the coupled observer's fiber prediction: their generated
C is built from it) or a float. The arithmetic is in one fixed order: changing it changes the
generated C and the plants' trajectories by rounding.
"""
from __future__ import annotations

from typing import Callable

__all__ = ["rk4", "midpoint", "euler", "METHODS", "METHOD_NAMES", "integrate"]


def rk4(rhs: Callable, x, dt: float):
    """One step of the classical Runge-Kutta method (order 4, four evaluations of ``rhs``).

    Parameters
    ----------
    rhs : callable
        ``x -> dx/dt``, autonomous over the step (an input is held: zero-order hold).
    x : array_like or casadi.SX
        The state at the start of the step.
    dt : float
        The step.

    Returns
    -------
    array_like or casadi.SX
        The state after ``dt``, of the type of ``x``.

    Examples
    --------
    >>> round(rk4(lambda x: -x, 1.0, 0.1), 8)     # exp(-0.1) = 0.90483742
    0.9048375
    """
    k1 = rhs(x)
    k2 = rhs(x + dt / 2 * k1)
    k3 = rhs(x + dt / 2 * k2)
    k4 = rhs(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def midpoint(rhs: Callable, x, dt: float):
    """One step of the explicit midpoint method (RK2, two evaluations of ``rhs``).

    Parameters
    ----------
    rhs : callable
        ``x -> dx/dt``.
    x : array_like or casadi.SX
        The state at the start of the step.
    dt : float
        The step.

    Returns
    -------
    array_like or casadi.SX
        The state after ``dt``.

    Examples
    --------
    >>> midpoint(lambda x: -x, 1.0, 0.1)     # 1 - 0.1 + 0.1**2 / 2
    0.905
    """
    return x + dt * rhs(x + dt / 2 * rhs(x))


def euler(rhs: Callable, x, dt: float):
    """One step of the explicit Euler method (order 1, one evaluation of ``rhs``).

    Parameters
    ----------
    rhs : callable
        ``x -> dx/dt``.
    x : array_like or casadi.SX
        The state at the start of the step.
    dt : float
        The step.

    Returns
    -------
    array_like or casadi.SX
        The state after ``dt``.

    Examples
    --------
    >>> euler(lambda x: -x, 1.0, 0.1)
    0.9
    """
    return x + dt * rhs(x)


#: the one-step methods by the name a spec gives them (``design.ekf_integrator``)
METHODS = {"rk4": rk4, "midpoint": midpoint, "euler": euler}

#: how generated headers and reports name them
METHOD_NAMES = {"rk4": "RK4", "midpoint": "midpoint (RK2)", "euler": "Euler"}


def integrate(rhs: Callable, x, step: float, substeps: int = 1, method: str = "rk4"):
    """``x`` after ``step``, in ``substeps`` equal steps of ``method``.

    Parameters
    ----------
    rhs : callable
        ``x -> dx/dt``, autonomous over ``step`` (an input is held: zero-order hold).
    x : array_like or casadi.SX
        The state at the start.
    step : float
        The whole interval (one sample).
    substeps : int
        The number of equal steps ``step / substeps``.
    method : {"rk4", "midpoint", "euler"}
        A key of :data:`METHODS`.

    Returns
    -------
    array_like or casadi.SX
        The state after ``step``.

    Raises
    ------
    ValueError
        For a method not in :data:`METHODS`.

    Examples
    --------
    >>> decay = lambda x: -x     # exp(-1) = 0.367879
    >>> round(integrate(decay, 1.0, 1.0, 4), 6), integrate(decay, 1.0, 1.0, 4, "euler")
    (0.367894, 0.31640625)
    """
    if method not in METHODS:
        raise ValueError(f"unknown integrator {method!r} (known: {', '.join(METHODS)})")
    one_step, dt = METHODS[method], step / substeps
    for _ in range(substeps):
        x = one_step(rhs, x, dt)
    return x
