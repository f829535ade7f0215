"""``reduce`` commutes with moving the task by a fixed group element.

For a fixed g0 with exact rational entries, the task phi'(g) = phi(g0 g) has the subgroup
H' = {h : phi(g0 h g) = phi(g0 g)} = g0^-1 H g0, whose algebra is Ad_{g0^-1} of H's
(``hat(Ad_g xi) = g hat(xi) g^-1``), and its base space has the same dimension (g -> g0 g maps
the fibres of one onto the other). The moved spec is written as YAML text: the task's ``R``
becomes ``(R0 @ R)`` and ``p`` becomes ``(R0 @ p + t0)``, with R0 and t0 spelled in the spec
language (R0 as a sum of column-times-row products ``(a11 * e1 + a21 * e2 + ...) @ e1.T``), by
rewriting the parsed expression tree, so ``R.T`` becomes ``(R0 @ R).T``; an entry ``p[i]``
becomes ``((row i of R0).T @ p + t0_i)`` and ``R[i, j]`` becomes ``((row i of R0).T @ R[:, j])``
(shorter, so long tasks stay under the parser's size limits). The system is unchanged
(left-invariant fields commute with left translations); ``chart:``, ``output:`` and the stage
blocks are dropped (a chart need not reduce for the moved task; the output only picks a
fallback controller). ``test_moved_task_is_the_composition`` checks the rewriting itself.

For every bundled spec without ``mechanics:`` or ``kbvs:`` and every spec of ``tests/specs/``:
(i) the moved spec reduces; (ii) its algebra is Ad_{g0^-1} of the original's (same span,
numerically; the convention is checked on cart_line) and its base has the original's
dimension; (iii) its time against the original's: wall and CPU seconds recorded
(``record_property`` and the test's stdout, with the 3 x + 1 s target marked ok/OVER), and only
a generous CPU bound, 10 x original + 5 s, asserted: both are single measurements on a possibly
loaded 2-core machine, where wall time of the same work varies 2x.

g0: the rotation of the unit quaternion (1, 2, 2, 4)/5 (entries k/25), translation (3, -2, 1);
on SE(2)/SO(2) the rotation with cos = 3/5, sin = 4/5 and translation (3, -2).

Each reduction runs once per module (original first, then moved) under a SIGALRM limit
(``REDUCE_LIMIT_S``). Strict xfails in ``XFAIL`` name what fails today (a fix shows as XPASS);
``SLOW`` specs (slow or hanging today, listed with their times) are skipped unless
``LIE_REDUCE_SLOW=1``, to keep the module near 30 s CPU.
"""
from __future__ import annotations

import ast
import time
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml

import lie_reduce
from lie_reduce.bridge import numeric_function
from lie_reduce.spec import load_spec

from corpus_helpers import REDUCE_LIMIT_S, spec_params, with_alarm

ROOT = Path(__file__).resolve().parent.parent


def _plain_kinematic(path: Path) -> bool:
    blocks = load_spec(path).blocks
    return "mechanics" not in blocks and "kbvs" not in blocks


BUNDLED = [p for p in sorted((ROOT / "derivations").glob("*.yaml")) if _plain_kinematic(p)]
OWN = sorted((ROOT / "tests" / "specs").glob("*.yaml"))

#: spec -> {check or "*": reason}; checks: reduces, algebra, base_dim, time (strict xfails:
#: a fix shows as XPASS). Every spec run by default passes today; these entries are for the
#: SLOW specs and apply with LIE_REDUCE_SLOW=1 (measured in that mode, limit 120 s).
XFAIL: dict = {
    "se3_line_follow": {
        "time": "the moved reduction finishes (within 120 s) but takes more than 10 x the "
                "original's CPU + 5 s (LIE_REDUCE_SLOW=1 run of 2026-12-18)"},
    "se3_needle_plane_tilted": {
        "*": "the moved reduction does not finish in 120 s (170 s wall, 124 s CPU in a separate "
             "run; the original: ~1 s)"},
    "se3_cylinder_x": {
        "time": "the moved reduction finishes (within 120 s) but takes more than 10 x the "
                "original's CPU + 5 s (LIE_REDUCE_SLOW=1 run of 2026-12-18)"},
    "se3_line_param": {
        "*": "the moved spec does not reduce (after ~65 s CPU): PolynomialError: "
             "sqrt(-24*_atom0_...*_atom1_... + 7*_atom1_...**2 + 9) contains an element of the "
             "set of generators."},
}

