"""The sections of a report, each a function of the :class:`~lie_reduce.report.collect.Collected`
that returns ``(title, html)`` or None when the spec has nothing for it.

:data:`SECTIONS` is the order; a later capability adds a section by appending a function. The
studies section needs no change for a new study kind: its document is tabulated as it is, and
its figures come from :func:`~lie_reduce.report.study_figures.study_figures`.
"""
from __future__ import annotations

import html

from lie_reduce.errors import SpecError
from lie_reduce.report.design_figures import closed_loop_figure, robust_figure, roa_figure
from lie_reduce.report.mathml import math_html, math_matrix, math_vector
from lie_reduce.report.study_figures import study_figures
from lie_reduce.report.tables import doc_tables, fmt, kv_table, num_cell, table, value_cell
from lie_reduce.report.thesis import MISSING, resolve

__all__ = ["SECTIONS"]


def _e(text) -> str:
    return html.escape(str(text))


def _equilibria(pairs) -> str:
    """Points (MathML vectors as rows) with their stability, one per line."""
    return "<br>".join(
        math_html(f"Matrix([[{', '.join(str(c) for c in point)}]])") + f" {_e(stability)}"
        for point, stability in pairs)


def _maths(items) -> str:
    return ", ".join(math_html(x) for x in items)


def _eq(label: str, body: str) -> str:
    return f'<div class="eq"><span class="lbl">{_e(label)}</span> {body}</div>'


def section_spec(c):
    spec = c.spec
    params = [[f"<th>{_e(n)}</th>", num_cell(float(p.value)), f"<td>{_e(p.unit or '')}</td>"]
              for n, p in spec.parameters.items()]
    skipped = "".join(f"<li><b>{_e(stage)}</b>: {_e(why)}</li>" for stage, why in c.skipped.items())
    try:
        source = open(c.path, encoding="utf-8").read()
    except OSError:
        source = ""
    times = ", ".join(f"{k} {v:.2f} s" for k, v in c.seconds.items())
    body = (f"<p>{_e(getattr(spec, 'description', '') or '')}</p>"
            f"<p>Group <b>{_e(spec.group.name)}</b>; file <code>{_e(c.path)}</code>.</p>"
            + (table(["parameter", "value", "unit"], params) if params else "")
            + (f"<p>Stages not shown:</p><ul>{skipped}</ul>" if skipped else "")
            + f"<p class=small>Stage wall times in this run: {_e(times)}.</p>"
            + f"<details><summary>the spec as written</summary><pre>{_e(source)}</pre></details>")
    return "Spec", body


def section_derivation(c):
    d = c.reduce
    if d is None:
        return None
    sub, base = d["subgroup"], d["base"]
    parts = [f"<p>Task-invariant subgroup H: <b>{_e(sub['description'])}</b>, dim H = "
             f"{sub['dim']} ({_e(sub.get('verified', ''))}); base space B = G/H of dim "
             f"{base['dim']} in coordinates {_e(', '.join(base['coordinates']))}.</p>"]
    if sub["basis"]:
        parts.append(_eq("Lie algebra of H (twists, translation first):",
                         " ".join(math_vector(b) for b in sub["basis"])))
    parts.append(_eq("projection π(g) =", math_vector(base["projection"])))
    if base.get("constraints"):
        parts.append(_eq("constraints (= 0):", _maths(base["constraints"])))
    sec = base.get("section")
    if sec:
        where = ("global" if sec.get("global")
                 else "local, excluding " + ", ".join(sec.get("excludes") or []))
        parts.append(_eq(f"section s(r) ({where}):", math_matrix(sec["element"])))
    red = d["reduced"]
    parts.append(_eq("reduced drift f₀(r) =", math_vector(red["drift"])))
    for name, f in red["inputs"].items():
        parts.append(_eq(f"input field of {name}:", math_vector(f)))
    rec = d.get("reconstruction")
    if rec:
        parts.append(_eq("reconstruction (5.4), drift on the basis of H:",
                         math_vector(rec["drift"])))
        for name, f in rec["inputs"].items():
            parts.append(_eq(f"reconstruction, input {name}:", math_vector(f)))
    parts.append(_eq("reduced task φ_B(r) =", math_html(d["task_reduced"])))
    ctrl = d.get("controller")
    if ctrl:
        parts.append(f"<h3>Controller ({_e(ctrl['method'])}, certified: "
                     f"{'yes' if ctrl.get('certified') else 'no'})</h3>")
        for name, u in ctrl["inputs"].items():
            parts.append(_eq(f"{name}(r) =", math_html(u)))
        parts.append(_eq("Lyapunov rate dV/dt =", math_html(ctrl["lyapunov_rate"])))
        rows = []
        for i, e in enumerate(ctrl.get("equilibria") or []):
            src = f"reduce.controller.equilibria.{i}"
            rows.append([value_cell(e["point"], f"{src}.point"),
                         value_cell(e["stability"], f"{src}.stability"),
                         value_cell([ev[0] for ev in e.get("eigenvalues", [])])])
        if rows:
            parts.append(table(["equilibrium r", "stability", "Re of eigenvalues"], rows,
                               "Closed-loop equilibria (LaSalle)"))
        parts.append(f"<p class=arg>{_e(ctrl.get('argument', ''))}</p>")
    for note in d.get("notes") or []:
        parts.append(f"<p class=note>{_e(note)}</p>")
    ch = d.get("chart")
    if ch:
        parts.append(f"<h3>Chart system in ({_e(', '.join(ch['reduced_coordinates']))})</h3>")
        parts.append(_eq("drift:", math_vector(ch["reduced"]["drift"])))
        for name, f in ch["reduced"]["inputs"].items():
            parts.append(_eq(f"input field of {name}:", math_vector(f)))
        parts.append(_eq("singular set (= 0):", _maths(ch["singular_set"])))
    return "Derivation (reduce)", "".join(parts)


