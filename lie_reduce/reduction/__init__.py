"""The ``reduce`` stage: Proposition 5.2.1 of the thesis done by the machine, for any task.

spec -> subgroup H -> base space B = G/H (projection, constraints, section) -> reduced fields
and reconstruction -> reduced task and certified Lyapunov controller (-> chart system).
Each step is a plain function in its own module; :func:`reduce` chains them and returns one
immutable :class:`Reduction`. A spec with ``mechanics:`` is reduced one layer up, by
:func:`lie_reduce.mechanics.reduce` (what :func:`lie_reduce.reduce` is), which derives its
kinematics and reduces them here.

Layer: above spec and check, below mechanics. It may import spec, check and the base
modules; it never imports mechanics, design or anything above them, nor the ``lie_reduce``
facade.

Example
-------
>>> import lie_reduce
>>> red = lie_reduce.reduce("derivations/cart_line.yaml")
>>> red.subgroup.description
'translations along the world x axis'
>>> red.controller.inputs["w"]
k*r2 - r3
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import sympy as sp

from lie_reduce.check import as_spec
from lie_reduce.errors import SpecError
from lie_reduce.reduction.base_space import BaseSpace, base_from_frame, base_space
from lie_reduce.reduction.chart import ChartReduction, reduce_chart
from lie_reduce.reduction.controller import Controller, NoController, design_controller
from lie_reduce.reduction.linearizing import linearizing_controller
from lie_reduce.reduction.dynamics import (NotInBase, ReducedSystem, express_in_base,
                                           reduce_fields)
from lie_reduce.reduction.moving_frame import is_algebraic, moving_frame
from lie_reduce.reduction.parameters import (parameter_atoms, simplify_coefficients,
                                             simplify_parameters)
from lie_reduce.reduction.restrict import on_section, section_values
from lie_reduce.reduction.section import (Reconstruction, Section, build_section,
                                          frame_section, reconstruction)
from lie_reduce.reduction.subgroup import Subgroup, finite_invariance_error, task_subgroup
from lie_reduce.spec import TaskSpec

__all__ = ["BaseReduction", "Reduction", "reduce", "reduce_base"]

@dataclass(frozen=True)
class Reduction:
    """Everything ``reduce`` derived from a spec; every part proven where it says so."""

    spec: TaskSpec
    subgroup: Subgroup
    base: BaseSpace
    section: Section | None
    reduced: ReducedSystem
    reconstruction: Reconstruction | None
    task_reduced: sp.Expr
    controller: Controller | None
    chart: ChartReduction | None
    notes: tuple
    shape: object = None      # a mechanics.ShapeReduction for specs with 'mechanics:' (5.5)

    def to_json(self) -> dict:
        """The ``reduce --json`` document (expressions as sympy-parsable strings)."""
        base = self.base.to_json()
        base["section"] = self.section.to_json() if self.section else None
        out = {"name": self.spec.name, "group": self.spec.group.name,
               "subgroup": self.subgroup.to_json(), "base": base,
               "reduced": self.reduced.to_json(),
               "reconstruction": ({"basis": self.subgroup.to_json()["basis"],
                                   **self.reconstruction.to_json()}
                                  if self.reconstruction else None),
               "task_reduced": str(self.task_reduced),
               "controller": self.controller.to_json() if self.controller else None,
               "notes": list(self.notes)}
        if self.chart is not None:
            out["chart"] = self.chart.to_json()
        if self.shape is not None:
            out["shape"] = self.shape.to_json()
        return out



@dataclass(frozen=True)
class BaseReduction:
    """The first half of a reduction: the spec, B, the reduced fields and the chart system,
    which is all ``design`` uses; :meth:`complete` derives the rest.

    Attributes
    ----------
    spec : TaskSpec
        The spec reduced.
    base : BaseSpace
        B = G/H: projection, coordinates, constraints.
    reduced : ReducedSystem
        The reduced fields on B.
    chart : ChartReduction or None
        The chart system, for a spec with ``chart:``.
    completion : callable
        ``completion()`` is the whole :class:`Reduction`: the subgroup's finite check, the
        section, reconstruction, reduced task, controller and notes, about half of the planar
        needle's reduction (derived anew at every call).

    Examples
    --------
    >>> first = reduce_base("derivations/cart_line.yaml")
    >>> first.base.coordinates, first.complete().controller.inputs["w"]
    ((r1, r2, r3), k*r2 - r3)
    """

    spec: TaskSpec
    base: BaseSpace
    reduced: ReducedSystem
    chart: ChartReduction | None
    completion: Callable[[], Reduction] = field(repr=False, compare=False)

    def complete(self) -> Reduction:
        """The whole reduction (what :func:`reduce` returns).

        Returns
        -------
        Reduction

        Examples
        --------
        >>> reduce_base("derivations/cart_line.yaml").complete().subgroup.dim
        1
        """
        return self.completion()


def reduce(spec) -> Reduction:
    """Derive the task-induced reduction of a spec and a certified controller on B.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text
        A kinematic spec (one with ``mechanics:`` is reduced by
        :func:`lie_reduce.mechanics.reduce`).

    Returns
    -------
    Reduction

    Raises
    ------
    SpecError
        For a constant task, a projection from the spec that is not H-invariant or has the
        wrong rank, a chart whose coordinates do not reduce.

    Examples
    --------
    >>> reduce("derivations/cart_line.yaml").base.projection
    (R11, R12, p2)
    """
    return reduce_base(spec).complete()


def reduce_base(spec) -> BaseReduction:
    """The first half of :func:`reduce`: H, B, the reduced fields and the chart system.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text
        A kinematic spec.

    Returns
    -------
    BaseReduction
        Its :meth:`~BaseReduction.complete` gives the whole :class:`Reduction`.

    Raises
    ------
    SpecError
        As :func:`reduce`, for what this half derives.

    Examples
    --------
    >>> reduce_base("derivations/cart_line.yaml").reduced.inputs["w"]
    (r2, -r1, 0)
    """
    spec = as_spec(spec)
    if "mechanics" in spec.blocks and not spec.inputs:
        # a mechanical system's kinematics are derived from its Lagrangian one layer up, by
        # lie_reduce.mechanics.reduce (what lie_reduce.reduce is), which then reduces them here
        raise SpecError("a spec with 'mechanics:' has no inputs until its kinematics are "
                        "derived: reduce it with lie_reduce.reduce (lie_reduce.mechanics)",
                        file=spec.file, field="mechanics")
    return _reduce_task(spec)


def _reduce_task(spec: TaskSpec) -> BaseReduction:
    """The task reduction of a kinematic spec (the body of :func:`reduce_base`)."""
    group = spec.group
    params = tuple(spec.parameter_symbols().values())
    phi = spec.task_sympy()
    H = task_subgroup(phi, group)
    if H.dim == group.tangent_dim:
        raise SpecError(f"the task is constant: every element of {group.name} leaves it "
                        f"unchanged, so there is nothing to control; make phi depend on R or p",
                        file=spec.file, field="task")
    try:
        B, section, base_notes, normal = _base_and_section(spec, group, H, params)
    except SpecError as exc:
        raise exc.located(file=spec.file) from None
    drift, inputs = spec.effective_system()
    # a frame moved by g0 computes on its normal form: the fields and the reconstruction are
    # the same there (left-invariant fields commute with left translations)
    B_work, section_work, H_work, shift = normal or (B, section, H, None)
    reduced = reduce_fields(B_work, group, drift, inputs,
                            section_work if B.source == "moving frame" else None)

    def complete() -> Reduction:
        """H with its finite check, reconstruction, phi_B, controller, notes: what design
        does not use."""
        checked = replace(H, finite_error=finite_invariance_error(phi, group, H,
                                                                  spec.parameter_values()))
        late_notes = list(base_notes)
        if checked.finite_error > 1e-8:
            late_notes.append(f"warning: the finite check phi(exp(eta) g) = phi(g) fails by "
                              f"{checked.finite_error:.2e}; the algebra is invariant only "
                              f"infinitesimally")
        if H.dim == 0:
            late_notes.append(f"H is trivial: the task breaks every symmetry of {group.name}, "
                              f"so there is no reduction; B is {group.name} itself in the "
                              f"coordinates below")
        if section is None:
            late_notes.append("no closed-form section was found for these invariants; the "
                              "reduced system and controller do not need one, the "
                              "reconstruction does")
        rec = (reconstruction(group, H_work, B_work, section_work, reduced, drift, inputs)
               if section else None)
        phi_B = _reduced_task(moved_by(phi, group, shift), B_work, group, section_work)
        gain, values = spec.gain_and_values()
        controller = _controller(spec, B_work, reduced, phi_B, gain, values, group,
                                 section_work, late_notes, shift)
        if controller is not None:
            late_notes.extend(controller.notes)
        return Reduction(spec, checked, B, section, reduced, rec, phi_B, controller, chart,
                         tuple(late_notes))

    chart = None
    if spec.chart is not None:
        try:
            chart = reduce_chart(group, spec.chart, drift, inputs, B.projection, params)
        except SpecError as exc:
            raise exc.located(file=spec.file, field="chart") from None
    return BaseReduction(spec, B, reduced, chart, complete)


def _base_and_section(spec: TaskSpec, group, H, params) -> tuple:
    """B, its section (or None) and notes on how they were found.

    Polynomial invariants where H is algebraic and they are found with a proven section (the
    thesis's forms); otherwise, and always for a screw, the moving frame, whose cross-section
    is the section.
    """
    if spec.projection:
        env = spec.environment()
        B = base_space(group, H, params, [e.to_sympy(env) for e in spec.projection])
        section = build_section(group, H, B)
        return _with_validity(B, section), section, (), None
    # the polynomial search is cheap on rational twists; with the parameters' functions in
    # them (an axis (0, sin a, cos a)) its exact sampling is slow and the frame is not
    cheap = not any(parameter_atoms(sp.Matrix(b), ()) for b in H.basis)
    if cheap and is_algebraic(group, H.basis):
        try:
            B = base_space(group, H, params)
        except SpecError:
            B = None            # no polynomial invariants of low degree: the frame has them
        if B is not None:
            section = build_section(group, H, B)
            if section is not None and section.verified:
                return _with_validity(B, section), section, (), None
    frame = moving_frame(group, H.basis)
    B = base_from_frame(group, H, frame)
    notes = () if H.dim == 0 else (
        f"pi by a moving frame: g is normalised by H onto the cross-section "
        f"{{{frame.cross_section}}}, and r is read off the normalised element"
        + ("" if frame.algebraic else "; H is not algebraic (a screw), so no polynomial "
           "separates its orbits and r carries sines and cosines of the normalising angle"),)
    if frame.normal is None:
        return B, frame_section(group, B, frame), notes, None
    # equivariance: pi(g0 s0(r)) = pi0(s0(r)) = r, so the moved section is proven with the
    # normal one (g0 is a fixed element of G)
    B0 = base_from_frame(group, H, frame.normal)
    section0 = frame_section(group, B0, frame.normal)
    Ad = sp.Matrix(group.adjoint(sp.Matrix(group.inverse(frame.shift))))
    basis0 = tuple(sp.ImmutableMatrix((Ad * b).applyfunc(simplify_parameters))
                   for b in H.basis)
    section = Section(frame.section, frame.singular, section0.verified)
    return B, section, notes, (B0, section0, replace(H, basis=basis0), frame.shift)


def moved_by(F, group, shift):
    """F(g0 g), its coefficients simplified in the parameters (F itself when g0 is None)."""
    if shift is None:
        return F
    g, symbols = group.symbolic_element("sympy")
    moved = sp.Matrix(shift) * sp.Matrix(g)
    return simplify_coefficients(F.xreplace(section_values(moved, group)),
                                 list(symbols.values()))


def _with_validity(B: BaseSpace, section: Section | None) -> BaseSpace:
    """B with the section's excluded set written on G (r = pi(g))."""
    if section is None or not section.singular:
        return B
    on_G = dict(zip(B.coordinates, B.projection))
    return replace(B, validity=tuple(sp.expand(e.xreplace(on_G)) for e in section.singular))


def _in_base(F, B: BaseSpace, group, section: Section | None):
    """An H-invariant function of g written on B: fitted and proven where pi is polynomial
    (the lowest-degree form), else F(s(r))."""
    if B.degree > 0:
        try:
            return express_in_base(F, B, group)
        except NotInBase:
            if section is None:
                raise
    return B.simplify(on_section(F, section.element, group))


def _controller(spec, B, reduced, phi_B, gain, values, group, section, notes, shift=None):
    """Damping on phi_B where it applies; else feedback linearisation of the output."""
    try:
        return design_controller(B, reduced, phi_B, gain, values)
    except NoController as exc:
        reason = str(exc)
    if spec.output and len(spec.output) == 1:
        try:
            output = _in_base(moved_by(spec.output[0].to_sympy(spec.environment()), group,
                                       shift), B, group, section)
            controller = linearizing_controller(B, reduced, output, gain, values)
        except NotInBase:
            notes.append(f"no controller: {reason}; the output is not a function on B")
            return None
        except NoController as exc:
            notes.append(f"no controller: {reason}; and {exc}")
            return None
        notes.append(f"damping on phi_B does not apply ({reason}); the controller linearises "
                     f"the output instead")
        return controller
    notes.append(f"no controller: {reason}; to get one, name an 'output:' whose relative "
                 f"degree on B is dim B (it is then linearised), or add to the task a term "
                 f"the inputs change directly (as the heading term of thesis (5.9))")
    return None


def _reduced_task(phi, B: BaseSpace, group, section: Section | None):
    """phi_B with phi = phi_B(pi(g)): fitted and proven, or phi(s(r)) from the section."""
    try:
        return _in_base(phi, B, group, section)
    except NotInBase:
        raise SpecError("the task is not a polynomial in the base coordinates and no "
                        "section was found to restrict it; give 'projection:'",
                        field="task") from None