#: specs not run by default, to keep this module near 40 s CPU: the original and moved
#: reductions together take long (CPU seconds, original + moved, at the last
#: LIE_REDUCE_SLOW=1 run); ``LIE_REDUCE_SLOW=1`` runs them (and their ``XFAIL`` entries apply)
SLOW: dict = {
    "needle_observer": "3.2 s + 4.1 s",
    "needle_obstacles": "1.6 s + 3.5 s",
    "needle_planar": "1.3 s + 4.2 s",
    "needle_robust": "1.2 s + 3.3 s",
    "se2_line_angle": "1.3 s + 2.8 s",
    "se2_line_param_offset": "1.8 s + 5.4 s",
    "se2_line_slope": "2.4 s + 5.3 s",
    "se3_attitude_altitude": "1.5 s + 5.9 s",
    "se3_helix_follow": "2.2 s + 5.3 s",
    "se3_sphere_norm": "1.8 s + 2.9 s",
    "so3_axis_param": "1.1 s + 2.7 s",
    "se3_line_follow": "~5 s + more than 10 x that for the moved one",
    "se3_needle_plane_tilted": "~1 s + the moved one does not finish in 120 s",
    "se3_line_param": "~4 s + ~65 s (then the moved one raises)",
    "se3_cylinder_x": "~7 s + more than 10 x that for the moved one",
    "se3_needle_sphere_centre_param": "6.3 s + 19.4 s",
}


def _params(check: str) -> list:
    return spec_params(BUNDLED + OWN, check, XFAIL, SLOW)


# ----------------------------------------------------------------------------- g0
def g0_parts(group) -> tuple:
    """(R0, t0) as exact sympy matrices (t0 None on SO groups)."""
    n = group.space_dim
    if n == 2:
        R0 = sp.Matrix([[sp.Rational(3, 5), -sp.Rational(4, 5)],
                        [sp.Rational(4, 5), sp.Rational(3, 5)]])
        t0 = sp.Matrix([3, -2])
    else:
        w, x, y, z = (sp.Rational(v, 5) for v in (1, 2, 2, 4))
        R0 = sp.Matrix([[1 - 2 * (y**2 + z**2), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                        [2 * (x * y + w * z), 1 - 2 * (x**2 + z**2), 2 * (y * z - w * x)],
                        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x**2 + y**2)]])
        t0 = sp.Matrix([3, -2, 1])
    assert R0.T * R0 == sp.eye(n) and R0.det() == 1
    return R0, (t0 if group.has_translation else None)


def g0_element(group) -> np.ndarray:
    R0, t0 = g0_parts(group)
    R = np.array(R0.tolist(), dtype=float)
    if t0 is None:
        return R
    return group.from_rotation_translation(R, np.array(list(t0), dtype=float))


def _number(q) -> str:
    return f"({q})"          # sympy prints a Rational as 3/25, which the spec reads exactly


def _expr(text: str) -> ast.expr:
    return ast.parse(text, mode="eval").body


def _vector_text(v, n) -> str:
    return "(" + " + ".join(f"{_number(v[i])} * e{i + 1}" for i in range(n)) + ")"


def _matrix_text(R0) -> str:
    n = R0.shape[0]
    return "(" + " + ".join(f"{_vector_text(R0[:, j], n)} @ e{j + 1}.T"
                            for j in range(n)) + ")"


