"""Write the generated controller: CasADi's C, the wrapper and header, a Makefile, .casadi."""
from __future__ import annotations

import os
import re
import shutil
import tempfile
import textwrap
from pathlib import Path

import casadi

from lie_reduce.codegen.config import CodegenConfig, CodegenResult
from lie_reduce.codegen.functions import ControllerFunctions
from lie_reduce.codegen.rewrite import cheapen
from lie_reduce.codegen.templates import HEADER, MAKEFILE, SOURCE
from lie_reduce.integrators import METHOD_NAMES

CASADI_OPTIONS = {"with_header": True, "casadi_int": "int", "casadi_real": "double",
                  "main": False, "mex": False, "with_mem": False, "verbose": False}

_DEFINITION = re.compile(r"^(static int casadi_f\d+|CASADI_SYMBOL_EXPORT [\w* ]+)"
                         r"\(([^)]*)\)\s*\{\s*$")




def _mark_parameters_used(text: str) -> str:
    """Add ``(void)p;`` for each parameter of CasADi's multi-line function definitions.

    CasADi's generated functions take ``iw, w, mem`` whether they use them or not, which
    ``-Wextra -Werror`` refuses; the casts are the standard way to say "unused on purpose".
    """
    out = []
    for line in text.splitlines(keepends=True):
        out.append(line)
        m = _DEFINITION.match(line)
        if not m or m.group(2).strip() in ("", "void"):
            continue
        names = [re.findall(r"\w+", p)[-1] for p in m.group(2).split(",")]
        out.append("".join(f"  (void){n};" for n in names) + "\n")
    return "".join(out)


#: C99 fmin / fmax as expressions: glibc's x86-64 fmin is ``minsd`` (x < y ? x : y) with the
#: NaN cases taken out (a NaN operand gives the other one), this is the same value in every
#: case; gcc inlines it, where it keeps fmin as a libm call without -ffinite-math-only
_MIN_MAX = {"return fmin(x, y);": "return (x < y || isnan(y)) ? x : y;  /* = fmin(x, y) */",
            "return fmax(x, y);": "return (x > y || isnan(y)) ? x : y;  /* = fmax(x, y) */"}


def _inline_min_max(text: str) -> str:
    """CasADi's ``casadi_fmin`` / ``casadi_fmax`` helpers without the libm call (same values)."""
    for call, inline in _MIN_MAX.items():
        text = text.replace(call, inline)
    return text


def _floats(values) -> str:
    return ", ".join(f"{float(v):.6g}" for v in values)


def _docs(design, functions: ControllerFunctions, config: CodegenConfig) -> dict:
    spec = design.reduction.spec
    fl, opt = design.linearization, design.options
    ref = functions.reference
    length = config.length_unit
    insertion = spec.insertion_input is not None
    time_unit = f"{length} of insertion" if insertion else config.time_unit
    output = spec.output[0].text
    if insertion:
        input_doc = (f"u = {design.input_name}/{spec.insertion_input} in rad per {length} of "
                     f"insertion (the input of (3.4))")
    else:
        input_doc = f"{design.input_name}"
    if opt.input_limit:
        input_doc += f", |u| <= {opt.input_limit:g}"
    state = ", ".join(map(str, fl.state))
    if functions.observer == "ekf":
        P0 = ref.ekf.initial_covariance
        method = METHOD_NAMES[ref.ekf.integrator]
        theta = ", ".join(map(str, ref.estimated))
        adapt = (f" and the parameter(s) {theta} as constant states (estimated; s, a and b "
                 f"are evaluated at the estimate)" if ref.estimated else "")
        observer_doc = (f"extended Kalman filter on q = ({state}){adapt}: {method} model ("
                        f"{ref.ekf.substeps} substeps per sample) driven by the held input, "
                        f"Joseph-form update with the measurement; then s = s(q_hat) clipped "
                        f"into the invertible range (estimator saturation, 3.4.1), "
                        f"nu = -Kd s, u = (nu - a(q_hat)) / b(q_hat), clipped.")
        nominal = "".join(f", {t} = {v!r}" for t, v in zip(ref.estimated, ref.theta0))
        init_doc = (f"q_hat = (y0, 0, ..., 0{nominal}), P = diag({_floats(P0.diagonal())}), "
                    f"held u = 0.")
    else:
        s = ", ".join(map(str, fl.coordinates))
        observer_doc = (f"Luenberger observer in predictor form (3.8) on s = ({s}); s_hat is "
                        f"clipped into the invertible range (estimator saturation, 3.4.1), "
                        f"nu = -Kd s, u = (nu - a(q(s))) / b(q(s)), clipped.")
        init_doc = "s_hat = (y0, 0, ..., 0), held u = 0."
    params = "\n".join(f" *   {p.name} = {p.value!r}" + (f"  ({p.unit})" if p.unit else "")
                       for p in spec.parameters.values()) or " *   (none)"
    layout = "\n".join(f" *   state[{i}] = {name}" for i, name in
                       enumerate(functions.state_layout))
    return {"description": spec.description or spec.name, "observer_doc": observer_doc,
            "meas_doc": f"{output} (the spec's output), in {length}",
            "input_doc": input_doc,
            "sample_doc": f"one step per {opt.step:g} {time_unit}; the input is held over the "
                          f"next {opt.step:g} {time_unit}",
            "parameter_doc": params, "state_doc": layout, "init_doc": init_doc}


