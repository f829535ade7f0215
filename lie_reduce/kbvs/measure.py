"""Kernel measurements (6.1) and their Jacobians, as dot products with arrays sampled once.

For every kernel k and every degree of freedom j it is asked about, :class:`MeasurementModel`
samples the weight array ``W_kj`` of :mod:`~lie_reduce.kbvs.motion` once, so that

    xi_k = <K_k, s>,   J_kj = d xi_k / d q_j = <W_kj, s>

with ``s`` the image (image kernels) or the magnitude of its zero-padded FFT (FFT kernels).
The fast path keeps each image array as a few separable factors (an SVD truncated where the
dropped part is below 1e-7 of the array; a Gaussian is one factor) and computes only the FFT
columns the FFT kernels reach, all in float32; :meth:`MeasurementModel.measure_reference` is
the same thing written straight (float64, full FFT, dense sums), for tests and the benchmark.

Example
-------
>>> import numpy as np
>>> from lie_reduce.kbvs.camera import Camera
>>> from lie_reduce.kbvs.kernels import Kernel
>>> from lie_reduce.kbvs.measure import MeasurementModel
>>> cam = Camera(24, 32, 30.0)
>>> k = Kernel("g", "image", "exp(-((w1 - 4)**2 + w2**2) / 50)")
>>> model = MeasurementModel(cam, [k], {"g": ("vx",)}, depth=0.6)
>>> image = np.random.default_rng(0).uniform(0, 255, (24, 32)).astype(np.float32)
>>> xi, J = model.measure(image)
>>> xi_ref, J_ref = model.measure_reference(image)
>>> bool(np.allclose(xi, xi_ref, rtol=1e-5) and np.allclose(J, J_ref, rtol=1e-4))
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft

from lie_reduce.kbvs.kernels import fourier_grid, half_plane_weights, sample
from lie_reduce.kbvs.motion import DOFS, frequency_matrix, image_field

__all__ = ["MeasurementModel", "FourierOptions", "fft_magnitude"]

_RANK_TOL = 1e-7       # relative Frobenius norm of what the separable factors may drop
_MAX_RANK = 12         # beyond this an array is kept dense
_SUPPORT_TOL = 1e-12   # FFT columns where every array is below this (relative) are skipped


@dataclass(frozen=True)
class FourierOptions:
    """How the FFT signal is made: ``size`` of the zero-padded square (0: the larger side of
    the image), and ``threshold``: the image becomes max(s - threshold, 0) first (the coarse
    segmentation of 6.3, which removes the black background and its noise)."""

    size: int = 0
    threshold: float = 0.0


def fft_magnitude(image: np.ndarray, size: int, columns: int | None = None) -> np.ndarray:
    """|rfft2| of ``image`` zero-padded to ``size x size``; only the first ``columns`` columns
    (horizontal frequencies 0 .. columns-1) when given, computed without the others."""
    rows_fft = scipy.fft.rfft(image, n=size, axis=1)
    if columns is not None:
        rows_fft = rows_fft[:, :columns]
    return np.abs(scipy.fft.fft(rows_fft, n=size, axis=0))


class MeasurementModel:
    """Measurements of ``kernels`` and their derivatives along the DOFs ``asked[name]``.

    ``depth`` is the scene depth at the goal (metres), which sets the image fields of
    translations; ``fourier`` the :class:`FourierOptions` for FFT kernels; ``finite_image``
    False leaves out the flux through the image border, as (6.4) and (6.7) do.
    """

    def __init__(self, camera, kernels, asked: dict, *, depth: float,
                 fourier: FourierOptions = FourierOptions(), finite_image: bool = True):
        self.camera = camera
        self.kernels = list(kernels)
        self.names = [k.name for k in self.kernels]
        self.dofs = [d for d in DOFS if any(d in asked.get(n, ()) for n in self.names)]
        self.fourier = fourier
        self.size = fourier.size or max(camera.height, camera.width)
        if self.size < max(camera.height, camera.width):
            raise ValueError(f"fourier size {self.size} is smaller than the image")
        # rows: (kernel index, dof index or -1 for the measurement itself, domain, array)
        self.rows = []
        w1, w2 = camera.pixel_coordinates()
        v1, v2 = fourier_grid(self.size)
        for k, kernel in enumerate(self.kernels):
            want = [d for d in self.dofs if d in asked.get(kernel.name, ())]
            if kernel.domain == "image":
                K, K1, K2 = sample(kernel, w1, w2)
                self.rows.append((k, -1, "image", K))
                for d in want:
                    L1, L2, div = image_field(d, w1, w2, focal=camera.focal, depth=depth)
                    weights = K1 * L1 + K2 * L2 + K * div
                    if finite_image:
                        _subtract_boundary_flux(weights, kernel, d, camera, depth)
                    self.rows.append((k, self.dofs.index(d), "image", weights))
            else:
                plus = sample(kernel, v1, v2)
                minus = sample(kernel, -v1, -v2)
                self.rows.append((k, -1, "fourier",
                                  half_plane_weights(plus[0], minus[0], self.size)))
                for d in want:
                    B = frequency_matrix(d, depth=depth)
                    arrays = []
                    for (K, K1, K2), s in ((plus, 1.0), (minus, -1.0)):
                        # at -v: grad K(-v) . B(-v), the field of the mirrored bin
                        b1 = s * (B[0, 0] * v1 + B[0, 1] * v2)
                        b2 = s * (B[1, 0] * v1 + B[1, 1] * v2)
                        arrays.append(K1 * b1 + K2 * b2)
                    self.rows.append((k, self.dofs.index(d), "fourier",
                                      half_plane_weights(*arrays, self.size)))
        self._compile()

    # -- fast path ------------------------------------------------------------------
    def _compile(self) -> None:
        image_rows = [(i, a) for i, (_k, _j, dom, a) in enumerate(self.rows) if dom == "image"]
        fourier_rows = [(i, a) for i, (_k, _j, dom, a) in enumerate(self.rows)
                        if dom == "fourier"]
        # separable factors of the image arrays: a_r^T S b_r summed per row
        lefts, rights, owner, dense, dense_owner = [], [], [], [], []
        for i, a in image_rows:
            factors = _separable_factors(a)
            if factors is not None:
                lefts.append(factors[0])
                rights.append(factors[1])
                owner += [i] * factors[0].shape[1]
            else:
                dense.append(a.ravel())
                dense_owner.append(i)
        self._left = np.ascontiguousarray(np.hstack(lefts), np.float32) if lefts else None
        self._right = np.ascontiguousarray(np.hstack(rights), np.float32) if rights else None
        self._owner = np.array(owner, dtype=int)
        self._dense = np.asarray(dense, np.float32) if dense else None
        self._dense_owner = np.array(dense_owner, dtype=int)
        # FFT arrays: only the columns some array reaches
        self._fourier_owner = np.array([i for i, _a in fourier_rows], dtype=int)
        self._columns = 0
        self._fourier = None
        if fourier_rows:
            stack = np.stack([a for _i, a in fourier_rows])
            scale = np.abs(stack).max(axis=(1, 2), keepdims=True)
            reach = np.any(np.abs(stack) > _SUPPORT_TOL * np.maximum(scale, 1e-300), axis=(0, 1))
            self._columns = int(np.nonzero(reach)[0].max()) + 1 if reach.any() else 1
            self._fourier = np.ascontiguousarray(
                stack[:, :, :self._columns].reshape(len(stack), -1), np.float32)

    def signal_for_fft(self, image: np.ndarray) -> np.ndarray:
        """The segmented image of 6.3: ``max(s - threshold, 0)``, which zeroes the background
        (and its noise) and, unlike a hard cut, is continuous in the grey levels, so an edge
        pixel crossing the threshold does not make the measurement jump."""
        t = self.fourier.threshold
        return np.maximum(image - image.dtype.type(t), 0) if t > 0 else image

    def _assemble(self, values: np.ndarray) -> tuple:
        xi = np.zeros(len(self.kernels))
        J = np.zeros((len(self.kernels), len(self.dofs)))
        for (k, j, _dom, _a), value in zip(self.rows, values):
            if j < 0:
                xi[k] = value
            else:
                J[k, j] = value
        return xi, J

    def measure(self, image: np.ndarray) -> tuple:
        """``(xi, J)``: the kernel measurements (one per kernel) and d xi / d q over
        :attr:`dofs` (zero where not asked), from one image (float32 is fastest)."""
        image = np.asarray(image, dtype=np.float32)
        values = np.zeros(len(self.rows))
        if self._left is not None:
            t = image @ self._right                     # (H, R): one pass over the image
            per_factor = np.einsum("hr,hr->r", self._left, t)
            np.add.at(values, self._owner, per_factor)
        if self._dense is not None:
            values[self._dense_owner] = self._dense @ image.ravel()
        if self._fourier is not None:
            F = fft_magnitude(self.signal_for_fft(image), self.size, self._columns)
            values[self._fourier_owner] = self._fourier @ F.ravel()
        return self._assemble(values)

    def measure_reference(self, image: np.ndarray) -> tuple:
        """:meth:`measure` written straight: float64, the full FFT, a dense sum per array."""
        image = np.asarray(image, dtype=np.float64)
        F = None
        values = []
        for _k, _j, dom, a in self.rows:
            if dom == "image":
                values.append(float(np.sum(a * image)))
            else:
                if F is None:
                    F = np.abs(np.fft.rfft2(self.signal_for_fft(image),
                                            s=(self.size, self.size)))
                values.append(float(np.sum(a * F)))
        return self._assemble(np.array(values))


def _separable_factors(a: np.ndarray):
    """``(U, V)`` with ``a ~ U V^T`` to a relative Frobenius error below ``_RANK_TOL``, of the
    smallest rank up to ``_MAX_RANK``, or None (a randomised range finder: cheap for the
    low-rank arrays smooth kernels give, and checked, not assumed)."""
    norm = np.linalg.norm(a)
    if norm == 0:
        return np.zeros((a.shape[0], 1)), np.zeros((a.shape[1], 1))
    rng = np.random.default_rng(0)
    Q, _ = np.linalg.qr(a @ rng.standard_normal((a.shape[1], _MAX_RANK + 4)))
    B = Q.T @ a
    U, sv, Vt = np.linalg.svd(B, full_matrices=False)
    for rank in range(1, _MAX_RANK + 1):
        left = Q @ (U[:, :rank] * sv[:rank])
        if np.linalg.norm(a - left @ Vt[:rank]) <= _RANK_TOL * norm:
            return left, Vt[:rank].T
    return None


def _subtract_boundary_flux(weights, kernel, dof, camera, depth) -> None:
    """Make ``<weights, s>`` the derivative of <K, s> on the finite image, in place.

    On the image rectangle, d xi/dq = -integral K grad s . L = integral s div(K L) minus the
    flux of K s L out through the border (the content that enters and leaves the view), which
    (6.4) and (6.7) leave out by taking the image infinite. The flux is a sum along the edge
    pixels (K and L at the edge itself, half a pixel out; s at the edge pixel).
    """
    H, W = camera.height, camera.width
    w1, w2 = camera.pixel_coordinates()
    col_edge, row_edge = W / 2, H / 2
    for side, column in ((1.0, -1), (-1.0, 0)):          # right and left edges: n = (+-1, 0)
        e1 = np.full(H, side * col_edge)
        K = sample(kernel, e1, w2[:, 0])[0]
        L1 = image_field(dof, e1, w2[:, 0], focal=camera.focal, depth=depth)[0]
        weights[:, column] -= side * K * L1
    for side, row in ((1.0, -1), (-1.0, 0)):             # bottom and top edges: n = (0, +-1)
        e2 = np.full(W, side * row_edge)
        K = sample(kernel, w1[0], e2)[0]
        L2 = image_field(dof, w1[0], e2, focal=camera.focal, depth=depth)[1]
        weights[row, :] -= side * K * L2