def _linearisation(fl) -> list:
    rd = fl["relative_degree"]
    parts = [f"<p>Output {math_html(fl['output'])}, relative degree "
             f'<span data-src="design.feedback_linearization.relative_degree" '
             f'data-value="{rd}">{rd}</span>; controllable: {fl.get("controllable")}, '
             f"observable: {fl.get('observable')}.</p>",
             _eq("s (3.5) =", math_vector(fl["coordinates"])),
             _eq("ν (3.6) =", math_html(fl["nu"])),
             _eq("singular set (= 0):", _maths(fl["singular_set"])),
             _eq("A, B, C (3.7):", " ".join(math_matrix(fl[m]) for m in "ABC"))]
    if fl.get("inverse"):
        parts.append(_eq("inverse map q(s):", math_vector(fl["inverse"])))
    return parts


def _gains(ctrl) -> str:
    def row(label, values, src):
        return [f"<th>{label}</th>"] + [num_cell(v, f"{src}.{i}") for i, v in enumerate(values)]
    rows = [row("K", ctrl["K"][0], "design.controller.K.0"),
            row("L", ctrl["L"], "design.controller.L"),
            row("discrete K", ctrl["discrete"]["K"][0], "design.controller.discrete.K.0")]
    poles = ", ".join(f"{p[0]:.4g}" for p in ctrl["poles"])
    return table(["gain", *(f"s{i + 1}" for i in range(len(ctrl["K"][0])))], rows,
                 f"Gains (observer: {ctrl['observer']}; poles of A - BK: {poles})")


def _regions(d) -> list:
    roa = d.get("region_of_attraction")
    if not roa:
        return []
    names, rows = list(roa["bounds"]), []
    for label, src in (("certified in s", "design.region_of_attraction.bounds"),
                       ("certified in T s", "design.region_of_attraction.scaled.bounds"),
                       ("empirical", "design.region_of_attraction.empirical")):
        values = resolve({"design": d}, src)
        if values is not MISSING:
            rows.append([f"<th>{label}</th>"] + [num_cell(values[n], f"{src}.{n}") for n in names])
    parts = [table(["region", *(f"|{n}|" for n in names)], rows,
                   "Region of attraction (3.3.2): the largest offset from the task point q* "
                   "per coordinate alone, in either direction, the others at q* = ("
                   + ", ".join(f"{n} = {fmt(v)}" for n, v in (roa.get("center") or {}).items())
                   + "); angles in radians, lengths in the spec's unit"),
             kv_table([(k, roa[k]) for k in ("d", "d_bound", "a", "b", "c", "epsilon") if k in roa],
                      "design.region_of_attraction", "Constants of the certificate")]
    fig = roa_figure(d)
    return parts + ([fig.to_html()] if fig else [])


def _codes(items) -> str:
    return "; ".join(math_html(x) for x in items or [])


def _routh(d) -> list:
    rh = d.get("routh_hurwitz")
    if not rh or not rh.get("polynomial"):
        return []
    parts = ["<h3>Routh-Hurwitz</h3>",
             _eq(f"characteristic polynomial (3.12) in {rh.get('variable', '')}:",
                 math_html(rh["polynomial"])),
             f"<p>Conditions: {_codes(rh['conditions'])}</p>"]
    rob = rh.get("robust")
    if not rob:
        return parts
    lo, hi = rob["interval"]
    verdict = "certified" if rob.get("certified") else "NOT certified"
    fails = (f" (fails at {rob['failing_value']:.6g})"
             if rob.get("failing_value") is not None else "")
    parts.append(f"<p>Over {_e(rob['parameter'])} in [{lo:.6g}, {hi:.6g}] the spec's gains are "
                 f"<b>{verdict}</b>{fails}. Gain region: {_codes(rob.get('gain_region'))}</p>")
    proposed = rob.get("proposed") or {}
    rows = [[f"<th>{_e(k)}</th>", num_cell(v, f"design.routh_hurwitz.robust.gains.{k}"),
             num_cell(proposed[k], f"design.routh_hurwitz.robust.proposed.{k}")
             if k in proposed else "<td></td>"] for k, v in rob["gains"].items()]
    parts.append(table(["gain", "spec", "proposed"], rows))
    fig = robust_figure(d)
    return parts + ([fig.to_html()] if fig else [])


