"""Every public function, class and method of the stages has a numpydoc docstring with a
``Parameters`` section naming each parameter, a ``Returns`` (or ``Yields``) section when it
returns something, and an ``Examples`` section whose ``>>>`` examples run and pass (issue 18,
part 7), in the spirit of python-control's ``docstrings_test.py``.

Public: a name without a leading underscore, defined in a module of a stage package (its
``__module__``), listed in ``__all__`` or not; an object of a private module (``_base.py``)
counts when a public module of its stage re-exports it. A class's constructor parameters are
named in its ``Parameters`` or, for a record (a dataclass or NamedTuple), its ``Attributes``
section; its public methods (``staticmethod`` and ``classmethod`` too, properties not) are
checked like functions, an override without a docstring of its own by the docstring it
inherits. Exceptions need a docstring only. ``*args``/``**kwargs`` must be named like any other
parameter (as ``*args``/``**kwargs`` or bare).

The parameters must be described (an indented line under each entry, not a type alone). What
is not documented yet is listed, with the reason, in :data:`NOT_YET_DOCUMENTED`: a check that
fails there is skipped with the reason (``python tests/test_docstrings.py -v`` says what each
object lacks); a check that passes there runs like any other, so it cannot regress; and an
entry whose objects all pass fails the test, so the list cannot go stale.

    python tests/test_docstrings.py        # the counts per stage package, and what is missing
"""
from __future__ import annotations

import ast
import collections
import dataclasses
import doctest
import functools
import importlib
import inspect
import pkgutil
import re
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

STAGES = ("lie_reduce.groups", "lie_reduce.expressions", "lie_reduce.charts", "lie_reduce.trig",
          "lie_reduce.integrators",
          "lie_reduce.spec", "lie_reduce.reduction", "lie_reduce.mechanics", "lie_reduce.design",
          "lie_reduce.observers", "lie_reduce.planning", "lie_reduce.kbvs", "lie_reduce.codegen",
          "lie_reduce.simulation", "lie_reduce.studies", "lie_reduce.report")

_NOT_WRITTEN = "not written yet (issue 18, part 7)"

#: module (or package) -> why its docstrings are not complete yet: the ONE list of what remains.
#: The longest key that covers a module applies.
NOT_YET_DOCUMENTED = {
    "lie_reduce.reduction": _NOT_WRITTEN,
    "lie_reduce.studies": _NOT_WRITTEN,
    "lie_reduce.design.roa": "not written yet: its functions are numeric studies (multi-start "
                             "SLSQP, closed-loop simulations) of several seconds; a quick "
                             "example needs a smaller entry point",
    "lie_reduce.design.reference": "not written yet: every example needs a design and a "
                                   "controller built (about 1.5 s each)",
    "lie_reduce.codegen.loader": "not written yet: these compile and load C, which an example "
                                 "must not do",
    "lie_reduce.codegen.observer": "not written yet: most of it compiles and loads C, which an "
                                   "example must not do",
    "lie_reduce.codegen.functions": _NOT_WRITTEN,
    "lie_reduce.codegen.pose": _NOT_WRITTEN,
    "lie_reduce.codegen.writer": _NOT_WRITTEN,
    "lie_reduce.planning": _NOT_WRITTEN,
    "lie_reduce.observers": _NOT_WRITTEN,
    "lie_reduce.kbvs": _NOT_WRITTEN,
    "lie_reduce.simulation": _NOT_WRITTEN,
    "lie_reduce.mechanics": _NOT_WRITTEN,
    "lie_reduce.report": _NOT_WRITTEN,
}

#: an example slower than this is a study, not an example (generous: a loaded 2-core CI)
EXAMPLE_LIMIT_S = 5.0
OPTIONFLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS

_SECTION = re.compile(r"^([A-Z][A-Za-z ]+)\n-{3,}[ \t]*$", re.M)


# --- what is public --------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Entry:
    """One public object: ``name`` is ``module.qualname``."""

    name: str
    module: str
    obj: object              # the function, or the class
    kind: str                # "function", "method", "class", "exception"
    owner: type | None = None

    @property
    def doc(self) -> str:
        doc = inspect.getdoc(self.obj) or ""
        if self.kind == "class" and "__init__" in vars(self.obj):
            # numpydoc lets the constructor's parameters be documented on __init__ instead
            doc += "\n\n" + (inspect.getdoc(self.obj.__init__) or "")
        return doc


