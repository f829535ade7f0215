"""The "thesis against lie_reduce" table: each statement of the thesis beside this run's value.

The statements are quotations kept in ``thesis_claims.yaml`` (per spec name, with the thesis's
section); our side is read from the JSON documents of the same run (:func:`resolve`), and the
two are compared by sympy or by numbers (:func:`compare`). Where they differ, the table gives
the reason recorded with the claim (or says that none is recorded).

>>> from lie_reduce.report.thesis import compare
>>> compare({"compare": "expression", "thesis": "k*r2"}, "2*k*r2", {"gain": "k"})[0]
'agrees up to the gain: k -> 2*k'
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import sympy as sp
import yaml

from lie_reduce.report.mathml import parse

__all__ = ["Claim", "claims_for", "resolve", "compare", "thesis_rows", "MISSING"]

CLAIMS_FILE = Path(__file__).with_name("thesis_claims.yaml")
MISSING = object()


@lru_cache(maxsize=1)
def _all_claims() -> dict:
    return yaml.safe_load(CLAIMS_FILE.read_text(encoding="utf-8")) or {}


def claims_for(name: str) -> list:
    """The thesis's statements for the spec called ``name`` (empty for a system it omits)."""
    return list(_all_claims().get(name) or [])


def resolve(docs: dict, path: str):
    """``docs["a"]["b"]...`` for ``path = "a.b..."``; list indices are numbers; a key that
    holds dots itself (a file name such as ``x.h``) is matched whole; MISSING if any step
    is absent."""
    node, parts = docs, path.split(".")
    while parts:
        if isinstance(node, dict):
            for n in range(len(parts), 0, -1):     # the longest key first
                key = ".".join(parts[:n])
                if key in node:
                    node, parts = node[key], parts[n:]
                    break
            else:
                return MISSING
        elif isinstance(node, list) and parts[0].isdigit() and int(parts[0]) < len(node):
            node, parts = node[int(parts[0])], parts[1:]
        else:
            return MISSING
        if node is None:
            return MISSING
    return node


@dataclass(frozen=True)
class Claim:
    """One row: the claim, our value and where it came from, the verdict and its reason."""

    what: str
    section: str
    quote: str
    thesis: object
    ours: object
    source: str
    status: str          # "agrees...", "differs", "not in this run"
    reason: str | None
    compare: str = "exact"

    @property
    def agrees(self) -> bool:
        return self.status.startswith("agrees")


def _expr(value, substitute: dict) -> sp.Expr:
    e = parse(value)
    subs = {sp.Symbol(k): parse(v) for k, v in (substitute or {}).items()}
    return e.xreplace(subs) if subs else e


def _state_symbols(e) -> set:
    """Symbols that are coordinates (r1.., chart angles, x), not parameters or gains."""
    names = {"x", "y", "z", "alpha", "beta", "gamma", "theta", "lam", "w", "u"}
    return {s for s in e.free_symbols
            if str(s) in names or (str(s)[0] == "r" and str(s)[1:].isdigit())}


def _zero(e) -> bool:
    e = sp.simplify(sp.expand_trig(e))
    return e == 0


def _compare_expr(thesis, ours, gain: str | None) -> str | None:
    """'agrees', 'agrees up to ...' or None for one pair of expressions."""
    if _zero(ours - thesis):
        return "agrees"
    if gain is not None and sp.Symbol(gain) in thesis.free_symbols:
        c = sp.Symbol("c_gain", positive=True)
        k = sp.Symbol(gain)
        num = sp.numer(sp.together(ours - thesis.xreplace({k: c * k})))
        for sol in sp.solve(num, c):
            if not _state_symbols(sol) and _zero(ours - thesis.xreplace({k: sol * k})):
                return f"agrees up to the gain: {gain} -> {sp.simplify(sol * k)}"
    if thesis != 0:
        ratio = sp.simplify(ours / thesis)
        if not _state_symbols(ratio) and ratio != 0:
            return f"agrees up to the factor {ratio}"
    return None


