"""The ``mechanics:`` block of a spec, read into a :class:`MechanicalModel`.

A mechanical system with symmetry lives on Q = G x S: the group G of the spec (the pose) and
shape coordinates sigma (wheel angles, joint angles). Its Lagrangian is a kinetic energy
written in the body velocity xi = g^-1 dg/dt (named by ``body_velocity``), the shape and the
shape velocities (``<name>_dot``); written in xi it is invariant under left translations of G
by construction. The nonholonomic constraints are expressions linear in the velocities, each
zero, in the same names. Every field is documented in ``derivations/README.md``.

Example
-------
>>> import lie_reduce
>>> from lie_reduce.mechanics.model import read_model
>>> model = read_model(lie_reduce.load_spec("derivations/diffdrive_circle.yaml"))
>>> [str(s) for s in model.shape], [str(s) for s in model.shape_velocity]
(['sigma1', 'sigma2'], ['sigma1_dot', 'sigma2_dot'])
>>> sorted(map(str, model.constraints[1].free_symbols))      # vx + w*omega - rho_w*sigma1_dot
['omega', 'rho_w', 'sigma1_dot', 'vx', 'w']
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sp

from lie_reduce.errors import SpecError
from lie_reduce.expressions import CONSTANTS, FUNCTIONS, parse_expression

FIELDS = ("shape", "body_velocity", "kinetic_energy", "constraints", "torques", "nominal",
          "gain")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = re.compile(r"^(R\d\d|p\d|r\d+|e\d|nu\d+|z\d+)$")


@dataclass(frozen=True)
class MechanicalModel:
    """The mechanical system of a spec: names, Lagrangian and constraints, in sympy."""

    spec: object                  # the TaskSpec it was read from
    shape: tuple                  # sympy symbols sigma
    shape_velocity: tuple         # sympy symbols sigma_dot
    body_velocity: tuple          # sympy symbols of xi, translation first
    kinetic_energy: sp.Expr       # in xi, sigma, sigma_dot and parameters
    constraints: tuple            # sympy expressions, each = 0
    torques: tuple                # names of the generalized forces on sigma, in order
    nominal: dict                 # body velocity name -> held value (sympy), for the task law
    gain: sp.Expr                 # the backstepping gain (a parameter symbol or a number)

    @property
    def group(self):
        return self.spec.group

    def error(self, message: str, *where) -> SpecError:
        return SpecError(message, file=self.spec.file,
                         field=".".join(["mechanics", *map(str, where)]))


def read_model(spec) -> MechanicalModel:
    """Read and check ``spec.blocks['mechanics']``; SpecError naming the field otherwise."""
    block = spec.blocks.get("mechanics")

    def error(message, *where):
        return SpecError(message, file=spec.file,
                         field=".".join(["mechanics", *map(str, where)]))

    if block is None:
        raise error("the spec has no 'mechanics:' block")
    for key in block:
        if key not in FIELDS:
            raise error(f"unknown field '{key}' (known: {', '.join(FIELDS)})", key)
    for key in ("shape", "body_velocity", "kinetic_energy", "constraints"):
        if block.get(key) is None:
            raise error(f"missing field '{key}'; see derivations/README.md", key)
    group = spec.group
    taken = set(spec.parameters) | {"R", "p"} | set(FUNCTIONS) | CONSTANTS
    shape = _names(block["shape"], "shape", taken, error, "a shape coordinate")
    taken |= set(shape)
    velocity = [f"{s}_dot" for s in shape]
    for v in velocity:
        if v in taken:
            raise error(f"'{v}' names the velocity of '{v[:-4]}' and is taken; rename one",
                        "shape")
    taken |= set(velocity)
    body = _names(block["body_velocity"], "body_velocity", taken, error,
                  "a body velocity component")
    if len(body) != group.tangent_dim:
        raise error(f"the body velocity on {group.name} has {group.tangent_dim} components "
                    f"(translation first), got {len(body)}", "body_velocity")
    taken |= set(body)
    if not block.get("constraints") or not isinstance(block["constraints"], (list, tuple)):
        raise error("expected a list of constraint expressions, each = 0", "constraints")
    names = [*spec.parameters, *shape, *velocity, *body]
    shapes = {n: () for n in names}
    env = {n: sp.Symbol(n, real=True) for n in names}
    kinetic = _scalar(block["kinetic_energy"], shapes, env, error, "kinetic_energy")
    constraints = tuple(_scalar(c, shapes, env, error, "constraints", i)
                        for i, c in enumerate(block["constraints"]))
    torques = block.get("torques")
    torques = (_names(torques, "torques", taken | set(body), error, "a torque")
               if torques is not None else [f"tau{i + 1}" for i in range(len(shape))])
    if len(torques) != len(shape):
        raise error(f"one torque per shape coordinate: {len(shape)} shape coordinates, "
                    f"{len(torques)} torques", "torques")
    nominal = {}
    for key, value in (block.get("nominal") or {}).items():
        if key not in body:
            raise error(f"'{key}' is not a body velocity component (known: {', '.join(body)})",
                        "nominal", key)
        nominal[key] = _constant(value, spec, error, "nominal", key)
    gain = _constant(block.get("gain", "k" if "k" in spec.parameters else 1), spec, error,
                     "gain")
    return MechanicalModel(spec, tuple(env[s] for s in shape), tuple(env[v] for v in velocity),
                           tuple(env[b] for b in body), kinetic, constraints, tuple(torques),
                           nominal, gain)


def _names(value, key, taken, error, what) -> list:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not value:
        raise error(f"expected a list of names ({what} each)", key)
    out = []
    for i, name in enumerate(value):
        if not isinstance(name, str) or not _IDENT.match(name):
            raise error(f"{name!r} is not a valid name for {what} (letters, digits, _)", key, i)
        if name in taken or name in out or _RESERVED.match(name):
            raise error(f"'{name}' is already used or reserved (parameters, R, p, e1.., r1.., "
                        f"functions, other mechanics names); rename {what}", key, i)
        out.append(name)
    return out


def _scalar(text, shapes, env, error, *where) -> sp.Expr:
    field = ".".join(["mechanics", *map(str, where)])
    try:
        e = parse_expression(text, shapes, field=field)
    except SpecError as exc:
        raise exc.located(file=error("").file) from None
    if e.shape != ():
        raise error("expected a scalar expression", *where)
    return sp.expand(e.to_sympy(env))


def _constant(value, spec, error, *where) -> sp.Expr:
    """A number or an expression of parameters only (kept symbolic)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise error(f"expected a number or an expression of parameters, got {value!r}", *where)
    shapes = {n: () for n in spec.parameters}
    try:
        e = parse_expression(str(value), shapes, field=".".join(["mechanics", *map(str, where)]))
    except SpecError as exc:
        raise exc.located(file=spec.file) from None
    return e.to_sympy(spec.parameter_symbols())
