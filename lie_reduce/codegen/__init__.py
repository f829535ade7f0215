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

:mod:`lie_reduce.codegen.loader` compiles the result and calls it through ctypes.
"""
from __future__ import annotations

from dataclasses import replace

from lie_reduce.codegen.config import CFLAGS, OBSERVERS, CodegenConfig, CodegenResult
from lie_reduce.codegen.functions import (CasadiController, ControllerFunctions,
                                          controller_functions)

__all__ = ["codegen", "CodegenConfig", "CodegenResult", "ControllerFunctions",
           "controller_functions", "CasadiController", "CFLAGS", "OBSERVERS"]


def codegen(spec, out_dir, config: CodegenConfig | None = None, *, design=None,
            **options) -> CodegenResult:
    """Generate the C controller of ``spec``'s design into ``out_dir``.

    Parameters
    ----------
    spec : TaskSpec, path or YAML text with ``output:`` and ``design:`` (ignored if
        ``design`` is given)
    out_dir : directory to write (created if missing; files of the same names are replaced)
    config : :class:`CodegenConfig`; keyword ``options`` override its fields
        (e.g. ``observer="luenberger"``)
    design : an already computed :class:`~lie_reduce.design.Design` (saves its ~5 s)
    """
    from lie_reduce.codegen.writer import write
    config = replace(config or CodegenConfig(), **options)
    if design is None:
        import lie_reduce
        design = lie_reduce.design(spec)
    functions = controller_functions(design, config.observer, config.name)
    return write(design, functions, out_dir, config)
