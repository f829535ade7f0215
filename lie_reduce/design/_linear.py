"""The linear-systems steps of ``design`` on scipy.linalg alone: pole placement for one input,
zero-order hold, and the stationary Kalman gains.

``import control`` pulls in scipy.signal, scipy.stats and matplotlib.pyplot: about 3 s on the
2-core test machine idle, more than the whole symbolic design of the planar needle, and
``lie-reduce simulate`` pays it on every run. These functions do the same floating-point
operations in the same order as python-control 0.10 with scipy (``control.place`` ->
``scipy.signal.place_poles(method="YT")``, ``control.c2d(..., "zoh")`` ->
``scipy.signal.cont2discrete``, ``control.lqe`` / ``control.dlqe`` -> ``care`` / ``dare`` with
``scipy.linalg.solve_*_are``), so the gains are the same to the last bit
(``tests/test_design_linear.py`` compares them with python-control). The cases they do not
cover (several inputs, LQR, Ackermann's formula) stay with python-control.

Example
-------
>>> A = np.diag([1.0, 1.0], 1); B = np.eye(3, 1, -2)
>>> place_one_input(A, B, [-1.0, -2.0, -3.0]).round(9).tolist()
[[6.0, 11.0, 6.0]]
"""
from __future__ import annotations

import numpy as np


def _linalg():
    import scipy.linalg     # heavy: loaded on first use (spec checks and reductions never need it)
    return scipy.linalg


def _ordered_poles(poles) -> np.ndarray:
    """Real poles sorted, then each complex pair (negative imaginary part first), as
    place_poles orders them; ValueError when a complex pole lacks its conjugate."""
    poles = np.asarray(poles)
    ordered = np.sort(poles[np.isreal(poles)])
    pairs = []
    for p in np.sort(poles[np.imag(poles) < 0]):
        if np.conj(p) in poles:
            pairs.extend((p, np.conj(p)))
    ordered = np.hstack((ordered, pairs))
    if poles.shape[0] != len(ordered):
        raise ValueError("Complex poles must come with their conjugates")
    return ordered


def place_one_input(A, B, poles) -> np.ndarray:
    """K with eig(A - B K) = poles for a single-input (A, B), as ``control.place`` gives it.

    With one input (rank B = 1) the robust method of Tits and Yang has nothing to optimise:
    each closed-loop eigenvector is the normalised sum of the kernel basis of
    ``U1' (A - p I)``, and K follows from one linear solve.

    Raises
    ------
    ValueError
        B has more than one column (use ``control.place``), a pole is repeated (a single
        input places each pole once), the pole count is not n, or (A, B) is uncontrollable
        at these poles.
    """
    A = np.array(A, ndmin=2, dtype=float)
    B = np.array(B, ndmin=2, dtype=float)
    if B.shape[1] != 1:
        raise ValueError("place_one_input takes one input (B with one column)")
    poles = _ordered_poles(np.atleast_1d(np.squeeze(np.asarray(poles))))
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n:
        raise ValueError(f"A must be square and B must have {n} rows")
    if len(poles) != n:
        raise ValueError(f"number of poles is {len(poles)} but you should provide {n}")
    rank = np.linalg.matrix_rank(B)
    for p in poles:
        if sum(p == poles) > rank:
            raise ValueError("at least one of the requested pole is repeated more than "
                             "rank(B) times")
    qr = _linalg().qr
    u, z = qr(B, mode="full")
    u0, u1, z = u[:, :rank], u[:, rank:], z[:rank, :]
    if n == rank:           # n = 1: B is invertible, K = B^-1 (diag(p) - A)
        gain = np.linalg.lstsq(B, np.diag(np.real(poles)) - A, rcond=-1)[0]
        return np.real(-gain)
    columns = []
    skip_conjugate = False
    for j in range(n):
        if skip_conjugate:
            skip_conjugate = False
            continue
        pole_space = np.dot(u1.T, A - poles[j] * np.eye(n)).T
        Q, _ = qr(pole_space, mode="full")
        vector = np.sum(Q[:, pole_space.shape[1]:], axis=1)[:, np.newaxis]
        vector = vector / np.linalg.norm(vector)
        if ~np.isreal(poles[j]):
            columns.append(np.hstack([np.real(vector), np.imag(vector)]))
            skip_conjugate = True
        else:
            columns.append(vector)
    X = np.hstack(columns).astype(complex)
    idx = 0
    while idx < n - 1:
        if ~np.isreal(poles[idx]):
            re, im = X[:, idx].copy(), X[:, idx + 1]
            X[:, idx] = re - 1j * im
            X[:, idx + 1] = re + 1j * im
            idx += 1
        idx += 1
    try:
        M = np.linalg.solve(X.T, np.dot(np.diag(poles), X.T)).T
        gain = np.linalg.solve(z, np.dot(u0.T, M - A))
    except np.linalg.LinAlgError as exc:
        raise ValueError("The poles you've chosen can't be placed. Check the "
                         "controllability matrix and try another set of poles") from exc
    return np.real(-gain)      # place_poles solves A + B K; the usual form is A - B K


