"""lie_reduce: task-induced reduction and controller design for systems on Lie groups.

The pipeline is a chain of plain stages, each a function of the one before:
``load_spec -> check -> reduce -> design``, then ``codegen -> simulate -> report``.

>>> import lie_reduce
>>> spec = lie_reduce.load_spec("derivations/cart_circle.yaml")
>>> lie_reduce.check(spec).group
'SE2'
"""
from lie_reduce._version import __version__
from lie_reduce.check import CheckSummary, check
from lie_reduce.errors import GroupError, LieReduceError, SpecError
from lie_reduce.design import Design, design
from lie_reduce.reduction import Reduction, reduce
from lie_reduce.report import ReportResult, report
from lie_reduce.spec import TaskSpec, load_spec, parse_spec

__all__ = ["__version__", "CheckSummary", "Design", "GroupError", "LieReduceError",
           "Reduction", "ReportResult", "SpecError", "TaskSpec", "check", "design", "load_spec",
           "parse_spec", "reduce", "report"]
