"""The task spec: one YAML file per system, read into an immutable :class:`TaskSpec`.

Every field is documented in ``derivations/README.md``. Reading checks everything that can be
checked without derivation: names, shapes, twist lengths, which names an expression may use.

Example
-------
>>> from lie_reduce.spec import load_spec
>>> spec = load_spec('''
... name: cart_line
... group: SE2
... parameters: {k: 1}
... system:
...   drift: [1, 0, 0]
...   inputs: {w: [0, 0, 1]}
... task: (1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2
... ''')
>>> spec.group.name, list(spec.inputs)
('SE2', ['w'])
"""
from __future__ import annotations

import keyword
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import sympy as sp

from lie_reduce._yaml import LocatedYaml, load_located
from lie_reduce.charts import Chart, get_chart
from lie_reduce.errors import GroupError, SpecError
from lie_reduce.expressions import (CONSTANTS, FUNCTIONS, Expression, SympyAlgebra,
                                    parse_expression)
from lie_reduce.groups import MatrixLieGroup, get_group

#: Top-level fields. Blocks that later stages read are accepted and kept as plain data.
CORE_FIELDS = ("name", "description", "group", "parameters", "system", "task", "chart",
               "output", "time", "projection")
STAGE_BLOCKS = ("design", "uncertain", "study", "hardware", "observer", "codegen", "report",
                "mechanics", "kbvs", "planner", "flip")
KNOWN_FIELDS = CORE_FIELDS + STAGE_BLOCKS

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_SPEC_NAME = re.compile(r"^[a-z][a-z0-9_]{0,47}$")
# names the tool itself writes in its outputs: group entries, base coordinates
_RESERVED = re.compile(r"^(R\d\d|p\d|r\d+|e\d)$")
_C_KEYWORDS = {"auto", "break", "case", "char", "const", "continue", "default", "do", "double",
               "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
               "register", "restrict", "return", "short", "signed", "sizeof", "static",
               "struct", "switch", "typedef", "union", "unsigned", "void", "volatile", "while"}


@dataclass(frozen=True)
class Parameter:
    """A named constant of the spec; ``unit`` is the comment on its line, if any.

    Attributes
    ----------
    name : str
        The parameter's name, a symbol in the spec's expressions.
    value : float
        Its value.
    unit : str or None
        The comment on its line in the spec (its unit and meaning), if any.
    exact : sympy.Rational or None
        The value as an exact sympy number (1/122, not 0.0081967...).

    Examples
    --------
    >>> load_spec("derivations/cart_line.yaml").parameters["k"]
    Parameter(name='k', value=1.0, unit='1/s, gain of the reduced controller', exact=1)
    """

    name: str
    value: float
    unit: str | None = None
    exact: Any = None          # the value as an exact sympy number (1/122, not 0.0081967...)

    @property
    def symbol(self) -> sp.Symbol:
        return sp.Symbol(self.name, real=True)


@dataclass(frozen=True)
class Twist:
    """A constant element of the Lie algebra, written translation first: ``[v; w]``.

    Attributes
    ----------
    entries : tuple of Expression
        One scalar expression over the parameters per entry of the twist.

    Examples
    --------
    >>> load_spec("derivations/cart_line.yaml").inputs["w"].text
    ['0', '0', '1']
    """

    entries: tuple  # of Expression, each a scalar over parameters only

    def to_sympy(self, env: Mapping[str, Any]) -> sp.ImmutableMatrix:
        """The twist as a sympy column.

        Parameters
        ----------
        env : mapping
            Parameter name -> value (a sympy symbol or a number) for every parameter the
            entries use.

        Returns
        -------
        sympy.ImmutableMatrix
            The ``(tangent_dim, 1)`` column of the entries' values.

        Examples
        --------
        >>> load_spec("derivations/cart_line.yaml").inputs["w"].to_sympy({}).T
        Matrix([[0, 0, 1]])
        """
        return sp.ImmutableMatrix([e.to_sympy(env) for e in self.entries])

    @property
    def text(self) -> list:
        return [e.text for e in self.entries]


