"""Chart reduction: the needle's (3.2) -> (3.4), checked symbolically and against SE(3) itself."""
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from lie_reduce.charts import get_chart
from lie_reduce.errors import SpecError
from lie_reduce.groups import get_group
from lie_reduce.reduction.chart import reduce_chart
from lie_reduce.spec import load_spec

KAPPA = 0.3  # larger than the spec's 1/122 so that the test trajectories actually turn


@pytest.fixture(scope="module")
def needle():
    spec = load_spec("derivations/needle_planar.yaml")
    _, s = spec.group.symbolic_element()
    drift, inputs = spec.effective_system()
    params = tuple(spec.parameter_symbols().values())
    red = reduce_chart(spec.group, spec.chart, drift, inputs,
                       [s["R11"], s["R12"], s["R13"], s["p1"]], params)
    return spec, red


def _syms(names):
    return {n: sp.Symbol(n, real=True) for n in names}


def test_needle_reduces_to_thesis_3_4(needle):
    spec, red = needle
    q = _syms(red.coordinates)
    kappa = spec.parameter_symbols()["kappa"]
    x, beta, gamma = q["x"], q["beta"], q["gamma"]
    assert red.reduced_coordinates == ("x", "beta", "gamma")
    thesis_drift = [sp.sin(beta), kappa * sp.sin(gamma), -kappa * sp.cos(gamma) * sp.tan(beta)]
    assert all(sp.simplify(a - b) == 0 for a, b in zip(red.drift, thesis_drift, strict=True))
    assert list(red.inputs) == ["w"]
    assert all(sp.simplify(a - b) == 0 for a, b in zip(red.inputs["w"], [0, 0, 1], strict=True))
    # the reduced fields live on the reduced coordinates only
    for e in red.drift + red.inputs["w"]:
        assert sp.sympify(e).free_symbols <= {x, beta, gamma, kappa}
    # singular set: cos(beta) = 0, for the chart and for the reduced system
    assert len(red.singular_set) == 1
    assert sp.simplify(red.singular_set[0] - sp.cos(beta)) == 0
    assert len(red.chart_singular_set) == 1
    assert sp.simplify(red.chart_singular_set[0] - sp.cos(beta)) == 0


def test_needle_full_system_is_thesis_3_2(needle):
    spec, red = needle
    q = _syms(red.coordinates)
    kappa = spec.parameter_symbols()["kappa"]
    a, b, g = q["alpha"], q["beta"], q["gamma"]
    thesis = [sp.sin(b), -sp.cos(b) * sp.sin(a), sp.cos(a) * sp.cos(b),
              kappa * sp.cos(g) / sp.cos(b), kappa * sp.sin(g), -kappa * sp.cos(g) * sp.tan(b)]
    assert all(sp.simplify(e - t) == 0 for e, t in zip(red.full_drift, thesis, strict=True))
    assert tuple(red.full_inputs["w"]) == (0, 0, 0, 0, 0, 1)


def test_to_json_round_trips(needle):
    spec, red = needle
    data = red.to_json()
    assert set(data) == {"coordinates", "reduced_coordinates", "reduced", "singular_set"}
    assert data["reduced_coordinates"] == ["x", "beta", "gamma"]
    names = _syms(list(red.coordinates) + list(spec.parameter_symbols()))
    for text, expr in zip(data["reduced"]["drift"], red.drift, strict=True):
        assert sp.simplify(sp.sympify(text, locals=names) - expr) == 0
    assert [sp.sympify(t, locals=names) for t in data["reduced"]["inputs"]["w"]] == [0, 0, 1]
    assert sp.sympify(data["singular_set"][0], locals=names) == sp.cos(names["beta"])


def _zyx_angles(R):
    """(alpha, beta, gamma) of R = Rx(alpha) Ry(beta) Rz(gamma), for |beta| < pi/2."""
    return (np.arctan2(-R[1, 2], R[2, 2]), np.arcsin(np.clip(R[0, 2], -1, 1)),
            np.arctan2(-R[0, 1], R[0, 0]))