def section_design(c):
    d = c.design
    if d is None:
        return None
    parts = (_linearisation(d["feedback_linearization"]) + [_gains(d["controller"])]
             + _regions(d) + _routh(d))
    return "Design", "".join(parts)


def section_codegen(c):
    g = c.codegen
    if g is None:
        return None
    rows = [[f"<td><code>{_e(f)}</code></td>", num_cell(size, f"codegen.sizes.{f}"),
             num_cell(g["lines"][f], f"codegen.lines.{f}") if f in g["lines"] else "<td></td>"]
            for f, size in g["sizes"].items()]
    if g.get("ns_per_step") is not None:
        timing = (f'<b data-src="codegen.ns_per_step" data-kind="timing">'
                  f'{g["ns_per_step"]:.1f} ns</b> of CPU time (best of 5 repeats of a C loop on '
                  f"this machine while the report was made; "
                  f"<code>{_e(g.get('cflags', ''))}</code>)")
    else:
        timing = "not timed"
    api = "".join(f"<pre>{_e(a)}</pre>" for a in g["api"])
    return "Generated code (codegen)", (
        f"<p>Controller <code>{_e(g['name'])}</code>, observer {_e(g['observer'])}: "
        f"{g['n_meas']} measurement(s), {g['n_state']} state double(s), "
        f"{g['n_input']} input(s).</p>" + api + f"<p>One <code>step</code> call: {timing}.</p>"
        + table(["file", "bytes", "lines"], rows))


def section_studies(c):
    if not c.studies:
        return None
    parts = []
    for run in c.studies:
        parts.append(f"<h3 id=\"study-{_e(run.name)}\">Study {_e(run.name)} "
                     f"(kind {_e(run.kind)})</h3>")
        if run.error:
            parts.append(f"<p class=note>not run: {_e(run.error)}</p>")
            continue
        if run.summary:
            parts.append(f"<p>{_e(run.summary)}</p>")
        parts.append(doc_tables(run.doc, f"studies.{run.name}"))
        parts.extend(f.to_html() for f in study_figures(run))
    return "Studies (simulate)", "".join(parts)


def section_closed_loop(c):
    """A closed-loop figure for a certified controller of reduce when no study shows one."""
    if c.reduction is None or c.studies or c.design is not None:
        return None
    opts = dict(c.spec.blocks.get("report") or {})
    start, horizon = opts.get("start"), opts.get("horizon")
    dim = c.spec.group.tangent_dim
    if start is not None and (not isinstance(start, (list, tuple)) or len(start) != dim
                              or not all(isinstance(v, (int, float)) for v in start)):
        raise SpecError(f"report.start must be a twist of {dim} numbers (translation first)",
                        file=c.spec.file, field="report.start")
    if horizon is not None and (not isinstance(horizon, (int, float)) or horizon <= 0):
        raise SpecError("report.horizon must be a positive number", file=c.spec.file,
                        field="report.horizon")
    fig = closed_loop_figure(c.reduction, c.spec, horizon=horizon, start=start)
    if fig is None:
        return None
    return "Closed-loop simulation", fig.to_html()


def section_thesis(c):
    rows = c.claims
    if not rows:
        return "Thesis against lie_reduce", "<p>The thesis states nothing for this system.</p>"
    body = []
    for r in rows:
        shown = r.thesis
        if r.compare == "equilibria":
            thesis_cell = "<td>" + _equilibria((p, st) for p, st in shown) + "</td>"
        else:
            thesis_cell = value_cell(shown, math=True)
        cls = "ok" if r.agrees else ("na" if r.status == "not in this run" else "bad")
        if r.ours is None:
            ours_cell = "<td>&mdash;</td>"
        elif r.compare == "equilibria":
            ours_cell = (f'<td data-src="{_e(r.source)}">'
                         + _equilibria((e["exact"] if "exact" in e else e["point"],
                                        e["stability"]) for e in r.ours) + "</td>")
        else:
            ours_cell = value_cell(r.ours, r.source, math=True)
        body.append([f"<td>{_e(r.what)}</td>", f"<td>{_e(r.section)}</td>",
                     f"<td class=quote>{_e(r.quote)}</td>", thesis_cell, ours_cell,
                     f'<td class="{cls}">{_e(r.status)}</td>',
                     f"<td>{_e(r.reason or ('no reason recorded' if cls == 'bad' else ''))}</td>"])
    n_ok = sum(r.agrees for r in rows)
    return "Thesis against lie_reduce", (
        f"<p>{n_ok} of {len(rows)} statements agree. Thesis statements are quotations "
        f"(section given); our values are this run's JSON fields.</p>"
        + table(["what", "thesis", "statement", "thesis value", "lie_reduce", "verdict",
                 "reason where they differ"], body, cls="wide thesis"))


SECTIONS = [section_spec, section_thesis, section_derivation, section_design, section_codegen,
            section_studies, section_closed_loop]
