"""The spec's left-invariant system as numbers: sample increments ``U = exp(step * xi)``.

Both observers' studies step the true pose exactly by the group exponential of the spec's
effective twist (after ``time: insertion``), ``g(k) = g(k-1) exp(step (xi_0 + sum_i xi_i u_i))``,
so nothing here is specific to one needle or one curvature.

Example
-------
>>> import lie_reduce
>>> sys = SampledSystem.from_spec(lie_reduce.load_spec("derivations/needle_planar.yaml"))
>>> sys.inputs, sys.step
(('w',), 1.0)
>>> bool(abs(sys.increment([0.0])[1, 2] + sys.increment([0.0])[2, 1]) < 1e-15)
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lie_reduce.bridge import numeric_function
from lie_reduce.design.options import read_options

__all__ = ["SampledSystem", "counter_uniform"]


@dataclass(frozen=True)
class SampledSystem:
    """``g -> g exp(step (drift + sum_i twists[i] u_i))`` on ``group`` (numpy)."""

    group: type
    drift: np.ndarray
    twists: np.ndarray          # (inputs, dim) one row per input
    inputs: tuple
    step: float

    @classmethod
    def from_spec(cls, spec, step: float | None = None) -> "SampledSystem":
        """The spec's effective system with its parameter values; ``step`` defaults to
        ``design.step`` (1 if absent)."""
        drift, inputs = spec.effective_system()
        values = spec.parameter_values()
        num = numeric_function([*drift, *[e for t in inputs.values() for e in t]], [], values)()
        d = spec.group.tangent_dim
        if step is None:
            step = read_options(spec).step if "design" in spec.blocks else 1.0
        return cls(spec.group, np.array(num[:d], dtype=float),
                   np.array(num[d:], dtype=float).reshape(len(inputs), d), tuple(inputs),
                   float(step))

    def twist(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float).reshape(len(self.inputs))
        return self.step * (self.drift + u @ self.twists)

    def increment(self, u) -> np.ndarray:
        """``U = exp(hat(step * xi(u)))`` for the inputs ``u`` held over one sample."""
        return np.asarray(self.group.exp(self.twist(u)), dtype=float)


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def counter_uniform(seed: int, runs, count: int, amplitude: float = 1.0,
                    first: int = 0) -> np.ndarray:
    """Draws ``first .. first + count - 1`` of each run, uniform in [-amplitude, amplitude).

    The counter-based generator of :mod:`lie_reduce.simulation.rng` (the same numbers as its
    ``uniform_noise``) on numpy ``uint64`` arrays: ``(len(runs), count)``, all runs at once.

    >>> from lie_reduce.simulation import rng
    >>> bool(np.array_equal(counter_uniform(3, [5], 4)[0], rng.uniform_noise(3, 5, 4)))
    True
    """
    runs = np.asarray(runs, dtype=np.uint64).reshape(-1, 1)
    with np.errstate(over="ignore"):
        key = _mix(_mix(np.uint64(seed & (2**64 - 1))) + runs * _GOLDEN)
        k = np.arange(first + 1, first + count + 1, dtype=np.uint64).reshape(1, -1)
        z = _mix(key + k * _GOLDEN)
    unit = (z >> np.uint64(11)).astype(np.float64) * 2.0 ** -53
    return amplitude * (2.0 * unit - 1.0)