@dataclass(frozen=True)
class TaskSpec:
    """A parsed, checked task spec. Immutable; build it with :func:`load_spec`.

    Attributes
    ----------
    name : str
        The spec's ``name:`` (lower case, a C identifier: it names generated files).
    group : type
        The :class:`~lie_reduce.groups.MatrixLieGroup` subclass of ``group:``.
    parameters : mapping
        Parameter name -> :class:`Parameter`, in the spec's order.
    drift : Twist or None
        The drift twist of ``system: drift:``, if any.
    inputs : mapping
        Input name -> its :class:`Twist`, in the spec's order.
    task : Expression
        The task functional, a scalar over R, p, e1.. and the parameters.
    file : str
        Where the spec was read from, for messages (``"<string>"`` for text).
    description : str or None
        The ``description:``.
    chart : Chart or None
        The chart of ``chart:``.
    output : tuple of Expression or None
        The measured functions of ``output:``.
    insertion_input : str or None
        The input that ``time: insertion`` makes the time (its speed is then 1).
    projection : tuple of Expression or None
        A projection onto the base space given by the spec instead of derived.
    blocks : mapping
        The later stages' blocks (``design:``, ``study:``, ...) as read-only plain data.

    Examples
    --------
    >>> spec = load_spec("derivations/cart_line.yaml")
    >>> spec.name, spec.group.name, list(spec.inputs), spec.task.text
    ('cart_line', 'SE2', ['w'], '(1 - e1.T @ R.T @ e1) + 0.5 * (e2.T @ p)**2')
    """

    name: str
    group: type[MatrixLieGroup]
    parameters: Mapping[str, Parameter]
    drift: Twist | None
    inputs: Mapping[str, Twist]
    task: Expression
    file: str = "<string>"
    description: str | None = None
    chart: Chart | None = None
    output: tuple | None = None          # of Expression
    insertion_input: str | None = None   # set by ``time: insertion``
    projection: tuple | None = None      # of Expression
    blocks: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    # -- symbols -----------------------------------------------------------
    def parameter_symbols(self) -> dict:
        """The parameters as real sympy symbols.

        Returns
        -------
        dict
            Parameter name -> ``sympy.Symbol(name, real=True)``.

        Examples
        --------
        >>> load_spec("derivations/cart_line.yaml").parameter_symbols()
        {'k': k}
        """
        return {name: p.symbol for name, p in self.parameters.items()}

    def parameter_values(self, exact: bool = False) -> dict:
        """sympy symbol -> the spec's value (a float, or the exact sympy number).

        Parameters
        ----------
        exact : bool
            False: the values as floats; True: as exact sympy numbers.

        Returns
        -------
        dict
            ``sympy.Symbol`` -> value, one entry per parameter.

        Examples
        --------
        >>> spec = load_spec("derivations/cart_line.yaml")
        >>> spec.parameter_values(), spec.parameter_values(exact=True)
        ({k: 1.0}, {k: 1})
        """
        return {p.symbol: (p.exact if exact else p.value) for p in self.parameters.values()}

    def environment(self) -> dict:
        """Values of every name a group expression may use, in sympy.

        Returns
        -------
        dict
            Name -> sympy value: ``R`` and ``p`` as matrices of the element's symbols
            (R11.., p1..), ``e1``.. as unit columns, and the parameters as symbols.

        Examples
        --------
        >>> env = load_spec("derivations/cart_line.yaml").environment()
        >>> list(env), env["R"]
        (['R', 'p', 'e1', 'e2', 'k'], Matrix([
        [R11, R12],
        [R21, R22]]))
        """
        return {**group_environment(self.group)[0], **self.parameter_symbols()}

    def gain_and_values(self) -> tuple:
        """The gain symbol ``k`` and exact values of all parameters (the reduce controller's
        gain, and the laws built on it).

        Returns
        -------
        tuple
            ``(k, values)``: the sympy symbol ``k`` and a dict symbol -> exact value of every
            parameter, with ``k`` = 1 when the spec gives no parameter ``k``.

        Examples
        --------
        >>> k, values = load_spec("derivations/cart_line.yaml").gain_and_values()
        >>> k, values[k]
        (k, 1)
        """
        values = self.parameter_values(exact=True)
        gain = sp.Symbol("k", real=True)
        if "k" not in self.parameters:
            values[gain] = sp.Integer(1)
        return gain, values

    def task_sympy(self) -> sp.Expr:
        """The task functional phi(R, p) over the group symbols R11.. p1.. and parameters.

        Returns
        -------
        sympy.Expr
            The task in the symbols of :meth:`environment`.

        Examples
        --------
        >>> load_spec("derivations/cart_line.yaml").task_sympy()
        -R11 + p2**2/2 + 1
        """
        return self.task.to_sympy(self.environment())

    # -- the system as it is controlled -------------------------------------
    def effective_system(self) -> tuple:
        """``(drift, inputs)`` as sympy twists after ``time: insertion``.

        With insertion as time the insertion speed is 1: its twist joins the drift and the
        remaining inputs are rates per unit insertion (u = w / v, as in (3.4)).

        Returns
        -------
        drift : sympy.ImmutableMatrix
            The drift twist (a zero column when there is none), in the parameters' symbols.
        inputs : dict
            Input name -> its twist, the insertion input left out.

        Examples
        --------
        >>> drift, inputs = load_spec("derivations/needle_planar.yaml").effective_system()
        >>> drift.T, list(inputs)
        (Matrix([[0, 0, 1, kappa, 0, 0]]), ['w'])
        """
        env = self.parameter_symbols()
        zero = sp.ImmutableMatrix.zeros(self.group.tangent_dim, 1)
        drift = self.drift.to_sympy(env) if self.drift else zero
        inputs = {}
        for name, twist in self.inputs.items():
            if name == self.insertion_input:
                drift = sp.ImmutableMatrix(drift + twist.to_sympy(env))
            else:
                inputs[name] = twist.to_sympy(env)
        return drift, inputs


