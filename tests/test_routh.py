"""Routh arrays, Hurwitz conditions and exact robust certification against numeric roots."""
import json
import random
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from lie_reduce.design.robust_gains import (NoCertifiedGains, certify, gain_region,
                                            propose_gains)
from lie_reduce.design.routh import (FALSE, hurwitz_conditions, is_hurwitz_numeric,
                                     routh_array, routh_conditions, simplify_conjunction)

lam, s, k, p = sp.symbols("lambda s kappa p", real=True)
K1, K2, K3, K4 = sp.symbols("K1 K2 K3 K4", real=True)
NEEDLE = lam**3 + K3 * lam**2 + (k**2 + K2 * k) * lam + K1 * k          # (3.12)
GAINS = [K1, K2, K3]

# (name, polynomial in lam, symbols, a stable point to sample around)
POLYS = [
    ("needle", NEEDLE, (K1, K2, K3, k), (1, 2, 1.5, 0.7)),
    ("deg2", lam**2 + K1 * p * lam + (K2 - p**2), (K1, K2, p), (1, 2, 1)),
    ("deg3, leading coefficient of either sign", (K1 - p) * lam**3 + lam**2 + K2 * lam
     + K1 * K2 * p, (K1, K2, p), (1, 1, 0.5)),
    ("deg4", lam**4 + K1 * lam**3 + (K2 + p) * lam**2 + K1 * K2 * p * lam + K3 * p**2,
     (K1, K2, K3, p), (3, 2, 1, 1)),
    ("deg5", lam**5 + K1 * lam**4 + (K2 + p) * lam**3 + K1 * K3 * lam**2 + p * K2 * lam
     + K3 * p**2 + K4, (K1, K2, K3, K4, p), (5, 9.7, 2, 1.8, 0.31)),
]


def max_real_part(C):
    """Largest real part of the roots of each row of coefficients C (highest power first)."""
    C = np.atleast_2d(np.asarray(C, dtype=float))
    n = C.shape[1] - 1
    M = np.zeros((len(C), n, n))
    M[:, 0, :] = -C[:, 1:] / C[:, :1]
    M[:, 1:, :-1] += np.eye(n - 1)
    return np.linalg.eigvals(M).real.max(axis=1)


def coefficient_fn(poly, syms, variable=lam):
    f = sp.lambdify(syms, sp.Poly(poly, variable).all_coeffs(), "numpy")
    return lambda X: np.array([np.broadcast_to(np.asarray(c, float), (len(X),))
                               for c in f(*np.asarray(X, float).T)]).T


def conditions_fn(conds, syms):
    f = sp.lambdify(syms, [c.lhs for c in conds], "numpy")
    return lambda X: np.all([np.broadcast_to(v, (len(X),)) > 0
                             for v in f(*np.asarray(X, float).T)], axis=0)


# --- (3.12) and (3.13) --------------------------------------------------------------------

def test_needle_conditions_symbolically():
    third = K3 * k + K2 * K3 - K1                        # K3 * ((3.13) third: K2 - K1/K3 + kappa)
    assert sp.expand(K3 * (K2 - (K1 / K3 - k)) - third) == 0
    assert hurwitz_conditions(NEEDLE, lam, positive=[k]) == [K1 > 0, K3 > 0, third > 0]
    assert [c.lhs for c in hurwitz_conditions(NEEDLE, lam)] == [K1 * k, K3, k * third]
    assert set(routh_conditions(NEEDLE, lam, positive=[k])) == {K1 > 0, K3 > 0, third > 0}


def test_needle_conditions_equal_313_on_samples():
    conds = hurwitz_conditions(NEEDLE, lam)
    ours = sp.lambdify((K1, K2, K3, k), [c.lhs for c in conds])
    rng = random.Random(0)
    for i in range(4000):
        a1, a3 = Fraction(rng.uniform(-3, 3)), Fraction(rng.uniform(-3, 3))
        kap = Fraction(10 ** rng.uniform(-3, 1))
        a2 = Fraction(rng.uniform(-3, 3))
        if i % 2 and a3 != 0:                            # exactly at / next to the boundary
            a2 = a1 / a3 - kap + rng.choice([0, 1, -1]) * Fraction(1, 10**12)
        thesis = a1 > 0 and a3 > 0 and a2 > a1 / a3 - kap
        assert all(v > 0 for v in ours(a1, a2, a3, kap)) == thesis


