"""Text and LaTeX renderings of a :class:`~lie_reduce.reduction.Reduction` (JSON is its own)."""
from __future__ import annotations

import sympy as sp


def _vec(items, fmt=str) -> str:
    return "(" + ", ".join(fmt(x) for x in items) + ")"


def to_text(red) -> str:
    """A readable account of the derivation, section by section."""
    spec, H, B = red.spec, red.subgroup, red.base
    out = [f"{spec.name}: {spec.group.name}, task phi = {spec.task_sympy()}", ""]
    out.append(f"subgroup H  dim {H.dim} (proven {H.verified}ally): {H.description}")
    if H.finite_error is not None:
        out.append(f"  finite check: |phi(exp(eta) g) - phi(g)| <= {H.finite_error:.1e} "
                   f"(relative, 20 random g and eta)")
    for b in H.basis:
        out.append(f"  basis twist {list(b)}")
    out.append(f"base B = G/H  dim {B.dim}, {B.source} projection")
    out.append(f"  r = pi(g) = {_vec(B.projection)}")
    for c in B.constraints:
        out.append(f"  constraint {c} = 0")
    if red.section:
        s = red.section
        where = "global" if s.is_global else "local, excludes " + ", ".join(
            f"{e} = 0" for e in s.singular)
        out.append(f"  section s(r) = {s.element.tolist()}  ({where}; "
                   f"pi(s(r)) = r {'proven' if s.verified else 'NOT verified'})")
    out.append("reduced system  dr/dt = f0(r) + sum_i f_i(r) u_i  (each field proven = T pi . g xi)")
    out.append(f"  f0 = {_vec(red.reduced.drift)}")
    for name, f in red.reduced.inputs.items():
        out.append(f"  f_{name} = {_vec(f)}")
    if red.reconstruction:
        rec = red.reconstruction
        out.append("reconstruction  h^-1 dh/dt = sum_l c_l eta_l over the basis of H (5.4)")
        out.append(f"  c(drift) = {_vec(rec.drift)}")
        for name, c in rec.inputs.items():
            out.append(f"  c({name}) = {_vec(c)}")
    out.append(f"reduced task  phi_B = {red.task_reduced}")
    c = red.controller
    if c:
        for name, u in c.inputs.items():
            out.append(f"controller  {name} = {u}")
        out.append(f"  dV/dt = {c.lyapunov_rate}" + ("  <= 0, proven on B" if c.certified else ""))
        inv = c.invariant_set
        out.append(f"  invariant set  dim {inv.dimension}: "
                   + (", ".join(f"{e} = 0" for e in inv.equations) or "all of B"))
        for e in c.equilibria:
            out.append(f"  equilibrium {_vec(e.point, lambda x: f'{x:.6g}')}: {e.stability}")
        out.append(f"  LaSalle: {c.argument}")
    if red.chart:
        ch = red.chart
        out.append(f"chart {red.spec.chart.name}  reduced coordinates "
                   f"{', '.join(ch.reduced_coordinates)}")
        out.append(f"  drift = {_vec(ch.drift)}")
        for name, f in ch.inputs.items():
            out.append(f"  f_{name} = {_vec(f)}")
        out.append(f"  singular where {' or '.join(f'{e} = 0' for e in ch.singular_set)}")
    if getattr(red, "shape", None) is not None:      # a mechanical system (5.5)
        out.extend(red.shape.text_lines())
    for note in red.notes:
        out.append(f"note: {note}")
    return "\n".join(out)


def to_latex(red) -> str:
    """The same derivation as a LaTeX fragment (an ``align*`` per section)."""
    L = sp.latex
    spec, H, B = red.spec, red.subgroup, red.base
    r = sp.Matrix(B.coordinates)
    lines = [f"% lie-reduce reduce {spec.name}",
             r"\begin{align*}",
             rf"\varphi(R, p) &= {L(spec.task_sympy())} \\",
             rf"\mathfrak{{h}} &= \operatorname{{span}}\{{{', '.join(L(sp.Matrix(b).T) for b in H.basis)}\}}"
             rf"\quad (\dim H = {H.dim}) \\",
             rf"{L(r)} &= \pi(g) = {L(sp.Matrix(B.projection))} \\"]
    for c in B.constraints:
        lines.append(rf"0 &= {L(c)} \\")
    if red.section:
        lines.append(rf"s(r) &= {L(sp.Matrix(red.section.element))} \\")
    rhs = L(sp.Matrix(red.reduced.drift)) + "".join(
        f" + {L(sp.Matrix(f))} {L(sp.Symbol(n))}" for n, f in red.reduced.inputs.items())
    lines.append(rf"\dot r &= {rhs} \\")
    lines.append(rf"\varphi_B(r) &= {L(red.task_reduced)} \\")
    if red.controller:
        for name, u in red.controller.inputs.items():
            lines.append(rf"{L(sp.Symbol(name))} &= {L(u)} \\")
        lines.append(rf"\dot V &= {L(red.controller.lyapunov_rate)}")
    lines.append(r"\end{align*}")
    return "\n".join(lines)
