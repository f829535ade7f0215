"""``reduce`` on a corpus of specs, checked against numbers that do not use its algorithm.

For every bundled spec of ``derivations/`` without a ``mechanics:`` block and every spec of
``tests/specs/``:

(a) the algebra of H against a purely numeric one: the matrix
    M[j, k] = d/de phi(exp(e E_k) g_j) at e = 0 (Richardson-extrapolated central differences)
    over 30 random g_j, its null space by SVD with a relative tolerance; the engine's basis must
    have the same dimension and span the same space (largest principal angle ~ 0);
(b) pi(h g) = pi(g) for h = exp(eta), eta random in that NUMERIC null space (not the engine's
    basis), g random;
(c) the rank of d pi (numeric Jacobian along left translations) at random g is
    dim G - dim H, with dim H the numeric one;
(d) the section: s(r) is in G (R^T R = I, det R = 1, bottom row [0 .. 0 1]) and pi(s(r)) = r at
    r = pi(g), g random, skipping points near the zeros of the section's ``singular`` and the
    base's ``validity`` expressions (where those attributes exist);
(e) phi(g) = phi_B(pi(g)): the reduced task is the task.

The only things taken from the engine are its outputs (basis, projection, section, phi_B); the
reference values come from the task expression (``spec.task_sympy()``, numeric through
:func:`lie_reduce.bridge.numeric_function`) and the group classes' ``exp``/``compose``/``sample``.

Each distinct spec is reduced once per module (a cache keyed by the fields ``reduce`` reads, so
the five ``kbvs_*`` specs, which share group, system and task, are reduced once). Specs that fail
today are marked ``xfail(strict=True)`` in ``XFAIL`` with the error they raise, so the suite stays
green and a fix shows up as XPASS (then delete the entry). Specs whose reduction takes far
longer than the corpus budget are in ``SLOW``: they are skipped unless ``LIE_REDUCE_SLOW=1``
is set, and then run under a ``REDUCE_LIMIT_S`` alarm (their xfails still apply).
"""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import lie_reduce
from lie_reduce.bridge import numeric_function
from lie_reduce.spec import load_spec

from corpus_helpers import REDUCE_LIMIT_S, spec_params, with_alarm

ROOT = Path(__file__).resolve().parent.parent


def _kinematic(path: Path) -> bool:
    return "mechanics" not in load_spec(path).blocks


BUNDLED = [p for p in sorted((ROOT / "derivations").glob("*.yaml")) if _kinematic(p)]
OWN = sorted((ROOT / "tests" / "specs").glob("*.yaml"))

CHECKS = ("algebra", "invariance", "rank", "section", "task")

#: spec -> {check or "*": reason}: what fails today (strict xfail; a fix shows as XPASS).
#: Empty at the last run: every spec passes every check. Earlier the same day, with the engine
#: in other states, these failed and were listed here (kept as examples of the format):
#:   "se2_circle_norm_quotient": {"*": "reduce raises PolynomialError: 1/(r1**2 + r2**2)
#:       contains an element of the set of generators."},
#:   "se3_line_param": {"algebra": "engine H has dim 1 (rotations about (0, sin a, cos a));
#:       the numeric null space has dim 2 (plus translations along d)", "invariance": ...,
#:       "rank": ...},
#:   "se3_cylinder_x": {"*": "reduce does not finish (> 120 s) ..."}
XFAIL: dict = {}

#: specs not run by default, to keep this module near 60 s CPU; LIE_REDUCE_SLOW=1 runs them.
#: Empty since 2026-12-18: the three that were here (se3_line_follow, se3_cylinder_x,
#: se3_needle_sphere_centre_param, 10-15 s each) now reduce in 5-7 s and run by default
SLOW: dict = {}


def _params(check: str) -> list:
    return spec_params(BUNDLED + OWN, check, XFAIL, SLOW)


# ----------------------------------------------------------------------------- reductions
class ReduceFailed(Exception):
    """``reduce`` raised (the message is its error; the cause is the original exception)."""


