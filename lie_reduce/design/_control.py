"""python-control, imported on first use.

Importing ``control`` pulls in scipy.signal, scipy.stats and matplotlib.pyplot (about 3 s on
the 2-core test machine); ``lie-reduce check`` and ``reduce`` never need it, so the design
modules reach it through this proxy. What ``lie-reduce simulate`` needs of a design (one-input
pole placement, zero-order hold, Kalman gains) is in :mod:`lie_reduce.design._linear`, with
the same numbers and no import of control; LQR, Ackermann's formula and the Lyapunov equations
of the regions of attraction still come from here.
"""
from __future__ import annotations


class _LazyControl:
    def __getattr__(self, name):
        import control as _control     # heavy (about 3 s): on first use
        return getattr(_control, name)


control = _LazyControl()
