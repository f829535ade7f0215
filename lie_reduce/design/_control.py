"""python-control, imported on first use.

Importing ``control`` pulls in scipy.signal and takes about a second; ``lie-reduce check`` and
``reduce`` never need it, so the design modules reach it through this proxy.
"""
from __future__ import annotations


class _LazyControl:
    def __getattr__(self, name):
        import control as _control
        return getattr(_control, name)


control = _LazyControl()