def _content_key(spec) -> tuple:
    """What ``reduce`` reads of a kinematic spec (the name, description and stage blocks are
    not read by it): specs equal in these reduce to the same thing."""
    exprs = [spec.task] + list(spec.projection or ()) + list(spec.output or ())
    twists = ([("", spec.drift)] if spec.drift else []) + list(spec.inputs.items())
    used = set().union(*(e.names for e in exprs),
                       *(e.names for _n, t in twists for e in t.entries))
    params = tuple(sorted((n, str(p.exact)) for n, p in spec.parameters.items()
                          if n in used or n == "k"))
    return (spec.group.name, spec.task.text, tuple(e.text for e in spec.projection or ()),
            tuple(e.text for e in spec.output or ()),
            tuple((n, tuple(t.text)) for n, t in twists), spec.insertion_input,
            spec.chart.name if spec.chart else None, params)


_REDUCED: dict = {}     # content key -> (Reduction or exception, seconds)


def _reduce(path: Path):
    """The Reduction of a spec, once per distinct content; an error is cached and re-raised."""
    spec = load_spec(path)
    key = _content_key(spec)
    if key not in _REDUCED:
        start = time.perf_counter()
        try:
            value = with_alarm(REDUCE_LIMIT_S, lie_reduce.reduce, spec)
        except Exception as exc:  # noqa: BLE001 - re-raised by every test of this spec
            value = exc
        _REDUCED[key] = (value, time.perf_counter() - start)
    value, _seconds = _REDUCED[key]
    if isinstance(value, Exception):
        # a new exception each time: re-raising the cached one would grow its traceback
        raise ReduceFailed(f"{type(value).__name__}: {value}") from value
    return value


# ----------------------------------------------------------------------------- numerics
def _values(spec) -> dict:
    values = {s: sp.Float(v) for s, v in spec.parameter_values().items()}
    values.setdefault(sp.Symbol("k", real=True), sp.Float(1))
    return values


def _flat(G, gs: np.ndarray) -> list:
    """The arguments R11.., p1.. of a numeric function for a stack of elements (N, m, m)."""
    n = G.space_dim
    args = [gs[:, i, j] for i in range(n) for j in range(n)]
    if G.has_translation:
        args += [gs[:, i, n] for i in range(n)]
    return args


def _left_moved(G, gs: np.ndarray, e: float) -> np.ndarray:
    """exp(e E_k) g_j for every k and j: shape (dim G, N, m, m)."""
    return np.stack([G.exp(e * unit) @ gs for unit in np.eye(G.tangent_dim)])


def _left_derivatives(G, f, gs: np.ndarray, h: float = 1e-3) -> np.ndarray:
    """D[j, k, :] = d/de f(exp(e E_k) g_j) at e = 0 for a vector-valued f of a stack of
    elements, by central differences extrapolated (Richardson) to O(h^4)."""
    def central(step):
        plus, minus = _left_moved(G, gs, step), _left_moved(G, gs, -step)
        k, N = plus.shape[:2]
        fp = f(plus.reshape((k * N,) + gs.shape[1:]))      # (outputs, k N)
        fm = f(minus.reshape((k * N,) + gs.shape[1:]))
        return ((fp - fm) / (2 * step)).reshape(-1, k, N).transpose(2, 1, 0)

    return (4 * central(h / 2) - central(h)) / 3


