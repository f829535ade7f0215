"""``lie-reduce report``: self-contained pages whose numbers are the stages' JSON.

Two reports are built once per module (cart_circle through the CLI; the planar needle with a
small grid study and Figure 3.4 through the API) and checked for: no URL of any kind, every
image a decodable PNG, and every table cell that names a JSON field equal to that field when
``reduce``, ``design``, ``codegen`` and ``simulate`` are run again, independently.
"""
from __future__ import annotations

import base64
import html
import io
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import lie_reduce
from lie_reduce.__main__ import main
from lie_reduce.report.tables import TIMING_KEYS, fmt
from lie_reduce.report.thesis import MISSING, claims_for, resolve

ROOT = Path(__file__).resolve().parent.parent
CART = ROOT / "derivations" / "cart_circle.yaml"
NEEDLE = ROOT / "derivations" / "needle_planar.yaml"
NEEDLE_RUNS, NEEDLE_STUDIES = 40, ("grid", "figure3_4")


class Cells(HTMLParser):
    """Every element with ``data-src``: its attributes and text; every ``img`` src; every
    attribute value (for the URL check)."""

    def __init__(self):
        super().__init__()
        self.cells, self.images, self.attributes, self._open = [], [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.attributes += [(tag, k, v) for k, v in attrs]
        if tag == "img":
            self.images.append(a.get("src", ""))
        if "data-src" in a:
            self._open.append([tag, a, []])
        elif self._open:
            self._open.append(None)

    def handle_endtag(self, tag):
        if self._open:
            top = self._open.pop()
            if top is not None:
                self.cells.append({"tag": top[0], **top[1], "text": "".join(top[2]).strip()})

    def handle_data(self, data):
        for entry in self._open:
            if entry is not None:
                entry[2].append(data)


def _parse(text: str) -> Cells:
    p = Cells()
    p.feed(text)
    return p


@pytest.fixture(scope="module")
def cart_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report_cart")
    assert main(["report", str(CART), "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def needle_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report_needle")
    result = lie_reduce.report([NEEDLE], out, runs=NEEDLE_RUNS, studies=NEEDLE_STUDIES,
                               timing_steps=2000)
    return out, result


def _pages(folder: Path) -> dict:
    return {p.name: p.read_text(encoding="utf-8") for p in sorted(folder.glob("*.html"))}


def test_cli_writes_a_page_per_spec_and_an_index(cart_report):
    assert sorted(_pages(cart_report)) == ["cart_circle.html", "index.html"]
    index = _pages(cart_report)["index.html"]
    assert 'href="cart_circle.html"' in index


def test_cli_bad_spec_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\ngroup: SE2\nsystem: {inputs: {w: [0, 0, 1]}}\ntask: q + 1\n")
    assert main(["report", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown name 'q'" in err[0]
    assert not (tmp_path / "out").exists()
    # a malformed spec after a good one: read before any stage runs, so still nothing written
    assert main(["report", str(CART), str(bad), "-o", str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()


def test_each_page_is_written_when_its_spec_is_done(tmp_path):
    """A long rebuild that stops keeps the pages it finished: the first spec's page exists
    (whole) when the second spec starts; the index comes last."""
    out, seen = tmp_path / "out", {}

    def progress(message):
        if message == "cart_line: reduce":
            seen["pages"] = sorted(p.name for p in out.glob("*"))
    result = lie_reduce.report([CART, ROOT / "derivations" / "cart_line.yaml"], out,
                               studies=[], timing_steps=0, progress=progress)
    assert seen["pages"] == ["cart_circle.html"]
    assert [p.name for p in result.files] == ["cart_circle.html", "cart_line.html",
                                              "index.html"]
    # rebuilding one page keeps the other listed in the index, with its own row
    before = _parse((out / "index.html").read_text(encoding="utf-8"))
    lie_reduce.report([CART], out, studies=[], timing_steps=0)
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'href="cart_circle.html"' in index and 'href="cart_line.html"' in index
    assert _parse(index).attributes == before.attributes
    assert "9 / 9" in index          # cart_line's thesis rows, read from its page


def test_records_with_nested_fields_become_a_table_whose_cells_point_into_the_json():
    from lie_reduce.report.tables import doc_tables
    doc = {"cells": [{"label": "vx", "value": 4.0, "frames": {"mean": 95.5, "std": 7.0},
                      "final": {"cm": {"mean": 0.02}}},
                     {"label": "vy", "value": 8.0, "frames": {"mean": 99.0, "std": 1.0},
                      "final": {"cm": {"mean": 0.5}}}],
           "runs": [{"x": [1, 2]}]}      # a list inside: stays one JSON cell
    cells = _parse(doc_tables(doc, "studies.d")).cells
    by_src = {c["data-src"]: c for c in cells}
    assert by_src["studies.d.cells.1.final.cm.mean"]["data-value"] == "0.5"
    for src, cell in by_src.items():
        if "data-value" in cell and src.startswith("studies.d.cells"):
            assert json.loads(cell["data-value"]) == resolve({"studies": {"d": doc}}, src)
    assert json.loads(by_src["studies.d.runs"]["text"]) == doc["runs"]


@pytest.mark.parametrize("which", ["cart", "needle"])
def test_no_url_and_nothing_to_fetch(which, cart_report, needle_report):
    folder = cart_report if which == "cart" else needle_report[0]
    for name, text in _pages(folder).items():
        # data URIs are base64 (no ':' or '/' pairs inside), so any scheme or '//' is a URL
        without_data = re.sub(r'data:image/png;base64,[A-Za-z0-9+/=]+', "DATA", text)
        assert not re.search(r"(?i)\b(?:https?|ftp|wss?|file):", without_data), name
        assert "//" not in re.sub(r"(?s)<pre>.*?</pre>", "", without_data).replace(
            "<!DOCTYPE html>", ""), name
        for tag, key, value in _parse(text).attributes:
            if key in ("src", "href", "srcset", "poster", "action", "data"):
                assert value.startswith(("data:image/png;base64,", "#")) or re.fullmatch(
                    r"[a-z0-9_]+\.html", value), (name, tag, key, value[:60])
        assert not re.search(r"(?i)<(?:script|link|iframe|object|embed)\b", text), name
        assert not re.search(r"(?i)@import|url\(", text), name


@pytest.mark.parametrize("which", ["cart", "needle"])
def test_every_image_decodes(which, cart_report, needle_report):
    folder = cart_report if which == "cart" else needle_report[0]
    seen = 0
    for name, text in _pages(folder).items():
        for src in _parse(text).images:
            head, data = src.split(",", 1)
            assert head == "data:image/png;base64"
            with Image.open(io.BytesIO(base64.b64decode(data, validate=True))) as im:
                im.load()
                assert im.format == "PNG" and im.width > 100 and im.height > 100
                lo, hi = im.convert("L").getextrema()
                assert hi - lo > 50, f"{name}: a blank image"
            seen += 1
    assert seen >= (1 if which == "cart" else 4)


def _fresh_docs(path: Path, runs=None, studies=(), regions=True) -> dict:
    """The stages run again, as ``lie-reduce reduce/design/simulate --json`` would
    (``regions=False``: the design without its regions of attraction, which cost most)."""
    import tempfile

    from lie_reduce.codegen import codegen, has_design
    from lie_reduce.studies import simulate
    spec = lie_reduce.load_spec(path)
    docs = {"reduce": lie_reduce.reduce(spec).to_json(), "design": None, "studies": {}}
    if has_design(spec):
        docs["design"] = lie_reduce.design(spec, regions=regions).to_json()
    with tempfile.TemporaryDirectory() as tmp:
        files = codegen(spec, tmp).files.values()
        docs["codegen"] = {"sizes": {Path(f).name: Path(f).stat().st_size for f in files},
                           "lines": {Path(f).name: len(Path(f).read_text().splitlines())
                                     for f in files if not str(f).endswith(".casadi")}}
    for name in studies:
        docs["studies"][name] = simulate(str(path), study=name, runs=runs, seed=0).to_json()
    return docs


def _check_cells(text: str, docs: dict) -> dict:
    """Compare every ``data-src`` cell with the fresh documents; count them per stage."""
    counted = {}
    for cell in _parse(text).cells:
        src = cell["data-src"]
        if src.rsplit(".", 1)[-1] in TIMING_KEYS or cell.get("data-kind") == "timing":
            continue
        expected = resolve(docs, src)
        assert expected is not MISSING, f"{src}: not in the fresh JSON"
        if "data-value" in cell:
            got = json.loads(html.unescape(cell["data-value"]))
            assert got == expected, (src, got, expected)
            if isinstance(expected, (int, float)) and not isinstance(expected, bool):
                assert cell["text"] == fmt(expected), (src, cell["text"])
                shown = float(cell["text"].replace("\u202f", ""))
                assert shown == pytest.approx(expected, rel=1e-5, abs=1e-300), src
        elif isinstance(expected, str) and "math" not in cell["text"]:
            # plain strings are shown as they are; expressions as MathML (checked below)
            if not re.search(r"[*/^()]", expected):
                assert cell["text"] in (expected, ""), (src, cell["text"], expected)
        counted[src.split(".")[0]] = counted.get(src.split(".")[0], 0) + 1
    return counted


def test_cart_numbers_are_the_stages_json(cart_report):
    counted = _check_cells(_pages(cart_report)["cart_circle.html"], _fresh_docs(CART))
    assert counted.get("reduce", 0) >= 8 and counted.get("codegen", 0) >= 7, counted


def test_needle_numbers_are_the_stages_json(needle_report):
    # the regions of attraction are most of design's cost (about 20 s): the fresh design
    # is computed without them, everything else of it must equal the report's run, and the
    # region cells are checked against the report's own design JSON (their tabulation)
    docs = _fresh_docs(NEEDLE, runs=NEEDLE_RUNS, studies=NEEDLE_STUDIES, regions=False)
    own = needle_report[1].collected["needle_planar"].design
    assert {k: v for k, v in own.items() if k != "region_of_attraction"} == \
        {k: v for k, v in docs["design"].items() if k != "region_of_attraction"}
    assert own["region_of_attraction"]["consistent"] is True
    docs["design"]["region_of_attraction"] = own["region_of_attraction"]
    counted = _check_cells(_pages(needle_report[0])["needle_planar.html"], docs)
    assert counted.get("design", 0) >= 20, counted
    assert counted.get("studies", 0) >= 20, counted
    assert counted.get("reduce", 0) >= 5, counted


def test_needle_report_has_the_thesis_figures(needle_report):
    text = _pages(needle_report[0])["needle_planar.html"]
    for caption in ("as thesis Figure 3.4", "as thesis Figure 3.5", "histogram of the final |x|",
                    "Regions of attraction"):
        assert caption in text, caption
    assert text.count("<math") > 20


def test_thesis_table_has_every_claim_with_our_value(needle_report):
    out, result = needle_report
    text = _pages(out)["needle_planar.html"]
    table = text[text.index('class="wide thesis"'):]
    table = table[:table.index("</table>")]
    rows = table.count("<tr>") - 1
    assert rows == len(claims_for("needle_planar"))
    # the grid claim compares the run's own converged fraction (a small study here)
    doc = result.collected["needle_planar"].docs()["studies"]["grid"]
    assert f'data-src="studies.grid.converged_fraction" data-value="{doc["converged_fraction"]}"' in table
    # a study this run did not do is said to be missing, not compared
    assert "not in this run" in table


def test_cart_thesis_rows_agree_and_name_the_gain_scale(cart_report):
    text = _pages(cart_report)["cart_circle.html"]
    table = text[text.index('class="wide thesis"'):]
    assert "agrees up to the gain: k -&gt; k*rho**2" in table
    assert 'class="bad"' not in table[:table.index("</table>")]


# ----------------------------------------------------------------------- a new kind of study
def fake_run(spec, name, entry, *, runs, seed, progress, save):
    """A study kind the report has never seen: a result with groups and saved arrays."""
    rng = np.random.default_rng(seed)
    n = runs or 5
    y = np.cumsum(rng.normal(size=(n, 30)), axis=1)
    if save:
        np.savez(save, y=y, label=np.array("fake"))
    if progress:
        progress(n, n)

    class Result:
        def to_json(self):
            return {"study": name, "runs": n, "score": float(np.abs(y[:, -1]).mean()),
                    "groups": {"left": {"runs": n // 2, "mean": float(y[: n // 2, -1].mean())},
                               "right": {"runs": n - n // 2,
                                         "mean": float(y[n // 2:, -1].mean())}}}

        def summary(self):
            return f"{name}: {n} fake runs"
    return Result()


def test_a_new_study_kind_appears_without_report_code(tmp_path, monkeypatch):
    from lie_reduce.studies import registry
    monkeypatch.setitem(registry.STUDY_KINDS, "fake_kind", "test_report:fake_run")
    spec = tmp_path / "cart_fake.yaml"
    spec.write_text(CART.read_text().replace("name: cart_circle", "name: cart_fake")
                    + "study:\n  wander: {kind: fake_kind}\n")
    result = lie_reduce.report([spec], tmp_path / "out", runs=6, timing_steps=0)
    text = result.html["cart_fake"]
    doc = fake_run(None, "wander", None, runs=6, seed=0, progress=None, save=None).to_json()
    assert f'data-src="studies.wander.score" data-value="{doc["score"]}"' in text
    assert f'data-src="studies.wander.groups.right.mean" data-value="{doc["groups"]["right"]["mean"]}"' in text
    assert "saved &#x27;y&#x27; over the samples" in text
    assert "wander: 6 fake runs" in text


def test_every_thesis_claim_names_a_bundled_spec_and_its_study():
    import yaml
    from lie_reduce.report.thesis import _all_claims
    for name, claims in _all_claims().items():
        spec_file = ROOT / "derivations" / f"{name}.yaml"
        assert spec_file.is_file(), name
        studies = yaml.safe_load(spec_file.read_text(encoding="utf-8")).get("study") or {}
        for claim in claims:
            assert claim["ours"].split(".")[0] in ("reduce", "design", "codegen", "studies")
            if claim["ours"].startswith("studies."):
                assert claim["ours"].split(".")[1] in studies, (name, claim["ours"])
