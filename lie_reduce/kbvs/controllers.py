"""The KBVS controllers of 6.2 as sums of Lyapunov-gradient terms.

A :class:`Term` names kernels and the degrees of freedom they drive. With ``e = xi - xi0``
over its kernels and ``J = d xi / d q`` over its DOFs (from the current image), the term's
Lyapunov function is ``V = |e|^2 / 2`` and its input the negative gradient

    u = -gamma J^T e,     so that   dV/dt = -gamma |J^T e|^2 <= 0.

One kernel and one DOF is (6.4); one kernel and (vx, vy) is (6.7), two one-DOF terms the
decoupled x and y kernels; an FFT kernel on vz is (6.10) and on wz (6.14); several terms add
their vector fields (6.4.4, 6.4.5). ``gamma = rate / lambda_max(J0^T J0)`` with J0 the
Jacobian at the goal image, so that ``rate`` is the fraction of the error removed per frame
near the goal whatever the scene's contrast (raw gains span many decades across scenes); a
higher rate for depth makes it converge first, as in the thesis.

Example
-------
>>> import numpy as np
>>> from lie_reduce.kbvs.controllers import GradientController, Term
>>> c = GradientController([Term(("k",), ("vx",), 0.5)], ["k"], ["vx"],
...                        xi0=np.array([1.0]), J0=np.array([[2.0]]))
>>> u, V, est = c(np.array([1.2]), np.array([[2.0]]))
>>> [round(float(x), 6) for x in (u[0], V[0], est[0])]   # u = -0.5/4 * 2 * 0.2
[-0.05, 0.02, 0.1]
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lie_reduce.kbvs.motion import DOFS

__all__ = ["Term", "GradientController"]


@dataclass(frozen=True)
class Term:
    """Kernels (names) driving DOFs (names of :data:`~lie_reduce.kbvs.motion.DOFS`) at
    ``rate`` (per frame, near the goal)."""

    kernels: tuple
    dofs: tuple
    rate: float


class GradientController:
    """The sum of the terms' gradient fields, as a camera twist (6,) in DOFS order.

    ``names`` and ``dofs`` index the rows and columns of the measurement model's ``xi`` and
    ``J``; ``xi0`` and ``J0`` are those of the goal image.
    """

    def __init__(self, terms, names, dofs, *, xi0, J0):
        self.terms = list(terms)
        self.xi0 = np.asarray(xi0, dtype=float)
        self._rows, self._jcols, self._cols, self.gains, self._pinv = [], [], [], [], []
        for term in self.terms:
            rows = [list(names).index(k) for k in term.kernels]
            cols = [list(dofs).index(d) for d in term.dofs]
            J = np.asarray(J0)[np.ix_(rows, cols)]
            top = float(np.linalg.eigvalsh(J.T @ J).max())
            if not top > 0:
                raise ValueError(f"kernels {', '.join(term.kernels)} do not see "
                                 f"{', '.join(term.dofs)} at the goal (zero Jacobian)")
            self._rows.append(rows)
            self._jcols.append(cols)
            self._cols.append([DOFS.index(d) for d in term.dofs])
            self.gains.append(term.rate / top)
            self._pinv.append(np.linalg.pinv(J))

    def __call__(self, xi, J) -> tuple:
        """``(u, V, estimate)`` for measurements ``xi`` and Jacobian ``J`` (model order):
        the twist (6,), each term's V, and the DOF error the goal Jacobian reads from
        ``xi - xi0`` (concatenated over the terms, the stopping rule's quantity)."""
        u = np.zeros(len(DOFS))
        V, estimate = [], []
        for rows, jcols, cols, gain, pinv in zip(self._rows, self._jcols, self._cols,
                                                self.gains, self._pinv):
            e = np.asarray(xi)[rows] - self.xi0[rows]
            Jt = np.asarray(J)[np.ix_(rows, jcols)]
            u[cols] += -gain * (Jt.T @ e)
            V.append(0.5 * float(e @ e))
            estimate.extend(pinv @ e)
        return u, np.array(V), np.array(estimate)
