"""``simulate(spec, study)``: run a named study of a spec; the needle campaigns of Chapter 3.

A study of a kind in the registry (:mod:`~lie_reduce.studies.registry`) is handed to its
runner; the others are the campaigns of 3.4 (kinds ``grid``, ``kappa``, ``single``,
:mod:`~lie_reduce.studies.campaign_studies`): the design's observer-based controller against
the needle on SE(3) in the C loop (:mod:`lie_reduce.simulation.native`) or the Python one
(:mod:`lie_reduce.simulation.reference`), the same counter-based noise in both.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from lie_reduce.codegen.loader import compiler
from lie_reduce.design import cached
from lie_reduce.design import design as derive_design
from lie_reduce.design.reference import ReferenceController
from lie_reduce.errors import SpecError
from lie_reduce.simulation import native, reference
from lie_reduce.simulation.hardware import Hardware, read_hardware
from lie_reduce.spec import load_spec, parse_spec
from lie_reduce.studies.campaign_figures import plot_study
from lie_reduce.studies.campaign_studies import Study, expand, get_study
from lie_reduce.studies.registry import runner_for

__all__ = ["simulate", "StudyResult", "variant_design", "scaled_design"]

_DESIGNS: dict = {}
_NATIVE: dict = {}
_DOCUMENTS: dict = {}     # id(variant design) -> (design, YAML document it was made from)


@dataclass
class StudyResult:
    """The outcome of a study. ``to_json()`` is what ``lie-reduce simulate --json`` prints."""

    study: Study
    seed: int
    backend: str
    x_end: np.ndarray
    flags: np.ndarray
    group: np.ndarray
    groups: list
    start: np.ndarray
    plant_kappa: np.ndarray
    controller_kappa: float
    wall_s: float
    setup_s: float
    threads: int
    x_traj: np.ndarray | None = None
    u_traj: np.ndarray | None = None
    saved: str | None = None
    group_controller_kappa: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)
    hardware: Hardware = field(default_factory=Hardware)
    observer: str = ""
    sample: float = 1.0                   # mm of insertion per sample
    figure: str | None = None

    def group_counts(self, mask) -> dict:
        """converged, diverged, ... over the runs selected by the boolean ``mask``."""
        return self._counts(np.asarray(mask, dtype=bool))

    def summary(self) -> str:
        """One line for people (what the CLI prints without --json)."""
        doc = self._counts(np.ones(self.runs, bool))
        line = (f"{self.study.name}: {doc['runs']} runs, converged {doc['converged']} "
                f"({doc['converged_fraction']:.4f}), diverged {doc['diverged']}, "
                f"non-finite {doc['nonfinite']}, {self.wall_s:.3f} s")
        if len(self.groups) > 1:
            parts = []
            for i, name in enumerate(self.groups):
                c = self._counts(self.group == i)
                parts.append(f"{name} {c['converged_fraction']:.4f}/{c['diverged']}")
            line += " [" + ", ".join(parts) + "]"
        if self.saved:
            line += f"; saved {self.saved}" + (f" and {self.figure}" if self.figure else "")
        return line

    @property
    def runs(self) -> int:
        return len(self.x_end)

    def _counts(self, mask) -> dict:
        x, f = self.x_end[mask], self.flags[mask]
        nonfinite = (f & native.NONFINITE) != 0
        nonfinite |= ~np.isfinite(x)
        ok = ~nonfinite
        conv = int(np.sum(ok & (np.abs(np.where(ok, x, 0)) <= self.study.converged_tol)))
        div = int(np.sum(ok & (np.abs(np.where(ok, x, 0)) > self.study.diverged_tol)))
        n = int(mask.sum())
        finite = np.abs(x[ok])
        return {"runs": n, "converged": conv, "diverged": div,
                "nonfinite": int(nonfinite.sum()),
                "converged_fraction": conv / n if n else 0.0,
                "controller_codes": int(np.sum((f & native.CODE) != 0)),
                "max_abs_x_end": float(finite.max()) if finite.size else None,
                "mean_abs_x_end": float(finite.mean()) if finite.size else None}

    @property
    def converged(self) -> int:
        return self._counts(np.ones(self.runs, bool))["converged"]

    @property
    def diverged(self) -> int:
        return self._counts(np.ones(self.runs, bool))["diverged"]

    @property
    def nonfinite(self) -> int:
        return self._counts(np.ones(self.runs, bool))["nonfinite"]

    @property
    def converged_fraction(self) -> float:
        return self._counts(np.ones(self.runs, bool))["converged_fraction"]

    def to_json(self) -> dict:
        out = {"study": self.study.name, **self._counts(np.ones(self.runs, bool)),
               "wall_s": self.wall_s, "setup_s": self.setup_s, "seed": self.seed,
               "backend": self.backend, "threads": self.threads,
               "controller_kappa": self.controller_kappa,
               "observer": self.observer, "hardware": self.hardware.to_json()}
        if len(self.groups) > 1:
            out["groups"] = {}
            for i, name in enumerate(self.groups):
                m = self.group == i
                entry = self._counts(m)
                entry["plant_kappa"] = float(self.plant_kappa[m][0]) if m.any() else None
                if self.group_controller_kappa:
                    entry["controller_kappa"] = self.group_controller_kappa[i]
                if self.study.kind == "single" and m.any():
                    entry["x_end"] = float(self.x_end[m][0])
                out["groups"][name] = entry
        if self.saved:
            out["saved"] = self.saved
        if self.figure:
            out["figure"] = self.figure
        out.update(self.extra)
        return out


def _kappa(design) -> float:
    for sym, value in design.values.items():
        if str(sym) == "kappa":
            return float(value)
    raise ValueError("the spec has no parameter 'kappa' (the needle's curvature): the "
                     "simulator's plant is the needle of (2.2)")


def _native(design, observer=None):
    key = (id(design), observer)
    if key not in _NATIVE:
        _NATIVE[key] = (design, native.build(design, observer=observer))
    return _NATIVE[key][1]


def simulate(spec, study: str | None = "grid", runs: int | None = None, seed: int = 0,
             progress=None, save=None, *, backend: str = "auto",
             threads: int = 2) -> StudyResult:
    """Run the named ``study`` of ``spec``'s designed controller on the simulated needle.

    Parameters
    ----------
    spec : path, YAML text, TaskSpec, or an already computed Design
    study : ``grid``, ``kappa``, ``figure3_4`` or a study named in the spec's ``study:``;
        None: the first study the spec names (``grid`` if it names none)
    runs : the first N runs of the grid (for ``kappa``: of each side); None: all
    seed : noise seed; run i's noise is a function of (seed, i) only (bit-for-bit repeatable)
    progress : optional ``callback(done, total)``
    save : optional ``.npz`` path for the trajectories (x per sample, u, starts, x_end)
    backend : ``c`` (generated controller and plant in a threaded C loop), ``python``
        (:class:`~lie_reduce.design.reference.ReferenceController`, numpy plant) or ``auto``
        (``c`` if a C compiler is found)
    threads : threads of the C loop
    """
    t_setup = time.perf_counter()
    if study is None:
        study = _first_study(spec)
    external = _registered(spec, study)
    if external is not None:
        run, task_spec, entry = external
        return run(task_spec, study, entry, runs=runs, seed=seed, progress=progress, save=save)
    design = cached(spec)
    task_spec = design.reduction.spec
    try:
        st = get_study(study, task_spec.blocks.get("study"))
        kappa = _kappa(design)
        noise = st.noise if st.noise is not None else design.options.noise
        hardware = read_hardware(task_spec.blocks.get("hardware"), st.hardware, noise=noise)
    except ValueError as exc:
        # the messages name the study or hardware field; the file is the spec's
        raise SpecError(str(exc), file=task_spec.file) from None
    table = expand(st, kappa, runs)
    sample = float(design.options.step)
    if backend == "auto":
        try:
            compiler()
            backend = "c"
        except RuntimeError:
            backend = "python"
    n, length = len(table), st.length
    want_traj = save is not None
    if backend not in ("c", "python"):
        raise ValueError(f"unknown backend {backend!r} (auto, c, python)")
    # one controller per group: the designed one, or (kappa, vary: controller) a redesign
    if st.design:
        design = variant_design(design, st.design)
    if st.kind == "kappa" and st.vary == "controller":
        designs = [scaled_design(design, r) for r in st.controller_kappa_ratio]
    else:
        designs = [design] * len(table.groups)
    runners = [_runner(backend, d) for d in designs]
    setup_s = time.perf_counter() - t_setup
    t0 = time.perf_counter()
    out = [np.zeros(n), np.zeros(n, dtype=np.int32),
           np.zeros((n, length + 1)) if want_traj or backend == "python" else None,
           np.zeros((n, length)) if want_traj or backend == "python" else None]
    done = 0
    if progress is not None:
        progress(0, n)
    chunk = n if (progress is None and backend == "c") else (
        max(500, -(-n // 20)) if backend == "c" else 1) or 1
    for g, run_rows in enumerate(runners):
        rows = np.flatnonzero(table.group == g)
        for a in range(0, len(rows), chunk):
            idx = rows[a:a + chunk]
            x, f, xt, ut = run_rows(table.take(idx), seed, length, hardware, threads,
                                    out[2] is not None, sample)
            out[0][idx], out[1][idx] = x, f
            if out[2] is not None:
                out[2][idx], out[3][idx] = xt, ut
            done += len(idx)
            if progress is not None:
                progress(done, n)
    wall = time.perf_counter() - t0
    x_end, flags, xt, ut = out
    if backend == "python":
        threads = 1
    result = StudyResult(st, seed, backend, x_end, flags, table.group, table.groups,
                         table.start, table.plant_kappa, kappa, wall, setup_s, threads,
                         xt, ut, group_controller_kappa=[_kappa(d) for d in designs],
                         hardware=hardware, observer=design.options.observer, sample=sample)
    if save is not None:
        np.savez_compressed(save, x=xt, u=ut, x_end=x_end, flags=flags, start=table.start,
                            plant_kappa=table.plant_kappa, group=table.group,
                            groups=np.array(table.groups), open_loop=table.open_loop,
                            run_index=table.run_index, seed=seed, study=st.name)
        result.saved = str(save)
        result.figure = str(plot_study(result, Path(save).with_suffix(".png")))
    return result


def _task_spec(spec):
    if hasattr(spec, "discrete") and hasattr(spec, "linearization"):
        return spec.reduction.spec
    if hasattr(spec, "blocks"):
        return spec
    if isinstance(spec, (str, os.PathLike)) and Path(spec).is_file():
        return load_spec(spec)
    return parse_spec(str(spec))


def _first_study(spec) -> str:
    names = list(_task_spec(spec).blocks.get("study") or {})
    return names[0] if names else "grid"


def _registered(spec, study: str):
    """(runner, TaskSpec, entry) when ``study`` is of a kind in the registry, else None."""
    if hasattr(spec, "discrete") and hasattr(spec, "linearization"):
        return None
    task_spec = _task_spec(spec)
    entry = (task_spec.blocks.get("study") or {}).get(study)
    run = runner_for(study, entry)
    return None if run is None else (run, task_spec, entry)


def _runner(backend, design, observer=None):
    """``run(rows, seed, length, hardware, threads, trajectories, sample)
    -> (x_end, flags, xt, ut)``; ``observer`` None: the design's."""
    if backend == "c":
        lib = _native(design, observer)
        return lib.run
    controller = ReferenceController(design, observer)

    def run(rows, seed, length, hardware, threads, trajectories, sample):
        return reference.run(controller, rows, seed, length, hardware, sample=sample)
    return run