def _conditions_agree(thesis, ours, sample: dict, subs: dict | None = None, n: int = 20000,
                      seed: int = 0) -> bool:
    """The two systems of strict inequalities hold at the same random points of ``sample``
    (``subs``: thesis symbol -> expression, put into the thesis's conditions)."""
    names = sorted(sample)
    symbols = [sp.Symbol(s) for s in names]
    rng = np.random.default_rng(seed)
    pts = [rng.uniform(lo, hi, n) for lo, hi in (sample[s] for s in names)]

    replace = {sp.Symbol(k): parse(v) for k, v in (subs or {}).items()}

    def holds(conds, put=None):
        ok = np.ones(n, bool)
        for text in conds:
            rel = parse(text)
            rel = rel.xreplace(put) if put else rel
            f = sp.lambdify(symbols, rel.lhs - rel.rhs, "numpy")
            val = np.broadcast_to(f(*pts), (n,))
            ok &= (val > 0) if isinstance(rel, sp.StrictGreaterThan) else (val < 0) if \
                isinstance(rel, sp.StrictLessThan) else (val >= 0)
        return ok
    return bool(np.array_equal(holds(thesis, replace), holds(ours)))


def compare(claim: dict, ours, context: dict) -> tuple:
    """(status, thesis value shown) for ``claim`` against ``ours``; ``context`` holds
    ``gain`` (the controller's gain symbol) and ``values`` (parameter name -> number)."""
    kind = claim.get("compare", "exact")
    thesis = claim.get("thesis")
    subs = claim.get("substitute") or {}
    values = {sp.Symbol(k): v for k, v in (context.get("values") or {}).items()}
    if kind == "exact":
        return ("agrees" if _plain(ours) == _plain(thesis) else "differs"), thesis
    if kind == "number":
        t = float(_expr(thesis, subs).xreplace(values)) if isinstance(thesis, str) else \
            float(thesis)
        tol = float(claim.get("tolerance", 0.0))
        return ("agrees" if abs(float(ours) - t) <= tol else "differs"), t
    if kind == "expression":
        t_list = thesis if isinstance(thesis, list) else [thesis]
        o_list = ours if isinstance(ours, list) else [ours]
        t_flat = [_expr(v, subs) for v in np.ravel(np.array(t_list, dtype=object))]
        o_flat = [_expr(v, {}) for v in np.ravel(np.array(o_list, dtype=object))]
        if len(t_flat) != len(o_flat):
            return "differs", thesis
        verdicts = [_compare_expr(t, o, context.get("gain")) for t, o in zip(t_flat, o_flat)]
        if any(v is None for v in verdicts):
            return "differs", thesis
        ups = sorted({v for v in verdicts if v != "agrees"})
        return ("agrees" if not ups else "; ".join(ups)), thesis
    if kind == "conditions":
        ok = _conditions_agree(thesis, ours, claim.get("sample") or {}, subs)
        return ("agrees (the same on 20,000 random samples)" if ok else "differs"), thesis
    if kind == "equilibria":
        want = []
        for point, stability in thesis:
            want.append(([float(_expr(c, subs).xreplace(values)) for c in point], stability))
        got = [([float(c) for c in e["point"]], e["stability"]) for e in ours]
        matched = all(any(np.allclose(p, q, atol=1e-6 * max(1, np.abs(q).max()))
                          and s == t for q, t in got) for p, s in want)
        return ("agrees" if matched and len(got) == len(want) else "differs"), thesis
    raise ValueError(f"thesis_claims.yaml: unknown compare {kind!r}")


def _plain(v):
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float, np.number)):
        return float(v)
    return v


def thesis_rows(name: str, docs: dict, context: dict) -> list:
    """One :class:`Claim` per thesis statement for spec ``name``, compared with ``docs``."""
    rows = []
    for claim in claims_for(name):
        ours = resolve(docs, claim["ours"])
        if ours is MISSING:
            status, shown = "not in this run", claim.get("thesis")
        else:
            status, shown = compare(claim, ours, context)
        rows.append(Claim(claim["what"], str(claim.get("section", "")), claim.get("quote", ""),
                          shown, None if ours is MISSING else ours, claim["ours"], status,
                          claim.get("reason") if status == "differs" else None,
                          claim.get("compare", "exact")))
    return rows