class Numbers:
    """A spec's task and the engine's outputs as numpy callables on stacks of elements."""

    def __init__(self, path: Path):
        self.spec = spec = load_spec(path)
        self.G = G = spec.group
        self.values = values = _values(spec)
        self.symbols = list(G.symbolic_element("sympy")[1].values())
        self._phi = numeric_function([spec.task_sympy()], self.symbols, values)

    def phi(self, gs: np.ndarray) -> np.ndarray:
        return self._phi(*_flat(self.G, gs))

    def samples(self, seed: int, count: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        return np.stack([self.G.sample(rng) for _ in range(count)])


_NUMBERS: dict = {}


def _numbers(path: Path) -> Numbers:
    if path not in _NUMBERS:
        _NUMBERS[path] = Numbers(path)
    return _NUMBERS[path]


NULL_TOL = 1e-7     # singular values below NULL_TOL * largest span the null space
GAP = 1e-4          # ... and the others must be above GAP * largest (else inconclusive)


def numeric_algebra(num: Numbers) -> np.ndarray:
    """An orthonormal basis (columns) of {eta : d/de phi(exp(e eta) g) = 0 for all g},
    from 30 random g."""
    cached = getattr(num, "_algebra", None)
    if cached is not None:
        return cached
    gs = num.samples(seed=11, count=30)
    M = _left_derivatives(num.G, num.phi, gs)[:, :, 0]        # (30, dim G)
    # rows scaled to unit size so that no sample dominates (phi can be 1e4 at one g, 1 at
    # another); the null space is unchanged
    M = M / np.maximum(np.linalg.norm(M, axis=1, keepdims=True), 1e-300)
    _u, s, vt = np.linalg.svd(M)
    s = np.r_[s, np.zeros(num.G.tangent_dim - len(s))]
    top = s[0] if s[0] > 0 else 1.0
    null = s <= NULL_TOL * top
    inconclusive = (s > NULL_TOL * top) & (s < GAP * top)
    assert not inconclusive.any(), (f"{num.spec.name}: numeric spectrum without a gap "
                                    f"{s / top}")
    num._algebra = vt[null].T
    return num._algebra


def _const(column, values) -> np.ndarray:
    return numeric_function(list(column), [], values)()


def engine_algebra(red, num: Numbers) -> np.ndarray:
    basis = [_const(b, num.values) for b in red.subgroup.basis]
    return np.column_stack(basis) if basis else np.zeros((num.G.tangent_dim, 0))


def principal_angle(A: np.ndarray, B: np.ndarray) -> float:
    """The largest principal angle between the column spans of A and B (same dimension)."""
    qa, _ = np.linalg.qr(A)
    qb, _ = np.linalg.qr(B)
    # the sine of the largest angle is the norm of the part of span B outside span A; unlike
    # arccos of the smallest cosine it is accurate for small angles (arccos(1 - 1e-16) = 1e-8)
    sine = np.linalg.norm(qb - qa @ (qa.T @ qb), 2)
    return float(np.arcsin(min(sine, 1.0)))


def _projection(red, num: Numbers):
    """pi as a function of a stack of elements (lambdified once per spec)."""
    f = getattr(num, "_pi", None)
    if f is None:
        f = num._pi = numeric_function(list(red.base.projection), num.symbols, num.values)
    return lambda gs: f(*_flat(num.G, gs))


def _close(a, b, rel) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.max(np.abs(b))) if b.size else 1.0)
    return bool(np.all(np.isfinite(a)) and np.max(np.abs(a - b), initial=0.0) <= rel * scale)


# ----------------------------------------------------------------------------- (a)
@pytest.mark.parametrize("path", _params("algebra"))
def test_algebra_matches_numeric_null_space(path):
    red = _reduce(path)
    num = _numbers(path)
    N = numeric_algebra(num)
    E = engine_algebra(red, num)
    assert red.subgroup.dim == E.shape[1] == len(red.subgroup.basis)
    assert E.shape[1] == N.shape[1], (
        f"{num.spec.name}: engine dim H = {E.shape[1]}, numeric dim H = {N.shape[1]} "
        f"(numeric basis {np.round(N.T, 6).tolist()})")
    if N.shape[1]:
        assert np.linalg.matrix_rank(E, tol=1e-9) == E.shape[1], "engine basis is dependent"
        angle = principal_angle(E, N)
        assert angle < 1e-6, (f"{num.spec.name}: the engine's H is not the numeric one "
                              f"(largest principal angle {angle:.2e} rad)")


# ----------------------------------------------------------------------------- (b)
@pytest.mark.parametrize("path", _params("invariance"))
def test_projection_invariant_under_numeric_h(path):
    red = _reduce(path)
    num = _numbers(path)
    N = numeric_algebra(num)
    if N.shape[1] == 0:
        pytest.skip("H is trivial (numerically): nothing to be invariant under")
    pi = _projection(red, num)
    rng = np.random.default_rng(12)
    G = num.G
    gs = num.samples(seed=13, count=25)
    hgs = np.stack([G.exp(N @ rng.normal(0, 1.5, N.shape[1])) @ g for g in gs])
    before, after = pi(gs), pi(hgs)
    for j in range(len(gs)):
        assert _close(after[:, j], before[:, j], 1e-7), (num.spec.name, before[:, j],
                                                         after[:, j])


# ----------------------------------------------------------------------------- (c)
@pytest.mark.parametrize("path", _params("rank"))
def test_projection_rank_is_dim_g_minus_dim_h(path):
    red = _reduce(path)
    num = _numbers(path)
    expected = num.G.tangent_dim - numeric_algebra(num).shape[1]
    pi = _projection(red, num)
    gs = num.samples(seed=14, count=3)
    D = _left_derivatives(num.G, pi, gs)                 # (3, dim G, m)
    for j in range(len(gs)):
        J = D[j].T                                       # (m, dim G)
        J = J / np.maximum(np.linalg.norm(J, axis=1, keepdims=True), 1e-12)
        s = np.linalg.svd(J, compute_uv=False)
        rank = int(np.sum(s > 1e-6 * max(s[0], 1e-300))) if s.size else 0
        assert rank == expected, (f"{num.spec.name}: rank d pi = {rank} at a random g, "
                                  f"dim G - dim H = {expected}; singular values {s}")


