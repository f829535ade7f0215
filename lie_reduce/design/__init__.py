"""The ``design`` stage: Chapter 3 of the thesis done by the machine for a reduced system.

reduce -> the reduced (chart) system with the spec's output -> feedback linearisation ->
state feedback and observers (continuous and discretised) -> region of attraction -> (with
``uncertain:``) the robust normal form and its Routh-Hurwitz certificate.

:func:`cached` is the design the simulator, the observers and ``codegen`` share: without the
regions of attraction, memoised for a spec file (:mod:`~lie_reduce.design.cache`).

Layer: above mechanics and reduction (it designs for their reduced systems), below the
algorithm packages. It may import mechanics, reduction, spec, check and the base modules; it
never imports observers, planning, kbvs, codegen, simulation, studies, report or the
``lie_reduce`` facade.

Example
-------
>>> import lie_reduce
>>> d = lie_reduce.design("derivations/needle_planar.yaml", regions=False)  # no ROA: quick
>>> d.linearization.relative_degree, d.linearization.coordinates
(3, (x, sin(beta), kappa*sin(gamma)*cos(beta)))
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.check import as_spec
from lie_reduce.design.cache import per_file
from lie_reduce.design.feedback import FeedbackLinearization, NotLinearizable, feedback_linearize
from lie_reduce.design.observers import (discrete_feedback, discretize, luenberger_lqg,
                                         state_feedback)
from lie_reduce.design.options import DesignOptions, read_options
from lie_reduce.design.roa import (NoTaskPoint, RegionOfAttraction, best_scaled_region,
                                   empirical_bounds, region_of_attraction, task_point)
from lie_reduce.design.robust import RobustForm, robust_normal_form
from lie_reduce.design.routh_hurwitz import robust_analysis
from lie_reduce.errors import SpecError
from lie_reduce.mechanics import reduce_base
from lie_reduce.reduction import BaseReduction
from lie_reduce.reduction.dynamics import NotInBase, express_in_base

__all__ = ["Design", "design", "cached"]


class DesignError(SpecError):
    """The spec cannot be designed for as it stands (no output, several inputs, singular)."""


@dataclass(frozen=True)
class Design:
    """Everything :func:`design` derived for a spec.

    Attributes
    ----------
    reduction : BaseReduction
        The first half of the spec's reduction (``reduce_base(spec)``: B, the reduced
        fields and the chart system); ``reduction.complete()`` is the whole one.
    options : DesignOptions
        The spec's ``design:`` and ``uncertain:`` blocks.
    input_name : str
        The single input's name.
    system : tuple
        (drift, input field) in the state of the linearisation.
    linearization : FeedbackLinearization
        s(q), nu = a + b u, (A, B, C) and the singular set.
    values : dict
        Parameter symbol -> float.
    K : numpy.ndarray
        The continuous state-feedback gain, ``(1, k)``.
    L : numpy.ndarray
        The continuous Luenberger gain, ``(k, 1)``.
    discrete : dict
        ``step``, ``Ad``, ``Bd``, ``Cd``, ``K``, ``L`` of the sampled loop.
    region : RegionOfAttraction or None
        The certified region of 3.3.2 in s (None with ``regions=False``).
    scaled_region : RegionOfAttraction or None
        The same certificate in T s, T chosen to enlarge it.
    empirical : dict or None
        Coordinate -> the largest offset alone that converged in simulations.
    robust : RobustForm or None
        The robust normal form, with ``uncertain:``.
    routh : RobustAnalysis or None
        Its Routh-Hurwitz analysis, with ``uncertain:``.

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
    >>> d.input_name, d.linearization.coordinates, d.K.round(6).tolist(), d.region
    ('w', (y, sin(theta)), [[1.1, 2.1]], None)
    """
    reduction: BaseReduction
    options: DesignOptions
    input_name: str
    system: tuple                   # (drift, input field) in the state of the linearisation
    linearization: FeedbackLinearization
    values: dict                    # parameter symbol -> float
    K: np.ndarray
    L: np.ndarray
    discrete: dict                  # step, Ad, Bd, Cd, K, L
    region: RegionOfAttraction | None   # the thesis's analysis in s (None: not asked for)
    scaled_region: RegionOfAttraction | None   # the same in T s, T chosen to enlarge it
    empirical: dict | None          # coordinate -> largest |q_i| alone that converged in sims
    robust: RobustForm | None
    routh: object | None            # the Routh-Hurwitz analysis (routh_hurwitz.py)

    @property
    def certificate_consistent(self) -> bool | None:
        """The certified bounds lie inside the empirical ones (else the certificate is wrong)."""
        if self.empirical is None or self.region is None:
            return None
        return all(r.bounds[c] <= self.empirical[c] for c in self.empirical
                   for r in (self.region, self.scaled_region))

    def to_json(self) -> dict:
        """The design as ``lie-reduce design --json`` prints it.

        Returns
        -------
        dict
            ``name``, ``feedback_linearization``, ``controller`` (gains, poles, observer, the
            input law, limits, the discretised loop), ``region_of_attraction`` (None without
            regions) and, with ``uncertain:``, ``routh_hurwitz``.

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
        >>> d.to_json()["controller"]["input"]
        '(-1.1*y - 2.1*sin(theta))/cos(theta)'
        """
        fl = self.linearization.to_json(self.input_name)
        out = {"name": self.reduction.spec.name,
               "feedback_linearization": fl,
               "controller": {"K": self.K.tolist(), "L": self.L.ravel().tolist(),
                              "poles": [[float(p.real), float(p.imag)] for p in np.linalg.eigvals(
                                  np.array(self.linearization.A, dtype=float)
                                  - np.array(self.linearization.B, dtype=float) @ self.K)],
                              "observer": self.options.observer,
                              "input": str(self.linearization.input_from_nu(
                                  -sum(float(k) * s for k, s in zip(self.K.ravel(),
                                                                    self.linearization.coordinates)))),
                              "input_limit": self.options.input_limit,
                              "s_limit": self.options.s_limit,
                              "discrete": {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                                           for k, v in self.discrete.items()}},
               "region_of_attraction": None if self.region is None else {
                   **self.region.to_json(), "scaled": self.scaled_region.to_json(),
                   "empirical": self.empirical, "consistent": self.certificate_consistent}}
        if self.routh is not None:
            out["routh_hurwitz"] = self.routh.to_json()
        if self.robust is not None:
            out.setdefault("routh_hurwitz", {})["normal_form"] = self.robust.to_json()
        return out


def _check_ekf_lengths(options, n: int, spec) -> None:
    """The EKF's standard deviations: one per reduced coordinate, then one per estimated
    parameter (those may be left out: defaults)."""
    if options.observer != "ekf":
        return
    p = len(options.ekf_estimate)
    for key in ("ekf_initial_std", "ekf_process_std"):
        value = getattr(options, key)
        if value is not None and len(value) not in (n, n + p):
            want = f"{n}" if not p else f"{n} (or {n + p} with the estimated parameters)"
            raise DesignError(f"has {len(value)} entries; the reduced state has {n} "
                              f"coordinates: give {want}", file=spec.file,
                              field=f"design.{key}")


def _system(red: BaseReduction):
    """The single-input system and output to design for: the chart's if any, else B's."""
    spec = red.spec
    if not spec.output or len(spec.output) != 1:
        raise DesignError("design needs one 'output:' (the measured function of g)",
                          file=spec.file, field="output")
    env = spec.environment()
    output = spec.output[0].to_sympy(env)
    if red.chart is not None:
        chart = red.chart
        inputs = dict(chart.inputs)
        state = tuple(sp.Symbol(c, real=True) for c in chart.reduced_coordinates)
        g = spec.chart.element()
        _g, symbols = spec.group.symbolic_element("sympy")
        entries = spec.group.flatten(g)
        h = sp.simplify(output.xreplace(dict(zip(symbols.values(), entries))))
        if not h.free_symbols <= set(state) | set(spec.parameter_symbols().values()):
            raise DesignError(f"the output {output} depends on chart coordinates outside the "
                              f"reduced ones {chart.reduced_coordinates}", file=spec.file,
                              field="output")
        drift = chart.drift
    else:
        try:
            h = express_in_base(output, red.base, spec.group)
        except NotInBase:
            raise DesignError(f"the output {output} is not a function on G/H: it changes along "
                              f"H, so the reduced system cannot see it", file=spec.file,
                              field="output") from None
        state, drift, inputs = red.base.coordinates, red.reduced.drift, dict(red.reduced.inputs)
    if len(inputs) != 1:
        raise DesignError(f"design handles one input; this system has {', '.join(inputs)}",
                          file=spec.file, field="system.inputs")
    (name, field), = inputs.items()
    return state, drift, name, field, h


def design(spec, regions: bool = True) -> Design:
    """Feedback linearisation, observer-based controller, region of attraction, robustness.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text
        The spec, with ``output:`` (one measured function of g) and a ``design:`` block.
    regions : bool
        Compute the regions of attraction (certified, rescaled, empirical): about 4 s for the
        needle. Code generation and simulation need only the controller and pass False.

    Returns
    -------
    Design
        The linearisation, gains, discretised loop and (with ``regions``) the regions of
        attraction; with ``uncertain:`` the robust form and its Routh-Hurwitz analysis.

    Raises
    ------
    DesignError
        When the spec has no output, several inputs, or an output without relative degree.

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
    >>> d.linearization.relative_degree, d.linearization.singular_set
    (2, (cos(theta),))
    >>> lie_reduce.design("derivations/cart_line.yaml")
    Traceback (most recent call last):
    ...
    lie_reduce.design.DesignError: derivations/cart_line.yaml: output: design needs one ...
    """
    spec = as_spec(spec)
    # the reduction's section, reconstruction and controller are not used here: derived by
    # red.complete() where something asks for them
    red = reduce_base(spec)
    options = read_options(spec)
    state, drift, name, field, h = _system(red)
    try:
        fl = feedback_linearize(state, drift, field, h)
    except NotLinearizable as exc:
        raise DesignError(str(exc), file=spec.file, field="output") from None
    values = spec.parameter_values()
    _check_ekf_lengths(options, len(state), spec)
    if options.demand_limits is not None and len(options.demand_limits) != len(state):
        raise DesignError(f"has {len(options.demand_limits)} entries; give one per linearised "
                          f"state ({len(state)}), null where there is no bound", file=spec.file,
                          field="design.demand_limits")
    A = np.array(fl.A, dtype=float)
    B = np.array(fl.B, dtype=float)
    C = np.array(fl.C, dtype=float)
    k = fl.relative_degree
    if options.lqr is not None:
        Qd, Rw = options.lqr
        gain = state_feedback(A, B, lqr=(np.diag(Qd), np.array([[Rw]])))
    else:
        poles = options.poles or tuple(-float(values.get(sp.Symbol("k", real=True), 1.0))
                                       * (1 + 0.1 * i) for i in range(k))
        if len(poles) != k:
            raise DesignError(f"design.poles has {len(poles)} poles, the linearised system has "
                              f"{k} states", file=spec.file, field="design.poles")
        gain = state_feedback(A, B, poles=poles)
    K = np.atleast_2d(gain.K)
    process = options.process_noise[0] if options.process_noise else 1e-8
    obs = luenberger_lqg(A, C, options.noise, options.step, process)
    L = np.asarray(obs.L).reshape(-1, 1)
    if options.observer_poles:
        L = np.atleast_2d(state_feedback(A.T, C.T, poles=options.observer_poles).K).T
    model = discretize(A, B, C, options.step)
    cl_poles = np.linalg.eigvals(A - B @ K)
    Kd = discrete_feedback(model.Ad, model.Bd, poles_continuous=cl_poles, step=options.step)
    discrete = {"step": options.step, "Ad": np.asarray(model.Ad), "Bd": np.asarray(model.Bd),
                "Cd": np.asarray(model.Cd), "K": np.atleast_2d(Kd.K),
                "L": np.asarray(obs.Ld).reshape(-1, 1)}
    region = scaled = empirical = None
    if regions:
        try:
            center = task_point(fl, values)     # where the loop rests; every region is about it
        except NoTaskPoint as exc:
            raise DesignError(str(exc), file=spec.file, field="output") from None
        region = region_of_attraction(fl, K, L, values, center=center)
        slowest = min(abs(np.linalg.eigvals(A - B @ K).real))
        if fl.inverse is not None:
            empirical = empirical_bounds(fl, (drift, field), K, L, values, horizon=25 / slowest,
                                         center=center)
        scaled = best_scaled_region(fl, K, L, values, slowest, empirical, center=center)
    robust, routh = None, None
    if options.uncertain is not None:
        robust, routh = _robust(spec, options, state, drift, field, h)
    return Design(red, options, name, (tuple(drift), tuple(field)), fl, values, K, L, discrete,
                  region, scaled, empirical, robust, routh)


def cached(spec) -> Design:
    """``design(spec, regions=False)``: the controller without the regions of attraction,
    what the simulator, the observers and ``codegen`` need; memoised for a spec file by its
    resolved path and modification time (:func:`~lie_reduce.design.cache.per_file`), so the
    studies and code generation of one process design it once. A :class:`Design` is returned
    as it is; a TaskSpec or YAML text is designed on every call.

    Parameters
    ----------
    spec : path, TaskSpec, YAML text or Design
        The spec to design (memoised only when it is a path to a file).

    Returns
    -------
    Design

    Examples
    --------
    >>> d = cached("derivations/needle_planar.yaml")
    >>> cached("derivations/needle_planar.yaml") is d, cached(d) is d
    (True, True)
    """
    if isinstance(spec, Design):
        return spec
    return per_file(spec, "design", lambda: design(spec, regions=False))


def _robust(spec, options, state, drift, field, h):
    name, low, high = options.uncertain
    p = sp.Symbol(name, real=True)
    try:
        form = robust_normal_form(state, drift, field, h, p)
    except NotLinearizable as exc:
        raise DesignError(f"no robust normal form in {name}: {exc}", file=spec.file,
                          field="uncertain") from None
    if options.gains is not None and len(options.gains) != len(form.gains):
        raise DesignError(f"design.gains has {len(options.gains)} entries, the robust "
                          f"coordinates have {len(form.gains)}", file=spec.file,
                          field="design.gains")
    return form, robust_analysis(form, (low, high), options.gains)
