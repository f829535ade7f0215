"""The full constrained Lagrangian dynamics of a ``mechanics:`` spec, independent of the reduction.

Nothing here uses the connection, the reduced mass matrix or the task reduction: the system is
written in generalized coordinates q = (chart coordinates of G, shape), the body velocity
xi(q, q_dot) = vee(g(q)^-1 dg/dt) is computed from the chart, the spec's kinetic energy and
constraints are rewritten in q_dot, and the Euler-Lagrange equations with multipliers

    M_q(q) q'' = dL/dq - (d^2 L / dq_dot dq) q_dot + [0; tau] + W(q)^T lambda,
    W(q) q'' = -(dW/dt) q_dot - alpha W q_dot                (constraints W q_dot = 0)

are solved for (q'', lambda) at every evaluation (a KKT system; alpha is a Baumgarte term
that keeps numerical drift off the constraints). Many runs are integrated as one batch.

Example
-------
>>> import numpy as np, lie_reduce
>>> plant = ConstrainedPlant(lie_reduce.load_spec("derivations/diffdrive_circle.yaml"))
>>> plant.coordinates
('x', 'y', 'theta', 'sigma1', 'sigma2')
>>> q = np.zeros((1, 5)); v = plant.admissible_velocity(q, np.array([[1.0, 1.0]]))
>>> np.round(v, 6) + 0.0      # both wheels at 1 rad/s: straight ahead at rho_w = 0.2 m/s
array([[0.2, 0. , 0. , 1. , 1. ]])
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.charts import CHARTS
from lie_reduce.integrators import integrate
from lie_reduce.mechanics.model import read_model

#: a chart per group for the generalized coordinates when the spec names none
DEFAULT_CHARTS = {"SE2": "planar", "SO2": "angle", "SE3": "zyx_fixed", "SO3": "zyx_fixed"}
BAUMGARTE = 10.0


def _body_velocity(group, g, q, qdot):
    """vee(g^-1 dg/dt) in the chart: xi as expressions in q and q_dot."""
    n = group.space_dim
    dg = sp.zeros(*g.shape)
    for qi, vi in zip(q, qdot):
        dg += sp.diff(g, qi) * vi
    R = g[:n, :n]
    if group.has_translation:
        inv = sp.eye(n + 1)
        inv[:n, :n] = R.T
        inv[:n, n] = -R.T * g[:n, n]
    else:
        inv = R.T
    Xi = (inv * dg).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    return [sp.expand(e) for e in group.vee(Xi)]


class ConstrainedPlant:
    """Numeric constrained Euler-Lagrange dynamics of a ``mechanics:`` spec, batched.

    The state of a run is ``(q, q_dot)``; arrays carry runs along the first axis.
    """

    def __init__(self, spec, chart: str | None = None):
        model = read_model(spec)
        group = spec.group
        chart_name = chart or (spec.chart.name if spec.chart else DEFAULT_CHARTS[group.name])
        chart_obj = CHARTS[(chart_name, group.name)]
        qg = chart_obj.symbols()
        q = list(qg) + list(model.shape)
        qdot = [sp.Symbol(f"{s}__rate", real=True) for s in qg] + list(model.shape_velocity)
        g = chart_obj.element()
        xi = _body_velocity(group, g, qg, qdot[:len(qg)])
        on = dict(zip(model.body_velocity, xi))
        L = sp.expand(model.kinetic_energy.xreplace(on))
        constraints = [sp.expand(c.xreplace(on)) for c in model.constraints]
        Mq = sp.hessian(L, qdot)
        dL_dq = sp.Matrix([sp.diff(L, s) for s in q])
        mixed = sp.Matrix([[sp.diff(L, a, b) for b in q] for a in qdot])
        rhs = dL_dq - mixed * sp.Matrix(qdot)
        W = sp.Matrix(constraints).jacobian(qdot)
        Wq = W * sp.Matrix(qdot)
        W_dot_qdot = sp.Matrix([sum(sp.diff(c, s) * v for s, v in zip(q, qdot)) for c in Wq])
        values = spec.parameter_values()
        args = q + qdot
        self.spec, self.model, self.group = spec, model, group
        self.coordinates = tuple(str(s) for s in q)
        self.n_group, self.n_shape = len(qg), len(model.shape)
        self.n_q = len(q)
        self.n_constraints = len(constraints)
        self._W = numeric_function(list(W), q, values)
        # one numpy function for every piece: a call per evaluation, not one per piece
        self._pieces = numeric_function(list(Mq) + list(rhs) + list(W) + list(W_dot_qdot),
                                        args, values)
        self._pose = numeric_function(group.flatten(g), list(qg), values)
        self._energy = numeric_function([L], args, values)

    # -- pieces, batched over runs ---------------------------------------------------------
    def _batch(self, f, n_rows, n_cols, *arrays):
        out = f(*np.concatenate(arrays, axis=1).T)
        batch = arrays[0].shape[0]
        if out.ndim == 1:                # every entry constant: one value per entry
            out = out[:, None]
        return np.broadcast_to(out, (n_rows * n_cols, batch)).T.reshape(batch, n_rows, n_cols)

    def constraint_matrix(self, q) -> np.ndarray:
        """W(q), shape (runs, constraints, coordinates)."""
        return self._batch(self._W, self.n_constraints, self.n_q, q)

    def pose(self, q) -> np.ndarray:
        """g(q) as the entries R row-major then p, shape (runs, entries)."""
        return self._batch(self._pose, 1, self._pose_size, q[:, :self.n_group])[:, 0, :]

    @property
    def _pose_size(self) -> int:
        n = self.group.space_dim
        return n * n + (n if self.group.has_translation else 0)

    def measurement(self, q, qdot) -> np.ndarray:
        """What the controller reads: pose entries, shape, shape velocities (runs, entries)."""
        ng = self.n_group
        return np.concatenate([self.pose(q), q[:, ng:], qdot[:, ng:]], axis=1)

    def energy(self, q, qdot) -> np.ndarray:
        return self._batch(self._energy, 1, 1, q, qdot)[:, 0, 0]

    def admissible_velocity(self, q, shape_velocity) -> np.ndarray:
        """q_dot with the given shape velocities that satisfies the constraints (W q_dot = 0),
        by solving the constraints for the chart velocities."""
        W = self.constraint_matrix(q)
        Wg, Ws = W[:, :, :self.n_group], W[:, :, self.n_group:]
        rhs = -np.einsum("bij,bj->bi", Ws, shape_velocity)
        vg = np.stack([np.linalg.lstsq(a, b, rcond=None)[0] for a, b in zip(Wg, rhs)])
        return np.concatenate([vg, shape_velocity], axis=1)

    def acceleration(self, q, qdot, torque):
        """(q'', lambda) from the KKT system, batched: the pieces M_q, the Euler-Lagrange
        right-hand side, W and (dW/dt) q_dot in one call, then numpy's batched solve."""
        batch, n, c = q.shape[0], self.n_q, self.n_constraints
        out = self._batch(self._pieces, 1, n * n + n + c * n + c, q, qdot)[:, 0, :]
        M = out[:, :n * n].reshape(batch, n, n)
        rhs = out[:, n * n:n * n + n].copy()
        rhs[:, self.n_group:] += torque
        W = out[:, n * n + n:n * n + n + c * n].reshape(batch, c, n)
        Wd = out[:, n * n + n + c * n:]
        K = np.zeros((batch, n + c, n + c))
        K[:, :n, :n] = M
        K[:, :n, n:] = -np.transpose(W, (0, 2, 1))
        K[:, n:, :n] = W
        b = np.concatenate([rhs, -Wd - BAUMGARTE * np.einsum("bij,bj->bi", W, qdot)], axis=1)
        sol = np.linalg.solve(K, b[:, :, None])[:, :, 0]
        return sol[:, :n], sol[:, n:]

    def hold_step(self, q, qdot, torque, dt: float, substeps: int = 4):
        """(q, q_dot) after ``dt`` with ``torque`` held (zero-order hold), by classical RK4
        in ``substeps`` steps: the plant of a sampled controller."""
        x = np.concatenate([q, qdot], axis=1)
        n = self.n_q

        def f(x):
            return np.concatenate([x[:, n:], self.acceleration(x[:, :n], x[:, n:], torque)[0]],
                                  axis=1)
        x = integrate(f, x, dt, substeps, "rk4")
        return x[:, :n], x[:, n:]

    def constraint_violation(self, q, qdot) -> np.ndarray:
        """|W(q) q_dot| per run."""
        return np.linalg.norm(np.einsum("bij,bj->bi", self.constraint_matrix(q), qdot), axis=1)


