"""The needle's arcs in the nominal plane and the obstacle geometry the planners query.

In the plane x = 0 the tip's pose is (y, z, alpha) and with bevel b (+1 or -1) the needle
follows ``dy/ds = -sin(alpha), dz/ds = cos(alpha), dalpha/ds = b kappa`` (s: insertion, mm):
arcs of radius 1/kappa, solved here in closed form.

>>> import numpy as np
>>> pts, heading = arc_points(np.zeros(2), 0.0, 1 / 50, 50 * np.pi / 2, 3)
>>> np.round(pts[-1], 6).tolist(), round(heading, 6)   # a quarter turn to the left (-y)
([-50.0, 50.0], 1.570796)
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.path import Path as PolygonPath

__all__ = ["arc_points", "arc_end", "point_segment_distance", "Occupancy", "LENGTH_SLACK"]

MAX_CELLS = 4_000_000

#: insertion lengths (mm) and their ratios to a step that agree to this are equal: a length of
#: n steps, computed with rounding, is n steps (not n + 1) and still fits what remains
LENGTH_SLACK = 1e-9


def arc_end(y, z, alpha, curvature, length):
    """End pose of the arc(s) from (y, z, alpha) with signed ``curvature`` over ``length``.

    Vectorised over any broadcastable arguments; exact for any curvature, 0 included
    (``sinc`` form of the closed-form solution).
    """
    half = 0.5 * np.asarray(curvature) * length
    mid = alpha + half
    chord = length * np.sinc(half / np.pi)          # sin(half) / half, 1 at 0
    return y - chord * np.sin(mid), z + chord * np.cos(mid), alpha + 2 * half


def arc_points(start, alpha, curvature, length, count):
    """``count`` points (count, 2) evenly spaced along the arc, both ends included, and the
    heading at the end."""
    s = np.linspace(0.0, length, count)
    y, z, a = arc_end(start[0], start[1], alpha, curvature, s)
    return np.column_stack([y, z]), float(a[-1])


def point_segment_distance(points, segments):
    """Distances (N, M) from points (N, 2) to segments (M, 2, 2)."""
    p = np.asarray(points, dtype=float)[:, None, :]
    a, b = segments[None, :, 0, :], segments[None, :, 1, :]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300),
                0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


class Occupancy:
    """A conservative raster of the obstacles grown by ``clearance`` and of the workspace.

    A cell is blocked when any point of it could be within ``clearance`` of an obstacle (its
    centre is inside, or nearer than clearance + half the cell's diagonal) or when the cell
    leaves the workspace; so a point that falls in a free cell has at least ``clearance`` mm
    to every obstacle. Queries are one array lookup, which is what makes the planners fast.
    """

    def __init__(self, obstacles, workspace, clearance: float, cell: float = 0.5):
        (self.y0, y1), (self.z0, z1) = workspace
        # coarser cells for a huge workspace: the raster stays at most MAX_CELLS (still
        # conservative: the margin grows with the cell)
        cell = max(float(cell), math.sqrt((y1 - self.y0) * (z1 - self.z0) / MAX_CELLS))
        self.cell = cell
        ny = max(1, int(np.ceil((y1 - self.y0) / cell)))
        nz = max(1, int(np.ceil((z1 - self.z0) / cell)))
        cy = self.y0 + (np.arange(ny) + 0.5) * cell
        cz = self.z0 + (np.arange(nz) + 0.5) * cell
        centres = np.column_stack([np.repeat(cy, nz), np.tile(cz, ny)])
        grow = clearance + cell * np.sqrt(0.5)
        blocked = np.zeros(len(centres), dtype=bool)
        for poly in obstacles:
            # only the centres in the polygon's box grown by the margin can be near it
            lo, hi = poly.min(axis=0) - grow, poly.max(axis=0) + grow
            box = np.flatnonzero(np.all((centres >= lo) & (centres <= hi), axis=1))
            edges = np.stack([poly, np.roll(poly, -1, axis=0)], axis=1)
            for chunk in range(0, len(box), 20000):   # bounded memory
                part = box[chunk:chunk + 20000]
                near = point_segment_distance(centres[part], edges).min(axis=1) < grow
                blocked[part] |= near | PolygonPath(poly).contains_points(centres[part])
        self.free = ~blocked.reshape(ny, nz)
        # the cells cut by the workspace's far edges are partly outside: blocked
        if (y1 - self.y0) / cell < ny:
            self.free[-1, :] = False
        if (z1 - self.z0) / cell < nz:
            self.free[:, -1] = False
        # a blocked border around the raster: any point outside maps onto it (one clip)
        self._padded = np.zeros((ny + 2, nz + 2), dtype=bool)
        self._padded[1:-1, 1:-1] = self.free
        self._flat = self._padded.ravel()

    def cells(self, points):
        """Integer cell indices (N, 2) of points (N, 2) (may fall outside the raster)."""
        p = np.asarray(points, dtype=float)
        return np.floor((p - (self.y0, self.z0)) / self.cell).astype(np.int64)

    def blocked(self, points):
        """Boolean array: the point is in a blocked cell or outside the workspace."""
        p = np.asarray(points, dtype=float)
        return self.blocked_yz(p[..., 0], p[..., 1])

    def blocked_yz(self, y, z):
        """:meth:`blocked` for coordinates given as two arrays of one shape."""
        ny, nz = self._padded.shape
        # +1: the padded border; clipping sends every outside point onto it
        iy = np.clip(np.floor((y - self.y0) / self.cell) + 1, 0, ny - 1).astype(np.intp)
        iz = np.clip(np.floor((z - self.z0) / self.cell) + 1, 0, nz - 1).astype(np.intp)
        return ~self._flat[iy * nz + iz]
