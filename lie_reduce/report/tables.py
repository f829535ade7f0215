"""HTML tables whose numbers carry the JSON field they came from.

Every number cell is ``<td class="num" data-src="design.region_of_attraction.d" data-value="...">``:
the ``data-src`` path points into the run's JSON documents (:meth:`Collected.docs`), and
``data-value`` is the exact value, so tests can recompute the stage and compare each cell.
A study's document becomes tables with no code per study kind (:func:`doc_tables`).

>>> from lie_reduce.report.tables import num_cell
>>> num_cell(0.25, "studies.grid.converged_fraction")
'<td class="num" data-src="studies.grid.converged_fraction" data-value="0.25">0.25</td>'
"""
from __future__ import annotations

import html
import json

from lie_reduce.report.mathml import math_html, math_matrix, math_vector

__all__ = ["num_cell", "value_cell", "table", "kv_table", "doc_tables", "fmt", "TIMING_KEYS"]

#: fields that measure this machine, not the result (not compared by the tests)
TIMING_KEYS = {"wall_s", "setup_s", "threads", "backend", "ns_per_step", "ok_fraction"}


def fmt(value) -> str:
    """How a number is printed: integers whole, floats to 6 significant digits."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}".replace(",", "\u202f") if abs(value) >= 10000 else str(value)
    return f"{value:.6g}"


def num_cell(value, src: str | None = None) -> str:
    attrs = ""
    if src is not None:
        kind = ' data-kind="timing"' if src.rsplit(".", 1)[-1] in TIMING_KEYS else ""
        attrs = f' data-src="{html.escape(src)}" data-value="{json.dumps(value)}"{kind}'
    return f'<td class="num"{attrs}>{html.escape(fmt(value))}</td>'


def value_cell(value, src: str | None = None, math: bool = False) -> str:
    """A cell for any JSON value: numbers as :func:`num_cell`, expressions as MathML."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return num_cell(value, src)
    attrs = f' data-src="{html.escape(src)}"' if src else ""
    if value is None:             # nothing to compare: the cell points nowhere
        return "<td>&mdash;</td>"
    if isinstance(value, bool):
        return f"<td{attrs}>{'yes' if value else 'no'}</td>"
    if isinstance(value, str):
        return f"<td{attrs}>{math_html(value) if math else html.escape(value)}</td>"
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                       for v in value) and len(value) <= 12:
        text = ", ".join(fmt(v) for v in value)
        value_attr = html.escape(json.dumps(value))
        return f'<td class="num"{attrs} data-value="{value_attr}">[{text}]</td>'
    if math and isinstance(value, list) and value and all(isinstance(v, str) for v in value):
        return f"<td{attrs}>{math_vector(value)}</td>"
    rows_of_entries = isinstance(value, list) and value and all(
        isinstance(r, list) and all(isinstance(v, (str, int, float)) for v in r) for r in value)
    if math and rows_of_entries:
        return f"<td{attrs}>{math_matrix(value)}</td>"
    text = json.dumps(value)
    if len(text) > 160:
        text = text[:157] + "..."
    return f"<td{attrs}><code>{html.escape(text)}</code></td>"


def table(header, rows, caption: str | None = None, cls: str = "") -> str:
    """``rows`` are lists of ready ``<td>`` strings."""
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(r) + "</tr>" for r in rows)
    return (f'<table class="{cls}">{cap}<thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>")


def kv_table(items, root: str, caption: str | None = None, math: bool = False) -> str:
    """A two-column table of ``key -> value`` where each value sits at ``root.key``."""
    rows = [[f"<th>{html.escape(str(k))}</th>", value_cell(v, f"{root}.{k}", math)]
            for k, v in items]
    return table(["field", "value"], rows, caption, cls="kv")


#: a list of records longer than this stays one (shortened) JSON cell
MAX_RECORD_ROWS = 60


def _flat(record: dict, prefix: str = "") -> dict | None:
    """``{"a": 1, "b": {"c": 2}}`` -> ``{"a": 1, "b.c": 2}``; None if a value is a list
    (not a table cell). The dotted names are also the JSON paths below the record."""
    out = {}
    for key, value in record.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            inner = _flat(value, name + ".")
            if inner is None:
                return None
            out.update(inner)
        elif isinstance(value, list):
            return None
        else:
            out[name] = value
    return out


def _records(value) -> list | None:
    """A short list of mappings of scalars, nested or not (a study's per-trial ``rows``, a
    sweep's ``cells``), flattened: shown as a table with a row per entry."""
    if not (isinstance(value, list) and 0 < len(value) <= MAX_RECORD_ROWS
            and all(isinstance(v, dict) and v for v in value)):
        return None
    flat = [_flat(v) for v in value]
    return None if any(f is None for f in flat) else flat


def doc_tables(doc: dict, root: str, caption: str | None = None) -> str:
    """Any JSON document as tables: the scalars (and short lists) in one key/value table
    (captioned ``caption``), each mapping of mappings (e.g. a study's ``groups``) and each
    short list of flat mappings (e.g. per-trial ``rows``) as a table with a row per entry,
    other mappings as key/value tables of their own, captioned by their key."""
    scalars, parts = [], []
    for key, value in doc.items():
        src = f"{root}.{key}"
        records = _records(value)
        if records:
            columns = list(dict.fromkeys(c for v in records for c in v))
            rows = [[value_cell(entry[c], f"{src}.{i}.{c}") if c in entry else "<td></td>"
                     for c in columns] for i, entry in enumerate(records)]
            parts.append(table(columns, rows, caption=key, cls="wide"))
        elif isinstance(value, dict) and value and all(isinstance(v, dict) for v in value.values()):
            columns = []
            for v in value.values():
                columns += [c for c in v if c not in columns and not isinstance(v[c], dict)]
            # an entry without a column (e.g. hardware: the tracker has no rate limit) gets
            # an empty cell that points nowhere, not a number the JSON does not hold
            rows = [[f"<th>{html.escape(str(name))}</th>"]
                    + [value_cell(entry[c], f"{src}.{name}.{c}") if c in entry else "<td></td>"
                       for c in columns]
                    for name, entry in value.items()]
            parts.append(table([key, *columns], rows, caption=key, cls="wide"))
        elif isinstance(value, dict):
            parts.append(doc_tables(value, src, caption=key)
                         .replace("<table", f"<table data-of=\"{key}\"", 1) if value else "")
        else:
            scalars.append((key, value))
    head = kv_table(scalars, root, caption) if scalars else ""
    return head + "".join(parts)
