"""lie_reduce: task-induced reduction and controller design for systems on Lie groups.

The pipeline is a chain of plain stages, each a function of the one before:
``load_spec -> check -> reduce -> design``, then ``codegen -> simulate -> report``;
``servo`` runs the visual-servoing experiments of Part II, ``plan`` the needle's bevel-flip
planner in its plane (4.5).

The facade is the top of the layers (README.md, Layout; the contract in pyproject.toml): it
names the public function of each stage, each imported from the module that owns it, and no
module of the package imports it (only the command line, :mod:`lie_reduce.__main__`, calls
the stages through it).

>>> import lie_reduce
>>> spec = lie_reduce.load_spec("derivations/cart_circle.yaml")
>>> lie_reduce.check(spec).group
'SE2'
"""
from lie_reduce._version import __version__
from lie_reduce.check import CheckSummary, check
from lie_reduce.errors import GroupError, LieReduceError, SpecError
from lie_reduce.design import Design, design
from lie_reduce.mechanics import reduce     # every spec: a mechanical one is derived first
from lie_reduce.reduction import Reduction
from lie_reduce.report import ReportResult, report
from lie_reduce.spec import TaskSpec, load_spec, parse_spec

__all__ = ["__version__", "CheckSummary", "Design", "GroupError", "LieReduceError",
           "Reduction", "ReportResult", "SpecError", "TaskSpec", "check", "design", "load_spec",
           "parse_spec", "plan", "reduce", "report", "servo"]


def __getattr__(name: str):
    # servo pulls in the imaging stack (scipy, scikit-image): loaded on first use only, so
    # ``import lie_reduce`` stays quick for the other stages
    if name == "servo":
        from lie_reduce.studies.servo import servo
        return servo
    if name == "plan":     # the planner of 4.5, lie_reduce.planning.plan_spec (heavy: matplotlib)
        from lie_reduce.planning.api import plan_spec
        return plan_spec
    raise AttributeError(f"module 'lie_reduce' has no attribute {name!r}")
