"""The backstepping torque law in numpy: the Python reference of the generated C controller.

The measurement is what the C controller reads: the pose g (R row-major then p, the order of
``group.symbolic_element``), then the shape sigma, then the shape velocities sigma_dot.

Example
-------
Skipped in the doctest run for its time (``tests/test_mechanics_loop.py`` runs the same):

>>> import numpy as np, lie_reduce
>>> law = TorqueLaw(lie_reduce.reduce("derivations/diffdrive_circle.yaml"))  # doctest: +SKIP
>>> meas = np.array([[1, 0, 0, 1, 0, 1, 0, 0, 2.5, 7.5]])   # on the circle, clockwise
>>> np.allclose(law(meas), 0), np.allclose(law.lyapunov(meas), 0)  # doctest: +SKIP
(True, True)
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function


class TorqueLaw:
    """``law(meas) -> tau``, batched over the first axis; also V and its parts."""

    def __init__(self, reduction):
        shape = reduction.shape
        if shape is None or shape.backstepping is None:
            raise ValueError("the reduction has no backstepping law (a spec with "
                             "'mechanics:' whose task reduction certifies a controller)")
        bs = shape.backstepping
        spec = reduction.spec
        model = shape.model
        _gain, values = spec.gain_and_values()
        _g, symbols = spec.group.symbolic_element("sympy")
        self.pose_symbols = tuple(symbols.values())
        self.shape_symbols = tuple(model.shape) + tuple(model.shape_velocity)
        self.measurement = self.pose_symbols + self.shape_symbols
        r = tuple(reduction.base.coordinates)
        self.n_meas = len(self.measurement)
        self._pi = numeric_function(list(reduction.base.projection), self.pose_symbols, values)
        self._tau = numeric_function(list(bs.torque), r + self.shape_symbols, values)
        nu_of_shape = sp.Matrix(shape.input_map) * sp.Matrix(model.shape_velocity)
        self._nu = numeric_function(list(nu_of_shape), self.shape_symbols, values)
        self._V = numeric_function([bs.lyapunov], r + bs.nu, values)
        self._phi_B = numeric_function([reduction.controller.lyapunov], r, values)
        self.n_pose = len(self.pose_symbols)

    def _split(self, meas):
        meas = np.atleast_2d(np.asarray(meas, dtype=float))
        return meas, self._pi(*meas[:, :self.n_pose].T)

    def __call__(self, meas) -> np.ndarray:
        meas, r = self._split(meas)
        tau = self._tau(*r, *meas[:, self.n_pose:].T)
        tau = tau[:, None] if tau.ndim == 1 else tau
        return np.broadcast_to(tau, (tau.shape[0], meas.shape[0])).T.copy()

    def virtual_inputs(self, meas) -> np.ndarray:
        meas = np.atleast_2d(np.asarray(meas, dtype=float))
        nu = self._nu(*meas[:, self.n_pose:].T)
        return np.broadcast_to(nu, (nu.shape[0], meas.shape[0])).T

    def lyapunov(self, meas) -> np.ndarray:
        """V = phi_B(r) + |nu - phi_kin(r)|^2 / 2 per row."""
        meas, r = self._split(meas)
        nu = self.virtual_inputs(meas)
        return np.broadcast_to(self._V(*r, *nu.T)[0], meas.shape[:1]).copy()

    def task(self, meas) -> np.ndarray:
        """phi_B(r) per row."""
        meas, r = self._split(meas)
        return np.broadcast_to(self._phi_B(*r)[0], meas.shape[:1]).copy()