def _modules() -> list:
    out = []
    for stage in STAGES:
        mod = importlib.import_module(stage)
        out.append(mod)
        if hasattr(mod, "__path__"):
            for info in pkgutil.walk_packages(mod.__path__, stage + "."):
                out.append(importlib.import_module(info.name))
    return out


def _private(module_name: str) -> bool:
    return any(part.startswith("_") for part in module_name.split("."))


def _stage_of(module_name: str) -> str:
    return next(s for s in STAGES if module_name == s or module_name.startswith(s + "."))


def collect() -> list:
    """Every public function, class and method of the stages, once each, in module order."""
    modules = _modules()
    reexported = set()      # (module, name) of private modules' objects a public module lists
    for mod in modules:
        if _private(mod.__name__):
            continue
        for name, obj in vars(mod).items():
            where = getattr(obj, "__module__", None) or ""
            if (not name.startswith("_") and where != mod.__name__ and _private(where)
                    and where.startswith(_stage_of(mod.__name__))):
                reexported.add((where, name))
    entries, seen = [], set()
    for mod in modules:
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if _private(mod.__name__) and (mod.__name__, name) not in reexported:
                continue
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isfunction(obj):
                entries.append(Entry(f"{mod.__name__}.{name}", mod.__name__, obj, "function"))
                continue
            kind = "exception" if issubclass(obj, BaseException) else "class"
            entries.append(Entry(f"{mod.__name__}.{name}", mod.__name__, obj, kind))
            if kind == "exception":
                continue
            for mname, raw in vars(obj).items():
                if mname.startswith("_"):
                    continue
                fn = raw.__func__ if isinstance(raw, (staticmethod, classmethod)) else raw
                if inspect.isfunction(fn):
                    # getattr, so that inspect.getdoc finds the docstring an override inherits
                    entries.append(Entry(f"{mod.__name__}.{name}.{mname}", mod.__name__,
                                         getattr(obj, mname), "method", obj))
    return entries


# --- what a docstring says -------------------------------------------------------------------

def sections(doc: str) -> dict:
    """numpydoc sections of a cleaned docstring: title -> body (the lines under the rule)."""
    marks = list(_SECTION.finditer(doc))
    out = {}
    for i, m in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(doc)
        out[m.group(1).strip()] = doc[m.end():end].strip("\n")
    return out


def documented_names(body: str) -> set:
    """The names a Parameters-like section documents: its unindented ``name : type`` lines
    (``x, y : float`` names two; ``*args`` and ``**kwargs`` are named with or without stars)."""
    names = set()
    for line in body.splitlines():
        if not line.strip() or line[0].isspace():
            continue
        for name in line.split(" : ", 1)[0].split(","):
            names.add(name.strip().lstrip("*"))
    return names


def undescribed(body: str) -> list:
    """The entries of a Parameters-like section with no indented description under them
    (a type alone does not say what the parameter means)."""
    lines = body.splitlines()
    out = []
    for i, line in enumerate(lines):
        if line.strip() and not line[0].isspace():
            nxt = lines[i + 1] if i + 1 < len(lines) else ""
            if not (nxt.strip() and nxt[0].isspace()):
                out.append(line.split(" : ", 1)[0].strip())
    return out


def _signature(obj):
    try:
        return inspect.signature(obj)
    except (TypeError, ValueError):     # a builtin or C-level constructor
        return None


def parameters_of(entry: Entry) -> list:
    """The parameters a caller passes (self and cls aside)."""
    sig = _signature(entry.obj)
    if sig is None:
        return []
    params = list(sig.parameters.values())
    if entry.kind == "method" and params and params[0].name in ("self", "cls") \
            and not isinstance(inspect.getattr_static(entry.owner, entry.obj.__name__),
                               staticmethod):
        params = params[1:]
    return [p.name for p in params if p.name not in ("self", "cls")]


