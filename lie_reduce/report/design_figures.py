"""Figures of the design and the derivation: the regions of attraction, the robust gain
region, and a closed-loop simulation of a certified Chapter 5 controller (public API only).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from lie_reduce.bridge import numeric_function
from lie_reduce.charts import ANGLE_COORDINATES
from lie_reduce.report.figures import new_figure, render

__all__ = ["roa_figure", "robust_figure", "closed_loop_figure"]


def roa_figure(design_doc: dict):
    """The certified bounds (in s and in T s) inside the empirical ones, per coordinate:
    the largest offset from the task point q* alone, angles drawn in degrees."""
    roa = (design_doc or {}).get("region_of_attraction")
    if not roa or not roa.get("bounds"):
        return None
    names = list(roa["bounds"])
    sets = [("certified in s (3.3.2)", roa["bounds"], "tab:red"),
            ("certified in T s", (roa.get("scaled") or {}).get("bounds"), "tab:orange"),
            ("empirical (simulations converge)", roa.get("empirical"), "tab:blue")]
    fig, ax = new_figure(height=2.2 + 0.7 * len(names))
    height = 0.8 / len(sets)
    for j, (label, bounds, color) in enumerate(sets):
        if not bounds:
            continue
        for i, n in enumerate(names):
            b = float(bounds[n])
            shown = np.degrees(b) if n in ANGLE_COORDINATES else b
            ax.barh(i + (j - 1) * height, shown, height=height * 0.9, color=color,
                    label=label if i == 0 else None)
            ax.text(shown, i + (j - 1) * height, f" {shown:.3g}", va="center", fontsize=7)
    ax.set_xscale("log")
    ax.set_yticks(range(len(names)),
                  [f"|{n} - {n}*|" + (" (deg)" if n in ANGLE_COORDINATES else "")
                   for n in names])
    ax.set_xlabel("largest offset from the task point q* alone (log scale)")
    ax.legend(fontsize=7, loc="lower right")
    caption = ("Regions of attraction: per coordinate, the largest offset from the task point "
               "q* with the others at q* (angles in degrees, lengths in the spec's unit). ")
    caption += ("The certified sets (red, orange) lie inside the region that converges in "
                "closed-loop simulations (blue); a certified bar longer than the blue one would "
                "mean a wrong certificate" if roa.get("empirical") else
                "No empirical region: simulating the loop needs the inverse map q(s), which "
                "this output does not have")
    return render(fig, caption)


def robust_figure(design_doc: dict):
    """The robust gain region in (K2, K3) at the spec's K1, with the conditions (3.13) drawn
    at both ends of the uncertain interval and the spec's and proposed gains marked."""
    rh = (design_doc or {}).get("routh_hurwitz") or {}
    robust = rh.get("robust")
    if not robust or not rh.get("conditions"):
        return None
    gains = robust.get("gains") or robust.get("proposed") or {}
    names = list(gains)
    if len(names) != 3:
        return None
    k1, k2, k3 = (sp.Symbol(n) for n in names)
    p = sp.Symbol(robust["parameter"])
    a, b = robust["interval"]
    g1, g2, g3 = (float(gains[n]) for n in names)
    # log axes reaching K3 = 2 K1 / kappa_min, where the boundaries K2 = K1/K3 - kappa of the
    # two ends of the interval part (on linear axes at the gains' scale they coincide)
    K2 = np.logspace(np.log10(max(g2, 1e-3)) - 4, np.log10(max(g2, 1e-3)) + 1, 400)
    K3 = np.logspace(np.log10(max(g3, 1e-3)) - 2, np.log10(max(2 * g1 / a, 10 * g3)), 400)
    G2, G3 = np.meshgrid(K2, K3)

    def holds(conds, subs):
        ok = np.ones_like(G2, dtype=bool)
        for c in conds:
            rel = sp.sympify(c, locals={n: sp.Symbol(n) for n in names + [str(p)]})
            f = sp.lambdify((k2, k3), (rel.lhs - rel.rhs).xreplace({k1: g1, **subs}), "numpy")
            ok &= np.broadcast_to(f(G2, G3), G2.shape) > 0
        return ok
    fig, ax = new_figure(height=4.0)
    region = holds(robust.get("gain_region") or [], {})
    ax.contourf(G2, G3, region.astype(float), levels=[0.5, 1.5], colors=["#cfe8cf"])
    for value, style, label in ((a, "-", f"{p} = {a:.4g} (smallest)"),
                                (b, "--", f"{p} = {b:.4g} (largest)")):
        ax.contour(G2, G3, holds(rh["conditions"], {p: value}).astype(float), levels=[0.5],
                   colors="k", linestyles=style)
        ax.plot([], [], "k" + style, label=f"(3.13) boundary at {label}")
    verdict = "certified" if robust.get("certified") else "NOT certified"
    ax.plot([g2], [g3], "r*", ms=12, label=f"spec's gains ({verdict})")
    prop = robust.get("proposed")
    if prop:
        ax.plot([float(prop[names[1]])], [float(prop[names[2]])], "bo", mfc="none", ms=10,
                label="proposed gains")
    ax.plot([], [], "s", color="#cfe8cf",
            label="robust gain region (every value in the interval)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(names[1])
    ax.set_ylabel(names[2])
    ax.set_title(f"{names[0]} = {g1:g}", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    return render(fig, "Routh-Hurwitz robust gain region (3.13) over the uncertain interval, in "
                       "the plane of the last two gains at the spec's first gain")


def closed_loop_figure(reduction, spec, horizon: float | None = None, start=None):
    """Integrate the full system on G under the certified controller u(pi(g)) and plot the
    task phi and the path of the position. ``start``: a twist (default: a fixed offset of
    size set by the parameters' scale); ``horizon``: default 8 / the slowest rate at the
    stable equilibria (from ``reduce``, at most 5000). Returns None where there is no
    certified controller."""
    from scipy.integrate import solve_ivp     # heavy: loaded on first use
    ctrl = reduction.controller
    if ctrl is None or not getattr(ctrl, "certified", False):
        return None
    G = spec.group
    values = {s: sp.Float(v) for s, v in spec.parameter_values().items()}
    _g, symbols = G.symbolic_element("sympy")
    symbols = list(symbols.values())
    coords = list(reduction.base.coordinates)
    drift, inputs = spec.effective_system()
    names = list(inputs)

    def const(column):
        return numeric_function(list(column), [], values)()
    X0 = G.hat(const(drift))
    Xi = [G.hat(const(inputs[n])) for n in names]
    law = numeric_function([ctrl.inputs[n] for n in names], coords, values)
    proj = numeric_function(list(reduction.base.projection), symbols, values)
    phi = numeric_function([spec.task_sympy()], symbols, values)
    n = G.space_dim
    if horizon is None:
        rates = [abs(ev[0]) for e in ctrl.to_json().get("equilibria", [])
                 if e["stability"] == "stable" for ev in e.get("eigenvalues", []) if ev[0] < 0]
        # the slowest stable mode sets the length, capped: the needle's sphere has a mode at
        # 3e-6 per mm beside one at 8 per mm
        horizon = min(8.0 / min(rates), 5000.0) if rates else 20.0
    if start is None:
        scale = max([1.0] + [abs(float(v)) for v in values.values()])
        tdim = G.tangent_dim
        start = np.array([0.6 * (-1) ** i for i in range(tdim)], dtype=float)
        if G.has_translation:
            start[:n] *= 0.4 * scale
    g0 = np.asarray(G.exp(np.asarray(start, dtype=float)), dtype=float)
    shape = g0.shape

    def rhs(_t, y):
        g = y.reshape(shape)
        u = law(*proj(*G.flatten(g)))
        X = X0 + sum(ui * Xk for ui, Xk in zip(u, Xi))
        return (g @ X).ravel()
    t = np.linspace(0, horizon, 600)
    sol = solve_ivp(rhs, (0, horizon), g0.ravel(), t_eval=t, method="LSODA", rtol=1e-9,
                    atol=1e-12)
    if not sol.success:
        return None
    gs = sol.y.T.reshape(-1, *shape)
    phis = np.array([float(phi(*G.flatten(g))[0]) for g in gs])
    fig, (ax, ax2) = new_figure(1, 2, width=8.4, height=3.6)
    ax.semilogy(sol.t, np.maximum(phis, 1e-16))
    ax.set_xlabel("insertion (mm)" if spec.insertion_input else "time")
    ax.set_ylabel("task φ(g)")
    if G.has_translation:
        P = gs[:, :n, n]
        ax2.plot(P[:, 1] if n == 3 else P[:, 0], P[:, 2] if n == 3 else P[:, 1])
        ax2.plot([ax2.lines[0].get_xdata()[0]], [ax2.lines[0].get_ydata()[0]], "go",
                 label="start")
        ax2.set_xlabel("p2" if n == 3 else "p1")
        ax2.set_ylabel("p3" if n == 3 else "p2")
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.legend(fontsize=7)
        ax2.set_title("path of the position" + (" (y-z plane)" if n == 3 else ""), fontsize=9)
    else:
        ax2.axis("off")
    start_txt = ", ".join(f"{v:.3g}" for v in start)
    return render(fig, f"Closed loop on {G.name} with the certified controller u(π(g)) (as "
                       f"thesis Figures 5.1/5.3), integrated on the group from "
                       f"g0 = exp([{start_txt}]): φ falls to {phis[-1]:.2g} from {phis[0]:.3g}")