def load_spec(source: str | Path) -> TaskSpec:
    """Read a task spec from a path or from YAML text.

    A string that names an existing file, or any ``Path``, is read as a file; any other string
    is YAML text.

    Parameters
    ----------
    source : str or pathlib.Path
        A spec file (a ``Path``, or a one-line string ending in ``.yaml``/``.yml``) or the YAML
        text itself.

    Returns
    -------
    TaskSpec
        The parsed, checked spec.

    Raises
    ------
    SpecError
        (a ``ValueError``) naming the file, field and line of the first problem.

    Examples
    --------
    >>> load_spec("derivations/cart_line.yaml").group.name
    'SE2'
    >>> load_spec("derivations/nope.yaml")
    Traceback (most recent call last):
    ...
    lie_reduce.errors.SpecError: derivations/nope.yaml: no such file
    """
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source
                                    and source.strip().endswith((".yaml", ".yml"))):
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise SpecError("no such file", file=str(path)) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SpecError(f"cannot read: {exc}", file=str(path)) from None
        return parse_spec(text, file=str(path))
    return parse_spec(str(source))


def parse_spec(text: str, *, file: str = "<string>") -> TaskSpec:
    """Parse spec YAML ``text``; ``file`` names it in errors.

    Parameters
    ----------
    text : str
        The spec as YAML (``derivations/README.md`` documents the fields).
    file : str
        The name that error messages give the text.

    Returns
    -------
    TaskSpec
        The parsed, checked spec.

    Raises
    ------
    SpecError
        Naming ``file``, the field and the line of the first problem.

    Examples
    --------
    >>> spec = parse_spec('''
    ... name: spin
    ... group: SO2
    ... parameters: {k: 2}
    ... system:
    ...   inputs: {w: [1]}
    ... task: 1 - e1.T @ R @ e1
    ... ''')
    >>> spec.name, spec.group.name, spec.task_sympy()
    ('spin', 'SO2', 1 - R11)
    >>> parse_spec("name: x\\ngroup: SO2\\n", file="x.yaml")
    Traceback (most recent call last):
    ...
    lie_reduce.errors.SpecError: x.yaml: missing field 'task'; see derivations/README.md
    """
    doc = load_located(text, file)
    return _Reader(doc, file).read()