# --- conditions against numeric eigenvalues -----------------------------------------------

@pytest.mark.parametrize("name,poly,syms,nominal", POLYS, ids=[x[0] for x in POLYS])
def test_conditions_agree_with_eigenvalues(name, poly, syms, nominal):
    rng = np.random.default_rng(len(name))
    coeffs = coefficient_fn(poly, syms)
    for conds in (hurwitz_conditions(poly, lam), routh_conditions(poly, lam)):
        holds = conditions_fn(conds, syms)
        near = np.array(nominal) * np.exp(rng.normal(0, 0.4, size=(2000, len(syms))))
        near *= np.where(rng.random(near.shape) < 0.05, -1, 1)
        X = np.vstack([rng.normal(0.5, 2.0, size=(2000, len(syms))), near])
        C = coeffs(X)
        keep = np.abs(C[:, 0]) > 1e-6
        X, C = X[keep], C[keep]
        mr = max_real_part(C)
        clear = np.abs(mr) > 1e-9
        stable, predicted = mr < 0, holds(X)
        assert np.array_equal(stable[clear], predicted[clear])
        assert 0.02 < stable[clear].mean() < 0.98         # both classes are exercised
        # points within 1e-7 (along a segment) of the boundary, found by bisection on the
        # conditions between a stable and an unstable sample
        inside, outside = X[clear & stable], X[clear & ~stable]
        for j in range(60):
            lo, hi = inside[j % len(inside)], outside[(7 * j) % len(outside)]
            t0, t1 = 0.0, 1.0                             # holds at t0, not at t1
            for _ in range(60):
                tm = (t0 + t1) / 2
                t0, t1 = (tm, t1) if holds((lo + tm * (hi - lo))[None])[0] else (t0, tm)
            for t in (t0 - 1e-7, t1 + 1e-7):
                x = (lo + t * (hi - lo))[None]
                m = max_real_part(coeffs(x))[0]
                assert abs(m) > 1e-12 and (m < 0) == holds(x)[0]
                assert is_hurwitz_numeric(coeffs(x)[0]) == holds(x)[0]


def test_simplification_is_an_equivalence():
    a, b, c = sp.symbols("a b c", real=True)
    exprs = [a, a * b, a**3 * b**3 * c, c * (b + 1)**2, a + b, -a * b * c * (a - c)]
    out = simplify_conjunction(exprs)
    assert out == [a > 0, b > 0, c > 0, (b + 1)**2 > 0, a + b > 0, c - a > 0]
    f_in = sp.lambdify((a, b, c), exprs)
    f_out = sp.lambdify((a, b, c), [x.lhs for x in out])
    rng = random.Random(3)
    for _ in range(2000):
        v = [rng.choice([0, rng.uniform(-2, 2)]) for _ in range(3)]
        assert all(x > 0 for x in f_in(*v)) == all(x > 0 for x in f_out(*v))
    assert simplify_conjunction([a, -a]) == [FALSE]
    assert simplify_conjunction([a, b, a + b]) == [a > 0, b > 0, a + b > 0]   # not provable here


# --- special cases of the Routh array ------------------------------------------------------

def reference_counts(poly):
    """(Re > 0, Re = 0) root counts from numpy on each irreducible factor (simple roots)."""
    rhp = jw = 0
    for f, m in sp.factor_list(poly)[1]:
        re = np.roots([float(c) for c in sp.Poly(f, s).all_coeffs()]).real
        rhp, jw = rhp + m * int(np.sum(re > 1e-9)), jw + m * int(np.sum(np.abs(re) <= 1e-9))
    return rhp, jw


