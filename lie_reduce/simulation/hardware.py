"""The simulated hardware around the needle: the tip tracker and the rotary stage (3.4.2).

Each component is a small frozen dataclass with its parameters; the Python loop
(:mod:`~lie_reduce.simulation.reference`) calls the methods here and the C loop
(:mod:`~lie_reduce.simulation.native`) implements the same formulas, so both backends give
the same runs.

* :class:`Tracker`: the stereo tip tracker, the tip's x plus noise, ``uniform`` on
  ``[-noise, noise)`` (default, the thesis's +-1 mm) or ``gaussian`` with standard deviation
  ``noise``; draws from :mod:`~lie_reduce.simulation.rng` (counter-based).
* :class:`RotaryStage`: the shaft spin. The commanded rate ``u`` (rad per mm of insertion) is
  limited to ``rate_limit``; the base turns at that rate over the sample, and the tip follows
  the base through a first-order torsional lag of ``torsion_lag`` mm of insertion (the
  "sluggish" response of 3.4.2). With a lag, the sample is split into ``substeps`` pieces and
  each is stepped by the exact exponential with the tip's mean spin over the piece (from the
  exact solution of the lag for a ramp input).

The spec's ``hardware:`` block sets them; a study may override any field::

    hardware:
      tracker: {distribution: gaussian, noise: 0.5}      # mm
      rotary_stage: {rate_limit: 0.2, torsion_lag: 3, substeps: 8}   # rad/mm, mm

>>> stage = RotaryStage(torsion_lag=2.0, substeps=4)
>>> pieces, state = stage.advance((0.0, 0.0), 0.1, 1.0)
>>> round(sum(h * w for h, w in pieces), 6) < 0.1      # the tip lags the base's 0.1 rad
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from lie_reduce.simulation import rng

__all__ = ["Tracker", "RotaryStage", "Hardware", "read_hardware", "DISTRIBUTIONS"]

DISTRIBUTIONS = ("uniform", "gaussian")


@dataclass(frozen=True)
class Tracker:
    """Tip tracker: measurement = tip x + noise (mm)."""

    noise: float = 1.0
    distribution: str = "uniform"

    def noise_sequence(self, seed: int, run: int, count: int) -> np.ndarray:
        """The run's first ``count`` noise values (the same numbers as the C loop)."""
        if self.distribution == "gaussian":
            return rng.gaussian_noise(seed, run, count, self.noise)
        return rng.uniform_noise(seed, run, count, self.noise)


@dataclass(frozen=True)
class RotaryStage:
    """Shaft spin from the commanded rate: rate limit, then torsional lag base -> tip."""

    rate_limit: float = math.inf      # rad per mm of insertion
    torsion_lag: float = 0.0          # mm of insertion (time constant); 0: the tip is the base
    substeps: int = 8                 # pieces per sample when torsion_lag > 0

    def advance(self, state: tuple, u: float, step: float) -> tuple[list, tuple]:
        """One sample of commanded rate ``u``: ``([(h, tip spin rate)...], new state)``.

        ``state`` is (base angle, tip angle) in rad, relative to the start. The pieces' lengths
        ``h`` add up to ``step``; the needle is stepped by ``exp(h [0, 0, 1, kappa, 0, w])``
        for each. A non-finite ``u`` passes through (the loop flags it).
        """
        rate = min(max(u, -self.rate_limit), self.rate_limit) if math.isfinite(u) else u
        base, tip = state
        if self.torsion_lag <= 0:
            return [(step, rate)], (base + rate * step, tip + rate * step)
        tau, n = self.torsion_lag, self.substeps
        h = step / n
        decay = math.exp(-h / tau)
        pieces = []
        for _ in range(n):
            # e = base - tip obeys de/dl = rate - e / tau for a ramping base: exact over h
            e0 = base - tip
            e1 = rate * tau + (e0 - rate * tau) * decay
            turned = rate * h - (e1 - e0)
            base += rate * h
            tip += turned
            pieces.append((h, turned / h))
        return pieces, (base, tip)

    def turn_in_place(self, state: tuple, angle: float) -> tuple:
        """Turn the base by ``angle`` (rad) without insertion: the new (base, tip) state.

        The lag is in mm of insertion, so with ``torsion_lag > 0`` the tip does not move
        until insertion resumes (it then follows by :meth:`advance`): that is the model, and
        why a flip needs the compensator of :mod:`~lie_reduce.simulation.torsion`. Without
        lag the tip is the base and turns at once. The rate limit (per mm of insertion) does
        not apply to a turn without insertion.

        >>> RotaryStage(torsion_lag=3.0).turn_in_place((0.0, 0.0), 3.0)
        (3.0, 0.0)
        """
        base, tip = state
        if self.torsion_lag <= 0:
            return base + angle, tip + angle
        return base + angle, tip