def variant_design(design, overrides: dict):
    """The design of the same spec with the ``design:`` fields in ``overrides`` replaced (a
    study's second design, e.g. the thesis's observer with its own poles); memoised."""
    spec = design.reduction.spec
    key = ("variant", id(design), repr(sorted(overrides.items())))
    if key in _DESIGNS:
        return _DESIGNS[key][1]
    doc = _spec_document(design)
    doc["design"] = {**dict(doc.get("design") or {}), **overrides}
    try:
        variant = derive_design(yaml.safe_dump(doc, sort_keys=False), regions=False)
    except SpecError as exc:
        # the error is in the study's override, not in the spec's own design block
        raise SpecError(f"{exc.message} (in the study's design override)", file=spec.file,
                        field=exc.field) from None
    _DESIGNS[key] = (design, variant)
    _DOCUMENTS[id(variant)] = (variant, doc)
    return variant


def _spec_document(design) -> dict:
    """The YAML document a design was made from (a variant's, or its spec file's)."""
    if id(design) in _DOCUMENTS:
        return dict(_DOCUMENTS[id(design)][1])
    return yaml.safe_load(Path(design.reduction.spec.file).read_text(encoding="utf-8"))


def scaled_design(design, ratio: float):
    """The design of the same spec with its parameter ``kappa`` multiplied by ``ratio``
    (expressions in kappa, e.g. the poles, follow it); memoised."""
    key = ("scaled", id(design), float(ratio))
    if key in _DESIGNS:
        return _DESIGNS[key][1]
    doc = _spec_document(design)
    params = dict(doc["parameters"])
    value = params["kappa"]
    if isinstance(value, dict):
        value = dict(value, value=f"({value['value']})*({ratio!r})")
    else:
        value = f"({value})*({ratio!r})"
    params["kappa"] = value
    doc["parameters"] = params
    scaled = derive_design(yaml.safe_dump(doc, sort_keys=False), regions=False)
    _DESIGNS[key] = (design, scaled)
    return scaled