@pytest.mark.parametrize("poly,pivots,aux,counts,marginal", [
    (s**4 + s**3 + 2 * s**2 + 2 * s + 3, (2,), 0, (2, 0), False),
    (s**3 + s**2 + s + 1, (), 1, (0, 2), True),
    (s**5 + 2 * s**4 + 3 * s**3 + 6 * s**2 + 2 * s + 4, (), 1, (0, 4), True),
    (s**4 - 1, (2,), 1, (1, 2), False),
    # the epsilon method alone miscounts this one (4 and 0): the axis roots are split off
    (sp.expand((s**2 + 1) * (s**4 + s**3 + 2 * s**2 + 2 * s + 3)), (2,), 0, (2, 2), False),
    (sp.expand((s**2 + 1)**2 * (s + 1)), (), 2, (0, 4), False),     # repeated: not marginal
    (s**3 + 3 * s**2 + 2 * s, (), 1, (0, 1), True),
])
def test_special_cases(poly, pivots, aux, counts, marginal):
    r = routh_array(poly, s)
    assert r.zero_pivot_rows == pivots and len(r.auxiliary) == aux
    assert (r.rhp_roots, r.imaginary_axis_roots) == counts == reference_counts(poly)
    sym = np.array(r.symmetric_roots)
    assert all(np.min(np.abs(sym + z)) < 1e-6 for z in sym)     # symmetric about 0
    assert r.marginally_stable == marginal


def test_epsilon_limit_and_auxiliary_polynomial():
    r = routh_array(s**4 + s**3 + 2 * s**2 + 2 * s + 3, s)
    eps = sp.Symbol("epsilon", positive=True)
    assert r.first_column[3] == (2 * eps - 3) / eps
    assert sp.limit(r.first_column[3], eps, 0, "+") == -sp.oo and r.signs[3] == -1
    r = routh_array(s**5 + 2 * s**4 + 3 * s**3 + 6 * s**2 + 2 * s + 4, s)
    assert r.auxiliary == ((2, 2 * s**4 + 6 * s**2 + 4),) and r.rows[2] == (8, 12)
    assert sorted(abs(z.imag) for z in r.symmetric_roots) == pytest.approx(
        [1, 1, np.sqrt(2), np.sqrt(2)])
    assert routh_conditions(s**3 + K1 * s**2 + s + K1, s) == [FALSE]  # zero row for every K1


def test_random_special_cases_against_numpy():
    rng = random.Random(7)
    seen = [0, 0]
    while min(seen) < 40:
        n = rng.randint(3, 6)
        c = [1] + [rng.randint(-3, 3) for _ in range(n)]
        if rng.random() < 0.5:                           # force a zero pivot in row 2
            c[3] = c[1] * c[2]
        poly = sp.Add(*[ci * s**(n - i) for i, ci in enumerate(c)])
        if rng.random() < 0.3:
            poly = sp.expand(poly * (s**2 + rng.randint(-2, 3)))
        r = routh_array(poly, s)
        if not (r.zero_pivot_rows or r.auxiliary):
            continue
        seen[0] += bool(r.zero_pivot_rows)
        seen[1] += bool(r.auxiliary)
        assert (r.rhp_roots, r.imaginary_axis_roots) == reference_counts(poly), poly


# --- exact certification over an interval ---------------------------------------------------

