"""The bevel flip as a symmetry of the observer-controller: ``g -> F g G`` (thesis 3.1, 4.5).

A flip physically turns the tip by ``G`` (the needle: a roll by pi about the body z axis,
``g -> g G``). A controller designed for one bevel works for the other through a left
translation ``F`` (the system is left-invariant, so ``F g`` obeys the same dynamics with the
same inputs): in mode ``m`` the controller is fed the measurement of ``F^m g`` and its memory
estimates ``F^m g``. At a flip event the memory is carried over as ``g_hat -> F g_hat G``.

The spec gives the pair as twists, ``F = exp(world)``, ``G = exp(body)``::

    flip:
      world: [0, 0, 0, 0, 0, pi]     # (v; w): F, rotation by pi about the world z axis
      body: [0, 0, 0, 0, 0, pi]      # G, rotation by pi about the body z axis (the tip roll)

and :func:`read_flip` VERIFIES on random group elements (no table of known cases) that

1. the task is invariant, ``c(F g G) = c(g)``;
2. the measurement of ``F g`` is a fixed linear map ``M`` of the measurement of ``g`` (found
   by least squares, residual checked): the controller in mode ``m`` is fed ``M^m y``;
3. in the spec's chart, ``F g(q) G = g(D q + c)`` (angles mod 2 pi) with constant ``D``, ``c``:
   ``D`` is the Jacobian of the coordinate map from CasADi AD of the chart (implicit function
   of ``g(q') = F g(q) G``), checked constant on random samples; among the branches of the
   chart's inverse the one with the smallest offset ``c`` is taken;
4. ``D`` maps the reduced coordinates to themselves, and each fiber angle to +-itself plus
   terms without other fiber angles, so the immersed fiber ``hbar`` (cos a, sin a pairs)
   transforms linearly.

For the needle (chart ``zyx_fixed``) this gives ``(x, y, z, alpha, beta, gamma) ->
(-x, -y, z, -alpha, -beta, gamma)`` and ``M = diag(-1, -1, 1)``. The EKF covariance goes
as ``P -> J P J^T``, ``J`` the reduced block of ``D`` (estimated parameters unchanged).

Example
-------
>>> import lie_reduce
>>> from lie_reduce.observers.coupled import coupled_observer
>>> obs = coupled_observer("derivations/needle_obstacles.yaml")
>>> flip = read_flip(obs.spec, obs)
>>> [round(v) for v in flip.coordinate_matrix.diagonal()], flip.measurement_map.diagonal()
([-1, -1, 1, -1, -1, 1], array([-1., -1.,  1.]))
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import casadi
import numpy as np

from lie_reduce.bridge import numeric_function
from lie_reduce.errors import SpecError, reject_unknown
from lie_reduce.observers.coupled import coupled_observer
from lie_reduce.observers.immersion import default_measurement
from lie_reduce.spec import constant

__all__ = ["BevelFlip", "read_flip", "flip_memory", "flip_state_function", "FLIP_FIELDS",
           "measurement_function"]

FLIP_FIELDS = ("world", "body")
_TOL = 1e-9          # residual of the verified identities (exact up to rounding)
_ZERO_ENTRY = 1e-12  # an entry of a fitted map (D, M) below this is rounding: set to an exact 0
_SAMPLES = 24        # random group elements per verification


@dataclass(frozen=True)
class BevelFlip:
    """The verified flip ``g -> F g G`` and what it does to measurements and coordinates."""

    world: np.ndarray              # F (matrix)
    body: np.ndarray               # G (matrix)
    measurement_map: np.ndarray    # M: h(F g) = M h(g)
    coordinate_matrix: np.ndarray  # D: coordinates of F g(q) G = D q + c (angles mod 2 pi)
    coordinate_offset: np.ndarray  # c
    left_matrix: np.ndarray        # coordinates of F^-1 g(q): (true pose from mode-1 memory)
    left_offset: np.ndarray
    angular: tuple                 # per chart coordinate: an angle (enters only by sin/cos)
    residuals: dict

    def coordinates(self, q) -> np.ndarray:
        """Chart coordinates of ``F g(q) G``."""
        return self.coordinate_matrix @ np.asarray(q, dtype=float) + self.coordinate_offset

    def untranslated(self, q, mode: int) -> np.ndarray:
        """Chart coordinates of ``F^-mode g(q)``: the true pose from a mode-``mode`` estimate."""
        q = np.asarray(q, dtype=float)
        for _ in range(int(mode)):
            q = self.left_matrix @ q + self.left_offset
        return q

    def measurement(self, y, mode: int) -> np.ndarray:
        """``M^mode y``: what the controller in mode ``mode`` is fed."""
        return np.linalg.matrix_power(self.measurement_map, int(mode)) @ np.asarray(y, float)

    def to_json(self) -> dict:
        return {"measurement_map": self.measurement_map.tolist(),
                "coordinate_matrix": self.coordinate_matrix.tolist(),
                "coordinate_offset": self.coordinate_offset.tolist(),
                "residuals": dict(self.residuals)}


def _wrap(a):
    return (np.asarray(a, dtype=float) + np.pi) % (2 * np.pi) - np.pi


def _twist(spec, block, key):
    value = block.get(key)
    n = spec.group.tangent_dim
    if value is None:
        raise SpecError(f"missing {key}: give the twist of {'F' if key == 'world' else 'G'} "
                        f"as {n} numbers (v; w), e.g. [0, 0, 0, 0, 0, pi]", file=spec.file,
                        field=f"flip.{key}")
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise SpecError(f"expected a twist of {n} numbers for {spec.group.name} (v; w)",
                        file=spec.file, field=f"flip.{key}")
    return np.array([constant(spec, v, f"flip.{key}.{i}") for i, v in enumerate(value)])


def _expressions_function(spec, expressions):
    """numpy callable g (matrix) -> values of spec expressions in R, p."""
    env = spec.environment()
    _g, symbols = spec.group.symbolic_element("sympy")
    f = numeric_function([e.to_sympy(env) for e in expressions], list(symbols.values()),
                         spec.parameter_values())

    def at(g):
        entries = spec.group.flatten(np.asarray(g, dtype=float))
        return np.atleast_1d(np.asarray(f(*entries), dtype=float)).ravel()
    return at


class _ChartMap:
    """Chart coordinates of ``L g(q) Rt`` as an affine map of ``q`` (verified)."""

    def __init__(self, obs, angular):
        n_q = len(obs.immersion.coordinates)
        self.q = q = casadi.SX.sym("q", n_q)
        pose = obs.chart_pose(q)
        self.pose = casadi.Function("flip_pose", [q], [pose, casadi.jacobian(pose, q)])
        self.n_q, self.angular = n_q, np.array(angular, dtype=bool)
        self.dim = obs.spec.group.space_dim
        self.group = obs.spec.group
        self.translation = obs.spec.group.has_translation

    def matrix(self, pose) -> np.ndarray:
        n = self.dim
        pose = np.asarray(pose, dtype=float).ravel()
        g = np.eye(n + 1) if self.translation else np.eye(n)
        g[:n, :n] = pose[:n * n].reshape(n, n)
        if self.translation:
            g[:n, n] = pose[n * n:n * n + n]
        return g

    def vector(self, g) -> np.ndarray:
        return np.array(self.group.flatten(g), dtype=float)

    def target(self, L, Rt, q):
        pose, J = (np.asarray(v, dtype=float) for v in self.pose(q))
        n = self.dim
        g = self.matrix(pose)
        out = self.vector(L @ g @ Rt)
        # d vec(L g Rt)/dq, column by column (linear in g)
        cols = []
        for k in range(self.n_q):
            dg = self.matrix(J[:, k])
            if self.translation:
                dg[n, n] = 0.0
            cols.append(self.vector(L @ dg @ Rt))
        return out, np.array(cols).T

    def solve(self, target, start):
        """Gauss-Newton on g(q') = target from ``start``; (q', residual)."""
        q = np.array(start, dtype=float)
        for _ in range(40):
            pose, J = (np.asarray(v, dtype=float) for v in self.pose(q))
            r = target - pose.ravel()
            try:
                dq = np.linalg.lstsq(J, r, rcond=None)[0]
            except np.linalg.LinAlgError:
                break
            q += dq
            if np.max(np.abs(dq)) < 1e-13:
                break
        pose = np.asarray(self.pose(q)[0], dtype=float).ravel()
        return q, float(np.max(np.abs(target - pose)))

    def fit(self, L, Rt, rng, where, spec):
        """(D, c, residual) with coordinates of L g(q) Rt = D q + c, angles mod 2 pi."""
        samples = [np.where(self.angular, rng.uniform(-0.6, 0.6, self.n_q),
                            rng.uniform(-5, 5, self.n_q)) for _ in range(_SAMPLES)]
        t0, dt0 = self.target(L, Rt, samples[0])
        candidates = []
        for _ in range(48):
            start = np.where(self.angular, rng.uniform(-np.pi, np.pi, self.n_q),
                             rng.uniform(-20, 20, self.n_q))
            q1, res = self.solve(t0, start)
            if res < _TOL:
                J = np.asarray(self.pose(q1)[1], dtype=float)
                D = np.linalg.lstsq(J, dt0, rcond=None)[0]
                c = q1 - D @ samples[0]
                c = np.where(self.angular, _wrap(c), c)
                candidates.append((float(np.linalg.norm(c)), D, c))
        candidates.sort(key=lambda item: item[0])
        for _norm, D, c in candidates:
            worst = 0.0
            for q in samples[1:]:
                t, dt = self.target(L, Rt, q)
                guess = D @ q + c
                q1, res = self.solve(t, guess)
                J = np.asarray(self.pose(q1)[1], dtype=float)
                Dk = np.linalg.lstsq(J, dt, rcond=None)[0]
                diff = np.where(self.angular, _wrap(q1 - guess), q1 - guess)
                worst = max(worst, res, float(np.max(np.abs(diff))),
                            float(np.max(np.abs(Dk - D))))
                if worst > 1e-7:
                    break
            if worst <= 1e-7:
                D = np.where(np.abs(D) < _ZERO_ENTRY, 0.0, D)
                return D, c, worst
        raise SpecError(f"{where}: F g G is not an affine map of the chart coordinates "
                        f"({', '.join(spec.chart.coordinates)}) on random samples; give a flip "
                        f"that maps the chart to itself (e.g. a half turn about an axis of it)",
                        file=spec.file, field=where)


def read_flip(spec, observer=None, seed: int = 0) -> BevelFlip | None:
    """The verified :class:`BevelFlip` of ``spec``'s ``flip:`` block (None without one).

    ``observer`` is the spec's :class:`~lie_reduce.observers.coupled.CoupledObserver` (built
    if not given). SpecError naming ``flip.*`` for a malformed block or a flip that is not a
    symmetry of the task and the measurement.
    """
    block = spec.blocks.get("flip")
    if block is None:
        return None
    block = dict(block)
    reject_unknown(block, FLIP_FIELDS, file=spec.file, field="flip")
    group = spec.group
    F = np.asarray(group.exp(_twist(spec, block, "world")), dtype=float)
    G = np.asarray(group.exp(_twist(spec, block, "body")), dtype=float)
    if observer is None:
        observer = coupled_observer(spec)
    rng = np.random.default_rng(seed)
    elements = [np.asarray(group.sample(rng), dtype=float) for _ in range(_SAMPLES)]
    if group.has_translation:
        for g in elements:                         # translations of the workspace's size
            g[:group.space_dim, group.space_dim] *= 20.0
    task = _expressions_function(spec, [spec.task])
    worst = max(abs(float(task(F @ g @ G)[0] - task(g)[0])) for g in elements)
    scale = 1.0 + max(abs(float(task(g)[0])) for g in elements)
    if worst > _TOL * scale:
        raise SpecError(f"the task is not invariant under g -> F g G: |c(F g G) - c(g)| = "
                        f"{worst:.3g} on a random g; the flip must map the task to itself",
                        file=spec.file, field="flip")
    h = measurement_function(spec, observer)
    Y = np.array([h(g) for g in elements])
    Yf = np.array([h(F @ g) for g in elements])
    M = np.linalg.lstsq(Y, Yf, rcond=None)[0].T
    m_res = float(np.max(np.abs(Y @ M.T - Yf)))
    if m_res > _TOL * (1.0 + float(np.max(np.abs(Yf)))):
        raise SpecError(f"the measurement of F g is not a fixed linear map of the measurement "
                        f"of g (least-squares residual {m_res:.3g}); choose F so that the "
                        f"measured entries transform linearly", file=spec.file,
                        field="flip.world")
    M = np.where(np.abs(M) < _ZERO_ENTRY, 0.0, M)
    angular = spec.chart.angular()
    chart = _ChartMap(observer, angular)
    D, c, c_res = chart.fit(F, G, rng, "flip", spec)
    Dl, cl, l_res = chart.fit(np.linalg.inv(F), np.eye(G.shape[0]), rng, "flip.world", spec)
    _check_structure(spec, observer, D, angular)
    return BevelFlip(F, G, M, D, c, Dl, cl, tuple(angular),
                     {"task": worst, "measurement": m_res, "chart": c_res, "left": l_res})


def _check_structure(spec, obs, D, angular):
    r, h = obs.r_index, obs.h_index
    if np.max(np.abs(D[np.ix_(r, h)]), initial=0.0) > _TOL:
        raise SpecError("the flip mixes the fiber into the reduced coordinates "
                        f"({', '.join(obs.immersion.reduced)}): the planar controller's "
                        f"memory could not be carried over", file=spec.file, field="flip")
    for i in h:
        for j in h:
            if j == i or not angular[j] or abs(D[i, j]) < _TOL:
                continue
            raise SpecError(f"the flip makes {spec.chart.coordinates[i]} depend on the fiber "
                            f"angle {spec.chart.coordinates[j]}: not linear in the immersed "
                            f"fiber", file=spec.file, field="flip")
        if angular[i] and abs(abs(D[i, i]) - 1) > _TOL:
            raise SpecError(f"the flip scales the angle {spec.chart.coordinates[i]} by "
                            f"{D[i, i]:.3g} (must be +-1)", file=spec.file, field="flip")


def measurement_function(spec, observer):
    """numpy callable: the observer's measured entries of a group element (4x4 for SE(3))."""
    return _expressions_function(spec, observer.options.measurement or default_measurement(spec))


