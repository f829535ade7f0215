"""Figures for the reports: matplotlib (Agg) drawn into PNG data URIs, nothing written to disk.

A :class:`Figure` is a caption and the PNG bytes; ``to_html()`` embeds it, so the report holds
the picture itself and fetches nothing.

>>> from lie_reduce.report.figures import new_figure, render
>>> fig, ax = new_figure()
>>> _ = ax.plot([0, 1], [1, 0])
>>> render(fig, "a line").png[:8]
b'\\x89PNG\\r\\n\\x1a\\n'
"""
from __future__ import annotations

import base64
import html
import io
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")  # the reports are drawn without a display; before pyplot is imported
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["Figure", "new_figure", "render", "DPI"]

DPI = 100


@dataclass(frozen=True)
class Figure:
    """One embedded picture: ``caption`` (plain text) and ``png`` (the encoded image)."""

    caption: str
    png: bytes

    def data_uri(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")

    def to_html(self) -> str:
        cap = html.escape(self.caption)
        return (f'<figure><img src="{self.data_uri()}" alt="{cap}">'
                f"<figcaption>{cap}</figcaption></figure>")


def new_figure(rows: int = 1, cols: int = 1, width: float = 6.4, height: float = 3.6,
               **kwargs):
    """``plt.subplots`` with the reports' size; the caller passes the figure to :func:`render`."""
    return plt.subplots(rows, cols, figsize=(width, height), **kwargs)


def render(fig, caption: str) -> Figure:
    """Encode ``fig`` as PNG and close it."""
    buf = io.BytesIO()
    try:
        fig.tight_layout()
        fig.savefig(buf, format="png", dpi=DPI)
    finally:
        plt.close(fig)
    return Figure(caption, buf.getvalue())
