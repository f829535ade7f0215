"""The stochastic motion roadmap (Alterovitz, Simeon and Goldberg, RSS 2007; Alterovitz et al.,
IJRR 2008) for the bevel-tip needle in its plane.

Nodes are states (y, z, alpha) drawn uniformly in the free workspace (obstacles grown by the
clearance). An action is the bevel used for the next ``replan_every`` mm (the same as now, or
flipped first). For each node and action, ``samples`` noisy outcomes are drawn: curvature
kappa (1 + kappa_std n1) and a heading error heading_std n2 at the interval's start (n1, n2
standard normal, the same draws for every node and action: common random numbers). An
outcome whose arc enters the target before any obstacle is a success, one that hits an
obstacle or leaves the workspace a failure, any other goes to the nearest node in
(y, z, cos alpha / kappa, sin alpha / kappa): the transition probabilities are the fractions.
Insertion is bounded, so the value is finite-horizon: V_k(i), the largest probability of
reaching the target within k more intervals, by value iteration V_k = max_b (S_b + P_b V_{k-1})
with sparse P_b (scipy). The policy at any state (not only a node) is the one-step look-ahead
with the same outcome model, so a replanning call costs one small batch of arcs.

>>> import lie_reduce
>>> from lie_reduce.planning import read_scenario
>>> spec = lie_reduce.load_spec("derivations/needle_planar.yaml")
>>> sc = read_scenario(spec, {"target": {"center": [0, 60], "radius": 4}, "nodes": 1000,
...                           "workspace": [[-30, 30], [-5, 80]]})
>>> rm = roadmap(sc)
>>> bevel, probability = rm.action(sc.start, 1, travelled=0.0)
>>> 0.5 < probability <= 1.0
True
"""
from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

from lie_reduce.planning.geometry import arc_end

__all__ = ["Roadmap", "roadmap"]

CHUNK = 1024           # nodes per batch of transitions (bounded memory)
QUERY_FACTOR = 4       # the look-ahead at a state draws this many times more outcomes
LOOKAHEAD = 2          # intervals a query simulates exactly before the roadmap's values
# an outcome's probability goes to its nearest node (the SMR's rule): averaging over more
# neighbours blurs the values and underestimated the closed-loop success (0.69-0.76 against
# 0.9-1.0 replanned over 40 noisy runs of tests/planning/wall.yaml), nearest converged on it
NEIGHBOURS = 1
UNIFORM_SHARE = 0.3    # nodes drawn uniformly in the free space; the rest along rollouts
ROLLOUT_FLIP = 0.25    # flip probability per interval of the sampling rollouts
ROLLOUT_HEADING_SPREAD = math.radians(10)   # start heading spread of the sampling rollouts


def roadmap(sc, progress=None) -> "Roadmap":
    """The scenario's roadmap, built once per scenario contents and cached."""
    from lie_reduce.planning.plan import cached
    return cached("roadmap", sc, lambda: Roadmap(sc, progress=progress))


