"""One self-contained HTML page per spec, and the index: CSS inline, pictures as data URIs,
mathematics as MathML, no URL of any kind (jinja2 templates with autoescape).

Each spec page carries its own index row (``<meta name="lie-reduce-index">``, JSON), so the
index lists every report in the folder, also those an earlier run wrote (:func:`index_rows`).

>>> row = {"file": "a.html", "name": "a", "description": "", "group": "SE2", "agree": "1 / 1",
...        "sections": "Spec", "made": "seed 0"}
>>> index_rows_of(spec_page("a", "", [], version="0", runs_text="x", seed=0, index_row=row))
{'file': 'a.html', 'name': 'a', 'description': '', 'group': 'SE2', 'agree': '1 / 1', 'sections': 'Spec', 'made': 'seed 0'}
"""
from __future__ import annotations

import html
import json
import re
from pathlib import Path

import jinja2

__all__ = ["spec_page", "index_page", "anchor", "index_rows", "index_rows_of"]

_ROW_META = re.compile(r'<meta name="lie-reduce-index" content="([^"]*)">')

CSS = """

body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;max-width:1100px;margin:0 auto;padding:1em 2em;color:#1d1d1f;line-height:1.45}
h1{border-bottom:3px solid #2b6cb0;padding-bottom:.2em}
h2{border-bottom:1px solid #ccd;margin-top:2em}nav ul{columns:2;list-style:none;padding:0}
nav a,a{color:#2b6cb0;text-decoration:none}
table{border-collapse:collapse;margin:.6em 0;font-size:.88em}
th,td{border:1px solid #d5d8de;padding:.25em .5em;vertical-align:top;text-align:left}
thead th{background:#eef2f7}td.num{text-align:right;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:600;padding:.3em 0}table.wide{width:100%}
td.ok{background:#e3f4e3}td.bad{background:#fbe3e0}td.na{background:#eee}
td.quote{font-style:italic;max-width:18em}.eq{margin:.5em 0 .5em 1em;overflow-x:auto}
.eq .lbl{color:#555;margin-right:.4em}math{font-size:1.05em}figure{margin:1em 0}
figure img{max-width:100%;border:1px solid #e2e2e2}
figcaption{font-size:.85em;color:#444;max-width:60em}
pre{background:#f6f8fa;padding:.6em;overflow-x:auto;font-size:.85em}
.note,.small{color:#666;font-size:.9em}.arg{font-size:.9em;background:#f9f9fb;padding:.5em}
"""

_ENV = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)

_SPEC = _ENV.from_string("""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{{ name }}: lie_reduce report</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
{% if index_row %}<meta name="lie-reduce-index" content="{{ index_row }}">
{% endif %}<style>{{ css }}</style></head><body>
<p class="small"><a href="index.html">all reports</a></p>
<h1>{{ name }}</h1>
<p>{{ description }}</p>
<p class="small">lie_reduce {{ version }}; studies run with {{ runs_text }}, seed {{ seed }}.
Every number in the tables is a field of this run's JSON output of <code>reduce</code>,
<code>design</code>, <code>codegen</code> or <code>simulate</code>.</p>
<nav><ul>{% for s in sections %}<li><a href="#{{ s.anchor }}">{{ s.title }}</a></li>{% endfor %}</ul></nav>
{% for s in sections %}<section id="{{ s.anchor }}"><h2>{{ s.title }}</h2>{{ s.body | safe }}</section>
{% endfor %}</body></html>
""")

_INDEX = _ENV.from_string("""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>lie_reduce reports</title>
<style>{{ css }}</style></head><body><h1>lie_reduce reports</h1>
<p class="small">Every report in this folder; index written by lie_reduce {{ version }}. Each row
says how its page was made.</p>
<table class="wide"><thead><tr><th>report</th><th>system</th><th>group</th>
<th>thesis statements agreeing</th><th>sections</th><th>made with</th></tr></thead><tbody>
{% for r in rows %}<tr><td><a href="{{ r.file }}">{{ r.name }}</a></td><td>{{ r.description }}</td>
<td>{{ r.group }}</td><td class="num">{{ r.agree }}</td><td>{{ r.sections }}</td>
<td>{{ r.made }}</td></tr>{% endfor %}
</tbody></table></body></html>
""")


def anchor(title: str) -> str:
    """An id from a section title."""
    return re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-")


def spec_page(name, description, sections, *, version, runs_text, seed,
              index_row: dict | None = None) -> str:
    """``sections``: list of (title, html body); ``index_row``: this page's row of the index
    (kept in the page, see :func:`index_rows`)."""
    return _SPEC.render(name=name, description=description, css=CSS, version=version,
                        runs_text=runs_text, seed=seed,
                        index_row=json.dumps(index_row) if index_row else "",
                        sections=[{"title": t, "anchor": anchor(t), "body": b}
                                  for t, b in sections])


def index_rows_of(page: str) -> dict | None:
    """The index row a spec page carries, or None (not a lie_reduce page, or an older one)."""
    m = _ROW_META.search(page)
    if m is None:
        return None
    try:
        return json.loads(html.unescape(m.group(1)))
    except ValueError:
        return None


def index_rows(folder) -> list:
    """The index rows of every spec page in ``folder``, by name."""
    rows = []
    for path in sorted(Path(folder).glob("*.html")):
        if path.name != "index.html":
            row = index_rows_of(path.read_text(encoding="utf-8"))
            if row is not None:
                rows.append({**row, "file": path.name})
    return sorted(rows, key=lambda r: r["name"])


def index_page(rows, *, version) -> str:
    return _INDEX.render(rows=rows, css=CSS, version=version)