def _own_body(fn) -> list:
    """The statements of ``fn``'s own body, without those of nested functions and classes."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    except (OSError, TypeError, SyntaxError):
        return []
    node = tree.body[0]
    out, todo = [], list(ast.iter_child_nodes(node))
    while todo:
        n = todo.pop()
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        out.append(n)
        todo.extend(ast.iter_child_nodes(n))
    return out


def gives(fn) -> str | None:
    """"Yields" for a generator, "Returns" when ``fn`` returns a value, else None."""
    fn = inspect.unwrap(fn)
    body = _own_body(fn)
    if any(isinstance(n, (ast.Yield, ast.YieldFrom)) for n in body):
        return "Yields"
    annotation = inspect.signature(fn).return_annotation
    if annotation in (None, "None"):
        return None
    if any(isinstance(n, ast.Return) and n.value is not None
           and not (isinstance(n.value, ast.Constant) and n.value.value is None) for n in body):
        return "Returns"
    return None


@functools.cache            # each object is asked by three tests and by the stale check
def problems(entry: Entry) -> dict:
    """What ``entry``'s docstring lacks, by check: "parameters", "returns", "examples"."""
    doc = entry.doc
    out = {}
    if not doc:
        return {"parameters": "no docstring", "returns": "no docstring",
                "examples": "no docstring"}
    if entry.kind == "exception":
        return out
    secs = sections(doc)
    params = parameters_of(entry)
    named = documented_names(secs.get("Parameters", ""))
    record = dataclasses.is_dataclass(entry.obj) or (
        entry.kind == "class" and issubclass(entry.obj, tuple) and hasattr(entry.obj, "_fields"))
    if entry.kind == "class" and record:
        named |= documented_names(secs.get("Attributes", ""))
    missing = [p for p in params if p not in named]
    bare = undescribed(secs.get("Parameters", "")) + (
        undescribed(secs.get("Attributes", "")) if record else [])
    if params and "Parameters" not in secs and not (record and "Attributes" in secs):
        out["parameters"] = "no Parameters section"
    elif missing:
        out["parameters"] = "not named: " + ", ".join(missing)
    elif bare:
        out["parameters"] = "no description under: " + ", ".join(bare)
    if entry.kind != "class":
        want = gives(entry.obj)
        if want == "Yields" and "Yields" not in secs:
            out["returns"] = "a generator without a Yields section"
        elif want == "Returns" and "Returns" not in secs:
            out["returns"] = "returns a value but has no Returns section"
    if ">>>" not in secs.get("Examples", ""):
        out["examples"] = "no Examples section with >>>"
    return out


def not_yet(entry: Entry) -> str | None:
    """The NOT_YET_DOCUMENTED reason that covers ``entry``, if any (the longest key)."""
    keys = [k for k in NOT_YET_DOCUMENTED if entry.module == k or entry.module.startswith(k + ".")]
    return NOT_YET_DOCUMENTED[max(keys, key=len)] if keys else None


def own_doc(entry: Entry) -> str:
    """The docstring written on the object itself (an inherited one runs where it is written;
    a dataclass's generated signature line has no examples)."""
    if entry.kind == "method":
        raw = inspect.getattr_static(entry.owner, entry.obj.__name__)
        return getattr(getattr(raw, "__func__", raw), "__doc__", None) or ""
    return entry.obj.__doc__ or ""


def _run_examples(entry: Entry):
    """Run the examples of ``entry``'s own docstring; (failures, tried, seconds, report)."""
    text = own_doc(entry)
    module = sys.modules[entry.module]
    test = doctest.DocTestParser().get_doctest(text, dict(vars(module)), entry.name,
                                               module.__file__, 0)
    runner = doctest.DocTestRunner(optionflags=OPTIONFLAGS)
    report = []
    t0 = time.perf_counter()
    runner.run(test, out=report.append)
    seconds = time.perf_counter() - t0
    return runner.failures, runner.tries, seconds, "".join(report)


# --- the tests -------------------------------------------------------------------------------

ENTRIES = collect()
_BY_NAME = {e.name: e for e in ENTRIES}


def _params(which: str, kinds) -> list:
    """One param per object of ``kinds``; skipped with the NOT_YET_DOCUMENTED reason where the
    object is listed there and lacks ``which``. A skip, not an xfail: pytest's ``-ra`` summary
    groups skips of one reason into one line (1200 xfail lines would bury every other report),
    and not running a known failure keeps this module quick; ``python
    tests/test_docstrings.py -v`` lists what each object lacks."""
    out = []
    for e in ENTRIES:
        if e.kind not in kinds:
            continue
        found, reason = problems(e).get(which), not_yet(e)
        marks = ([pytest.mark.skip(reason=f"NOT_YET_DOCUMENTED: {reason}")]
                 if found and reason else [])
        out.append(pytest.param(e.name, id=e.name, marks=marks))
    return out