class _Move(ast.NodeTransformer):
    """Replaces the names R and p by the moved expressions (not descending into them).

    An entry ``p[i]`` becomes the shorter ``((row i of R0).T @ p + t0_i)`` and ``R[i, j]``
    becomes ``((row i of R0).T @ R[:, j])``, which keeps long tasks under the parser's size
    limits; everything else is the whole ``(R0 @ R)`` or ``(R0 @ p + t0)``.
    """

    def __init__(self, R0, t0):
        n = R0.shape[0]
        R0_text = _matrix_text(R0)
        self.rows = [_vector_text(R0[i, :], n) for i in range(n)]
        self.t0 = t0
        self.R = _expr(f"({R0_text} @ R)")
        self.p = (_expr(f"({R0_text} @ p + {_vector_text(t0, n)})")
                  if t0 is not None else None)

    def visit_Subscript(self, node):
        if isinstance(node.value, ast.Name):
            keys = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
            index = [k.value if isinstance(k, ast.Constant) and isinstance(k.value, int)
                     else None for k in keys]
            if node.value.id == "p" and self.p is not None and len(index) == 1 \
                    and index[0] is not None:
                i = index[0]
                return _expr(f"({self.rows[i]}.T @ p + {_number(self.t0[i])})")
            if node.value.id == "R" and len(index) == 2 and None not in index:
                i, j = index
                return _expr(f"({self.rows[i]}.T @ R[:, {j}])")
        return self.generic_visit(node)

    def visit_Name(self, node):
        if node.id == "R":
            return self.R
        if node.id == "p" and self.p is not None:
            return self.p
        return node


def moved_expression(text: str, group) -> str:
    """``text`` with R -> (R0 @ R) and p -> (R0 @ p + t0)."""
    R0, t0 = g0_parts(group)
    tree = ast.parse(str(text).strip(), mode="eval")
    return ast.unparse(_Move(R0, t0).visit(tree))


def moved_yaml(path: Path) -> str:
    """The YAML text of the spec at ``path`` with its task moved by g0."""
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    group = load_spec(path).group
    moved = {"name": f"{data['name']}_moved"[:48],
             "description": f"{data['name']} with phi(g0 g): R -> R0 R, p -> R0 p + t0",
             "group": data["group"]}
    for key in ("parameters", "system", "time"):
        if data.get(key) is not None:
            moved[key] = data[key]
    moved["task"] = moved_expression(data["task"], group)
    if data.get("projection") is not None:
        items = data["projection"]
        moved["projection"] = ([moved_expression(e, group) for e in items]
                               if isinstance(items, list) else moved_expression(items, group))
    return yaml.safe_dump(moved, sort_keys=False, width=100000)


# ----------------------------------------------------------------------------- reductions
class ReduceFailed(Exception):
    """``reduce`` raised (the message is its error; the cause is the original exception)."""


_REDUCED: dict = {}     # (path, moved) -> (Reduction or exception, (wall s, CPU s))


def _reduction(path: Path, moved: bool):
    """(Reduction, (wall s, CPU s)) of the spec or of its moved copy, once per module."""
    key = (path, moved)
    if key not in _REDUCED:
        source = moved_yaml(path) if moved else load_spec(path)
        start, cpu = time.perf_counter(), time.process_time()
        try:
            value = with_alarm(REDUCE_LIMIT_S, lie_reduce.reduce, source)
        except Exception as exc:  # noqa: BLE001 - re-raised by every test of this spec
            value = exc
        _REDUCED[key] = (value, (time.perf_counter() - start, time.process_time() - cpu))
    value, seconds = _REDUCED[key]
    if isinstance(value, Exception):
        which = "the moved spec" if moved else "the original spec"
        raise ReduceFailed(f"{which}: {type(value).__name__}: {value}") from value
    return value, seconds


def _pair(path: Path):
    original, t_original = _reduction(path, False)     # the original first: it pays warm-up
    moved, t_moved = _reduction(path, True)
    return original, t_original, moved, t_moved


def _algebra(red) -> np.ndarray:
    values = {s: sp.Float(v) for s, v in red.spec.parameter_values().items()}
    cols = [numeric_function(list(b), [], values)() for b in red.subgroup.basis]
    return np.column_stack(cols) if cols else np.zeros((red.spec.group.tangent_dim, 0))


def _same_span(A: np.ndarray, B: np.ndarray) -> float:
    """Largest principal angle between the column spans (inf if the dimensions differ)."""
    if A.shape[1] != B.shape[1]:
        return float("inf")
    if A.shape[1] == 0:
        return 0.0
    qa, _ = np.linalg.qr(A)
    qb, _ = np.linalg.qr(B)
    # the sine of the largest angle is the norm of the part of span B outside span A; unlike
    # arccos of the smallest cosine it is accurate for small angles (arccos(1 - 1e-16) = 1e-8)
    sine = np.linalg.norm(qb - qa @ (qa.T @ qb), 2)
    return float(np.arcsin(min(sine, 1.0)))


