"""One needle insertion with the coupled observer-controller, the rotary stage and bevel flips.

The low-level loop of thesis Figure 3.3, every sample (1 mm): the tip tracker measures the
true tip (noise on every measured entry), the controller in mode ``m`` is fed ``M^m y`` (the
measurement of ``F^m g``, :mod:`~lie_reduce.observers.flip`) and returns the spin rate; the
rotary stage (rate limit, torsional lag, :mod:`~lie_reduce.simulation.hardware`) turns the
tip and the plant steps exactly (:mod:`~lie_reduce.simulation.plant`, one exponential per
stage piece). A flip requested at sample ``k`` (by a schedule or a callback, the planner)
carries the controller's memory over (``g_hat -> F g_hat G``), switches the mode and hands the
base a dead-beat command from :class:`~lie_reduce.simulation.torsion.TorsionCompensator`
(queued in-place turns at the next sample boundaries, added to whatever is pending: the lag
is linear). The plant here is the needle's (SE(3), twist [0, 0, 1, kappa, 0, u]).

Two controller adapters share one API (``init``, ``step``, ``flip``, ``estimate``): the
generated C (:class:`~lie_reduce.codegen.observer.CompiledObserver`, as it is) and
:class:`ReferenceFlipController` around the Python reference.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lie_reduce.groups import SE3
from lie_reduce.observers.flip import flip_memory
from lie_reduce.simulation import plant

__all__ = ["ReferenceFlipController", "Insertion", "insert", "flip_angle"]


class ReferenceFlipController:
    """The Python reference :class:`~lie_reduce.observers.coupled.CoupledObserver` with the
    generated controller's API (``flip`` by :func:`~lie_reduce.observers.flip.flip_memory`)."""

    def __init__(self, observer, flip):
        self.observer, self.flip_map = observer, flip

    def init(self, meas0):
        return self.observer.init(meas0)

    def step(self, memory, meas):
        return self.observer.step(memory, meas)

    def flip(self, memory):
        return flip_memory(self.observer, self.flip_map, memory)

    def estimate(self, memory) -> np.ndarray:
        return self.observer.pose(memory)


def flip_angle(flip, group, spin_twist) -> float:
    """The angle by which the stage must turn the shaft for ``G = exp(angle * spin_twist)``.

    ValueError when the flip's body twist is not along the spin input's twist (the stage can
    only roll the shaft).

    >>> from lie_reduce.observers.flip import BevelFlip
    >>> G = SE3.exp(np.array([0, 0, 0, 0, 0, 3.0]))
    >>> flip = BevelFlip(np.eye(4), G, *[None] * 5, (), {})
    >>> round(flip_angle(flip, SE3, [0, 0, 0, 0, 0, 1]), 12)
    3.0
    """
    body = np.asarray(group.log(flip.body), dtype=float).ravel()
    twist = np.asarray(spin_twist, dtype=float).ravel()
    angle = float(body @ twist / (twist @ twist))
    if np.max(np.abs(body - angle * twist)) > 1e-9:
        raise ValueError("the flip's body twist is not a turn of the shaft (the spin input): "
                         "the rotary stage cannot make it")
    return angle


@dataclass
class Insertion:
    """What one insertion did: true poses, estimates, inputs, modes and flip samples."""

    poses: np.ndarray                 # (samples + 1, 12) true poses, R row-major then p
    estimates: np.ndarray | None      # (samples + 1, 12) controller estimates (mode frame)
    inputs: np.ndarray                # (samples,) commanded spin rates
    modes: np.ndarray                 # (samples + 1,) controller mode at each sample
    flips: list = field(default_factory=list)    # sample indices of the flip events
    codes: int = 0                    # OR of the controller's non-zero codes

    @property
    def positions(self) -> np.ndarray:
        return self.poses[:, 9:12]


def insert(controller, flip, stage, compensator, g0, kappa, length, noise, measure, *,
           step=1.0, mode=0, flips_at=(), decide=None, control=True, angle=math.pi,
           lead=False):
    """Run one insertion of up to ``length`` samples; returns an :class:`Insertion`.

    ``noise`` (length + 1, n_meas) is added to ``measure(g)``; ``flips_at`` are samples at
    which to flip; ``decide(k, estimate, mode, g)`` (optional) returns "flip" to flip at
    sample ``k``, "stop" to end the insertion there, or None; ``control=False`` holds u = 0
    (no observer: the open-loop execution of a plan). ``angle`` is the shaft turn of a flip
    (:func:`flip_angle`). ``lead``: the compensator also cancels the lag on the controller's
    spin (:meth:`~lie_reduce.simulation.torsion.TorsionCompensator.lead_turn`); it tracks the
    flips' part of the base and tip separately, by the same lag model, so the two superpose.
    """
    g = plant.pose_matrix(g0) if np.ndim(g0) == 1 else np.array(g0, dtype=float)
    M = flip.measurement_map if flip is not None else None
    fed = (lambda y, m: np.linalg.matrix_power(M, m) @ y) if M is not None else \
        (lambda y, m: y)
    spin, turns, u, codes = (0.0, 0.0), [], 0.0, 0
    flip_part = (0.0, 0.0)              # the flips' share of (base, tip): the lag is linear
    y = measure(g) + noise[0]
    memory = controller.init(fed(y, mode)) if control else None
    poses, ests, inputs, modes, flips = [plant.pose_vector(g)], [], [], [mode], []
    schedule, stopped = set(int(k) for k in flips_at), False
    flip_turns = None                   # the compensator's command: the same for every flip
    for k in range(int(length)):
        if control:
            new, u_new, code = controller.step(memory, fed(y, mode))
            if code:
                codes |= code           # the C leaves its memory as it was: hold the input
            else:
                memory, u = new, float(u_new)
            ests.append(controller.estimate(memory))
        action = decide(k, ests[-1] if control else None, mode, g) if decide else None
        if action == "stop":
            stopped = True
            break
        if action == "flip" or k in schedule:
            if control:
                memory = controller.flip(memory)
            mode = 1 - mode
            flips.append(k)
            if flip_turns is None:
                flip_turns = compensator.plan(angle).turns
            turns = [a + b for a, b in zip(_pad(turns, len(flip_turns)),
                                           _pad(flip_turns, len(turns)))]
        turn = turns.pop(0) if turns else 0.0
        flip_part = stage.turn_in_place(flip_part, turn)
        if lead:
            own = (spin[0] - flip_part[0] + turn, spin[1] - flip_part[1])
            turn += compensator.lead_turn(own, u)
        if turn:
            before = spin[1]
            spin = stage.turn_in_place(spin, turn)
            if spin[1] != before:       # no lag: the tip turns with the base, in place
                g = g @ SE3.exp(np.array([0, 0, 0, 0, 0, spin[1] - before], dtype=float))
        _p, flip_part = stage.advance(flip_part, 0.0, step)
        pieces, spin = stage.advance(spin, u, step)
        for h, w in pieces:
            g = plant.step(g, w, kappa, h)
        inputs.append(u)
        poses.append(plant.pose_vector(g))
        modes.append(mode)
        y = measure(g) + noise[k + 1]
    if control and not stopped:         # the estimate at the last sample
        new, _u, code = controller.step(memory, fed(y, mode))
        memory = memory if code else new
        ests.append(controller.estimate(memory))
    return Insertion(np.array(poses), np.array(ests) if control else None, np.array(inputs),
                     np.array(modes), flips, codes)


def _pad(values, n):
    values = list(values)
    return values + [0.0] * max(0, n - len(values))