def constant(spec: TaskSpec, value, where: str) -> float:
    """A number or constant expression of ``spec``'s parameters (a block's field, e.g.
    ``2/kappa``) as a float; SpecError naming the field ``where`` otherwise.

    Parameters
    ----------
    spec : TaskSpec
        The spec whose parameters the expression may use.
    value : str or number
        The field's text or number.
    where : str
        The field's name, for the error message.

    Returns
    -------
    float

    Raises
    ------
    SpecError
        When ``value`` is not a constant expression of the parameters.

    Examples
    --------
    >>> constant(load_spec("derivations/needle_planar.yaml"), "2/kappa", "example")
    244.0
    """
    shapes = {name: () for name in spec.parameters}
    try:
        e = parse_expression(value, shapes, field=where)
        return float(e.to_sympy(spec.parameter_symbols()).xreplace(
            spec.parameter_values(exact=True)))
    except SpecError as exc:
        raise exc.located(file=spec.file) from None
    except TypeError:
        raise SpecError(f"{value!r} is not a number", file=spec.file, field=where) from None


def group_environment(group) -> tuple:
    """(sympy values, shapes) of R, p, e1.. for ``group``: the names a spec expression in the
    group element may use (the task, the output, a block's measurement).

    Parameters
    ----------
    group : MatrixLieGroup
        The group of the spec (SO2, SE2, SO3 or SE3).

    Returns
    -------
    tuple
        ``(values, shapes)``: name -> sympy matrix of the element's symbols, and name -> shape.

    Examples
    --------
    >>> from lie_reduce.groups import SE2
    >>> values, shapes = group_environment(SE2)
    >>> list(values), shapes["p"]
    (['R', 'p', 'e1', 'e2'], (2, 1))
    """
    g, _symbols = group.symbolic_element("sympy")
    n = group.space_dim
    g = sp.ImmutableMatrix(g)
    values = {"R": sp.ImmutableMatrix(g[:n, :n])}
    if group.has_translation:
        values["p"] = sp.ImmutableMatrix(g[:n, n])
    for i in range(n):
        values[f"e{i + 1}"] = sp.ImmutableMatrix([1 if j == i else 0 for j in range(n)])
    shapes = {k: tuple(v.shape) for k, v in values.items()}
    return values, shapes