def _wrap(a):
    return np.angle(np.exp(1j * np.asarray(a)))


@pytest.mark.parametrize("time_varying", [False, True])
def test_needle_reduced_matches_group_integration(needle, time_varying):
    """Independent of the chart algebra: integrate g' = g hat(xi) on SE(3), read off angles."""
    spec, red = needle
    G = spec.group
    kappa = spec.parameter_symbols()["kappa"]
    q_all = [sp.Symbol(n, real=True) for n in red.coordinates]
    idx = [red.coordinates.index(n) for n in red.reduced_coordinates]
    q_red = [q_all[i] for i in idx]
    f0 = sp.lambdify((q_red, kappa), list(red.drift), "numpy")
    f1 = sp.lambdify((q_red, kappa), list(red.inputs["w"]), "numpy")
    F0 = sp.lambdify((q_all, kappa), list(red.full_drift), "numpy")
    F1 = sp.lambdify((q_all, kappa), list(red.full_inputs["w"]), "numpy")
    xi0 = np.array([0.0, 0.0, 1.0, KAPPA, 0.0, 0.0])   # v = 1 twist of needle_planar.yaml
    xi1 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])

    rng = np.random.default_rng(7 + time_varying)
    T = 2.0
    for _ in range(3):
        q0 = np.concatenate([rng.normal(size=3), rng.uniform(-np.pi, np.pi, 1),
                             rng.uniform(-0.4, 0.4, 1), rng.uniform(-np.pi, np.pi, 1)])
        g0 = np.array(get_chart("zyx_fixed", "SE3").build(*q0), dtype=float)
        c = rng.uniform(-1, 1)
        u = (lambda t, c=c: c + 0.8 * np.sin(3 * t)) if time_varying else (lambda t, c=c: c)

        if time_varying:
            sol = solve_ivp(lambda t, y: (y.reshape(4, 4) @ G.hat(xi0 + u(t) * xi1)).ravel(),
                            (0, T), g0.ravel(), method="DOP853", rtol=1e-11, atol=1e-12)
            gT = sol.y[:, -1].reshape(4, 4)
        else:  # exact: a constant twist integrates to the group exponential
            gT = g0 @ G.exp(T * (xi0 + c * xi1))
        alpha, beta, gamma = _zyx_angles(gT[:3, :3])
        truth = np.array([gT[0, 3], gT[1, 3], gT[2, 3], alpha, beta, gamma])

        red_sol = solve_ivp(lambda t, r: np.add(f0(r, KAPPA), np.multiply(f1(r, KAPPA), u(t))),
                            (0, T), q0[idx], method="DOP853", rtol=1e-10, atol=1e-12)
        rT = red_sol.y[:, -1]
        assert abs(rT[0] - truth[0]) < 1e-7
        assert np.all(np.abs(_wrap(rT[1:] - truth[[4, 5]])) < 1e-7)

        full_sol = solve_ivp(lambda t, r: np.add(F0(r, KAPPA), np.multiply(F1(r, KAPPA), u(t))),
                             (0, T), q0, method="DOP853", rtol=1e-10, atol=1e-12)
        qT = full_sol.y[:, -1]
        assert np.all(np.abs(qT[:3] - truth[:3]) < 1e-7)
        assert np.all(np.abs(_wrap(qT[3:] - truth[3:])) < 1e-7)


def _cart(projection_names):
    G = get_group("SE2")
    _, s = G.symbolic_element()
    return reduce_chart(G, get_chart("planar", "SE2"), sp.Matrix([1, 0, 0]),
                        {"w": sp.Matrix([0, 0, 1])}, [s[n] for n in projection_names])