@dataclass(frozen=True)
class Hardware:
    """The tracker and the rotary stage of one study."""

    tracker: Tracker = Tracker()
    rotary_stage: RotaryStage = RotaryStage()

    def to_json(self) -> dict:
        out = {}
        for part in ("tracker", "rotary_stage"):
            obj = getattr(self, part)
            out[part] = {f.name: (None if isinstance(v := getattr(obj, f.name), float)
                                  and math.isinf(v) else v) for f in fields(obj)}
        return out

    @property
    def plant_substeps(self) -> int:
        return self.rotary_stage.substeps if self.rotary_stage.torsion_lag > 0 else 1


_FIELDS = {"tracker": {"noise": float, "distribution": str},
           "rotary_stage": {"rate_limit": float, "torsion_lag": float, "substeps": int}}


def read_hardware(block, overrides=None, noise: float | None = None) -> Hardware:
    """The :class:`Hardware` of a spec's ``hardware:`` block, with a study's ``overrides``
    (the same two-level mapping) laid over it; ``noise`` is the default tracker noise (the
    design's). ValueError naming the field for anything unknown or out of range."""
    hw = Hardware(Tracker(noise=1.0 if noise is None else float(noise)))
    for source in (block, overrides):
        for part, values in dict(source or {}).items():
            if part not in _FIELDS:
                raise ValueError(f"hardware: unknown component {part!r} (known: "
                                 f"{', '.join(_FIELDS)})")
            if not hasattr(values, "items"):
                raise ValueError(f"hardware.{part}: expected a mapping of "
                                 f"{', '.join(_FIELDS[part])}")
            obj = getattr(hw, part)
            for key, value in values.items():
                kind = _FIELDS[part].get(key)
                if kind is None:
                    raise ValueError(f"hardware.{part}: unknown field {key!r} (known: "
                                     f"{', '.join(_FIELDS[part])})")
                obj = replace(obj, **{key: _convert(value, kind, f"hardware.{part}.{key}")})
            hw = replace(hw, **{part: obj})
    _validate(hw)
    return hw


def _convert(value, kind, where):
    if kind is str:
        if not isinstance(value, str):
            raise ValueError(f"{where}: expected a name")
        return value
    if isinstance(value, bool) or value is None:
        raise ValueError(f"{where}: expected a number")
    if kind is int:
        if not isinstance(value, int):
            raise ValueError(f"{where}: expected a whole number")
        return value
    if isinstance(value, str) and value.strip().lower() in ("inf", ".inf", "infinity"):
        return math.inf
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: expected a number, got {value!r}") from None


def _validate(hw: Hardware) -> None:
    t, s = hw.tracker, hw.rotary_stage
    if t.distribution not in DISTRIBUTIONS:
        raise ValueError(f"hardware.tracker.distribution: {t.distribution!r} is not one of "
                         f"{', '.join(DISTRIBUTIONS)}")
    if not (math.isfinite(t.noise) and t.noise >= 0):
        raise ValueError("hardware.tracker.noise: must be a finite number >= 0 (mm)")
    if not s.rate_limit > 0:
        raise ValueError("hardware.rotary_stage.rate_limit: must be positive (rad per mm); "
                         "leave it out for no limit")
    if not (math.isfinite(s.torsion_lag) and s.torsion_lag >= 0):
        raise ValueError("hardware.rotary_stage.torsion_lag: must be a finite number >= 0 (mm)")
    if not 1 <= s.substeps <= 1000:
        raise ValueError("hardware.rotary_stage.substeps: must be from 1 to 1000")
