"""The dead-beat (batch) observer of thesis 4.2: R(0) from N + 1 tip positions and the inputs.

With ``g(k) = g(0) Ubar(k)`` (4.2), ``Ubar(k) = U(1) ... U(k)`` and ``U(i)`` the group
exponential of the sample's twist (known inputs), the positions satisfy
``p(k) - p(0) = R(0) q(k)`` with ``q(k)`` the translation of ``Ubar(k)`` (4.3); collected
column by column this is ``P = R(0) Q`` (4.4). R(0) is the linear least-squares solution
``P Q^+`` projected onto SO(n) by SVD with det +1. When Q has rank n - 1 (a planar path in
3-D) the missing direction is completed as the thesis says: rotations preserve cross
products, ``R (a x b) = R a x R b``, so ``q_i x q_j`` and ``p_i x p_j`` are stacked onto Q and
P (in 2-D, the quarter turn ``J q`` plays that role: ``R J = J R`` on SO(2)). Lower rank (the
collinear or coincident samples of the thesis's footnote) raises :class:`DegenerateSamples`.

The error metric is the geodesic angle ``arccos((trace(R* R^T) - 1) / 2)``. The thesis's (4.5)
prints ``arccos((1 - trace(...)) / 2)``, which is pi at zero error (trace 3 gives arccos(-1)):
a sign slip. :func:`geodesic_angle` evaluates the correct angle as
``atan2(|vee(E - E^T)| / 2, (trace E - 1) / 2)``, accurate near zero where arccos is not
(arccos resolves angles only down to about 1e-8 rad in double precision).

Example
-------
>>> import numpy as np
>>> from lie_reduce.groups import SE3
>>> twist = np.array([0, 0, 1, 1 / 122, 0, 0.035])      # 1 mm in, 2 deg of spin
>>> U = [SE3.exp(twist)] * 20
>>> g0 = SE3.exp(np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.5]))
>>> Ubar = cumulative(U)
>>> p = np.array([(g0 @ Ub)[:3, 3] for Ub in [np.eye(4)] + Ubar])
>>> R0 = estimate_initial_rotation(displacements(p), translations(Ubar))
>>> bool(geodesic_angle(g0[:3, :3], R0) < 1e-12)
True
"""
from __future__ import annotations

import numpy as np

__all__ = ["DegenerateSamples", "cumulative", "translations", "displacements",
           "project_to_rotations", "estimate_initial_rotation", "rotations_along",
           "geodesic_angle", "thesis_error_4_5", "RANK_TOLERANCE"]

#: relative singular value below which a direction of Q counts as missing
RANK_TOLERANCE = 1e-9


class DegenerateSamples(ValueError):
    """The samples do not determine R(0): Q has rank below n - 1 (collinear samples)."""


def cumulative(increments) -> list:
    """``[Ubar(1), ..., Ubar(N)]`` with ``Ubar(k) = U(1) ... U(k)`` (4.2), numpy matrices."""
    out, acc = [], None
    for U in increments:
        acc = np.array(U, dtype=float) if acc is None else acc @ U
        out.append(acc)
    return out


def translations(cumulative_increments) -> np.ndarray:
    """Q of (4.4): column k the translation of ``Ubar(k)`` (n x N)."""
    mats = [np.asarray(U, dtype=float) for U in cumulative_increments]
    if not mats:
        return np.zeros((0, 0))
    n = mats[0].shape[0] - 1
    return np.stack([U[:n, n] for U in mats], axis=1)


def displacements(positions) -> np.ndarray:
    """P of (4.4) from the N + 1 positions (rows): column k is ``p(k) - p(0)``."""
    p = np.asarray(positions, dtype=float)
    return (p[1:] - p[0]).T


def project_to_rotations(M) -> np.ndarray:
    """The rotation nearest ``M`` in the Frobenius norm: ``U diag(1, .., det(U V^T)) V^T``."""
    U, _s, Vt = np.linalg.svd(np.asarray(M, dtype=float))
    d = np.ones(U.shape[0])
    d[-1] = np.sign(np.linalg.det(U @ Vt)) or 1.0
    return (U * d) @ Vt


