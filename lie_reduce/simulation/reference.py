"""The campaign in pure Python: :class:`ReferenceController` and the numpy plant, run by run.

Slow (about 15 ms per 120 mm run) but independent of the C: for small studies and for
checking the native loop. Same noise (:mod:`~lie_reduce.simulation.rng`), same run table.
"""
from __future__ import annotations

import numpy as np

from lie_reduce.simulation import plant
from lie_reduce.simulation.hardware import Hardware
from lie_reduce.simulation.native import CODE, NONFINITE

__all__ = ["run_one", "run"]


def run_one(controller, g0, kappa, open_loop, seed, run_index, length, hardware=None,
            sample: float = 1.0):
    """One insertion: (x_end, flags, x trajectory (length + 1), u trajectory (length)).

    ``hardware``: the :class:`~lie_reduce.simulation.hardware.Hardware` (tracker noise,
    rotary stage); ``sample``: mm of insertion per sample."""
    hardware = hardware or Hardware()
    eta = hardware.tracker.noise_sequence(seed, int(run_index), length + 1)
    stage = hardware.rotary_stage
    g = plant.pose_matrix(g0)
    xs, us = np.empty(length + 1), np.empty(length)
    flags, u, spin = 0, 0.0, (0.0, 0.0)
    xs[0] = g[0, 3]
    y = g[0, 3] + eta[0]
    memory = None if open_loop else controller.init(y)
    for k in range(length):
        if not open_loop:
            memory, u, code = controller.step(memory, y)
            if code:
                flags |= CODE
        if not (np.isfinite(u) and np.isfinite(y)):
            flags |= NONFINITE
        us[k] = u
        pieces, spin = stage.advance(spin, float(u), sample)
        for h, w in pieces:
            g = plant.step(g, w, kappa, h)
        if not np.all(np.isfinite(g)):
            flags |= NONFINITE
        xs[k + 1] = g[0, 3]
        y = g[0, 3] + eta[k + 1]
    return g[0, 3], flags, xs, us


def run(controller, table, seed, length, hardware=None, progress=None, offset=0, total=None,
        sample: float = 1.0):
    n = len(table)
    x_end, flags = np.zeros(n), np.zeros(n, dtype=np.int32)
    xt, ut = np.zeros((n, length + 1)), np.zeros((n, length))
    for i in range(n):
        x_end[i], flags[i], xt[i], ut[i] = run_one(
            controller, table.g0[i], table.plant_kappa[i], table.open_loop[i], seed,
            table.run_index[i], length, hardware, sample)
        if progress is not None:
            progress(offset + i + 1, total or n)
    return x_end, flags, xt, ut
