"""Figures of the studies, chosen by what a study's result offers.

* a result with a ``figures()`` method (returning ``[(caption, matplotlib figure), ...]``)
  draws its own: a new study kind shows its figures with no change here;
* the kinds of Chapter 3 have the thesis's figures (:data:`BY_KIND`): ``single`` as Figure 3.4
  (x over insertion, open against closed loop, and the cumulative input), ``grid`` and
  ``kappa`` as Figure 3.5-like campaign results (mean and spread of x over insertion, the
  histogram of the final |x| against the tolerances, the converged fraction per group);
* any other study with saved trajectories gets a plain plot of its (runs x samples) arrays.
"""
from __future__ import annotations

import numpy as np

from lie_reduce.report.figures import new_figure, render
from lie_reduce.simulation.plant import start_pose, step

__all__ = ["study_figures", "BY_KIND"]


def _groups(arrays):
    names = [str(g) for g in arrays.get("groups", np.array(["all"]))]
    group = arrays.get("group", np.zeros(len(arrays["x_end"]), dtype=int))
    return [(name, group == i) for i, name in enumerate(names)]


def _replayed_angles(a, i):
    """Pitch and roll (deg) of run ``i`` replayed on the exact plant from its start with its
    saved inputs, or None if the replay does not reproduce the saved x (then nothing is
    drawn that the study did not itself produce)."""
    if not {"start", "u", "plant_kappa"} <= set(a):
        return None
    g = start_pose(*a["start"][i])
    xs, beta, gamma = [g[0, 3]], [g[0, 2]], [(g[0, 1], g[0, 0])]
    for u in a["u"][i]:
        g = step(g, float(u), float(a["plant_kappa"][i]))
        xs.append(g[0, 3])
        beta.append(g[0, 2])
        gamma.append((g[0, 1], g[0, 0]))
    if np.max(np.abs(np.array(xs) - a["x"][i])) > 1e-9 * max(1.0, np.max(np.abs(xs))):
        return None
    # R = Rx(alpha) Ry(beta) Rz(gamma): R13 = sin(beta), (R12, R11) = cos(beta) (-sin, cos)(gamma)
    b = np.degrees(np.arcsin(np.clip(beta, -1, 1)))
    c = np.degrees([np.arctan2(-r12, r11) for r12, r11 in gamma])
    return b, c


def figure_single(run) -> list:
    """Figure 3.4: x, pitch and roll over insertion for each loop from the same start, and
    the cumulative input (pitch and roll replayed on the exact plant from the saved inputs)."""
    a = run.arrays
    if "x" not in a or a["x"] is None or a["x"].ndim != 2:
        return []
    angles = [_replayed_angles(a, i) for i in range(len(a["x"]))]
    show_angles = all(v is not None for v in angles)
    rows = 4 if show_angles else 2
    fig, axes = new_figure(rows, 1, height=2.0 * rows + 1.0, sharex=True)
    tol = run.result.study.converged_tol if hasattr(run.result, "study") else 1.0
    for name, mask in _groups(a):
        label = name.replace("_", " ")
        for i in np.flatnonzero(mask):
            t = np.arange(len(a["x"][i]))
            axes[0].plot(t, a["x"][i], label=label)
            if show_angles:
                axes[1].plot(t, angles[i][0], label=label)
                axes[2].plot(t, angles[i][1], label=label)
            if "u" in a:
                axes[-1].plot(np.arange(1, len(a["u"][i]) + 1), np.degrees(np.cumsum(a["u"][i])),
                              label=label)
    axes[0].axhspan(-tol, tol, color="0.9", zorder=0, label=f"|x| <= {tol:g} mm")
    axes[0].set_ylabel("x = r1 (mm)")
    axes[0].legend(loc="best", fontsize=8)
    if show_angles:
        axes[1].set_ylabel("pitch β = r2 (deg)")
        axes[2].set_ylabel("roll γ = r3 (deg)")
    for ax in axes[:-1]:
        ax.axhline(0, color="k", lw=0.6, ls="--")
    start = a.get("start")
    if start is not None and len(start):
        x0, b0, g0 = start[0]
        axes[0].set_title(f"start r = ({x0:g} mm, {np.degrees(b0):.3g} deg, "
                          f"{np.degrees(g0):.3g} deg)", fontsize=9)
    axes[-1].set_ylabel("cumulative u (deg)")
    axes[-1].set_xlabel("insertion (mm)")
    extra = (" (pitch and roll replayed on the exact plant from the saved inputs, which "
             "reproduces the saved x)" if show_angles else "")
    return [render(fig, f"Study {run.name}, as thesis Figure 3.4: the states over the "
                        f"insertion, open against closed loop (same noise), and the cumulative "
                        f"rotation input{extra}")]


