"""Textured planar scenes: a natural image that scikit-image ships, or an object cut out of it
onto a black background (the segmented scenes of 6.3 for depth and roll).

``scene:`` block of a KBVS spec (all fields optional)::

    scene:
      image: camera          # a grey or colour image of skimage.data (camera, astronaut, ...)
      width_cm: 100          # the image's width on the plane
      depth_cm: 60           # the plane's distance from the camera at the goal
      mask: none             # none (texture everywhere, mirrored beyond its edge) or the name
                             #   of a skimage.data silhouette (e.g. horse): the object on black
      object_width_cm: 25    # with a mask: the object's width on the plane
      floor: 60              # with a mask: the object's darkest grey level, so that a threshold
                             #   segments it (6.3)
      blur_px: 0.8           # the optics' blur (Gaussian sigma, pixels at the goal depth),
                             #   which keeps texture finer than a pixel from aliasing

Example
-------
>>> from lie_reduce.kbvs.scene import load_scene
>>> load_scene({"image": "camera"}).texture.shape
(512, 512)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Scene", "load_scene", "SCENE_FIELDS"]

SCENE_FIELDS = ("image", "width_cm", "depth_cm", "mask", "object_width_cm", "floor", "blur_px")


@dataclass(frozen=True, eq=False)
class Scene:
    """A texture (grey levels, rows down = world +y, columns right = world +x) on the plane
    z = ``depth`` metres, ``texel`` metres per texture pixel, centred on the optical axis at the
    goal. ``outside``: how the texture continues beyond its edge (``mirror`` or ``constant``,
    i.e. black)."""

    texture: np.ndarray
    texel: float
    depth: float
    outside: str = "mirror"

    def texel_index(self, x, y) -> tuple:
        """(row, column) texture coordinates of world points (x, y) on the plane."""
        rows, cols = self.texture.shape
        inverse = np.float32(1 / self.texel)
        return (y * inverse + np.float32((rows - 1) / 2),
                x * inverse + np.float32((cols - 1) / 2))


def _skimage_image(name: str) -> np.ndarray:
    from skimage import color, data    # heavy (scikit-image, about 1 s): first scene only
    loader = getattr(data, name, None)
    if loader is None or name.startswith("_") or not callable(loader):
        raise ValueError(f"scene image {name!r} is not an image of skimage.data "
                         f"(e.g. camera, astronaut, coins)")
    image = np.asarray(loader())
    if image.ndim == 3:
        image = color.rgb2gray(image[..., :3]) * 255.0
    elif image.dtype == bool:
        image = image * 255.0
    return image.astype(np.float64)


def load_scene(block=None, *, pixel_m: float | None = None) -> Scene:
    """The scene of a spec's ``scene:`` block (see the module docstring); metres inside.

    ``pixel_m``: the size of a pixel's footprint on the plane at the goal (depth / focal),
    which sets the blur in texels; without it the texture is not blurred.
    """
    block = dict(block or {})
    bad = set(block) - set(SCENE_FIELDS)
    if bad:
        raise ValueError(f"unknown scene field(s) {', '.join(sorted(bad))} "
                         f"(known: {', '.join(SCENE_FIELDS)})")
    image = _skimage_image(str(block.get("image", "camera")))
    depth = float(block.get("depth_cm", 60.0)) / 100
    mask_name = str(block.get("mask", "none"))
    if mask_name == "none":
        width = float(block.get("width_cm", 100.0)) / 100
        texel = width / image.shape[1]
        return Scene(_blur(image, block, pixel_m, texel, "mirror"), texel=texel, depth=depth)
    mask = _skimage_image(mask_name) > 127.5
    # the silhouette on black, with a black margin so that the object never touches the edge
    silhouette = mask if mask.mean() < 0.5 else ~mask
    rows, cols = np.nonzero(silhouette)
    silhouette = silhouette[rows.min():rows.max() + 1, cols.min():cols.max() + 1]
    h, w = silhouette.shape
    texture = _resample(image, h, w)
    floor = float(block.get("floor", 60.0))
    texture = floor + (255.0 - floor) * (texture - texture.min()) / max(np.ptp(texture), 1e-9)
    obj = np.where(silhouette, texture, 0.0)
    pad = max(h, w)
    canvas = np.zeros((h + 2 * pad, w + 2 * pad))
    canvas[pad:pad + h, pad:pad + w] = obj
    texel = float(block.get("object_width_cm", 25.0)) / 100 / w
    return Scene(_blur(canvas, block, pixel_m, texel, "constant"), texel=texel, depth=depth,
                 outside="constant")


def _blur(texture, block, pixel_m, texel, mode) -> np.ndarray:
    """The texture seen through the optics: a Gaussian of ``blur_px`` pixels, in texels."""
    from scipy import ndimage     # heavy: loaded on first use
    sigma_px = float(block.get("blur_px", 0.8))
    if pixel_m is not None and sigma_px > 0:
        texture = ndimage.gaussian_filter(texture, sigma_px * pixel_m / texel, mode=mode)
    return np.asarray(texture, np.float32)


def _resample(image: np.ndarray, h: int, w: int) -> np.ndarray:
    """``image`` resampled to (h, w) by bilinear interpolation."""
    from scipy import ndimage     # heavy: loaded on first use
    r = np.linspace(0, image.shape[0] - 1, h)
    c = np.linspace(0, image.shape[1] - 1, w)
    R, C = np.meshgrid(r, c, indexing="ij")
    return ndimage.map_coordinates(image, [R, C], order=1)