def simulate_batch(plant: ConstrainedPlant, law, q0, qdot0, times, *, rtol=1e-6, atol=1e-8,
                   on_time=None):
    """Integrate the closed loop of ``plant`` with the continuous feedback ``law`` for a batch.

    ``law(meas) -> tau`` takes the measurements of every run, shape (runs, pose entries +
    2 x shape): the pose g (R row-major then p), the shape and the shape velocities, as the
    generated controllers do. Returns ``(q, q_dot)`` at ``times``, each (runs, times, n_q),
    integrated by scipy's DOP853 on the whole batch at once. ``on_time(t)``, if given, is
    called with the time reached (for progress).
    """
    from scipy.integrate import solve_ivp     # heavy: loaded on first use
    q0, qdot0 = np.atleast_2d(q0), np.atleast_2d(qdot0)
    batch, n = q0.shape

    def rhs(_t, x):
        x = x.reshape(batch, 2 * n)
        q, qdot = x[:, :n], x[:, n:]
        qddot, _lam = plant.acceleration(q, qdot, law(plant.measurement(q, qdot)))
        if on_time is not None:
            on_time(_t)
        return np.concatenate([qdot, qddot], axis=1).ravel()

    x0 = np.concatenate([q0, qdot0], axis=1).ravel()
    sol = solve_ivp(rhs, (times[0], times[-1]), x0, method="DOP853", t_eval=times,
                    rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"the integration failed: {sol.message}")
    x = sol.y.T.reshape(len(times), batch, 2 * n).transpose(1, 0, 2)
    return x[:, :, :n], x[:, :, n:]
