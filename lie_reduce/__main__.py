"""The ``lie-reduce`` command line: a thin layer that chains public stages and writes files.

Every sub-command calls the public function of the same name in :mod:`lie_reduce` (``codegen``
and ``simulate``: in :mod:`lie_reduce.codegen` and :mod:`lie_reduce.studies`). Errors the tool
raises on purpose become one line on stderr and exit code 2; only here, at the boundary.

Layer: the top, with the facade it calls the stages through (so a test can replace one): it may
import every layer; nothing in the package imports it.

>>> from lie_reduce.__main__ import main
>>> main(["check", "derivations/cart_line.yaml"])  # doctest: +SKIP
0
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from pathlib import Path

import lie_reduce
from lie_reduce.design.render import design_text
from lie_reduce.errors import LieReduceError, OutputError
from lie_reduce.reduction.render import to_latex, to_text

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 70


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lie-reduce",
        description="Task-induced reduction and controller design for systems on Lie groups.")
    parser.add_argument("--version", action="version",
                        version=f"lie-reduce {lie_reduce.__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an internal error")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    check = commands.add_parser("check", help="parse and validate task specs, print a summary",
                                description="Parse and validate each spec and print what was "
                                            "read: group, inputs, parameters, the task.")
    check.add_argument("specs", nargs="+", metavar="SPEC", help="task spec YAML files")
    check.add_argument("--json", action="store_true", help="print one JSON document")
    red = commands.add_parser(
        "reduce", help="derive H, G/H, the reduced system and a certified controller",
        description="Derive the task-invariant subgroup H, the base space G/H with projection "
                    "and section, the reduced and reconstruction dynamics, the reduced task and "
                    "a Lyapunov controller with its LaSalle argument (thesis Ch. 5).")
    red.add_argument("spec", metavar="SPEC", help="task spec YAML file")
    fmt = red.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="print one JSON document")
    fmt.add_argument("--latex", action="store_true", help="print a LaTeX fragment")
    red.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    des = commands.add_parser(
        "design", help="feedback linearisation, observer-based controller, ROA, Routh-Hurwitz",
        description="Feedback-linearise the reduced system's output, design state feedback and "
                    "observers (continuous and discretised), certify a region of attraction and, "
                    "with 'uncertain:', robust gains by Routh-Hurwitz (thesis Ch. 3).")
    des.add_argument("spec", metavar="SPEC", help="task spec YAML file with output and design")
    des.add_argument("--json", action="store_true", help="print one JSON document")
    des.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    gen = commands.add_parser(
        "codegen", help="C99 controller and observer from a design, with a Makefile",
        description="Generate the design's discrete observer-based controller as C99 "
                    "(<name>.h/.c with the init/step API, CasADi's C, a Makefile for static "
                    "and shared libraries) and a .casadi serialisation.")
    gen.add_argument("spec", metavar="SPEC", help="task spec YAML file: with output and design "
                     "(the observer-based controller) or with a certified reduce controller")
    gen.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder")
    gen.add_argument("--observer", choices=("ekf", "luenberger"),
                     help="override the design's observer")
    gen.add_argument("--json", action="store_true", help="print what was written as JSON")
    sim = commands.add_parser(
        "simulate", help="run a study of the spec: campaigns, observers, mechanics, servoing",
        description="Run a study of the spec's 'study:' block: the needle campaigns (grid, "
                    "kappa, kappa_redesign, figure3_4, ...) with the generated controller in the "
                    "loop, the Chapter 4 observer studies, a mechanical system's random starts, "
                    "visual-servoing trials; reproducible for a seed, both cores used.")
    sim.add_argument("spec", metavar="SPEC", help="task spec YAML file with design and study")
    sim.add_argument("--study", default=None,
                     help="study name (default: the first in the spec's study: block, else grid)")
    sim.add_argument("--runs", type=int, help="only the first N runs")
    sim.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    sim.add_argument("--save", metavar="FILE.npz", help="save the trajectories")
    sim.add_argument("--json", action="store_true", help="print one JSON document")
    srv = commands.add_parser(
        "servo", help="kernel-based visual servoing: one experiment set of 6.4 (Part II)",
        description="Servo the simulated eye-in-hand camera of the spec's 'kbvs:' block to its "
                    "goal view from random starts (drawn like the thesis's offsets), pixel noise "
                    "on, with the spec's kernels or the thesis's own.")
    srv.add_argument("spec", metavar="SPEC", help="task spec YAML file with a kbvs: block")
    srv.add_argument("--trials", type=int, help="number of trials (default: the spec's, 10)")
    srv.add_argument("--seed", type=int, default=0, help="starts and noise seed (default 0)")
    srv.add_argument("--kernels", default="default",
                     help="kernel set: default (the spec's) or thesis (the thesis's own)")
    srv.add_argument("--save", metavar="FILE.npz", help="save the trajectories and a figure")
    srv.add_argument("--json", action="store_true", help="print one JSON document")
    pln = commands.add_parser(
        "plan", help="bevel-flip plan in the needle's plane to a target around obstacles (4.5)",
        description="Plan, from the spec's 'planner:' block, the arcs and bevel flips that take "
                    "the needle from its start to the target without entering an obstacle: "
                    "stochastic motion roadmap (highest probability of success) or shortest "
                    "path.")
    pln.add_argument("spec", metavar="SPEC", help="task spec YAML file with a planner: block")
    pln.add_argument("--method", choices=("roadmap", "shortest"),
                     help="planner (default: the spec's, else roadmap)")
    pln.add_argument("--save", metavar="FILE.png", help="save a figure of the plan")
    pln.add_argument("--json", action="store_true", help="print one JSON document")
    rep = commands.add_parser(
        "report", help="self-contained HTML reports of every stage, with the thesis's figures",
        description="Run reduce, design, codegen and each study of the spec's 'study:' block, "
                    "and write DIR/<name>.html per spec and DIR/index.html: one file each, "
                    "CSS inline, figures embedded, MathML, no network; with a 'thesis against "
                    "lie_reduce' table.")
    rep.add_argument("specs", nargs="+", metavar="SPEC", help="task spec YAML files")
    rep.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder")
    rep.add_argument("--runs", type=int, help="only the first N runs of each study")
    rep.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    rep.add_argument("--study", action="append", dest="studies", metavar="NAME",
                     help="run only this study (repeatable; default: all of the spec's)")
    return parser


def _cmd_check(args) -> int:
    # read every spec before printing anything, so an error leaves no partial output
    summaries = [lie_reduce.check(path) for path in args.specs]
    if args.json:
        docs = [s.to_dict() for s in summaries]
        print(json.dumps(docs[0] if len(docs) == 1 else docs, indent=2))
    else:
        print("\n\n".join(s.text() for s in summaries))
    return EXIT_OK


def _cmd_reduce(args) -> int:
    reduction = lie_reduce.reduce(args.spec)
    if args.json:
        text = json.dumps(reduction.to_json(), indent=2)
    elif args.latex:
        text = to_latex(reduction)
    else:
        text = to_text(reduction)
    _emit(text, args.output)
    return EXIT_OK


def _emit(text: str, path: str | None) -> None:
    """Print, or write the file whole: to a temporary name first, then renamed."""
    if path is None:
        print(text)
        return
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")   # one per writer: no race
    try:
        tmp.write_text(text + "\n", encoding="utf-8")
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{path}: cannot write: {exc.strerror}") from None


def _cmd_design(args) -> int:
    result = lie_reduce.design(args.spec)
    _emit(json.dumps(result.to_json(), indent=2) if args.json else design_text(result),
          args.output)
    return EXIT_OK


def _cmd_codegen(args) -> int:
    from lie_reduce.codegen import codegen     # heavy: loaded for this command only
    options = {"observer": args.observer} if args.observer else {}
    result = codegen(args.spec, args.output, **options)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        for role, path in result.files.items():
            print(f"{role:<15} {path}")
    return EXIT_OK


def _progress_bar(stream=sys.stderr, unit="runs"):
    """A one-line progress bar on a terminal; nothing when output is not a terminal."""
    if not stream.isatty():
        return None

    def show(done: int, total: int) -> None:
        width = 30
        filled = width * done // max(total, 1)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {unit}")
        if done >= total:
            stream.write("\n")
        stream.flush()
    return show


def _cmd_simulate(args) -> int:
    from lie_reduce.studies import simulate    # heavy: loaded for this command only
    if args.runs is not None and args.runs < 1:
        raise LieReduceUsage("--runs must be at least 1")
    result = simulate(args.spec, study=args.study, runs=args.runs, seed=args.seed,
                      progress=_progress_bar(), save=args.save)
    doc = result.to_json()
    if args.json:
        print(json.dumps(doc, indent=2))
    elif hasattr(result, "summary"):
        print(result.summary())
    else:
        print(f"{doc['study']}: {doc['runs']} runs, converged {doc['converged']} "
              f"({doc['converged_fraction']:.4f}), diverged {doc['diverged']}, "
              f"non-finite {doc['nonfinite']}, {doc['wall_s']:.3f} s")
    return EXIT_OK


def _cmd_servo(args) -> int:
    if args.trials is not None and args.trials < 1:
        raise LieReduceUsage("--trials must be at least 1")
    result = lie_reduce.servo(args.spec, trials=args.trials, seed=args.seed,
                              kernels=args.kernels, progress=_progress_bar(), save=args.save)
    print(json.dumps(result.to_json(), indent=2) if args.json else result.summary())
    return EXIT_OK


def _cmd_plan(args) -> int:
    result = lie_reduce.plan(args.spec, method=args.method, save=args.save,
                             progress=_progress_bar(unit="roadmap transitions"))
    print(json.dumps(result.to_json(), indent=2) if args.json else result.summary())
    return EXIT_OK


def _report_progress(stream=sys.stderr):
    """Stage lines always; the runs of a study as one rewritten line on a terminal."""
    tty = stream.isatty()

    def show(message: str) -> None:
        if message.endswith(" runs"):
            if tty:
                stream.write(f"\r  {message}")
                done, total = message.rsplit(" ", 2)[-2].split("/")
                if done == total:
                    stream.write("\n")
                stream.flush()
            return
        stream.write(f"report: {message}\n")
        stream.flush()
    return show


def _cmd_report(args) -> int:
    if args.runs is not None and args.runs < 1:
        raise LieReduceUsage("--runs must be at least 1")
    result = lie_reduce.report(args.specs, args.output, runs=args.runs, seed=args.seed,
                               studies=args.studies, progress=_report_progress())
    for path in result.files:
        print(path)
    return EXIT_OK


class LieReduceUsage(LieReduceError, ValueError):
    """A command-line argument out of range."""


COMMANDS = {"check": _cmd_check, "reduce": _cmd_reduce, "design": _cmd_design,
            "codegen": _cmd_codegen, "simulate": _cmd_simulate, "report": _cmd_report,
            "servo": _cmd_servo, "plan": _cmd_plan}


def main(argv: list[str] | None = None) -> int:
    """Run the CLI with ``argv`` (without the program name); returns the exit code."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help, --version and usage errors
        return int(exc.code or 0)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return COMMANDS[args.command](args)
    except LieReduceError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - last line of defence at the CLI boundary
        if args.debug:
            traceback.print_exc()
        else:
            first = str(exc).splitlines()[0] if str(exc) else ""
            print(f"error: internal error {type(exc).__name__}: {first} (a bug in lie-reduce; "
                  f"rerun with --debug for the traceback and report it)", file=sys.stderr)
        return EXIT_INTERNAL


def entrypoint() -> None:
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":
    entrypoint()