def _check(name: str, which: str) -> None:
    found = problems(_BY_NAME[name]).get(which)
    assert found is None, f"{name}: {found}"


@pytest.mark.parametrize("name", _params("parameters", ("function", "method", "class",
                                                        "exception")))
def test_parameters_are_documented(name):
    _check(name, "parameters")


@pytest.mark.parametrize("name", _params("returns", ("function", "method")))
def test_returns_is_documented(name):
    _check(name, "returns")


@pytest.mark.parametrize("name", _params("examples", ("function", "method", "class")))
def test_has_an_example(name):
    _check(name, "examples")


@pytest.mark.parametrize("name", [e.name for e in ENTRIES if ">>>" in own_doc(e)])
def test_examples_pass_quickly(name, monkeypatch):
    monkeypatch.chdir(ROOT)          # examples name the bundled specs relative to the root
    entry = _BY_NAME[name]
    failures, tried, seconds, report = _run_examples(entry)
    assert tried > 0
    assert failures == 0, f"{name}: {failures} of {tried} examples fail\n{report}"
    assert seconds < EXAMPLE_LIMIT_S, f"{name}: examples take {seconds:.1f} s"


def test_every_stage_has_public_objects():
    # guards the collector: an import or filter bug would make every other test vacuous
    per_stage = collections.Counter(_stage_of(e.module) for e in ENTRIES)
    assert set(per_stage) == set(STAGES), set(STAGES) - set(per_stage)
    assert len(ENTRIES) > 500


def test_not_yet_documented_is_not_stale():
    for key, reason in NOT_YET_DOCUMENTED.items():
        covered = [e for e in ENTRIES if not_yet(e) == reason and
                   (e.module == key or e.module.startswith(key + "."))]
        assert covered, f"NOT_YET_DOCUMENTED[{key!r}] covers no public object"
        assert any(problems(e) for e in covered), \
            f"everything under {key!r} is documented now: remove it from NOT_YET_DOCUMENTED"


def _undocumented(a, b=1, *rest, flag=False, **options):
    """Something.

    Examples
    --------
    >>> _undocumented(1)
    1
    """
    return a


def _documented(a, b=1, *rest, flag=False, **options):
    """Something.

    Parameters
    ----------
    a, b : int
        Two numbers.
    *rest : int
        More.
    flag : bool
        A flag.
    **options
        Passed on.

    Returns
    -------
    int
        ``a``.

    Examples
    --------
    >>> _documented(1)
    1
    """
    return a


def test_the_checks_see_a_missing_section():
    bad = problems(Entry("x._undocumented", __name__, _undocumented, "function"))
    assert bad == {"parameters": "no Parameters section",
                   "returns": "returns a value but has no Returns section"}
    assert problems(Entry("x._documented", __name__, _documented, "function")) == {}

    def partly(a, b):
        """Parameters
        ----------
        a : int
            One.

        Examples
        --------
        >>> 1
        1
        """
    assert problems(Entry("x.partly", __name__, partly, "function")) == \
        {"parameters": "not named: b"}


def main() -> int:
    """Per stage: the public objects, how many functions and methods have each section, and
    how many objects pass every check; with ``-v`` also what each failing object lacks."""
    table = collections.defaultdict(collections.Counter)
    for e in ENTRIES:
        row = table[_stage_of(e.module)]
        secs = sections(e.doc)
        row[e.kind] += 1
        if e.kind in ("function", "method"):
            row["Parameters"] += "Parameters" in secs
            row["Returns"] += bool({"Returns", "Yields"} & set(secs))
            row["Examples"] += ">>>" in secs.get("Examples", "")
        row["complete"] += not problems(e)
    cols = ("function", "method", "class", "exception", "Parameters", "Returns", "Examples",
            "complete")
    print(f"{'stage':<24}" + "".join(f"{c:>11}" for c in cols))
    total = collections.Counter()
    for stage in STAGES:
        total.update(table[stage])
        print(f"{stage:<24}" + "".join(f"{table[stage][c]:>11}" for c in cols))
    print(f"{'total':<24}" + "".join(f"{total[c]:>11}" for c in cols))
    print("Parameters/Returns/Examples: functions and methods with that section (Examples: with "
          ">>>); complete: objects of every kind that pass every check")
    if "-v" in sys.argv:
        for e in ENTRIES:
            if problems(e):
                print(e.name, problems(e))
    return 0


if __name__ == "__main__":
    sys.exit(main())
