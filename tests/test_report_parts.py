"""The report's parts without running stages: thesis comparisons, tables, MathML."""
from __future__ import annotations

import json
import re

import pytest
from hypothesis import given, settings, strategies as st

from lie_reduce.report.mathml import math_html
from lie_reduce.report.tables import doc_tables
from lie_reduce.report.thesis import MISSING, _all_claims, compare, resolve

CTX = {"gain": "k", "values": {"kappa": 1 / 122, "rho": 2.0, "k": 0.05}}


def test_expressions_equal_up_to_trig_identities():
    assert compare({"compare": "expression", "thesis": ["sin(2*r2)"]},
                   ["2*sin(r2)*cos(r2)"], CTX)[0] == "agrees"


def test_expression_that_differs_is_found():
    assert compare({"compare": "expression", "thesis": "k*r2"}, "k*r3", CTX)[0] == "differs"
    # a factor that depends on the state is not "up to a factor"
    assert compare({"compare": "expression", "thesis": "r2"}, "r2*r1", CTX)[0] == "differs"


def test_gain_scale_and_constant_factor_are_named():
    status, _ = compare({"compare": "expression", "thesis": "-(1 + r1*k)/rho"},
                        "(-k*r1*rho**2 - 1)/rho", CTX)
    assert status == "agrees up to the gain: k -> k*rho**2"
    status, _ = compare({"compare": "expression", "thesis": "-(r2 + r1)**2"},
                        "-4*k*(r2 + r1)**2", CTX)
    assert status == "agrees up to the factor 4*k"


def test_substitution_maps_thesis_symbols_to_ours():
    claim = {"compare": "expression", "thesis": ["r1", "kappa*cos(r2)*sin(r3)"],
             "substitute": {"r1": "x", "r2": "beta", "r3": "gamma"}}
    assert compare(claim, ["x", "kappa*sin(gamma)*cos(beta)"], CTX)[0] == "agrees"
    assert compare(claim, ["x", "kappa*sin(beta)*cos(gamma)"], CTX)[0] == "differs"


def test_number_with_parameters_and_tolerance():
    claim = {"compare": "number", "thesis": "Min(1, 1/kappa)/2", "tolerance": 1e-6}
    assert compare(claim, 0.5, CTX) == ("agrees", 0.5)
    assert compare(claim, 0.5 / 122, CTX)[0] == "differs"
    assert compare({"compare": "number", "thesis": 0.9856, "tolerance": 0.002}, 0.9870,
                   CTX)[0] == "agrees"


def test_conditions_compared_on_samples():
    sample = {"K1": [-1, 1], "K2": [-1, 1], "K3": [-1, 1], "kappa": [0.001, 0.1]}
    thesis = ["K1 > 0", "K3 > 0", "K2 > K1/K3 - kappa"]
    same = ["K1 > 0", "K3 > 0", "-K1 + K2*K3 + K3*kappa > 0"]
    claim = {"compare": "conditions", "thesis": thesis, "sample": sample}
    assert compare(claim, same, CTX)[0].startswith("agrees")
    # without K3 > 0 the division cannot be cleared: not equivalent
    assert compare(claim, ["K1 > 0", "-K1 + K2*K3 + K3*kappa > 0"], CTX)[0] == "differs"
    # the condition at kappa_max against the one at kappa_min
    at = {"compare": "conditions", "sample": {"K1": [0, 0.2], "K2": [0, 1], "K3": [0, 1]},
          "thesis": ["K1 > 0", "K3 > 0", "K2 > K1/K3 - 1.2/122"]}
    assert compare(at, ["K1 > 0", "K3 > 0", "-305*K1 + 305*K2*K3 + 2*K3 > 0"],
                   CTX)[0] == "differs"


def test_equilibria_need_point_and_stability():
    claim = {"compare": "equilibria", "thesis": [[[1, 0, 0], "stable"], [[-1, 0, 0], "saddle"]]}
    ours = [{"point": [1.0, 0.0, 0.0], "stability": "stable"},
            {"point": [-1.0, 0.0, 0.0], "stability": "saddle"}]
    assert compare(claim, ours, CTX)[0] == "agrees"
    ours[1]["stability"] = "unstable"
    assert compare(claim, ours, CTX)[0] == "differs"
    rho = {"compare": "equilibria", "thesis": [[["0", "rho"], "stable"]]}
    assert compare(rho, [{"point": [0.0, 2.0], "stability": "stable"}], CTX)[0] == "agrees"


def test_resolve_paths_with_dotted_keys_and_indices():
    docs = {"codegen": {"sizes": {"a.h": 3}}, "x": {"l": [{"b": 2}]}, "n": {"v": None}}
    assert resolve(docs, "codegen.sizes.a.h") == 3
    assert resolve(docs, "x.l.0.b") == 2
    assert resolve(docs, "x.l.1.b") is MISSING
    assert resolve(docs, "n.v") is MISSING


def test_claims_file_is_well_formed():
    kinds = {"exact", "number", "expression", "conditions", "equilibria"}
    claims = _all_claims()
    assert claims
    for spec, rows in claims.items():
        for row in rows:
            assert {"what", "section", "quote", "thesis", "ours"} <= set(row), (spec, row)
            assert row.get("compare", "exact") in kinds, (spec, row)
            assert row["ours"].split(".")[0] in {"reduce", "design", "codegen", "studies"}
            if row.get("compare") == "number" and isinstance(row["thesis"], float):
                assert "tolerance" in row, (spec, row["what"])


scalars = st.one_of(st.integers(-10**6, 10**6),
                    st.floats(allow_nan=False, allow_infinity=False, width=64),
                    st.text(alphabet="abc xyz", max_size=6))
keys = st.text(alphabet="abcdefgh_", min_size=1, max_size=5)
docs = st.recursive(st.dictionaries(keys, scalars, min_size=1, max_size=4),
                    lambda children: st.dictionaries(keys, children, min_size=1, max_size=3),
                    max_leaves=12)


@settings(max_examples=60, deadline=None)
@given(docs)
def test_every_number_in_a_doc_table_points_at_its_value(doc):
    text = doc_tables(doc, "root")
    for src, value in re.findall(r'data-src="([^"]+)" data-value="([^"]+)"', text):
        import html
        got = resolve({"root": doc}, src)
        assert got is not MISSING, src
        assert json.loads(html.unescape(value)) == got


@pytest.mark.parametrize("expr", ["kappa*sin(beta)", "K1 < 0", "-K1 + K2*K3 > 0",
                                  "asin(s3/(kappa*sqrt(1 - s2**2)))", "r1**2/2 + rho"])
def test_mathml_is_well_formed_and_has_no_url(expr):
    import xml.etree.ElementTree as ET
    text = math_html(expr)
    assert "http" not in text and text.startswith("<math")
    ET.fromstring(text.replace("&InvisibleTimes;", "&#8290;").replace("&#", "&#"))


def test_text_sympy_cannot_read_is_escaped():
    assert math_html("a <= = b") == "<code>a &lt;= = b</code>"
