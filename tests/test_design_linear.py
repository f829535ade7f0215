"""The scipy.linalg-only linear steps of design (design/_linear.py) against python-control.

They replace python-control in the design path only to avoid its import; they must give the
very same floating-point numbers (the design JSON must not change), so the comparisons here
are exact (``np.array_equal``), on random systems of the sizes design meets.
"""
import control
import numpy as np
import pytest

from lie_reduce.design import _linear


def _system(rng, n):
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, 1))
    C = rng.normal(size=(1, n))
    return A, B, C


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_place_one_input_is_control_place(n):
    rng = np.random.default_rng(n)
    for trial in range(5):
        A, B, _C = _system(rng, n)
        poles = -rng.uniform(0.1, 3.0, size=n)
        if n >= 2 and trial % 2:    # a complex pair
            poles = poles.astype(complex)
            poles[:2] = complex(-0.5, 0.7), complex(-0.5, -0.7)
        K = _linear.place_one_input(A, B, poles)
        assert np.array_equal(K, np.asarray(control.place(A, B, poles)))
        # and it does what it is for
        assert np.allclose(np.sort_complex(np.linalg.eigvals(A - B @ K)),
                           np.sort_complex(np.asarray(poles, dtype=complex)), atol=1e-6)


def test_place_one_input_transposed_observer_layout():
    # design places observer poles on (A', C'): Fortran-ordered views
    rng = np.random.default_rng(7)
    A, _B, C = _system(rng, 3)
    poles = [-0.3, -0.31, -0.32]
    K = _linear.place_one_input(A.T, C.T, poles)
    assert np.array_equal(K, np.asarray(control.place(A.T, C.T, poles)))


def test_place_one_input_refuses_what_place_poles_refuses():
    A = np.diag([1.0, 1.0], 1)
    B = np.eye(3, 1, -2)
    with pytest.raises(ValueError, match="repeated more than rank"):
        _linear.place_one_input(A, B, [-1.0, -1.0, -2.0])
    with pytest.raises(ValueError, match="conjugates"):
        _linear.place_one_input(A, B, [-1.0, complex(-1, 1), -2.0])
    with pytest.raises(ValueError, match="one input"):
        _linear.place_one_input(A, np.eye(3, 2), [-1.0, -2.0, -3.0])
    with pytest.raises(ValueError, match="should provide 3"):
        _linear.place_one_input(A, B, [-1.0, -2.0])


@pytest.mark.parametrize("n", [1, 3, 5])
def test_zoh_is_control_c2d(n):
    rng = np.random.default_rng(10 + n)
    A, B, C = _system(rng, n)
    for step in (1.0, 0.37):
        Ad, Bd = _linear.zoh(A, B, step)
        sysd = control.c2d(control.ss(A, B, C, np.zeros((1, 1))), step, "zoh")
        assert np.array_equal(Ad, np.asarray(sysd.A))
        assert np.array_equal(Bd, np.asarray(sysd.B))


@pytest.mark.parametrize("n", [2, 3, 4])
def test_kalman_gains_are_control_lqe_dlqe(n):
    rng = np.random.default_rng(20 + n)
    A, _B, C = _system(rng, n)
    G = np.eye(n)
    Q = np.diag(rng.uniform(1e-8, 1e-2, size=n))
    R = np.array([[1.0 / 3.0]])
    assert np.array_equal(_linear.lqe(A, G, C, Q, R), np.asarray(control.lqe(A, G, C, Q, R)[0]))
    Ad, _Bd = _linear.zoh(A, np.zeros((n, 1)), 1.0)
    Ad = Ad / (1.1 * max(abs(np.linalg.eigvals(Ad))))     # a stable discrete model
    assert np.array_equal(_linear.dlqe(Ad, G, C, Q, R),
                          np.asarray(control.dlqe(Ad, G, C, Q, R)[0]))


def test_kalman_gains_refuse_an_asymmetric_covariance():
    A, C = np.diag([1.0], 1), np.eye(1, 2)
    with pytest.raises(ValueError, match="symmetric"):
        _linear.lqe(A, np.eye(2), C, np.array([[1.0, 0.5], [0.0, 1.0]]), [[1.0]])
