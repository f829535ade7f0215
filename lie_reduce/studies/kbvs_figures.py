"""Figures of KBVS trials, as the thesis draws them in Section 6.4.

* :func:`convergence_figure`: per controller term, its Lyapunov function (left, log scale) and
  the errors of the DOFs it drives (right) over the frames, for the trial that started farthest
  and the one that started nearest (solid and dashed), as Figures 6.3, 6.5, 6.7, 6.9 and 6.11;
* :func:`final_error_figure`: every trial's initial and final error beside the thesis's mean and
  standard deviation, the comparison its text states in numbers;
* :func:`image_figure`: the goal image and the differences goal - initial and goal - final of one
  trial, as Figures 6.2, 6.4, 6.6, 6.8 and 6.10.

Each returns a matplotlib figure and leaves saving (or embedding in a report) to the caller.

Example
-------
>>> from lie_reduce.studies.kbvs_figures import extreme_trials
>>> import numpy as np
>>> from types import SimpleNamespace as T
>>> extreme_trials([T(position_cm=np.array([3.0]), roll_deg=np.zeros(1)),
...                 T(position_cm=np.array([9.0]), roll_deg=np.zeros(1)),
...                 T(position_cm=np.array([5.0]), roll_deg=np.zeros(1))])
[1, 0]
"""
from __future__ import annotations

import numpy as np

from lie_reduce.plotting import pyplot

__all__ = ["convergence_figure", "final_error_figure", "image_figure", "extreme_trials",
           "plot_trials"]

# dof_error's columns: x, y, z in cm and the roll about the optical axis in deg
_COLUMNS = {"vx": (0, "x (cm)"), "vy": (1, "y (cm)"), "vz": (2, "z (cm)"), "wz": (3, "roll (deg)")}
_STYLES = ("-", "--", ":", "-.")


def _initial_size(t) -> float:
    """How far a trial started: its position error, or its roll where it did not translate."""
    p = float(t.position_cm[0])
    return p if p > 0 else float(t.roll_deg[0])


def extreme_trials(trajectories) -> list:
    """Indices of the trial that started farthest and the one that started nearest (the two
    the thesis plots); one index when there is a single trial."""
    if not trajectories:
        return []
    sizes = [_initial_size(t) for t in trajectories]
    far, near = int(np.argmax(sizes)), int(np.argmin(sizes))
    return [far] if far == near else [far, near]


def _term_dofs(term: str) -> list:
    return [d for d in term.split("-> ")[1].split(",") if d in _COLUMNS]


def convergence_figure(result, trials=None):
    """One row per controller term: its Lyapunov function and its DOFs' errors over the frames
    for ``trials`` (indices; default the two extremes, drawn solid and dashed; any other list is
    overlaid in thin lines)."""
    plt = pyplot()
    terms = result.term_names
    chosen = extreme_trials(result.trajectories) if trials is None else list(trials)
    thesis_style = trials is None
    fig, axes = plt.subplots(len(terms), 2, figsize=(9, 2.4 * len(terms) + 0.5), squeeze=False)
    colours = plt.cm.tab10.colors
    for row, term in enumerate(terms):
        left, right = axes[row]
        for n, i in enumerate(chosen):
            t = result.trajectories[i]
            ls = _STYLES[n % len(_STYLES)] if thesis_style else "-"
            lw = 1.3 if thesis_style else 0.7
            frames = np.arange(len(t.lyapunov))
            left.semilogy(frames, np.maximum(t.lyapunov[:, row], 1e-300), color="k", ls=ls,
                          lw=lw, label=f"trial {i}" if thesis_style else None)
            for k, dof in enumerate(_term_dofs(term)):
                col, name = _COLUMNS[dof]
                right.plot(np.arange(len(t.dof_error)), t.dof_error[:, col], ls=ls, lw=lw,
                           color=colours[k % len(colours)],
                           label=name if n == 0 else None)
        left.set_title(f"V of {term}", fontsize=9)
        left.set_xlabel("frame")
        right.axhline(0, color="k", lw=0.5)
        right.set_title("error relative to the goal", fontsize=9)
        right.set_xlabel("frame")
        right.legend(fontsize=7, loc="upper right")
        if thesis_style and row == 0:
            left.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def _thesis_band(ax, thesis: dict, key: str, colour: str, label: str) -> None:
    if key in thesis:
        mean, std = (float(v) for v in thesis[key])
        ax.axhspan(max(mean - std, 1e-6), mean + std, color=colour, alpha=0.15)
        ax.axhline(mean, color=colour, lw=1.2, ls="--", label=label)


def final_error_figure(result):
    """Per trial, the initial and final position error (and roll where the trials roll), on a
    log scale, with the thesis's mean (dashed) and mean +- std (band)."""
    plt = pyplot()
    from matplotlib.ticker import MaxNLocator     # heavy: matplotlib on first use
    kinds = [("position_cm", "position error (cm)")]
    if any(t.roll_deg[0] > 0 for t in result.trajectories):
        kinds.append(("roll_deg", "roll error (deg)"))
    if all(t.position_cm[0] == 0 for t in result.trajectories):
        kinds = kinds[1:]
    fig, axes = plt.subplots(1, len(kinds), figsize=(4.6 * len(kinds), 3.4), squeeze=False)
    flags = result.converged_flags()
    n = np.arange(len(result.trajectories))
    for ax, (key, label) in zip(axes[0], kinds):
        start = np.array([getattr(t, key)[0] for t in result.trajectories])
        end = np.array([getattr(t, key)[-1] for t in result.trajectories])
        ax.semilogy(n, np.maximum(start, 1e-6), "^", color="tab:grey", label="ours, initial")
        ok = np.array(flags, bool)
        if ok.any():
            ax.semilogy(n[ok], np.maximum(end[ok], 1e-6), "o", color="tab:blue",
                        label="ours, final")
        if (~ok).any():
            ax.semilogy(n[~ok], np.maximum(end[~ok], 1e-6), "x", color="tab:red",
                        label="ours, final (not converged)")
        _thesis_band(ax, result.thesis, "initial_" + key, "tab:grey", "thesis, initial mean")
        _thesis_band(ax, result.thesis, "final_" + key, "tab:orange", "thesis, final mean")
        ax.set_xlabel("trial")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel(label)
        ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    return fig


def image_figure(images: dict):
    """The goal image and the differences goal - initial, goal - final (``images`` holds the
    three frames as arrays under ``goal``, ``initial``, ``final``)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(10, 2.9))
    goal = images["goal"]
    panels = [(goal, "(A) goal image", "gray", None),
              (goal - images["initial"], "(B) goal - initial", "RdBu_r", True),
              (goal - images["final"], "(C) goal - final", "RdBu_r", True)]
    span = float(np.abs(goal - images["initial"]).max()) or 1.0
    for ax, (img, title, cmap, diff) in zip(axes, panels):
        # the two differences share one colour scale, so (C) shows how much is left
        ax.imshow(img, cmap=cmap, vmin=-span if diff else None, vmax=span if diff else None)
        ax.set_title(title, fontsize=9)
        ax.set_axis_off()
    fig.tight_layout()
    return fig


def plot_trials(result, path) -> None:
    """Every trial's Lyapunov functions and errors overlaid (the ``--save`` figure), to ``path``."""
    plt = pyplot()
    fig = convergence_figure(result, trials=range(len(result.trajectories)))
    doc = result.to_json()
    fig.suptitle(f"{result.experiment} [{result.kernels}]: {doc['converged']}/{doc['trials']} "
                 f"converged", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