# -- the memory transform: numpy (reference) and CasADi (generated C) --------------------------
def _fiber_map(obs, flip, r, hbar, backend):
    """Immersed fiber of F g G from (r, hbar): each angle pair rotated/reflected, linear
    entries mapped affinely (the same formulas in numpy and CasADi)."""
    D, c, ang = flip.coordinate_matrix, flip.coordinate_offset, flip.angular
    h_index, r_index = obs.h_index, obs.r_index
    # positions of each fiber coordinate in hbar, and its linear value
    slots, j = [], 0
    for is_angle in obs.immersion.angular:
        slots.append(j)
        j += 2 if is_angle else 1
    lin = {i: hbar[slots[k]] for k, i in enumerate(h_index) if not ang[i]}
    out = []
    for k, i in enumerate(h_index):
        shift = c[i] + sum(D[i, rj] * r[m] for m, rj in enumerate(r_index) if D[i, rj] != 0)
        shift = shift + sum(D[i, lj] * lin[lj] for lj in lin if lj != i and D[i, lj] != 0)
        if not ang[i]:
            out.append(D[i, i] * lin[i] + shift)
            continue
        cos_a, sin_a = hbar[slots[k]], D[i, i] * hbar[slots[k] + 1]
        cs, sn = (np.cos(shift), np.sin(shift)) if backend == "numpy" else \
            (casadi.cos(shift), casadi.sin(shift))
        out += [cs * cos_a - sn * sin_a, sn * cos_a + cs * sin_a]
    return out


