"""What a scenario's planner calls share: its raster of obstacles and its roadmap, built once.

The planner is called every replan interval of every run with the same scenario, so its
occupancy raster (obstacles grown by the clearance) and its stochastic motion roadmap
(:mod:`~lie_reduce.planning.roadmap`) are built once per scenario contents and kept for a few
scenarios.

>>> from types import SimpleNamespace
>>> sc = SimpleNamespace(key=("example",))
>>> cached("answer", sc, lambda: 42), cached("answer", sc, lambda: 0)
(42, 42)
"""
from __future__ import annotations

from collections import OrderedDict

from lie_reduce.planning.geometry import Occupancy

__all__ = ["cached", "occupancy"]

_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 8


def cached(kind, sc, build):
    """``build()`` once per (kind, scenario contents); a few scenarios kept."""
    key = (kind, sc.key)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    value = build()
    _CACHE[key] = value
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return value


def occupancy(sc) -> Occupancy:
    """The scenario's raster of obstacles grown by its clearance (built once)."""
    return cached("occupancy", sc, lambda: Occupancy(sc.obstacles, sc.workspace, sc.clearance))