# ----------------------------------------------------------------------------- reading
class _Reader:
    """Reads one located YAML document into a TaskSpec, field by field."""

    def __init__(self, doc: LocatedYaml, file: str):
        self.doc = doc
        self.file = file

    def error(self, message: str, *path) -> SpecError:
        return SpecError(message, file=self.file, field=".".join(map(str, path)) or None,
                         line=self.doc.line(*path))

    def read(self) -> TaskSpec:
        data = self.doc.data
        if not isinstance(data, dict):
            raise self.error("a spec is a YAML mapping of fields (name, group, system, task, "
                             "...); see derivations/README.md")
        for key in data:
            if key not in KNOWN_FIELDS:
                raise self.error(f"unknown field '{key}' (known: {', '.join(KNOWN_FIELDS)})",
                                 key)
        # a mechanical system's kinematics are derived from its 'mechanics:' block
        derived = data.get("mechanics") is not None and data.get("system") is None
        for key in ("name", "group", "task") + (() if derived else ("system",)):
            if key not in data or data[key] is None:
                raise self.error(f"missing field '{key}'; see derivations/README.md")
        name = self.read_name(data["name"])
        group = self.read_group(data["group"])
        chart = self.read_chart(data.get("chart"), group)
        parameters = self.read_parameters(data.get("parameters"), chart)
        system = {"inputs": None} if derived else data["system"]
        if not isinstance(system, dict):
            raise self.error("expected a mapping with 'inputs' (and optional 'drift')", "system")
        for key in system:
            if key not in ("drift", "inputs"):
                raise self.error(f"unknown field '{key}' (known: drift, inputs)", "system", key)
        drift = None
        if system.get("drift") is not None:
            drift = self.read_twist(system["drift"], group, parameters, "system", "drift")
        inputs = ({} if derived else
                  self.read_inputs(system.get("inputs"), group, parameters, chart))
        _values, group_shapes = group_environment(group)
        shapes = {**group_shapes, **{p: () for p in parameters}}
        task = self.read_expression(data["task"], shapes, "task")
        if task.shape != ():
            raise self.error(f"the task must be a scalar function phi(R, p), got a value of "
                             f"shape {task.shape}", "task")
        output = None
        if data.get("output") is not None:
            output = self.read_expressions(data["output"], shapes, "output")
        projection = None
        if data.get("projection") is not None:
            projection = self.read_expressions(data["projection"], shapes, "projection")
        insertion = self.read_time(data.get("time"), inputs)
        description = data.get("description")
        if description is not None and not isinstance(description, str):
            raise self.error("expected text", "description")
        blocks = {}
        for key in STAGE_BLOCKS:
            if data.get(key) is not None:
                if not isinstance(data[key], dict):
                    raise self.error("expected a mapping", key)
                blocks[key] = _freeze(data[key])
        return TaskSpec(name=name, group=group, parameters=MappingProxyType(parameters),
                        drift=drift, inputs=MappingProxyType(inputs), task=task,
                        file=self.file, description=description, chart=chart, output=output,
                        insertion_input=insertion, projection=projection,
                        blocks=MappingProxyType(blocks))

    # -- fields --------------------------------------------------------------
    def read_name(self, value) -> str:
        if not isinstance(value, str) or not _SPEC_NAME.match(value) or value in _C_KEYWORDS:
            raise self.error(f"{value!r} is not a valid name: it names generated files and C "
                             f"functions, so use lower-case letters, digits and _, starting "
                             f"with a letter (e.g. cart_line)", "name")
        return value

    def read_group(self, value) -> type[MatrixLieGroup]:
        if not isinstance(value, str):
            raise self.error(f"expected a group name such as SE3, got {value!r}", "group")
        try:
            return get_group(value)
        except GroupError as exc:
            raise self.error(str(exc), "group") from None

    def read_chart(self, value, group) -> Chart | None:
        if value is None:
            return None
        if not isinstance(value, str):
            raise self.error(f"expected a chart name, got {value!r}", "chart")
        try:
            return get_chart(value, group.name)
        except SpecError as exc:
            raise exc.located(file=self.file, line=self.doc.line("chart")) from None

    def read_parameters(self, value, chart) -> dict:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise self.error("expected a mapping name: number", "parameters")
        taken = set(chart.coordinates) if chart else set()
        out = {}
        for name, number in value.items():
            where = ("parameters", name)
            self.check_identifier(name, where, taken, "parameter")
            exact = self.read_number(number, where)
            out[name] = Parameter(name, float(exact), self.doc.comment(*where), exact)
        return out

    def read_number(self, value, where) -> sp.Expr:
        """A number, or a constant expression of numbers such as ``1/122``, kept exact."""
        hint = f"(units go in a comment: '{where[-1]}: 0.0082  # 1/mm')"
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise self.error(f"expected a number, got {value!r} {hint}", *where)
        if isinstance(value, str):
            try:
                value = parse_expression(value, {}).to_sympy({})
            except SpecError:
                raise self.error(f"expected a number or a constant expression such as 1/122, "
                                 f"got {value!r} {hint}", *where) from None
            if not value.is_real:
                raise self.error(f"{value} is not a real number", *where)
        try:
            number = float(value)
        except (TypeError, ValueError, OverflowError):
            raise self.error(f"expected a number, got {value!r} {hint}", *where) from None
        if not math.isfinite(number):
            raise self.error(f"{value!r} is not a finite number", *where)
        if isinstance(value, (int, float)):
            return SympyAlgebra().number(value)
        return value

    def check_identifier(self, name, where, taken, what) -> None:
        if not _IDENT.match(name) or keyword.iskeyword(name):
            raise self.error(f"'{name}' is not a valid {what} name (letters, digits, _)",
                             *where)
        reserved = ({"R", "p"} | set(FUNCTIONS) | CONSTANTS | taken)
        if name in reserved or _RESERVED.match(name):
            raise self.error(f"'{name}' is reserved (the group entries R11.., p1.., base "
                             f"coordinates r1.., unit vectors e1.., functions and chart "
                             f"coordinates); rename the {what}", *where)

    def read_twist(self, value, group, parameters, *where) -> Twist:
        order = _twist_order(group)
        if not isinstance(value, list):
            raise self.error(f"expected a twist, a list of {group.tangent_dim} entries "
                             f"[{', '.join(order)}]", *where)
        if len(value) != group.tangent_dim:
            raise self.error(f"a twist on {group.name} has {group.tangent_dim} entries "
                             f"[{', '.join(order)}], got {len(value)}", *where)
        shapes = {p: () for p in parameters}
        entries = []
        for i, item in enumerate(value):
            e = self.read_expression(item, shapes, *where, i)
            if e.shape != ():
                raise self.error("a twist entry must be a scalar", *where, i)
            entries.append(e)
        return Twist(tuple(entries))

    def read_inputs(self, value, group, parameters, chart) -> dict:
        if not isinstance(value, dict) or not value:
            raise self.error("expected at least one input, name: twist, e.g. "
                             "'w: [0, 0, 1]'", "system", "inputs")
        taken = set(parameters) | (set(chart.coordinates) if chart else set())
        out = {}
        for name, twist in value.items():
            where = ("system", "inputs", name)
            self.check_identifier(name, where, taken, "input")
            out[name] = self.read_twist(twist, group, parameters, *where)
        return out

    def read_expression(self, value, shapes, *where) -> Expression:
        try:
            return parse_expression(value, shapes, field=".".join(map(str, where)),
                                    line=self.doc.line(*where))
        except SpecError as exc:
            raise exc.located(file=self.file) from None

    def read_expressions(self, value, shapes, key) -> tuple:
        """A list of scalar expressions, or one expression of a vector (flattened)."""
        items = value if isinstance(value, list) else [value]
        if not items:
            raise self.error("expected at least one expression", key)
        out = []
        for i, item in enumerate(items):
            where = (key, i) if isinstance(value, list) else (key,)
            e = self.read_expression(item, shapes, *where)
            if e.shape == ():
                out.append(e)
            elif e.shape[1] == 1 and not isinstance(value, list):
                out.extend(self.read_expression(f"({e.text})[{j}]", shapes, *where)
                           for j in range(e.shape[0]))
            else:
                raise self.error("expected scalar expressions (or one vector expression)",
                                 *where)
        return tuple(out)

    def read_time(self, value, inputs) -> str | None:
        if value is None or value == "time":
            return None
        if value == "insertion":
            name = "v"
        elif isinstance(value, dict) and set(value) == {"insertion"}:
            name = value["insertion"]
        else:
            raise self.error(f"expected 'time' or 'insertion' (or 'insertion: INPUT'), got "
                             f"{value!r}", "time")
        if name not in inputs:
            raise self.error(f"time: insertion sets the insertion speed to 1, but there is no "
                             f"input '{name}' (inputs: {', '.join(inputs)}); name it v or "
                             f"write 'time: {{insertion: NAME}}'", "time")
        if len(inputs) < 2:
            raise self.error("with insertion as time no input is left to control", "time")
        return name


def _twist_order(group) -> list:
    n = group.space_dim
    rot = ["w"] if n == 2 else ["wx", "wy", "wz"]
    trans = (["vx", "vy"] if n == 2 else ["vx", "vy", "vz"]) if group.has_translation else []
    return trans + rot


def _freeze(value):
    """Deep read-only copy of plain YAML data, so a TaskSpec stays immutable."""
    if isinstance(value, dict):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    return value
