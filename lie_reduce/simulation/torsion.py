"""Torsion compensator for a bevel flip (thesis 3.3, 4.5; after Reed's compensator).

The rotary stage's tip follows its base through a first-order lag of ``torsion_lag`` mm of
insertion (:class:`~lie_reduce.simulation.hardware.RotaryStage`): a base turn of pi made
without insertion reaches the tip only slowly as insertion resumes (after one 1 mm sample
with a 3 mm lag, 1 - exp(-1/3) = 28 % of it). The compensator uses that model: the extra
base angle is held piecewise constant over the samples (in-place turns at the sample
boundaries, on top of whatever the controller commands: the lag is linear, so the two
superpose), and over a sample the tip's extra angle goes exactly as
``t_{k+1} = d t_k + (1 - d) b_k`` with ``d = exp(-step / torsion_lag)``. The dead-beat command
puts the tip at the target angle at the end of the fewest samples and then turns the base
back onto the tip, so the error base - tip is zero and the tip holds:

* no limit on an in-place turn: one sample, ``b_0 = angle / (1 - d)``, then ``angle - b_0``;
* ``max_turn`` (rad per in-place turn): the fewest samples ``n`` for which a command exists
  (a small linear program minimising the largest turn, scipy's ``linprog``).

Without lag the tip is the base: one in-place turn, no sample.

The same model also cancels the lag on the controller's own spin (:meth:`lead_turn`, Reed's
compensator keeps the tip where the base is commanded): turning the base in place at each
sample start so that base - tip = u tau, the base then ramping at u, keeps the error
constant and the tip spins at exactly u over the sample (the first-order lag is linear: the
flip's part and this part superpose). The compensator cannot see the tip: in a loop it runs
the lag model on its own commands (here the model is the stage's, so it is exact).

>>> from lie_reduce.simulation.hardware import RotaryStage
>>> comp = TorsionCompensator(RotaryStage(torsion_lag=3.0))
>>> plan = comp.plan(math.pi)
>>> plan.samples, [round(t, 4) for t in plan.turns]
(1, [11.0827, -7.9411])
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lie_reduce.simulation.hardware import RotaryStage

__all__ = ["TorsionCompensator", "CompensationPlan"]

MAX_SAMPLES = 200


@dataclass(frozen=True)
class CompensationPlan:
    """In-place base turns: ``turns[k]`` before sample ``k`` (the last one after the last
    sample); the tip has turned by ``angle`` after ``samples`` samples and holds."""

    angle: float
    turns: tuple
    samples: int

    def tip_angles(self, stage: RotaryStage, step: float = 1.0) -> np.ndarray:
        """The tip's extra angle at each sample boundary, from the stage model itself."""
        state, out = (0.0, 0.0), [0.0]
        for k, turn in enumerate(self.turns):
            state = stage.turn_in_place(state, turn)
            if k < self.samples:
                _pieces, state = stage.advance(state, 0.0, step)
                out.append(state[1])
        return np.array(out)


@dataclass(frozen=True)
class TorsionCompensator:
    """Dead-beat base command for a turn of the tip, from the stage's lag model."""

    stage: RotaryStage
    step: float = 1.0                 # mm of insertion per sample
    max_turn: float = math.inf        # rad, largest in-place turn of the base

    def lead_turn(self, state: tuple, u: float) -> float:
        """In-place turn at a sample start after which the tip spins at exactly ``u`` (the
        rate-limited command) over the sample: it sets base - tip = u tau.

        >>> stage = RotaryStage(torsion_lag=3.0)
        >>> comp = TorsionCompensator(stage)
        >>> state = stage.turn_in_place((0.0, 0.0), comp.lead_turn((0.0, 0.0), 0.2))
        >>> round(stage.advance(state, 0.2, 1.0)[1][1], 12)     # the tip turned 0.2 rad
        0.2
        """
        tau = self.stage.torsion_lag
        if tau <= 0 or not math.isfinite(u):
            return 0.0
        rate = min(max(u, -self.stage.rate_limit), self.stage.rate_limit)
        base, tip = state
        return tip + rate * tau - base

    def plan(self, angle: float = math.pi) -> CompensationPlan:
        """The fewest-samples command turning the tip by ``angle`` (rad), then holding.

        ValueError if no command within ``MAX_SAMPLES`` samples respects ``max_turn``.
        """
        tau = self.stage.torsion_lag
        if tau <= 0:
            if abs(angle) > self.max_turn:
                raise ValueError(f"torsion compensator: a turn of {angle:.3g} rad exceeds "
                                 f"max_turn {self.max_turn:.3g} rad and the stage has no lag")
            return CompensationPlan(angle, (angle,), 0)
        d = math.exp(-self.step / tau)
        if math.isinf(self.max_turn):
            b0 = angle / (1.0 - d)
            return CompensationPlan(angle, (b0, angle - b0), 1)
        for n in range(1, MAX_SAMPLES + 1):
            base = self._solve(angle, d, n)
            if base is not None:
                turns = np.diff(np.concatenate([[0.0], base, [angle]]))
                return CompensationPlan(angle, tuple(float(t) for t in turns), n)
        raise ValueError(f"torsion compensator: no command turns the tip by {angle:.3g} rad "
                         f"within {MAX_SAMPLES} samples with max_turn {self.max_turn:.3g} rad")

    def _solve(self, angle, d, n):
        """Base angles b_0..b_{n-1} with t_n = angle and every turn <= max_turn, or None."""
        from scipy.optimize import linprog     # heavy: loaded on first use
        weights = np.array([(1 - d) * d ** (n - 1 - k) for k in range(n)])
        # turns T = E b + f: T_k = b_k - b_{k-1} (b_{-1} = 0), T_n = angle - b_{n-1}
        E = np.zeros((n + 1, n))
        for k in range(n):
            E[k, k] = 1.0
            E[k + 1, k] = -1.0
        f = np.zeros(n + 1)
        f[n] = angle
        # variables b_0..b_{n-1}, w (the largest turn): minimise w with |T| <= w
        ones = np.ones((n + 1, 1))
        rows = np.vstack([np.hstack([E, -ones]), np.hstack([-E, -ones])])
        rhs = np.concatenate([-f, f])
        res = linprog(np.r_[np.zeros(n), 1.0], A_ub=rows, b_ub=rhs,
                      A_eq=np.r_[weights, 0.0].reshape(1, -1), b_eq=[angle],
                      bounds=[(None, None)] * n + [(0, self.max_turn)], method="highs")
        if res.status != 0:
            return None
        base = res.x[:n]
        # one exact solve of the equality on the last entry (the LP's tolerance is ~1e-9)
        base[-1] += (angle - weights @ base) / weights[-1]
        return base
