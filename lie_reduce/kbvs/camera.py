"""A pinhole camera on SE(3) looking at a textured plane, rendered by inverse mapping.

Frames: the world frame is the camera frame at the goal; the camera looks along its +z axis,
x right, y down, so centred pixel coordinates ``w = (w1, w2)`` (w1 right, w2 down) are
``f * (x/z, y/z)``. The scene is the plane z = ``depth`` of the world frame, textured over
its x-y coordinates. A camera pose ``g = (R, p)`` (camera to world) sees at pixel ``w`` the
point where the ray ``p + t R (w1, w2, f)`` meets the plane: that inverse map is a homography
of the pixel grid, sampled with bilinear interpolation (:func:`bilinear`),
so every pixel of the frame has a value and motion below a pixel changes the image smoothly.

Example
-------
>>> import numpy as np
>>> from lie_reduce.kbvs.camera import Camera, render
>>> from lie_reduce.kbvs.scene import Scene
>>> scene = Scene(np.tile(np.arange(64.0), (64, 1)), texel=0.01, depth=0.6)
>>> cam = Camera(height=24, width=32, focal=60.0)
>>> render(scene, np.eye(4), cam).shape
(24, 32)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Camera", "render", "ray_hits", "bilinear"]


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics: image size in pixels and focal length in pixels (square pixels,
    principal point at the image centre)."""

    height: int = 480
    width: int = 640
    focal: float = 600.0

    def pixel_coordinates(self, dtype=np.float64) -> tuple:
        """Centred pixel coordinates ``(w1, w2)`` as (height, width) arrays: w1 right, w2 down,
        zero at the image centre (between pixels for even sizes)."""
        w1 = np.arange(self.width, dtype=dtype) - (self.width - 1) / 2
        w2 = np.arange(self.height, dtype=dtype) - (self.height - 1) / 2
        return np.meshgrid(w1, w2)


def ray_hits(pose: np.ndarray, camera: Camera, depth: float) -> tuple:
    """World x, y (metres) where each pixel's ray meets the plane z = ``depth``.

    ``pose`` is the 4x4 camera-to-world transform. The map from pixels is a homography, so
    each coordinate is a ratio of functions affine in w1 (columns) and w2 (rows), evaluated by
    broadcasting. Raises ValueError when the plane is not in front of the camera for some
    pixel (the camera is on or beyond it, or looks away).
    """
    pose = np.asarray(pose, dtype=float)
    R, p = pose[:3, :3], pose[:3, 3]
    w1 = (np.arange(camera.width) - (camera.width - 1) / 2)[None, :]
    w2 = (np.arange(camera.height) - (camera.height - 1) / 2)[:, None]
    # ray direction in the world for pixel w: R (w1, w2, f); the plane is met at
    # p + t d with t = (depth - p3) / d3, so x = (p1 d3 + (depth - p3) d1) / d3 (same for y)
    dx, dy, dz = ((R[i, 0] * w1).astype(np.float32) + np.float32(R[i, 1]) * w2.astype(
        np.float32) + np.float32(R[i, 2] * camera.focal) for i in range(3))
    if not (depth - p[2]) * dz.min() > 0 or not dz.min() * dz.max() > 0:
        raise ValueError("the scene plane is not in front of the camera for every pixel")
    scale = np.float32(depth - p[2]) / dz
    return np.float32(p[0]) + scale * dx, np.float32(p[1]) + scale * dy


def bilinear(texture: np.ndarray, rows: np.ndarray, cols: np.ndarray, outside: str) -> np.ndarray:
    """``texture`` at fractional (rows, cols) by bilinear interpolation (float32).

    ``outside``: ``mirror`` reflects coordinates beyond the edge back into the texture,
    ``constant`` gives 0 there (black).
    """
    H, W = texture.shape
    rows = np.asarray(rows, np.float32)
    cols = np.asarray(cols, np.float32)
    inside = None
    if outside == "mirror":
        rows = _reflect(rows, H - 1)
        cols = _reflect(cols, W - 1)
    elif rows.min() <= -1 or rows.max() >= H or cols.min() <= -1 or cols.max() >= W:
        inside = (rows > -1) & (rows < H) & (cols > -1) & (cols < W)
    r0 = np.floor(rows)
    c0 = np.floor(cols)
    fr = rows - r0
    fc = cols - c0
    r0 = np.clip(r0, 0, H - 2).astype(np.int32)
    c0 = np.clip(c0, 0, W - 2).astype(np.int32)
    flat = np.asarray(texture, np.float32).ravel()
    base = r0 * W + c0
    top = np.take(flat, base) * (1 - fc) + np.take(flat, base + 1) * fc
    bottom = np.take(flat, base + W) * (1 - fc) + np.take(flat, base + W + 1) * fc
    image = top + (bottom - top) * fr
    if inside is not None:
        # within one texel outside the edge the clipped index already interpolates towards
        # the edge; beyond, black
        image = np.where(inside, image, np.float32(0))
    return image.astype(np.float32, copy=False)


def _reflect(x: np.ndarray, top: int) -> np.ndarray:
    if x.min() >= 0 and x.max() <= top:
        return x
    period = 2 * top
    x = np.mod(x, period)
    return np.where(x > top, period - x, x)


def render(scene, pose: np.ndarray, camera: Camera, *, noise: float = 0.0,
           brightness: float = 1.0, rng: np.random.Generator | None = None) -> np.ndarray:
    """The camera's image (float32 grey levels, (height, width)) of ``scene`` from ``pose``.

    ``brightness`` multiplies the scene's radiance (a lighting change); ``noise`` is the
    standard deviation of Gaussian pixel noise in grey levels, drawn from ``rng``.
    """
    x, y = ray_hits(pose, camera, scene.depth)
    rows, cols = scene.texel_index(x, y)
    image = bilinear(scene.texture, rows, cols, scene.outside)
    if brightness != 1.0:
        image *= np.float32(brightness)
    if noise > 0:
        if rng is None:
            raise ValueError("pixel noise needs a random generator (rng=)")
        image += np.float32(noise) * rng.standard_normal(image.shape, dtype=np.float32)
    return image
