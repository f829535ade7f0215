"""How the image moves when the camera moves: the fields of the interaction matrix (6.2).

For a camera twist component (``vx, vy, vz`` in metres, ``wx, wy, wz`` in radians, camera frame
x right, y down, z along the optical axis) and a fronto-parallel plane at depth Z, a scene point
seen at centred pixel ``w`` moves in the image with velocity ``L(w)`` (pixels per unit of the
component); these are the rows of the classical interaction matrix in pixel units. Intensity is
carried along (d s/dt = -grad s . L), so for a kernel K on the image

    d xi / dq = integral of s (grad K . L + K div L) dw                       (image kernels)

and, because the magnitude of the FFT of an image moved by w' = A w + b is carried along the
frequency field -A^T v as a density (mass-preserving; b drops out),

    d xi / dq = integral of |F| grad K . (-A^T v) dv                          (FFT kernels)

which are (6.4), (6.7), (6.10) and (6.14) up to the sign convention of each (the thesis writes
image motion, not camera motion): every sign here follows from the camera model, and the
tests check each against a finite difference of the rendered measurement.

Example
-------
>>> import numpy as np
>>> from lie_reduce.kbvs.motion import image_field
>>> L1, L2, div = image_field("vz", np.array([10.0]), np.array([0.0]), focal=600, depth=0.6)
>>> float(L1[0]), float(div[0])     # moving forward 1 m expands the image by 1/Z
(16.66..., 3.33...)
"""
from __future__ import annotations

import numpy as np

__all__ = ["DOFS", "TRANSLATIONS", "image_field", "frequency_matrix"]

#: twist components in the order of the spec's twists on SE(3): translation, then rotation
DOFS = ("vx", "vy", "vz", "wx", "wy", "wz")
TRANSLATIONS = ("vx", "vy", "vz")


def image_field(dof: str, w1, w2, *, focal: float, depth: float) -> tuple:
    """``(L1, L2, div L)``: image velocity of the points at pixels (w1, w2) per unit of ``dof``."""
    f, Z = float(focal), float(depth)
    zero = np.zeros_like(w1)
    if dof == "vx":
        return zero - f / Z, zero, zero
    if dof == "vy":
        return zero, zero - f / Z, zero
    if dof == "vz":
        return w1 / Z, w2 / Z, zero + 2.0 / Z
    if dof == "wx":
        return w1 * w2 / f, f + w2 ** 2 / f, 3.0 * w2 / f
    if dof == "wy":
        return -(f + w1 ** 2 / f), -w1 * w2 / f, -3.0 * w1 / f
    if dof == "wz":
        return w2, -w1, zero
    raise ValueError(f"unknown degree of freedom {dof!r} (known: {', '.join(DOFS)})")


def frequency_matrix(dof: str, *, depth: float) -> np.ndarray:
    """The 2x2 matrix B with frequency velocity ``B v`` (B = -A^T of the image field A w + b).

    Only the components whose image field is affine have one: vx, vy (B = 0: the magnitude of
    the FFT does not see them), vz and wz.
    """
    if dof in ("vx", "vy"):
        return np.zeros((2, 2))
    if dof == "vz":
        return -np.eye(2) / float(depth)
    if dof == "wz":
        A = np.array([[0.0, 1.0], [-1.0, 0.0]])
        return -A.T
    if dof in ("wx", "wy"):
        raise ValueError(f"{dof}: the image motion of a tilt is not affine, so the magnitude "
                         f"of the FFT has no transport law for it; use an image kernel")
    raise ValueError(f"unknown degree of freedom {dof!r} (known: {', '.join(DOFS)})")