def zoh(A, B, step: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, Bd) of the zero-order hold over ``step``: the blocks of expm(step [[A, B], [0, 0]]).

    >>> Ad, Bd = zoh([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], 0.5)
    >>> Ad.tolist(), Bd.ravel().tolist()
    ([[1.0, 0.5], [0.0, 1.0]], [0.125, 0.5])
    """
    A = np.array(A, ndmin=2, dtype=float)
    B = np.array(B, ndmin=2, dtype=float)
    n, m = A.shape[0], B.shape[1]
    em = np.vstack((np.hstack((A, B)), np.hstack((np.zeros((m, n)), np.zeros((m, m))))))
    ms = _linalg().expm(step * em)[:n, :]
    return ms[:, :n], ms[:, n:]


def _riccati_inputs(A, G, C, QN, RN):
    """The arguments of the Riccati equation of the filter, laid out as python-control lays
    them out (the transposes are views: the same memory order gives the same rounding)."""
    A, G, C = (np.array(M, ndmin=2, dtype=float) for M in (A, G, C))
    QN, RN = np.array(QN, ndmin=2, dtype=float), np.array(RN, ndmin=2, dtype=float)
    A, B, Q, R = (np.array(M, ndmin=2) for M in (A.T, C.T, G @ QN @ G.T, RN))
    for M, name in ((Q, "G QN G'"), (R, "RN")):
        # python-control's test (one-sided, as there) before calling the solvers
        if M.shape[0] != M.shape[1] or not ((M - M.T) < np.finfo(M.dtype).eps).all():
            raise ValueError(f"{name} must be a symmetric matrix")
    return A, B, Q, R


def lqe(A, G, C, QN, RN) -> np.ndarray:
    """Gain L of the stationary continuous Kalman filter (``control.lqe(A, G, C, QN, RN)[0]``).

    >>> L = lqe([[0.0, 1.0], [0.0, 0.0]], np.eye(2), [[1.0, 0.0]], np.eye(2), [[1.0]])
    >>> L.round(6).ravel().tolist()
    [1.732051, 1.0]
    """
    A, B, Q, R = _riccati_inputs(A, G, C, QN, RN)
    X = _linalg().solve_continuous_are(A, B, Q, R)
    return np.linalg.solve(R, B.T @ X).T


def dlqe(A, G, C, QN, RN) -> np.ndarray:
    """Gain L of the stationary discrete (predictor) Kalman filter
    (``control.dlqe(A, G, C, QN, RN)[0]``)."""
    A, B, Q, R = _riccati_inputs(A, G, C, QN, RN)
    linalg = _linalg()
    X = linalg.solve_discrete_are(A, B, Q, R, e=None, s=None)
    return linalg.solve(B.T @ X @ B + R, B.T @ X @ A).T