def _complement(a, b) -> np.ndarray:
    """The column a rotation maps like the others: a x b in 3-D, the quarter turn of a in 2-D."""
    if a.shape[0] == 3:
        return np.cross(a, b)
    return np.array([-a[1], a[0]])


def estimate_initial_rotation(P, Q, tolerance: float = RANK_TOLERANCE,
                              method: str = "projected") -> np.ndarray:
    """R(0) from ``P = R(0) Q`` (4.4): least squares, completed if rank n - 1, projected.

    ``method="projected"`` (the default, as the issue asks): the linear least squares
    ``P Q^+`` projected onto SO(n). ``method="constrained"``: the thesis's first option, the
    least squares over SO(n) itself (Wahba's problem, solved by the SVD of ``P Q^T``); it
    weighs every sample equally instead of through ``(Q Q^T)^-1``.

    Raises
    ------
    DegenerateSamples
        When Q's rank is below n - 1: all sample displacements lie on one line (or vanish),
        which fixes only the rotation about that line's normal plane partially.
    """
    P, Q = np.asarray(P, dtype=float), np.asarray(Q, dtype=float)
    if P.shape != Q.shape or P.ndim != 2 or P.shape[0] not in (2, 3):
        raise ValueError(f"P and Q must both be n x N with n = 2 or 3, got {P.shape} and "
                         f"{Q.shape}")
    n = Q.shape[0]
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(Q))):
        raise ValueError("P or Q has a non-finite entry (a NaN position?)")
    s = np.linalg.svd(Q, compute_uv=False) if Q.shape[1] else np.zeros(0)
    scale = s[0] if s.size else 0.0
    rank = int(np.sum(s > tolerance * scale)) if scale > 0 else 0
    if rank < n - 1:
        raise DegenerateSamples(
            f"the {Q.shape[1]} sample displacements span {rank} direction(s), R(0) needs "
            f"{n - 1}: the samples are collinear or coincide (thesis 4.2 footnote: a plain arc "
            f"sampled at multiples of pi/kappa, or spins differing by multiples of pi at equal "
            f"insertions); insert further or change the spin between samples")
    if rank == n - 1:
        # the column of largest norm and the one most independent of it (largest complement)
        i = int(np.argmax(np.linalg.norm(Q, axis=0)))
        comps = np.array([np.linalg.norm(_complement(Q[:, i], Q[:, j])) for j in
                          range(Q.shape[1])]) if n == 3 else np.zeros(Q.shape[1])
        j = int(np.argmax(comps))
        Q = np.column_stack([Q, _complement(Q[:, i], Q[:, j])])
        P = np.column_stack([P, _complement(P[:, i], P[:, j])])
    if method == "constrained":
        return project_to_rotations(P @ Q.T)
    if method != "projected":
        raise ValueError(f"unknown method {method!r} (projected, constrained)")
    least_squares = P @ np.linalg.pinv(Q)
    return project_to_rotations(least_squares)


def rotations_along(R0, cumulative_increments) -> list:
    """R(k) = R(0) times the rotation of Ubar(k), by (4.2)."""
    n = np.asarray(R0).shape[0]
    return [np.asarray(R0) @ np.asarray(U)[:n, :n] for U in cumulative_increments]


def geodesic_angle(R_true, R_est) -> float:
    """The angle of ``R_true R_est^T`` in radians, in [0, pi] (correct form of (4.5))."""
    E = np.asarray(R_true, dtype=float) @ np.asarray(R_est, dtype=float).T
    if E.shape == (2, 2):
        return float(abs(np.arctan2(E[1, 0] - E[0, 1], E[0, 0] + E[1, 1])))
    w = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]]) / 2
    return float(np.arctan2(np.linalg.norm(w), (np.trace(E) - 1) / 2))


def thesis_error_4_5(R_true, R_est) -> float:
    """(4.5) exactly as printed, ``arccos((1 - trace(R* R^-1)) / 2)``: kept to show the slip."""
    E = np.asarray(R_true, dtype=float) @ np.linalg.inv(np.asarray(R_est, dtype=float))
    return float(np.arccos(np.clip((1 - np.trace(E)) / 2, -1, 1)))
