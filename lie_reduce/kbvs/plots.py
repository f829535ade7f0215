"""Figures of KBVS trials: Lyapunov functions and errors against frames (as Figs 6.3-6.11)."""
from __future__ import annotations

import numpy as np

__all__ = ["plot_trials"]

_ERRORS = (("x (cm)", 0), ("y (cm)", 1), ("z (cm)", 2), ("roll (deg)", 3))


def plot_trials(result, path) -> None:
    """One row per controller term: its Lyapunov function (left, log scale) and the errors of
    the DOFs it drives (right), every trial overlaid; written to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    terms = result.term_names
    fig, axes = plt.subplots(len(terms), 2, figsize=(10, 2.6 * len(terms) + 0.6),
                             squeeze=False)
    colours = plt.cm.viridis(np.linspace(0, 0.9, max(len(result.trajectories), 1)))
    for row, term in enumerate(terms):
        dofs = term.split("-> ")[1].split(",")
        index = [{"vx": 0, "vy": 1, "vz": 2, "wz": 3}[d] for d in dofs if d in
                 ("vx", "vy", "vz", "wz")]
        left, right = axes[row]
        for t, colour in zip(result.trajectories, colours):
            left.semilogy(np.maximum(t.lyapunov[:, row], 1e-300), color=colour, lw=1)
            for k, j in enumerate(index):
                right.plot(t.dof_error[:, j], color=colour, lw=1,
                           ls=("-", "--", ":")[k % 3])
        left.set_title(f"V of {term}", fontsize=9)
        left.set_xlabel("frame")
        right.set_title("error: " + ", ".join(_ERRORS[j][0] for j in index)
                        + " (solid, dashed, dotted)", fontsize=9)
        right.axhline(0, color="k", lw=0.5)
        right.set_xlabel("frame")
    doc = result.to_json()
    fig.suptitle(f"{result.experiment} [{result.kernels}]: {doc['converged']}/{doc['trials']} "
                 f"converged", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