def scan_agrees(poly, gains, interval, n=20001):
    """Certificate vs a dense eigenvalue scan; returns the certificate."""
    conds = hurwitz_conditions(poly, lam)
    cert = certify(conds, p if p in poly.free_symbols else k, interval, gains)
    par = cert.parameter
    grid = np.linspace(float(interval[0]), float(interval[1]), n)
    f = sp.lambdify(par, sp.Poly(poly.subs({g: sp.nsimplify(v, rational=True)
                                            for g, v in gains.items()}), lam).all_coeffs())
    C = np.array([np.broadcast_to(np.asarray(c, float), grid.shape) for c in f(grid)]).T
    mr = max_real_part(C)
    fails = np.zeros(n, bool)
    near = np.zeros(n, bool)
    for u, v in cert.failing_set:
        fails |= (grid >= u) & (grid <= v)
        near |= (np.abs(grid - u) < 1e-9) | (np.abs(grid - v) < 1e-9)
    assert np.array_equal(mr[~near] >= 0, fails[~near])
    assert cert.certified == (not cert.failing_set)
    if not cert.certified:
        bad = grid[mr >= 0]
        h = grid[1] - grid[0]
        assert bad.min() - h <= cert.failing_value <= bad.max() + h
        assert cert.failing_value == cert.failing_set[0][0]
    return cert


def test_certify_needle_pass_and_fail():
    assert scan_agrees(NEEDLE, {K1: 1, K2: 1, K3: 2}, (0.5, 2)).certified
    c = scan_agrees(NEEDLE, {K1: 1, K2: -0.9, K3: 1}, (0.5, 2))
    assert c.failing_set == ((0.5, 1.9),) and c.failing_condition == hurwitz_conditions(
        NEEDLE, lam)[2]


def test_certify_narrow_interior_failure():
    poly = lam**3 + 3 * lam**2 + (K2 + 10 * (p - 1)**2) * lam + K1   # Delta2 = 30 (p-1)^2 - 3e-4
    c = scan_agrees(poly, {K1: 3, K2: 0.9999}, (0, 2))
    w = np.sqrt(1e-5)
    assert not c.certified and len(c.failing_set) == 1
    assert c.failing_set[0] == pytest.approx((1 - w, 1 + w))
    assert isinstance(c.exact_failing_value, sp.Basic)
    c = scan_agrees(poly, {K1: 3, K2: 1}, (0, 2))          # touches 0 at p = 1 only
    assert c.failing_set == ((1.0, 1.0),) and c.failing_value == 1.0
    half = sp.Rational(1, 2)
    two = lam**3 + 3 * lam**2 + (K2 + 10 * ((p - half) * (p - 3 * half))**2) * lam + K1
    c = scan_agrees(two, {K1: 3, K2: 0.9999}, (0, 2))    # |(p-1/2)(p-3/2)| < w fails
    assert len(c.failing_set) == 2 and c.failing_value == pytest.approx(1 - np.sqrt(0.25 + w))
    assert c.failing_set[1][1] == pytest.approx(1 + np.sqrt(0.25 + w))
    assert scan_agrees(two, {K1: 3, K2: 1.0001}, (0, 2)).certified


# --- gain region -----------------------------------------------------------------------------

@pytest.mark.parametrize("poly,interval,expected", [
    (NEEDLE, (0.5, 2), [K1 > 0, K3 > 0, 2 * K2 * K3 - 2 * K1 + K3 > 0]),
    (NEEDLE, (0.8 / 122, 1.2 / 122), None),
    (lam**2 + K1 * lam + (k**2 + K2 * k + K3), (0.5, 2), None),      # convex in kappa: Or
    (lam**2 + K1 * lam + (K3 - k**2 + K2 * k), (0.5, 2), None),      # concave: ends only
])
def test_gain_region_agrees_with_certify(poly, interval, expected):
    conds = hurwitz_conditions(poly, lam)
    region = gain_region(conds, k, interval, GAINS)
    if expected is not None:
        assert list(region.conditions) == expected
    rng = random.Random(11)
    a = sp.nsimplify(interval[0], rational=True)
    verdicts = []
    for i in range(150):
        g = {K: sp.Rational(rng.randint(lo, 3000), 1000)
             for K, lo in ((K1, -1000), (K2, -3000), (K3, -1000))}
        if i % 3 == 0 and poly == NEEDLE and g[K3] != 0:      # near the kappa_min boundary
            g[K2] = g[K1] / g[K3] - a + sp.Rational(rng.randint(-10, 10), 10**7)
        inside = region.contains(g)
        assert inside == certify(conds, k, interval, g).certified, g
        verdicts.append(inside)
    assert 10 < sum(verdicts) < 140
    for c in region.conditions:
        assert str(sp.sympify(str(c))) == str(c)


