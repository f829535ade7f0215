"""The needle in tissue on SE(3), stepped exactly by the group exponential of (2.2).

One sample is 1 mm of insertion (``step`` in general) with the spin u held:
``g_next = g exp(step * hat([0, 0, 1, kappa, 0, u]))``, no integration error. The pose is
kept as 12 numbers, R row-major then p (the layout of the C plant too).
"""
from __future__ import annotations

import casadi
import numpy as np
from scipy.spatial.transform import Rotation

from lie_reduce.groups import SE3

__all__ = ["twist", "step", "start_pose", "pose_vector", "pose_matrix", "casadi_step"]


def twist(kappa, u, step_length=1.0):
    """The body twist of one sample: ``step * [0, 0, 1, kappa, 0, u]`` (insertion v = 1)."""
    return [0 * u, 0 * u, step_length + 0 * u, step_length * kappa, 0 * u, step_length * u]


def step(g: np.ndarray, u: float, kappa: float, step_length: float = 1.0) -> np.ndarray:
    """``g exp(hat(xi))`` for a 4x4 numpy pose."""
    return g @ SE3.exp(np.array(twist(kappa, u, step_length), dtype=float))


def start_pose(x0: float, pitch: float, roll: float) -> np.ndarray:
    """R = Rx(0) Ry(pitch) Rz(roll) (3.2), p = (x0, 0, 0); angles in radians."""
    g = np.eye(4)
    g[:3, :3] = Rotation.from_euler("XYZ", [0, pitch, roll]).as_matrix()
    g[0, 3] = x0
    return g


def pose_vector(g: np.ndarray) -> np.ndarray:
    return np.array(SE3.flatten(g), dtype=float)


def pose_matrix(v) -> np.ndarray:
    g = np.eye(4)
    g[:3, :3] = np.reshape(v[:9], (3, 3))
    g[:3, 3] = v[9:12]
    return g


def casadi_step(name: str = "lr_sim_plant") -> casadi.Function:
    """``name(g[12], u, kappa, h) -> g_next[12]``: :func:`step` over length ``h``, from
    ``SE3.exp`` on SX."""
    g, u, kappa = casadi.SX.sym("g", 12), casadi.SX.sym("u"), casadi.SX.sym("kappa")
    step_length = casadi.SX.sym("h")
    G = casadi.SX.eye(4)
    for i in range(3):
        for j in range(3):
            G[i, j] = g[3 * i + j]
        G[i, 3] = g[9 + i]
    E = SE3.exp(twist(kappa, u, step_length))
    N = casadi.mtimes(G, E)
    out = casadi.vertcat(*SE3.flatten(N))
    return casadi.Function(name, [g, u, kappa, step_length], [out], ["g", "u", "kappa", "h"],
                           ["g_next"])