# ----------------------------------------------------------------------------- (d)
def _near_zero(exprs, red, num: Numbers):
    """A function (g, r) -> min |e| over ``exprs`` (each in r or in the group symbols)."""
    coords = list(red.base.coordinates)
    fs = []
    for e in exprs:
        e = sp.sympify(e)
        free = e.free_symbols - set(num.values)
        if free <= set(coords):
            f = numeric_function([e], coords, num.values)
            fs.append(lambda g, r, f=f: f(*r)[0])
        else:
            f = numeric_function([e], num.symbols, num.values)
            fs.append(lambda g, r, f=f: f(*_flat(num.G, g[None]))[0][0])
    return lambda g, r: min((abs(float(f(g, r))) for f in fs), default=np.inf)


@pytest.mark.parametrize("path", _params("section"))
def test_section_is_a_right_inverse_of_pi(path):
    red = _reduce(path)
    num = _numbers(path)
    sec = red.section
    if sec is None:
        pytest.skip(f"{num.spec.name}: no section (notes: {' '.join(red.notes)[:200]})")
    coords = list(red.base.coordinates)
    shape = sec.element.shape
    entries = numeric_function(list(sp.Matrix(sec.element)), coords, num.values)
    excluded = list(getattr(sec, "singular", ()) or ()) + \
        list(getattr(red.base, "validity", ()) or ())
    distance = _near_zero(excluded, red, num)
    pi = _projection(red, num)
    G, n = num.G, num.G.space_dim
    gs = num.samples(seed=15, count=60)
    rs = pi(gs).T
    checked = 0
    for g, r in zip(gs, rs):
        if distance(g, r) < 0.1:
            continue
        s = entries(*r).reshape(shape)
        R = s[:n, :n]
        assert _close(R.T @ R, np.eye(n), 1e-9), (num.spec.name, r, s)
        assert abs(np.linalg.det(R) - 1) < 1e-9, (num.spec.name, r, s)
        if G.has_translation:
            assert _close(s[n], np.r_[np.zeros(n), 1.0], 0), (num.spec.name, r, s)
        assert _close(pi(s[None])[:, 0], r, 1e-8), (num.spec.name, r, pi(s[None])[:, 0])
        checked += 1
    assert checked >= 20, f"{num.spec.name}: only {checked}/60 samples away from the " \
                          f"section's singular set"


# ----------------------------------------------------------------------------- (e)
@pytest.mark.parametrize("path", _params("task"))
def test_task_is_reduced_task_of_projection(path):
    red = _reduce(path)
    num = _numbers(path)
    phi_B = numeric_function([red.task_reduced], list(red.base.coordinates), num.values)
    gs = num.samples(seed=16, count=25)
    rs = _projection(red, num)(gs)
    got = phi_B(*rs)[0]
    want = num.phi(gs)[0]
    for j in range(len(gs)):
        assert _close(got[j], want[j], 1e-8), (num.spec.name, rs[:, j], got[j], want[j])


# ----------------------------------------------------------------------------- refused specs
REFUSED = sorted((ROOT / "tests" / "specs_refused").glob("*.yaml"))


def _cli() -> list:
    here = Path(sys.executable).parent / "lie-reduce"
    return [str(here)] if here.exists() else [sys.executable, "-m", "lie_reduce"]


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem) for p in REFUSED])
def test_reduce_refuses_a_task_invariant_under_the_whole_group(path):
    """H = G (the task is constant on G, though not as a polynomial): ``lie-reduce reduce``
    exits non-zero within 10 s with one line on stderr naming the file, and no traceback."""
    try:
        out = subprocess.run([*_cli(), "reduce", str(path)], cwd=ROOT, capture_output=True,
                             text=True, timeout=10)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lie-reduce reduce {path.name} ran for more than 10 s")
    assert out.returncode != 0, out.stdout
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr and "internal error" not in out.stderr, out.stderr
    assert path.name in lines[0] and "task" in lines[0], lines[0]
