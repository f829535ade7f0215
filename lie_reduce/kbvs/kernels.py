"""Kernels on pixel or frequency coordinates, differentiated by CasADi and sampled once (6.3).

A kernel is a spec expression (parsed by the AST whitelist of :mod:`lie_reduce.expressions`,
never evaluated as Python) over the spec's parameters and two coordinates: ``w1, w2`` (centred pixels, w1 right, w2 down)
for a kernel on the image, ``v1, v2`` (bins of the zero-padded N x N FFT, v1 along image rows,
i.e. the horizontal frequency, v2 the vertical one) for a kernel on the magnitude of the FFT.
CasADi derives the gradient symbolically; kernel and gradient are then sampled once on the
grid, so that every measurement is a dot product of arrays.

Example
-------
>>> import numpy as np
>>> from lie_reduce.kbvs.kernels import Kernel, sample
>>> k = Kernel("g", "image", "exp(-(w1**2 + w2**2) / 50)")
>>> w1, w2 = np.meshgrid(np.arange(-3.0, 4.0), np.arange(-2.0, 3.0))
>>> K, dK1, dK2 = sample(k, w1, w2)
>>> float(K[2, 3]), float(dK1[2, 4])   # at the centre, and d/dw1 one pixel right of it
(1.0, -0.0392...)
>>> wide = Kernel("g", "image", "exp(-(w1**2 + w2**2) / s**2)", parameters=(("s", 10.0),))
>>> round(float(sample(wide, w1, w2)[0][2, 4]), 4)
0.99
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np

from lie_reduce.expressions import parse_expression

__all__ = ["Kernel", "DOMAINS", "sample", "fourier_grid", "half_plane_weights"]

#: domain -> the names of its two coordinates
DOMAINS = {"image": ("w1", "w2"), "fourier": ("v1", "v2")}


@dataclass(frozen=True)
class Kernel:
    """A named kernel: ``domain`` is ``image`` or ``fourier``; ``expression`` its text."""

    name: str
    domain: str
    expression: str
    parameters: tuple = ()     # ((name, value), ...): the spec's parameters it may use

    def __post_init__(self):
        if self.domain not in DOMAINS:
            raise ValueError(f"kernel {self.name!r}: domain must be image or fourier, "
                             f"got {self.domain!r}")
        parsed = parse_expression(self.expression, self._names(), field=f"kernels.{self.name}")
        if parsed.shape != ():
            raise ValueError(f"kernel {self.name!r}: a kernel is a scalar function")

    def _names(self) -> dict:
        return {**{p: () for p, _v in self.parameters}, **{c: () for c in DOMAINS[self.domain]}}

    def casadi_function(self) -> casadi.Function:
        """``(c1, c2) -> (K, dK/dc1, dK/dc2)`` as a CasADi function (symbolic gradient)."""
        a, b = DOMAINS[self.domain]
        c = casadi.SX.sym("c", 2)
        env = {p: casadi.SX(float(v)) for p, v in self.parameters}
        expr = parse_expression(self.expression, self._names()).to_casadi(
            {**env, a: c[0], b: c[1]})
        expr = casadi.SX(expr)
        grad = casadi.jacobian(expr, c)
        return casadi.Function(f"kernel_{self.name}", [c], [expr, grad[0], grad[1]])


def sample(kernel: Kernel, c1: np.ndarray, c2: np.ndarray) -> tuple:
    """``(K, dK/dc1, dK/dc2)`` sampled at the points ``(c1, c2)`` (arrays of one shape)."""
    c1, c2 = np.broadcast_arrays(np.asarray(c1, float), np.asarray(c2, float))
    points = np.vstack([c1.ravel(), c2.ravel()])
    f = kernel.casadi_function().map(points.shape[1], "serial")
    out = [np.asarray(v).reshape(c1.shape) for v in f(points)]
    if not all(np.all(np.isfinite(v)) for v in out):
        raise ValueError(f"kernel {kernel.name!r} is not finite everywhere on its grid "
                         f"({kernel.expression})")
    return tuple(out)


def fourier_grid(size: int) -> tuple:
    """``(v1, v2)`` bin coordinates of ``scipy.fft.rfft2`` of a ``size x size`` array: the
    half plane v1 = 0 .. size//2 (columns), v2 signed (rows, in FFT order)."""
    v1 = np.arange(size // 2 + 1, dtype=float)
    v2 = np.fft.fftfreq(size, 1.0 / size)
    return np.meshgrid(v1, v2)


def half_plane_weights(values_at_v: np.ndarray, values_at_minus_v: np.ndarray,
                       size: int) -> np.ndarray:
    """Weights on the rfft half plane whose dot product with |F| is the full-plane sum.

    |F(-v)| = |F(v)| for a real image, so a column that stands for both v and -v carries
    K(v) + K(-v); the columns v1 = 0 (and v1 = size/2 for even size) hold both already.
    """
    w = values_at_v + values_at_minus_v
    w[:, 0] = values_at_v[:, 0]
    if size % 2 == 0:
        w[:, -1] = values_at_v[:, -1]
    return w
