"""Figures of a needle study (matplotlib, Agg): what ``simulate --save F.npz`` writes as F.png.

* ``single`` studies (Figure 3.4): x over the insertion for each loop, open and closed;
* ``grid`` and ``kappa`` studies (the campaigns of 3.4): per group, the median and the 5-95 %
  and 0-100 % bands of |x| over the insertion, the converged and diverged thresholds, and a
  histogram of |x| at the end (the converged fraction in the legend).

>>> import numpy as np
>>> from lie_reduce.studies.campaign_figures import band_statistics
>>> lo, med, hi = band_statistics(np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]]), (0, 100))
>>> med.tolist(), lo.tolist(), hi.tolist()
([2.0, 3.0], [0.0, 1.0], [4.0, 5.0])
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from lie_reduce.plotting import pyplot

__all__ = ["plot_study", "band_statistics"]


def band_statistics(values: np.ndarray, percentiles: tuple) -> tuple:
    """(low percentile, median, high percentile) over runs (axis 0), ignoring NaN."""
    lo, hi = np.nanpercentile(values, percentiles, axis=0)
    return lo, np.nanmedian(values, axis=0), hi


def plot_study(result, path) -> Path:
    """Write the figure of a :class:`~lie_reduce.studies.campaign.StudyResult` that kept its
    trajectories (``save=``) to ``path`` (PNG); returns the path."""
    plt = pyplot()

    path = Path(path)
    xt, st = result.x_traj, result.study
    if xt is None:
        raise ValueError("the study kept no trajectories: run simulate with save=")
    length = xt.shape[1] - 1
    insertion = np.arange(length + 1) * result.sample
    if st.kind == "single":
        fig, ax = plt.subplots(figsize=(7, 4))
        for g, name in enumerate(result.groups):
            rows = np.flatnonzero(result.group == g)
            for r in rows:
                ax.plot(insertion, xt[r], label=name.replace("_", " "))
        _thresholds(ax, st, signed=True)
        ax.set_xlabel("insertion (mm)")
        ax.set_ylabel("x (mm)")
        start = ", ".join(f"{v:g}" for v in st.start)
        ax.set_title(f"{st.name}: start (x0 mm, pitch deg, roll deg) = ({start})")
        ax.legend()
    else:
        groups = result.groups
        fig, axes = plt.subplots(len(groups), 2, figsize=(11, 3.6 * len(groups)),
                                 squeeze=False, gridspec_kw={"width_ratios": [2.2, 1]})
        for g, name in enumerate(groups):
            rows = result.group == g
            ax, hist = axes[g]
            ax_abs = np.abs(xt[rows])
            lo, med, hi = band_statistics(ax_abs, (5, 95))
            ax.fill_between(insertion, np.nanmin(ax_abs, axis=0), np.nanmax(ax_abs, axis=0),
                            color="tab:blue", alpha=0.15, label="all runs")
            ax.fill_between(insertion, lo, hi, color="tab:blue", alpha=0.35, label="5-95 %")
            ax.plot(insertion, med, color="tab:blue", label="median")
            _thresholds(ax, st, signed=False)
            ax.set_xlabel("insertion (mm)")
            ax.set_ylabel("|x| (mm)")
            counts = result.group_counts(rows)
            ax.set_title(f"{st.name} / {name}: {counts['runs']} runs, converged "
                         f"{counts['converged_fraction']:.2%}, diverged {counts['diverged']}")
            ax.legend(loc="upper right", fontsize=8)
            end = np.abs(result.x_end[rows])
            end = end[np.isfinite(end)]
            hist.hist(end, bins=40, color="tab:blue")
            hist.axvline(st.converged_tol, color="tab:green", ls="--")
            hist.axvline(st.diverged_tol, color="tab:red", ls="--")
            hist.set_xlabel("|x| at the end (mm)")
            hist.set_ylabel("runs")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _thresholds(ax, st, signed: bool) -> None:
    for tol, colour, label in ((st.converged_tol, "tab:green", "converged"),
                               (st.diverged_tol, "tab:red", "diverged")):
        ax.axhline(tol, color=colour, ls="--", lw=0.8, label=f"{label} |x| = {tol:g} mm")
        if signed:
            ax.axhline(-tol, color=colour, ls="--", lw=0.8)