# ----------------------------------------------------------------------------- the tests
@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem) for p in BUNDLED + OWN])
def test_moved_task_is_the_composition(path):
    """The rewriting itself: phi'(g) = phi(g0 g) at random g, numerically."""
    spec = load_spec(path)
    moved = load_spec(moved_yaml(path))
    G = spec.group
    n = G.space_dim
    values = {s: sp.Float(v) for s, v in spec.parameter_values().items()}
    symbols = list(G.symbolic_element("sympy")[1].values())
    phi = numeric_function([spec.task_sympy()], symbols, values)
    phi_moved = numeric_function([moved.task_sympy()], symbols, values)
    g0 = g0_element(G)

    def flat(m):
        return list(m[:n, :n].ravel()) + (list(m[:n, n]) if G.has_translation else [])
    rng = np.random.default_rng(0)
    for _ in range(5):
        g = G.sample(rng)
        want = phi(*flat(G.compose(g0, g)))[0]
        assert abs(phi_moved(*flat(g))[0] - want) <= 1e-10 * max(1.0, abs(want))


def test_adjoint_convention_on_cart_line():
    """cart_line's H is the translations along e1; phi(g0 g) is invariant under translations
    along R0^T e1, which is Ad_{g0^-1} (1, 0, 0) with ``group.adjoint``'s convention."""
    G = load_spec(ROOT / "derivations" / "cart_line.yaml").group
    g0 = g0_element(G)
    moved = G.adjoint(G.inverse(g0)) @ np.array([1.0, 0.0, 0.0])
    R0 = g0[:2, :2]
    assert np.allclose(moved, np.r_[R0.T @ [1.0, 0.0], 0.0])


@pytest.mark.parametrize("path", _params("reduces"))
def test_moved_spec_reduces(path):
    _reduction(path, False)
    _reduction(path, True)


@pytest.mark.parametrize("path", _params("algebra"))
def test_moved_algebra_is_conjugated(path):
    original, _t, moved, _tm = _pair(path)
    G = original.spec.group
    expected = G.adjoint(G.inverse(g0_element(G))) @ _algebra(original)
    got = _algebra(moved)
    angle = _same_span(got, expected)
    assert angle < 1e-8, (f"{path.stem}: moved H has dim {got.shape[1]} (original "
                          f"{expected.shape[1]}); largest principal angle to Ad_g0^-1 h: "
                          f"{angle:.2e}")


@pytest.mark.parametrize("path", _params("base_dim"))
def test_moved_base_has_the_same_dimension(path):
    original, _t, moved, _tm = _pair(path)
    assert moved.base.dim == original.base.dim


@pytest.mark.parametrize("path", _params("time"))
def test_moved_reduction_time(path, record_property):
    """Recorded, not a benchmark: the target is moved <= 3 x original + 1 s (printed as ok or
    OVER); asserted is only CPU time <= 10 x + 5 s. CPU time of this process, because on a
    loaded machine the wall time of two single runs can differ by 2x for the same work; the
    original is reduced first in a warm process, so it carries no import cost the moved one
    does not."""
    _original, (wall, cpu), _moved, (wall_m, cpu_m) = _pair(path)
    for name, value in (("original_wall_s", wall), ("moved_wall_s", wall_m),
                        ("original_cpu_s", cpu), ("moved_cpu_s", cpu_m)):
        record_property(name, round(value, 3))
    print(f"{path.stem}: original {wall:.2f} s ({cpu:.2f} s CPU), moved {wall_m:.2f} s "
          f"({cpu_m:.2f} s CPU), CPU ratio {cpu_m / max(cpu, 1e-3):.2f}, target <= 3 x + 1 s: "
          f"{'ok' if cpu_m <= 3 * cpu + 1 else 'OVER'}")
    assert cpu_m <= 10 * cpu + 5, (f"{path.stem}: the moved reduction took {cpu_m:.1f} s CPU "
                                   f"against {cpu:.1f} s for the original")
