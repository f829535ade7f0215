"""A readable account of a :class:`~lie_reduce.design.Design`."""
from __future__ import annotations

import numpy as np


def _fmt(values) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in np.ravel(values)) + "]"


def design_text(d) -> str:
    """The design for people, as ``lie-reduce design`` prints it.

    Parameters
    ----------
    d : Design
        From :func:`lie_reduce.design`.

    Returns
    -------
    str
        The linearisation, the controller and observer gains, the discretised loop, and the
        regions of attraction and robust analysis where the design has them.

    Examples
    --------
    >>> import lie_reduce
    >>> spec = '''
    ... name: cart_y
    ... group: SE2
    ... parameters: {k: 1}
    ... system:
    ...   drift: [1, 0, 0]
    ...   inputs: {w: [0, 0, 1]}
    ... task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
    ... chart: planar
    ... output: p[1]
    ... design: {step: 0.1}
    ... '''
    >>> d = lie_reduce.design(spec, regions=False)
    >>> print(design_text(d))
    cart_y: design for output y = y in (y, theta)
    <BLANKLINE>
    feedback linearisation  relative degree 2
      s  = (y, sin(theta))
      nu = 0 + (cos(theta)) w
      singular where cos(theta) = 0
      inverse q(s) = (s1, asin(s2))
      (A, B, C) chain of integrators; controllable True, observable True
    controller  nu = -K s, K = [1.1, 2.1]; observer ekf, Luenberger L = [0.033102, 0.000547723]
      discretised for step 0.1: Kd = [0.991269, 1.94372], Ld = [0.0033102, 5.46817e-05]
    """
    fl, opt, roa = d.linearization, d.options, d.region
    a, b = fl.nu_terms
    out = [f"{d.reduction.spec.name}: design for output y = {fl.output} in "
           f"({', '.join(map(str, fl.state))})", ""]
    out.append(f"feedback linearisation  relative degree {fl.relative_degree}")
    out.append(f"  s  = ({', '.join(map(str, fl.coordinates))})")
    out.append(f"  nu = {a} + ({b}) {d.input_name}")
    out.append(f"  singular where {' or '.join(f'{e} = 0' for e in fl.singular_set)}")
    if fl.inverse:
        out.append(f"  inverse q(s) = ({', '.join(map(str, fl.inverse))})")
    out.append(f"  (A, B, C) chain of integrators; controllable {fl.controllable}, "
               f"observable {fl.observable}")
    if fl.zero_dynamics:
        out.append(f"  zero dynamics on s = 0: {fl.zero_dynamics[1]}")
    out.append(f"controller  nu = -K s, K = {_fmt(d.K)}; observer {opt.observer}, "
               f"Luenberger L = {_fmt(d.L)}")
    out.append(f"  discretised for step {opt.step}: Kd = {_fmt(d.discrete['K'])}, "
               f"Ld = {_fmt(d.discrete['L'])}")
    if roa is None:
        return "\n".join(out)
    out.append(f"region of attraction (3.3.2)  d = {roa.d:.6g} (bound {roa.d_bound:.6g} from the "
               f"singular set), c = {roa.c:.4g}, a = {roa.a:g}, b = {roa.b:.4g}")
    center = roa.center or {}
    if any(v != 0 for v in center.values()):
        out.append("  about the task point q* = ("
                   + ", ".join(f"{k} = {v:.6g}" for k, v in center.items())
                   + "): each bound is |q_i - q*_i|, the others at q*")
    out.append("  certified alone: " + ", ".join(f"|{k}| <= {v:.4g}" for k, v in roa.bounds.items()))
    sc = d.scaled_region
    out.append(f"  in T s, T = diag({', '.join(f'{t:.4g}' for t in sc.scale)}): d = {sc.d:.4g}, "
               f"c = {sc.c:.4g}; certified alone: "
               + ", ".join(f"|{k}| <= {v:.4g}" for k, v in sc.bounds.items()))
    if d.empirical is not None:
        out.append("  converged in simulation alone: "
                   + ", ".join(f"|{k}| <= {v:.4g}" for k, v in d.empirical.items())
                   + ("  (certificate inside: consistent)" if d.certificate_consistent
                      else "  (CERTIFIED SET EXCEEDS WHAT CONVERGES: the certificate is wrong)"))
    if d.routh is not None:
        out.append(d.routh.text())
    return "\n".join(out)
