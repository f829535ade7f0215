"""A counter-based RNG for the campaign's measurement noise, the same in C and in Python.

Draw ``k`` of run ``run`` under ``seed`` is a pure function of the three integers
(splitmix64's finaliser applied to a counter), so a run's noise never depends on which
thread, chunk or backend computed it::

    key  = mix(mix(seed) + run * GOLDEN)
    z    = mix(key + (k + 1) * GOLDEN)
    unit = (z >> 11) * 2**-53                 in [0, 1)
    noise = amplitude * (2 * unit - 1)        in [-amplitude, amplitude)

Gaussian noise (Box-Muller) uses draws ``2k`` and ``2k + 1`` for value ``k``::

    gauss = std * sqrt(-2 log(1 - unit_2k)) * cos(2 pi unit_2k+1)

All arithmetic is modulo 2**64. :data:`C_SOURCE` is the same in C (``static inline``).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["GOLDEN", "mix", "run_key", "unit", "uniform_noise", "gaussian_noise", "C_SOURCE"]

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def mix(z: int) -> int:
    """splitmix64's finaliser (a bijection of 64-bit integers)."""
    z &= MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def run_key(seed: int, run: int) -> int:
    return mix(mix(seed & MASK) + (run & MASK) * GOLDEN)


def unit(seed: int, run: int, k: int) -> float:
    """Draw ``k`` of run ``run``: a double in [0, 1) with 53 random bits."""
    z = mix(run_key(seed, run) + ((k + 1) & MASK) * GOLDEN)
    return (z >> 11) * 2.0 ** -53


def uniform_noise(seed: int, run: int, count: int, amplitude: float = 1.0) -> np.ndarray:
    """The first ``count`` noise values of a run, uniform in [-amplitude, amplitude)."""
    key = run_key(seed, run)
    out = np.empty(count)
    for k in range(count):
        z = mix(key + ((k + 1) & MASK) * GOLDEN)
        out[k] = amplitude * (2.0 * ((z >> 11) * 2.0 ** -53) - 1.0)
    return out


def gaussian_noise(seed: int, run: int, count: int, std: float = 1.0) -> np.ndarray:
    """The first ``count`` Gaussian noise values of a run, standard deviation ``std``.

    ``math`` (the C library's log, sqrt, cos) rather than numpy's vectorised versions, so the
    values are the C loop's to the last bit.
    """
    key = run_key(seed, run)
    out = np.empty(count)
    for k in range(count):
        u1 = (mix(key + ((2 * k + 1) & MASK) * GOLDEN) >> 11) * 2.0 ** -53
        u2 = (mix(key + ((2 * k + 2) & MASK) * GOLDEN) >> 11) * 2.0 ** -53
        out[k] = std * (math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2))
    return out


C_SOURCE = r"""
static inline uint64_t lr_mix(uint64_t z) {
  z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
  z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
  return z ^ (z >> 31);
}
static inline uint64_t lr_run_key(uint64_t seed, uint64_t run) {
  return lr_mix(lr_mix(seed) + run * UINT64_C(0x9E3779B97F4A7C15));
}
static inline double lr_noise(uint64_t key, uint64_t k, double amplitude) {
  uint64_t z = lr_mix(key + (k + 1) * UINT64_C(0x9E3779B97F4A7C15));
  return amplitude * (2.0 * ((double)(z >> 11) * 0x1.0p-53) - 1.0);
}
static inline double lr_gauss(uint64_t key, uint64_t k, double std) {
  uint64_t z1 = lr_mix(key + (2 * k + 1) * UINT64_C(0x9E3779B97F4A7C15));
  uint64_t z2 = lr_mix(key + (2 * k + 2) * UINT64_C(0x9E3779B97F4A7C15));
  double u1 = (double)(z1 >> 11) * 0x1.0p-53, u2 = (double)(z2 >> 11) * 0x1.0p-53;
  return std * (sqrt(-2.0 * log(1.0 - u1)) * cos(2.0 * 3.14159265358979323846 * u2));
}
"""