def test_gain_region_limits():
    conds = hurwitz_conditions(NEEDLE, lam)
    assert gain_region(conds, k, (-1, 2), GAINS).empty          # kappa = 0 is in the interval
    with pytest.raises(NotImplementedError, match="leading coefficient K1"):
        gain_region([K1 * k**2 + K2 > 0], k, (0, 1), [K1, K2])
    with pytest.raises(NotImplementedError, match="degree 3"):
        gain_region([k**3 + K1 > 0], k, (0, 1), [K1])


# --- the thesis's kappa_max claim and propose_gains --------------------------------------------

def test_kappa_min_not_kappa_max():
    conds = hurwitz_conditions(NEEDLE, lam)
    kmin, kmax = 0.5, 2.0
    at_max = {K1: 1, K3: 1, K2: 1 - kmax + 0.1}      # (3.13) with kappa <- kappa_max
    c = certify(conds, k, (kmin, kmax), at_max)
    assert not c.certified and c.failing_set == ((0.5, 1.9),)
    at_min = {K1: 1, K3: 1, K2: 1 - kmin + 0.1}      # (3.13) with kappa <- kappa_min
    assert certify(conds, k, (kmin, kmax), at_min).certified
    assert certify(conds, k, (kmin, 1e6), at_min).certified     # and for all larger kappa
    assert certify(conds, k, (kmin, kmax), {"K1": 1, "K2": 0.6, "K3": 1}).certified  # names


@pytest.mark.parametrize("interval", [(0.8 / 122, 1.2 / 122), (0.5, 2)])
def test_propose_gains_needle(interval):
    prop = propose_gains(None, k, interval, GAINS, poly=NEEDLE, variable=lam)
    assert prop.certificate.certified and prop.strategy == "pole placement"
    scan_agrees(NEEDLE, {g: v for g, v in prop.gains.items()}, interval)
    again = propose_gains(hurwitz_conditions(NEEDLE, lam), k, interval, GAINS,
                          nominal=prop.gains)
    assert again.strategy == "nominal" and again.gains == prop.gains
    js = prop.to_json()
    assert {sp.Symbol(n, real=True): sp.sympify(v) for n, v in js["gains"].items()} == prop.gains
    assert sp.sympify(js["certificate"]["interval"][0]) == sp.nsimplify(interval[0], rational=True)


def test_propose_gains_gives_up_honestly():
    with pytest.raises(NoCertifiedGains):
        propose_gains(hurwitz_conditions(NEEDLE, lam), k, (-1, 1), GAINS,
                      nominal={K1: 1, K2: 1, K3: 1})


def test_to_json_parses():
    r = routh_array(s**4 + s**3 + 2 * s**2 + 2 * s + 3, s).to_json()
    assert json.loads(json.dumps(routh_array(s**3 + s**2 + s + 1, s).to_json()))["auxiliary"]
    assert sp.sympify(r["rows"][3][0]) == sp.sympify("(2*epsilon - 3)/epsilon")
    c = certify(hurwitz_conditions(NEEDLE, lam), k, (0.5, 2), {K1: 1, K2: -0.9, K3: 1}).to_json()
    assert sp.sympify(c["failing_condition"]) == sp.sympify("kappa*(-K1 + K2*K3 + K3*kappa) > 0")
    g = gain_region(hurwitz_conditions(lam**2 + K1 * lam + k**2 + K2 * k + K3, lam), k, (0.5, 2),
                    GAINS).to_json()
    assert any(isinstance(sp.sympify(x), sp.Or) for x in g["conditions"])
    for obj in (r, c, g, propose_gains(None, k, (0.5, 2), GAINS, poly=NEEDLE, variable=lam)):
        json.dumps(obj if isinstance(obj, dict) else obj.to_json())
