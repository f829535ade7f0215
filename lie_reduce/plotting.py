"""matplotlib for the tool's figures: the Agg backend, chosen before pyplot is imported, so
figures are drawn on machines without a display; imported on first use (``check`` and
``reduce`` never draw).

>>> plt = pyplot()
>>> plt.get_backend().lower()
'agg'
"""
from __future__ import annotations

__all__ = ["pyplot"]


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib     # heavy: loaded by the first figure, not at import
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
