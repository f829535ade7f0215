"""The planar needle's closed loop on the exact SE(3) plant, shared by the controller tests.

The plant is stepped exactly by the group exponential of [0, 0, 1, kappa, 0, u] per mm (2.2)
and measured by its tip's x with uniform noise.
"""
import numpy as np
from scipy.spatial.transform import Rotation

from lie_reduce.groups import SE3

KAPPA = 1 / 122


def insert(controller, x0, pitch, roll, seed, length=120, noise=1.0):
    """Close the loop; ``controller`` has the C API's shape (init, step). Returns x_end, u."""
    rng = np.random.default_rng(seed)
    g = np.eye(4)
    g[:3, :3] = Rotation.from_euler("XYZ", [0, pitch, roll]).as_matrix()  # Rx Ry Rz, (3.2)
    g[0, 3] = x0
    y = g[0, 3] + rng.uniform(-noise, noise)
    memory = controller.init(y)
    inputs = []
    for _ in range(length):
        memory, u, code = controller.step(memory, y)
        assert code == 0 and np.isfinite(u)
        inputs.append(u)
        g = g @ SE3.exp(np.array([0, 0, 1, KAPPA, 0, u]))
        y = g[0, 3] + rng.uniform(-noise, noise)
    return g[0, 3], np.array(inputs)
