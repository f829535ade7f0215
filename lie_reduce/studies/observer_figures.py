"""The figures of Chapter 4 (matplotlib, Agg): written only where the caller says."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from lie_reduce.plotting import pyplot

__all__ = ["figure_4_1", "figure_asymptotic"]


def figure_4_1(result, path) -> Path:
    """Dead-beat error against noise, one curve per insertion distance (log-log)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for d, row in zip(result.insertion_mm, result.error_deg):
        ax.loglog(result.noise_mm, row, marker="o", ms=3, label=f"{d:g} mm")
    ax.set_xlabel("uniform measurement noise bound (mm)")
    ax.set_ylabel(f"mean R(0) error (deg), {result.runs} runs")
    ax.set_title("Dead-beat observer (thesis Fig. 4.1)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(title="insertion", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def figure_asymptotic(result, path) -> Path:
    """The six estimation errors against insertion: reduced left, fiber right (Figs 4.3/4.4)."""
    plt = pyplot()
    names, errors = result.coordinates, np.asarray(result.errors)     # (seeds, samples, 6)
    left = [i for i, c in enumerate(names) if c in result.reduced]
    right = [i for i, c in enumerate(names) if c not in result.reduced]
    rows = max(len(left), len(right))
    fig, axes = plt.subplots(rows, 2, figsize=(9, 2.2 * rows), sharex=True, squeeze=False)
    s = np.arange(errors.shape[1]) * result.step
    for col, idx in enumerate((left, right)):
        for row, i in enumerate(idx):
            ax = axes[row][col]
            unit = "rad" if result.angular[i] else "mm"
            if result.noise == 0:       # convergence to zero: |error| on a log axis
                for run in errors:
                    ax.semilogy(s, np.maximum(np.abs(run[:, i]), 1e-16), lw=0.8)
                ax.axhline(1e-6, color="k", lw=0.5, ls="--")
                ax.set_ylabel(f"|{names[i]} error| ({unit})")
            else:
                scale = np.degrees(1) if result.angular[i] else 1.0
                for run in errors:
                    ax.plot(s, run[:, i] * scale, lw=0.8)
                ax.axhline(0, color="k", lw=0.5)
                ax.set_ylabel(f"{names[i]} error ({'deg' if result.angular[i] else 'mm'})")
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("insertion (mm)")
    fig.suptitle(f"Coupled pose observer, noise +-{result.noise:g} mm, "
                 f"{errors.shape[0]} run(s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