class Roadmap:
    """A built roadmap: nodes, sparse transitions per action, values per horizon."""

    def __init__(self, sc, progress=None):
        from lie_reduce.planning.plan import occupancy
        self.sc = sc
        self.occupancy = occupancy(sc)
        self.step = sc.replan_every
        self.horizon = max(1, int(math.ceil(sc.max_length / self.step - 1e-9)))
        self.count = max(2, int(math.ceil(self.step)) + 1)   # arc samples at most 1 mm apart
        rng = np.random.default_rng(sc.seed)
        self.nodes = self._sample_nodes(rng, sc.nodes)
        self.tree = cKDTree(self._embed(self.nodes))
        normals = rng.standard_normal((2, sc.samples))
        self.noise = normals
        self.query_noise = rng.standard_normal((2, sc.samples * QUERY_FACTOR))
        self.success, self.transitions = [], []
        for b in (1, -1):
            s, p = self._transitions(b, progress)
            self.success.append(s)
            self.transitions.append(p)
        self.values = self._value_iteration()

    # -- building -----------------------------------------------------------
    def _sample_nodes(self, rng, n):
        """A share of uniform free states, the rest along random noisy insertions from the
        start (random flips), where the needle can actually be: far denser where it matters
        than uniform sampling of the whole (y, z, alpha) space."""
        occ = self.occupancy
        free = np.argwhere(occ.free)
        if len(free) == 0:
            return np.zeros((0, 3))
        n_uniform = int(round(UNIFORM_SHARE * n))
        cells = free[rng.integers(0, len(free), n_uniform)]
        yz = (cells + rng.random((n_uniform, 2))) * occ.cell + (occ.y0, occ.z0)
        uniform = np.column_stack([yz, rng.uniform(-math.pi, math.pi, n_uniform)])
        return np.concatenate([uniform, self._rollout_states(rng, n - n_uniform)])

    def _rollout_states(self, rng, n):
        sc = self.sc
        kappa_std, heading_std = sc.uncertainty
        out, total = [], 0
        for _attempt in range(50):      # bounded: each round adds the rollouts' free states
            if total >= n:
                break
            runs = max(64, (n - total) // self.horizon + 1)
            state = np.tile(np.asarray(sc.start, dtype=float), (runs, 1))
            # heading spread wider than the model's noise: replanning starts off the plan
            state[:, 2] += rng.normal(0.0, ROLLOUT_HEADING_SPREAD + heading_std, runs)
            bevel = np.where(rng.random(runs) < 0.5, 1.0, -1.0)
            alive = np.ones(runs, dtype=bool)
            for _ in range(self.horizon):
                bevel = np.where(rng.random(runs) < ROLLOUT_FLIP, -bevel, bevel)
                kappa = sc.kappa * np.maximum(1 + kappa_std * rng.standard_normal(runs), 0)
                alpha = state[:, 2] + heading_std * rng.standard_normal(runs)
                at = rng.random(runs) * self.step          # a state inside the interval
                y, z, a = arc_end(state[:, 0], state[:, 1], alpha, bevel * kappa, at)
                keep = alive & ~self.occupancy.blocked(np.column_stack([y, z]))
                out.append(np.column_stack([y, z, a])[keep])
                total += int(keep.sum())
                y, z, a = arc_end(state[:, 0], state[:, 1], alpha, bevel * kappa, self.step)
                state = np.column_stack([y, z, a])
                alive &= keep & ~self.occupancy.blocked(state[:, :2])
        states = np.concatenate(out) if out else np.zeros((0, 3))
        if len(states) > n:
            states = states[rng.choice(len(states), n, replace=False)]
        return states

    def _embed(self, states):
        w = 1.0 / self.sc.kappa       # 1 rad of heading counts like 1/kappa mm of position
        return np.column_stack([states[:, 0], states[:, 1], w * np.cos(states[:, 2]),
                                w * np.sin(states[:, 2])])

    def outcomes(self, states, bevel, noise, length=None):
        """Noisy outcomes of inserting ``length`` (default: the step) with ``bevel`` from each
        of ``states`` (N, 3) for each noise column: (hit target, failed, end states), the
        first two (N, M) booleans, the ends (N, M, 3)."""
        sc = self.sc
        length = self.step if length is None else length
        count = max(2, int(math.ceil(length)) + 1)
        s = np.linspace(0.0, length, count)
        kappa = np.maximum(sc.kappa * (1 + sc.uncertainty[0] * noise[0]), 0.0)   # (M,)
        alpha = states[:, 2:3] + sc.uncertainty[1] * noise[1]                     # (N, M)
        y, z, a = arc_end(states[:, 0, None, None], states[:, 1, None, None],
                          alpha[..., None], bevel * kappa[None, :, None], s[None, None, :])
        points = np.stack([y, z], axis=-1)                                       # (N, M, K, 2)
        blocked = self.occupancy.blocked(points[:, :, 1:])
        inside = np.hypot(y[..., 1:] - sc.target_center[0],
                          z[..., 1:] - sc.target_center[1]) <= sc.target_radius
        k = count - 1
        first_block = np.where(blocked.any(-1), blocked.argmax(-1), k)
        first_hit = np.where(inside.any(-1), inside.argmax(-1), k)
        hit = inside.any(-1) & (first_hit < first_block)
        failed = ~hit & blocked.any(-1)
        ends = np.stack([y[..., -1], z[..., -1], a[..., -1]], axis=-1)
        return hit, failed, ends

    def _transitions(self, bevel, progress):
        n, m = len(self.nodes), self.noise.shape[1]
        success = np.zeros(n)
        rows, cols = [], []
        for start in range(0, n, CHUNK):
            part = self.nodes[start:start + CHUNK]
            hit, failed, ends = self.outcomes(part, bevel, self.noise)
            success[start:start + len(part)] = hit.mean(axis=1)
            go = ~hit & ~failed
            idx = np.nonzero(go)
            if len(idx[0]):
                _, nearest = self.tree.query(self._embed(ends[idx]), k=NEIGHBOURS)
                nearest = nearest.reshape(len(idx[0]), -1)
                rows.append(np.repeat(idx[0] + start, nearest.shape[1]))
                cols.append(nearest.ravel())
            if progress is not None:
                progress(start + len(part) + (0 if bevel == 1 else n), 2 * n)
        rows = np.concatenate(rows) if rows else np.zeros(0, dtype=int)
        cols = np.concatenate(cols) if cols else np.zeros(0, dtype=int)
        k = min(NEIGHBOURS, n)
        p = sparse.csr_matrix((np.full(len(rows), 1.0 / (m * k)), (rows, cols)), shape=(n, n))
        return success, p

    def _value_iteration(self):
        n = len(self.nodes)
        values = np.zeros((self.horizon + 1, n))
        for k in range(1, self.horizon + 1):
            values[k] = np.maximum(self.success[0] + self.transitions[0] @ values[k - 1],
                                   self.success[1] + self.transitions[1] @ values[k - 1])
        return values

    # -- queries --------------------------------------------------------------
    def _steps_left(self, travelled):
        remaining = self.sc.max_length - travelled
        return max(0, int(math.ceil(remaining / self.step - 1e-9))), remaining

    def q_values(self, state, travelled=0.0):
        """Estimated success probability of each bevel (+1, -1) for the next interval from
        ``state`` (y, z, alpha): the exact outcomes of the next :data:`LOOKAHEAD` intervals
        (the noise model's draws), then the roadmap's values."""
        steps, remaining = self._steps_left(travelled)
        if len(self.nodes) == 0:
            return {1: 0.0, -1: 0.0}
        q = self._q(np.array([state], dtype=float), steps, remaining, LOOKAHEAD,
                    self.query_noise)[0]
        return {1: float(q[0]), -1: float(q[1])}

    def _q(self, states, steps, remaining, depth, noise):
        """(N, 2): success probability of bevel +1, -1 for the next interval from ``states``,
        ``steps`` intervals (``remaining`` mm) left, then acting optimally."""
        out = np.zeros((len(states), 2))
        if steps == 0 or len(states) == 0:
            return out
        length = min(self.step, remaining)
        for column, b in enumerate((1, -1)):
            hit, failed, ends = self.outcomes(states, b, noise, length)
            value = hit.astype(float)
            go = ~hit & ~failed
            if go.any() and steps > 1:
                if depth > 1:
                    value[go] = self._q(ends[go], steps - 1, remaining - length, depth - 1,
                                        self.noise).max(axis=1)
                else:
                    later = self.values[min(steps - 1, self.horizon)]
                    _, nearest = self.tree.query(self._embed(ends[go]), k=NEIGHBOURS)
                    value[go] = later[nearest.reshape(int(go.sum()), -1)].mean(axis=1)
            out[:, column] = value.mean(axis=1)
        return out

    def action(self, state, bevel, travelled=0.0):
        """``(bevel to use next, its success probability)``; no flip unless it is better."""
        q = self.q_values(state, travelled)
        best = bevel if q[bevel] >= q[-bevel] - 1e-12 else -bevel
        return best, q[best]

    def most_likely(self, state, bevel, travelled=0.0):
        """Follow the policy on the nominal model: ``(segments, probability at state)``.

        Stops inside the target (where the arc comes closest to its centre), at a collision
        or when the insertion is used up.
        """
        sc = self.sc
        segments, probability = [], None
        state = tuple(float(v) for v in state)
        while True:
            steps, remaining = self._steps_left(travelled)
            if steps == 0:
                break
            b, q = self.action(state, bevel, travelled)
            probability = q if probability is None else probability
            if q <= 0:
                break
            length = min(self.step, remaining)
            s = np.linspace(0.0, length, max(2, int(math.ceil(length)) + 1))
            y, z, a = arc_end(state[0], state[1], state[2], b * sc.kappa, s)
            points = np.column_stack([y, z])
            hit_at = np.flatnonzero(sc.collides(points[1:]))
            end = hit_at[0] + 1 if len(hit_at) else len(s)
            d = np.hypot(y[:end] - sc.target_center[0], z[:end] - sc.target_center[1])
            if d.min() <= sc.target_radius:
                best = int(np.argmin(d))
                segments.append((b, float(s[best])))
                break
            if len(hit_at):     # the nominal arc hits an obstacle: the path stops before
                segments.append((b, float(s[end - 1])))
                break
            segments.append((b, length))
            state, bevel, travelled = (float(y[-1]), float(z[-1]), float(a[-1])), b, \
                travelled + length
        merged = []
        for b, length in segments:
            if length <= 0:
                continue
            if merged and merged[-1][0] == b:
                merged[-1] = (b, merged[-1][1] + length)
            else:
                merged.append((b, length))
        return merged, (0.0 if probability is None else probability)