def figure_campaign(run) -> list:
    """Figure 3.5-like: x over insertion (median, band), final |x| histogram, fractions."""
    a = run.arrays
    out = []
    tol = getattr(getattr(run.result, "study", None), "converged_tol", 1.0)
    div = getattr(getattr(run.result, "study", None), "diverged_tol", 3.0)
    groups = _groups(a)
    if "x" in a and a["x"].ndim == 2:
        fig, ax = new_figure(height=3.8)
        for name, mask in groups:
            xs = np.abs(a["x"][mask])
            t = np.arange(xs.shape[1])
            lo, med, hi = np.nanpercentile(xs, [5, 50, 95], axis=0)
            line, = ax.plot(t, med, label=f"{name.replace('_', ' ')}: median |x|")
            ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.25,
                            label="5 % to 95 % of the runs")
            ax.plot(t, np.nanmax(xs, axis=0), color=line.get_color(), lw=0.7, ls=":",
                    label="largest |x|")
        ax.axhline(tol, color="g", lw=0.8, ls="--", label=f"{tol:g} mm (converged at the end)")
        ax.set_xlabel("insertion (mm)")
        ax.set_ylabel("|x| (mm)")
        ax.legend(fontsize=7)
        out.append(render(fig, f"Study {run.name}, as thesis Figure 3.5 (there: the mean of nine "
                               f"phantom trials; here: {len(a['x_end'])} simulated runs): the "
                               f"distance |x| from the plane over the insertion, median, 5-95 % "
                               f"band and largest"))
    x_end = np.abs(a["x_end"])
    finite = np.isfinite(x_end)
    fig, (ax, ax2) = new_figure(1, 2, width=8.0, height=3.4,
                                gridspec_kw={"width_ratios": [2.2, 1]})
    top = max(div * 1.5, float(np.max(x_end[finite])) if finite.any() else div)
    bins = np.linspace(0, top, 60)
    for name, mask in groups:
        ax.hist(x_end[mask & finite], bins=bins, alpha=0.6, label=name.replace("_", " "))
    ax.axvline(tol, color="g", ls="--", label=f"converged: |x| <= {tol:g} mm")
    ax.axvline(div, color="r", ls="--", label=f"diverged: |x| > {div:g} mm")
    ax.set_yscale("log")
    ax.set_xlabel("|x| at the end of the insertion (mm)")
    ax.set_ylabel("runs")
    ax.legend(fontsize=7)
    fractions = [float(np.mean(x_end[mask] <= tol)) if mask.any() else 0.0
                 for _, mask in groups]
    ax2.bar(range(len(groups)), fractions, color="tab:green")
    ax2.set_xticks(range(len(groups)), [n.replace("controller_kappa_", "ctrl κ ")
                                        .replace("_plant", "").replace("_", " ")
                                        for n, _ in groups], fontsize=7, rotation=15)
    ax2.set_ylim(min(fractions + [0.9]) - 0.02, 1.0)
    ax2.set_ylabel("converged fraction")
    for i, f in enumerate(fractions):
        ax2.text(i, f, f"{f:.4f}", ha="center", va="bottom", fontsize=7)
    out.append(render(fig, f"Study {run.name}: histogram of the final |x| (log count) and the "
                           f"converged fraction per group"))
    return out


def figure_generic(run) -> list:
    """Up to three (rows x samples) arrays of the saved trajectories, a line for each of the
    first 40 rows (a study that knows what its arrays mean offers ``figures()`` instead)."""
    out = []
    for key, arr in run.arrays.items():
        if not (isinstance(arr, np.ndarray) and arr.ndim == 2 and arr.shape[1] >= 3
                and np.issubdtype(arr.dtype, np.floating)):
            continue
        fig, ax = new_figure(height=3.2)
        for row in arr[:40]:
            ax.plot(row, lw=0.8)
        ax.set_xlabel("sample")
        ax.set_ylabel(key)
        out.append(render(fig, f"Study {run.name}: saved '{key}' over the samples "
                               f"(first {min(40, len(arr))} of {len(arr)} rows)"))
        if len(out) == 3:
            break
    return out


BY_KIND = {"single": figure_single, "grid": figure_campaign, "kappa": figure_campaign}


def study_figures(run) -> list:
    """The figures for one :class:`~lie_reduce.report.collect.StudyRun`."""
    offered = getattr(run.result, "figures", None)
    if callable(offered):
        return [render(fig, caption) for caption, fig in offered()]
    draw = BY_KIND.get(run.kind)
    if draw is not None and "x_end" in run.arrays:
        return draw(run)
    return figure_generic(run) if run.arrays else []
