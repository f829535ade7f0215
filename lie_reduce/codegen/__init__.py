"""The ``codegen`` stage: a design's discrete controller as C99 with a small, stable API.

``codegen(spec, out_dir)`` writes ``<name>.h`` / ``<name>.c`` (the API, documented in the
header), CasADi's generated ``<name>_casadi.c`` / ``.h`` (the numerics: one whole controller
step), a ``Makefile`` (static and shared library) and ``<name>_step.casadi`` /
``<name>_init.casadi`` (``Function.save``) for CasADi users in other languages::

    #define NEEDLE_PLANAR_N_MEAS 1
    #define NEEDLE_PLANAR_N_STATE 10     /* ekf: q_hat, upper triangle of P, held u */
    #define NEEDLE_PLANAR_N_INPUT 1
    void needle_planar_init(double state[...], const double meas0[...]);
    int  needle_planar_step(double state[...], const double meas[...], double input[...]);

A spec with ``output:``, ``design:`` and an ``observer:`` block gets the coupled pose
observer with the planar controller (:mod:`lie_reduce.codegen.observer`, measurement the tip
position, plus ``<name>_estimate(state, pose)``); with ``output:`` and ``design:`` only, that
design's observer-based controller; any
other spec gets the certified static feedback of :func:`lie_reduce.reduce`
(:mod:`lie_reduce.codegen.pose`: measurement the full pose, R row-major then p, input the
spec's inputs, ``N_STATE`` 1 unused double); a spec with neither raises
:class:`~lie_reduce.codegen.pose.CodegenError` (a :class:`~lie_reduce.errors.SpecError`).

:mod:`lie_reduce.codegen.loader` compiles the result and calls it through ctypes.

Layer: above the algorithm packages (it generates their controllers: the coupled observer
and bevel flip of observers, design's controller, the mechanical torque law through
:mod:`~lie_reduce.codegen.torque`), below simulation. It may import the algorithm packages
(observers, planning, kbvs), design, mechanics, reduction, spec, check and the base modules;
it never imports simulation, studies, report or the ``lie_reduce`` facade.
"""
from __future__ import annotations

from dataclasses import replace

from lie_reduce.check import as_spec
from lie_reduce.codegen.config import CFLAGS, OBSERVERS, CodegenConfig, CodegenResult
from lie_reduce.codegen.functions import (CasadiController, ControllerFunctions,
                                          controller_functions)
from lie_reduce.codegen.observer import codegen_observer
from lie_reduce.codegen.pose import CodegenError, PoseFunctions, pose_docs, pose_functions
from lie_reduce.codegen.templates import HEADER_POSE, SOURCE_POSE
from lie_reduce.codegen.torque import TEMPLATES, torque_docs, torque_functions
from lie_reduce.codegen.writer import write
from lie_reduce.design import design as derive_design
from lie_reduce.mechanics import reduce

__all__ = ["codegen", "CodegenConfig", "CodegenResult", "ControllerFunctions",
           "controller_functions", "CasadiController", "CFLAGS", "OBSERVERS",
           "CodegenError", "PoseFunctions", "pose_functions", "has_design"]


def has_design(spec) -> bool:
    """True for a spec that takes the design path (``output:`` and a ``design:`` block).

    Parameters
    ----------
    spec : TaskSpec
        A loaded spec.

    Returns
    -------
    bool
        True when :func:`codegen` generates the design's observer-based controller, False
        when it generates reduce's certified controller.

    Examples
    --------
    >>> from lie_reduce import load_spec
    >>> has_design(load_spec("derivations/needle_planar.yaml"))
    True
    >>> has_design(load_spec("derivations/cart_line.yaml"))
    False
    """
    return bool(spec.output) and "design" in spec.blocks


def codegen(spec, out_dir, config: CodegenConfig | None = None, *, design=None,
            reduction=None, **options) -> CodegenResult:
    """Generate the C controller of ``spec`` (its design, else reduce's) into ``out_dir``.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text
        Ignored if ``design`` or ``reduction`` is given. With ``output:`` and ``design:``:
        the design's observer-based controller; otherwise the certified controller of
        ``reduce`` (CodegenError if there is none).
    out_dir : str or pathlib.Path
        The folder to write (created if missing; files of the same names are replaced).
    config : CodegenConfig, optional
        What to generate; the keyword ``options`` override its fields.
    design : Design, optional
        An already computed :class:`~lie_reduce.design.Design` (saves its ~5 s).
    reduction : Reduction, optional
        An already computed :class:`~lie_reduce.reduction.Reduction` of a spec without a
        design (the reduce path).
    **options
        Fields of :class:`CodegenConfig` (e.g. ``observer="luenberger"``).

    Returns
    -------
    CodegenResult
        The files written (C header and source, CasADi's C, Makefile, ``.casadi``) and the
        sizes of the C API.

    Raises
    ------
    CodegenError
        When the spec has neither a design nor a certified reduce controller.

    Examples
    --------
    >>> import tempfile
    >>> result = codegen("derivations/cart_line.yaml", tempfile.mkdtemp())
    >>> result.name, result.observer, sorted(result.files)
    ('cart_line', 'none', ['casadi_header', 'casadi_init', 'casadi_source', 'casadi_step',
     'header', 'makefile', 'source'])
    """
    config = replace(config or CodegenConfig(), **options)
    if design is None:
        if reduction is None:
            spec = as_spec(spec)
            if not has_design(spec):
                reduction = reduce(spec)
            elif "observer" in spec.blocks:
                return codegen_observer(spec, out_dir, config)
        if reduction is not None:
            return _codegen_reduce(reduction, out_dir, config)
        design = derive_design(spec, regions=False)
    functions = controller_functions(design, config.observer, config.name)
    return write(design, functions, out_dir, config)


def _codegen_reduce(reduction, out_dir, config: CodegenConfig) -> CodegenResult:
    if config.observer is not None:
        raise CodegenError(f"observer {config.observer!r} applies to a design only: this spec "
                           f"has no 'output:' with 'design:', its controller is reduce's static "
                           f"feedback of the full pose; drop the observer option",
                           file=reduction.spec.file, field="design")
    if reduction.shape is not None:       # a mechanical system: the backstepping torques
        functions = torque_functions(reduction, config.name)
        return write(None, functions, out_dir, config, docs=torque_docs(functions, config),
                     templates=TEMPLATES)
    functions = pose_functions(reduction, config.name)
    return write(None, functions, out_dir, config, docs=pose_docs(functions, config),
                 templates=(HEADER_POSE, SOURCE_POSE))