def test_cart_line_following_reduces():
    red = _cart(["R11", "R21", "p2"])
    theta = sp.Symbol("theta", real=True)
    assert red.reduced_coordinates == ("y", "theta")
    assert red.drift == (sp.sin(theta), 0)
    assert red.inputs["w"] == (0, 1)
    assert red.full_drift == (sp.cos(theta), sp.sin(theta), 0)
    assert red.singular_set == () and red.chart_singular_set == ()


def test_so3_rigid_body_heading_reduces():
    """Not in the thesis: SO(3) alone, pi(R) = R^T e1, in the zyx chart."""
    G = get_group("SO3")
    _, s = G.symbolic_element()
    k = sp.Symbol("k", real=True)
    red = reduce_chart(G, get_chart("zyx_fixed", "SO3"), sp.Matrix([k, 0, 0]),
                       {"u": sp.Matrix([0, 0, 1])}, [s["R11"], s["R12"], s["R13"]], (k,))
    beta, gamma = sp.symbols("beta gamma", real=True)
    assert red.reduced_coordinates == ("beta", "gamma")
    expected = [k * sp.sin(gamma), -k * sp.cos(gamma) * sp.tan(beta)]
    assert all(sp.simplify(a - b) == 0 for a, b in zip(red.drift, expected, strict=True))
    assert red.singular_set == (sp.cos(beta),)


def test_cart_position_alone_does_not_reduce():
    with pytest.raises(SpecError, match=r"chart coordinates y that the projection depends on do "
                                        r"not evolve independently.*dy/dt = sin\(theta\).*theta"):
        _cart(["p2"])
    with pytest.raises(SpecError) as err:
        _cart(["p1", "p2"])
    assert err.value.field == "chart"


def test_needle_tip_x_alone_does_not_reduce():
    spec = load_spec("derivations/needle_planar.yaml")
    _, s = spec.group.symbolic_element()
    drift, inputs = spec.effective_system()
    with pytest.raises(SpecError, match=r"coordinates x that .*dx/dt = sin\(beta\).*on beta"):
        reduce_chart(spec.group, spec.chart, drift, inputs, [s["p1"]],
                     tuple(spec.parameter_symbols().values()))


def test_bad_projection_and_chart():
    G = get_group("SE2")
    _, s = G.symbolic_element()
    chart = get_chart("planar", "SE2")
    xi = sp.Matrix([1, 0, 0])
    with pytest.raises(SpecError, match="uses q7") as err:
        reduce_chart(G, chart, xi, {}, [s["p2"] + sp.Symbol("q7")])
    assert err.value.field == "projection"
    with pytest.raises(SpecError, match="depends on no chart coordinate"):
        reduce_chart(G, chart, xi, {}, [s["R11"] ** 2 + s["R21"] ** 2])
    with pytest.raises(SpecError, match="is for SE3, not SE2"):
        reduce_chart(G, get_chart("zyx_fixed", "SE3"), xi, {}, [s["p2"]])
    with pytest.raises(SpecError, match="3 entries"):
        reduce_chart(G, chart, sp.Matrix([1, 0]), {}, [s["p2"]])


def test_trig_normal_form_helpers():
    """The exact zero test and the fallback that removes a coordinate an expression ignores."""
    from lie_reduce.trig import TrigPolynomials as _TrigPolynomials
    a, b = sp.symbols("a b", real=True)
    alg = _TrigPolynomials((a, b))
    assert alg.is_zero(alg.poly(sp.sin(2 * a) - 2 * sp.sin(a) * sp.cos(a)))
    assert not alg.depends_on(alg.poly(sp.sin(a) ** 2 + sp.cos(a) ** 2 + b), a)
    assert alg.depends_on(alg.poly(sp.tan(a)), a)
    raw = (alg.S[a] ** 2 + alg.C[a] ** 2) * sp.sin(b)   # mentions a, does not depend on it
    assert alg.mentions(raw, a) and alg.drop(raw, a) == sp.sin(b)