def _reduced_map(obs, flip):
    r = obs.r_index
    return flip.coordinate_matrix[np.ix_(r, r)], flip.coordinate_offset[r]


def flip_memory(obs, flip: BevelFlip, memory):
    """The reference's memory (CoupledMemory) carried over a flip: estimates of F g G."""
    Dr, cr = _reduced_map(obs, flip)
    planar = memory.planar
    n_r = len(cr)
    if obs.planar.observer != "ekf":
        raise ValueError("the bevel flip carries over the EKF's memory only (observer: ekf)")
    est = np.array(planar.estimate, dtype=float)
    J = np.eye(est.size)
    J[:n_r, :n_r] = Dr                          # estimated parameters: unchanged
    est[:n_r] = Dr @ est[:n_r] + cr
    new = replace(planar, estimate=est, covariance=J @ planar.covariance @ J.T)
    r_used = np.asarray(memory.reduced, dtype=float)
    hbar = np.array(_fiber_map(obs, flip, r_used, np.asarray(memory.hbar, float), "numpy"),
                    dtype=float)
    return type(memory)(new, hbar, Dr @ r_used + cr)


def flip_state_function(functions, flip: BevelFlip, name: str) -> casadi.Function:
    """``name(state) -> state``: :func:`flip_memory` on the generated observer's state array."""
    obs = functions.reference
    planar = functions.planar
    Dr, cr = _reduced_map(obs, flip)
    n_p, n_z = planar.n_state, len(obs.immersion.symbols)
    n_r = len(cr)
    state = casadi.SX.sym("state", functions.n_state)
    P, hbar, used = state[:n_p], state[n_p:n_p + n_z], state[n_p + n_z:]
    Dm = casadi.DM(Dr)
    if planar.observer != "ekf":
        raise ValueError("the bevel flip carries over the EKF's memory only (observer: ekf)")
    n = len(planar.reference.fl.state) + len(planar.reference.estimated)
    q = P[:n]
    q_new = casadi.vertcat(casadi.mtimes(Dm, q[:n_r]) + casadi.DM(cr), q[n_r:])
    # J from AD of the coordinate map (affine: constant, as verified)
    jac = casadi.jacobian(q_new, q)
    tri = [(i, j) for i in range(n) for j in range(i, n)]
    Pm = casadi.SX(n, n)
    for k, (i, j) in enumerate(tri):
        Pm[i, j] = P[n + k]
        Pm[j, i] = P[n + k]
    Pn = casadi.mtimes(casadi.mtimes(jac, Pm), jac.T)
    planar_new = casadi.vertcat(q_new, *[Pn[i, j] for i, j in tri], P[n_p - 1])
    hbar_new = casadi.vertcat(*_fiber_map(obs, flip, [used[i] for i in range(n_r)],
                                          [hbar[i] for i in range(n_z)], "casadi"))
    out = casadi.vertcat(planar_new, hbar_new, casadi.mtimes(Dm, used) + casadi.DM(cr))
    return casadi.Function(name, [state], [out], ["state"], ["state_flipped"])