def _wrap(text: str, width: int = 96) -> str:
    """Wrap the long comment lines of the header at ``width`` characters."""
    out = []
    for line in text.splitlines():
        if len(line) > width and line.startswith(" * "):
            indent = " * " + " " * (len(line[3:]) - len(line[3:].lstrip()))
            out.extend(textwrap.wrap(line, width, subsequent_indent=indent + "  "))
        else:
            out.append(line)
    return "\n".join(out) + "\n"


def write(design, functions: ControllerFunctions, out_dir, config: CodegenConfig, *,
          docs: dict | None = None, templates=(HEADER, SOURCE)) -> CodegenResult:
    """Write every file of the controller into ``out_dir`` (created if missing).

    ``docs`` (the header's documentation) defaults to the design's; ``templates`` are the
    header and wrapper templates (the reduce path passes its own, with ``design=None``).

    The files are written into a staging folder beside ``out_dir`` and moved in only when all
    of them exist, so a failure leaves nothing half written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{functions.name}-", dir=out_dir))
    try:
        staged = _write_into(design, functions, stage, config, docs, templates)
        files = {}
        for role, path in staged.items():
            final = out_dir / path.name
            os.replace(path, final)
            files[role] = final
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return CodegenResult(functions.name, functions.observer, out_dir, files, functions.n_meas,
                         functions.n_state, functions.n_input, functions.state_layout)


def _write_into(design, functions: ControllerFunctions, out_dir: Path,
                config: CodegenConfig, docs: dict | None = None,
                templates=(HEADER, SOURCE)) -> dict:
    header, source = templates
    name = functions.name
    casadi_name = f"{name}_casadi"
    # every path's functions (design, reduce, observer, mechanics) get the graph rewrites;
    # the .casadi files below are these same functions
    step, init = cheapen(functions.step), cheapen(functions.init)
    extras = [cheapen(f) for f in getattr(functions, "extra_functions", ())]  # e.g. estimate
    gen = casadi.CodeGenerator(casadi_name, CASADI_OPTIONS)
    for f in (step, init, *extras):
        gen.add(f)
    gen.generate(str(out_dir) + "/")
    csrc = out_dir / f"{casadi_name}.c"
    csrc.write_text(_inline_min_max(_mark_parameters_used(csrc.read_text())))
    subst = {"name": name, "NAME": name.upper(), "casadi": casadi_name,
             "observer": functions.observer, "n_meas": functions.n_meas,
             "n_state": functions.n_state, "n_input": functions.n_input,
             "step_fn": functions.step.name(), "init_fn": functions.init.name(),
             "cc": config.cc, "cflags": " ".join(config.cflags),
             **(_docs(design, functions, config) if docs is None else docs)}
    files = {"header": out_dir / f"{name}.h", "source": out_dir / f"{name}.c",
             "casadi_header": out_dir / f"{casadi_name}.h", "casadi_source": csrc,
             "makefile": out_dir / "Makefile"}
    files["header"].write_text(_wrap(header.substitute(subst)))
    files["source"].write_text(source.substitute(subst))
    files["makefile"].write_text(MAKEFILE.substitute(subst))
    if config.serialise:
        # the same functions as the C, for CasADi users in other languages; an extra function
        # (the observer's estimate) is saved beside step and init under its own role
        serialised = [("casadi_step", step), ("casadi_init", init)]
        for extra in extras:
            serialised.append((f"casadi_{extra.name().rsplit('_', 1)[-1]}", extra))
        for role, f in serialised:
            path = out_dir / f"{name}_{role.split('_', 1)[1]}.casadi"
            f.save(str(path))
            files[role] = path
    return files
