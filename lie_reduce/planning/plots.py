"""The scenario and its paths as a figure, like the thesis's Figure 4.5 (matplotlib, Agg).

>>> import lie_reduce
>>> from lie_reduce.planning import read_scenario, plan
>>> from lie_reduce.planning.plots import plot_plan
>>> spec = lie_reduce.load_spec("derivations/needle_planar.yaml")
>>> sc = read_scenario(spec, {"target": {"center": [0, 60], "radius": 3},
...                           "workspace": [[-40, 40], [-5, 100]], "method": "shortest"})
>>> ax = plot_plan(sc, plan(sc), executed=[[[0, 0], [0.5, 10]]])
>>> ax.get_aspect(), ax.get_xlabel()
(1.0, 'y (mm)')
"""
from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from lie_reduce.errors import OutputError  # noqa: E402

__all__ = ["plot_plan", "save_plan_figure"]


def plot_plan(scenario, *plans, executed=(), ax=None, labels=None):
    """Draw the obstacles (filled dark), the workspace, the target circle, each planned path
    (a :class:`~lie_reduce.planning.Plan` or an (N, 2) array of (y, z)) as a line and each
    ``executed`` path ((N, 2) arrays) as dots; axes in mm, equal aspect. Returns the axes."""
    if ax is None:
        _fig, ax = plt.subplots(figsize=(5, 6))
    for poly in scenario.obstacles:
        ax.add_patch(Polygon(poly, closed=True, facecolor="0.2", edgecolor="0.1"))
    (y0, y1), (z0, z1) = scenario.workspace
    ax.plot([y0, y1, y1, y0, y0], [z0, z0, z1, z1, z0], color="0.6", lw=0.8)
    ax.add_patch(Circle(scenario.target_center, scenario.target_radius, facecolor="none",
                        edgecolor="tab:red", lw=1.5))
    ax.plot(*scenario.start[:2], marker="^", color="tab:green", ms=7, ls="none")
    for i, item in enumerate(plans):
        path = np.asarray(getattr(item, "path", item), dtype=float)
        label = labels[i] if labels and i < len(labels) else (
            f"planned ({item.method})" if hasattr(item, "method") else "planned")
        ax.plot(path[:, 0], path[:, 1], lw=1.5, label=label)
    for j, path in enumerate(executed):
        path = np.asarray(path, dtype=float)
        ax.plot(path[:, 0], path[:, 1], ".", color="k", ms=2,
                label="executed" if j == 0 else None)
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_aspect("equal")
    ax.set_xlim(y0, y1)
    ax.set_ylim(z0, z1)
    if plans or len(executed):
        ax.legend(loc="best", fontsize=8)
    return ax


def save_plan_figure(path, scenario, *plans, executed=(), title=None) -> None:
    """:func:`plot_plan` into a new figure written to ``path`` (PNG, PDF, ... by suffix)."""
    fig, ax = plt.subplots(figsize=(5, 6))
    plot_plan(scenario, *plans, executed=executed, ax=ax)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    target = Path(path)
    tmp = target.with_name(f".{target.stem}.tmp{target.suffix}")   # nothing half written
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
