"""The stochastic motion roadmap (Alterovitz, Simeon and Goldberg, RSS 2007; Alterovitz et al.,
IJRR 2008) for the bevel-tip needle in its plane.

Nodes are states (y, z, alpha): 30 % drawn uniformly in the free workspace (obstacles grown
by the clearance), the rest along random noisy insertions from the start, where the needle
can be. An action is the bevel used for the next ``replan_every`` mm (the same as now, or
flipped first). For each node and action, ``samples`` noisy outcomes are drawn: curvature
kappa (1 + kappa_std n1) and a heading error heading_std n2 at the interval's start (n1, n2
standard normal, the same draws for every node and action: common random numbers). An
outcome whose arc enters the target before any obstacle is a success, one that hits an
obstacle or leaves the workspace a failure, any other goes to the nearest node in
(y, z, alpha / kappa): the transition probabilities are the fractions. Insertion is bounded,
so the value is finite-horizon: V_k(i), the largest probability of reaching the target within
k more intervals, by value iteration V_k = max_b (S_b + P_b V_{k-1}) with sparse P_b (scipy);
the same with a discount breaks ties in favour of the sooner success. The policy at any
state (not only a node) simulates the next three intervals with the same outcome model and
then reads the values, so a replanning call costs a batch of a few thousand arcs (30-90 ms
on the 2-core test machine).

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

from lie_reduce.planning.cache import cached, occupancy
from lie_reduce.planning.geometry import LENGTH_SLACK, arc_end

__all__ = ["Roadmap", "roadmap"]

CHUNK_POINTS = 400_000   # arc samples per batch of transitions (bounded memory)
# the look-ahead at a query simulates this many intervals (draws per interval: these times
# ``samples``) before it reads the roadmap's values. The values are optimistic where nodes
# are coarse (a node 2.6 mm behind the needle, or a few degrees off, can still hit), and the
# max over actions exploits that: with two levels the policy curved too long past a wall and
# missed. Over 100 noisy replanned runs (bench_planning.py, the roadmap's motion model):
# tests/planning/fig45.yaml 95 % with (4, 1), 98 % with (2, 0.5), 100 % with (2, 0.5, 0.25);
# tests/planning/wall.yaml at 10000 nodes 71 % with (2, 0.5), 98 % with (2, 0.5, 0.25).
# (2, 0.25, 0.125) costs half as much (99 % and 98 %, but one obstacle hit on fig45)
LOOKAHEAD_SAMPLES = (2, 0.5, 0.25)
DISCOUNT = 0.98        # per interval, for the tie-break between equal probabilities only
TIE = 0.01             # probabilities this close count as equal
# an outcome's probability goes to its nearest node (the SMR's rule); sharing it among the 4
# nearest did better on the wall (80 % against 71 %) and worse on fig45 (90 % against 98 %)
NEIGHBOURS = 1
WRAP_MARGIN = 1.0      # rad: nodes this near alpha = +-pi are repeated across the wrap
UNIFORM_SHARE = 0.3    # nodes drawn uniformly in the free space; the rest along rollouts
ROLLOUT_FLIP = 0.25    # flip probability per interval of the sampling rollouts
ROLLOUT_HEADING_SPREAD = math.radians(10)   # start heading spread of the sampling rollouts


def roadmap(sc, progress=None) -> "Roadmap":
    """The scenario's roadmap, built once per scenario contents and cached."""
    return cached("roadmap", sc, lambda: Roadmap(sc, progress=progress))


class Roadmap:
    """A built roadmap: nodes, sparse transitions per action, values per horizon."""

    def __init__(self, sc, progress=None):
        self.sc = sc
        self.occupancy = occupancy(sc)
        self.step = sc.replan_every
        self.horizon = max(1, int(math.ceil(sc.max_length / self.step - LENGTH_SLACK)))
        self.count = max(2, int(math.ceil(self.step)) + 1)   # arc samples at most 1 mm apart
        rng = np.random.default_rng(sc.seed)
        self.nodes = self._sample_nodes(rng, sc.nodes)
        self._build_tree()
        self.noise = rng.standard_normal((2, sc.samples))
        # the look-ahead's draws per level: many at the first interval, fewer deeper
        self.lookahead_noise = [rng.standard_normal((2, max(2, int(sc.samples * f))))
                                for f in LOOKAHEAD_SAMPLES]
        self.success, self.transitions = [], []
        for b in (1, -1):
            s, p = self._transitions(b, progress)
            self.success.append(s)
            self.transitions.append(p)
        self.values, self.discounted = self._value_iteration()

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
        """(y, z, w alpha) with alpha wrapped to [-pi, pi): 1 rad of heading counts like
        w = 1/kappa mm of position (the distance at which a heading error of 1 rad moves
        the tip by about as much)."""
        alpha = np.mod(states[:, 2] + math.pi, 2 * math.pi) - math.pi
        return np.column_stack([states[:, 0], states[:, 1], alpha / self.sc.kappa])

    def _build_tree(self):
        # the nodes near alpha = +-pi again on the far side, so that the nearest node across
        # the wrap is found by a plain 3-d tree (half the cost of a (cos, sin) 4-d one)
        points = self._embed(self.nodes)
        wrap = 2 * math.pi / self.sc.kappa
        margin = WRAP_MARGIN / self.sc.kappa
        high = np.flatnonzero(points[:, 2] > wrap / 2 - margin)
        low = np.flatnonzero(points[:, 2] < -wrap / 2 + margin)
        extra = np.concatenate([points[high] - (0, 0, wrap), points[low] + (0, 0, wrap)])
        self._tree_index = np.concatenate([np.arange(len(points)), high, low])
        self._tree = cKDTree(np.concatenate([points, extra]))

    def nearest(self, states, k=1):
        """Index of the nearest node of each of ``states`` (N, 3); (N, k) for k > 1."""
        _, index = self._tree.query(self._embed(states), k=k)
        return self._tree_index[index]

    def outcomes(self, states, bevel, noise, length=None):
        """Noisy outcomes of inserting ``length`` (default: the step) with ``bevel`` from each
        of ``states`` (N, 3) for each noise column: (hit target, failed, end states), the
        first two (N, M) booleans, the ends (N, M, 3)."""
        sc = self.sc
        length = self.step if length is None else length
        count = max(2, int(math.ceil(length)) + 1)
        s = np.linspace(0.0, length, count)[1:]
        kappa = np.maximum(sc.kappa * (1 + sc.uncertainty[0] * noise[0]), 0.0)   # (M,)
        # the arcs from heading 0 (M, K), then turned by each start heading: trig on (N, M)
        turn = bevel * kappa[:, None] * s
        y_local, z_local, _ = arc_end(0.0, 0.0, 0.0, bevel * kappa[:, None], s)
        alpha = states[:, 2:3] + sc.uncertainty[1] * noise[1]                     # (N, M)
        ca, sa = np.cos(alpha)[..., None], np.sin(alpha)[..., None]
        y = states[:, 0, None, None] + y_local * ca - z_local * sa              # (N, M, K)
        z = states[:, 1, None, None] + y_local * sa + z_local * ca
        blocked = self.occupancy.blocked_yz(y, z)
        cy, cz = sc.target_center
        inside = (y - cy) ** 2 + (z - cz) ** 2 <= sc.target_radius ** 2
        k = count - 1
        any_block, any_inside = blocked.any(-1), inside.any(-1)
        first_block = np.where(any_block, blocked.argmax(-1), k)
        first_hit = np.where(any_inside, inside.argmax(-1), k)
        hit = any_inside & (first_hit < first_block)
        failed = ~hit & any_block
        ends = np.stack([y[..., -1], z[..., -1], alpha + turn[:, -1]], axis=-1)
        return hit, failed, ends

    def _transitions(self, bevel, progress):
        n, m = len(self.nodes), self.noise.shape[1]
        success = np.zeros(n)
        rows, cols = [], []
        chunk = max(1, CHUNK_POINTS // (m * self.count))    # bounded memory
        for start in range(0, n, chunk):
            part = self.nodes[start:start + chunk]
            hit, failed, ends = self.outcomes(part, bevel, self.noise)
            success[start:start + len(part)] = hit.mean(axis=1)
            go = ~hit & ~failed
            idx = np.nonzero(go)
            if len(idx[0]):
                rows.append(np.repeat(idx[0] + start, NEIGHBOURS))
                cols.append(self.nearest(ends[idx], NEIGHBOURS).ravel())
            if progress is not None:
                progress(start + len(part) + (0 if bevel == 1 else n), 2 * n)
        rows = np.concatenate(rows) if rows else np.zeros(0, dtype=int)
        cols = np.concatenate(cols) if cols else np.zeros(0, dtype=int)
        p = sparse.csr_matrix((np.full(len(rows), 1.0 / (m * NEIGHBOURS)), (rows, cols)),
                              shape=(n, n))
        return success, p

    def _value_iteration(self):
        """V_k (probability of success within k intervals) and, to break ties between equal
        probabilities in favour of the sooner success, the same with DISCOUNT per interval."""
        n = len(self.nodes)
        values, discounted = np.zeros((self.horizon + 1, n)), np.zeros((self.horizon + 1, n))
        for k in range(1, self.horizon + 1):
            values[k] = np.maximum(self.success[0] + self.transitions[0] @ values[k - 1],
                                   self.success[1] + self.transitions[1] @ values[k - 1])
            discounted[k] = np.maximum(
                self.success[0] + DISCOUNT * (self.transitions[0] @ discounted[k - 1]),
                self.success[1] + DISCOUNT * (self.transitions[1] @ discounted[k - 1]))
        return values, discounted

    # -- queries --------------------------------------------------------------
    def _steps_left(self, travelled):
        remaining = self.sc.max_length - travelled
        return max(0, int(math.ceil(remaining / self.step - LENGTH_SLACK))), remaining

    def q_values(self, state, travelled=0.0):
        """Estimated success probability of each bevel (+1, -1) for the next interval from
        ``state`` (y, z, alpha): the outcomes of the next ``len(LOOKAHEAD_SAMPLES)``
        intervals simulated (the noise model's draws), then the roadmap's values."""
        q, _ = self._q_both(state, travelled)
        return {1: float(q[0]), -1: float(q[1])}

    def _q_both(self, state, travelled):
        steps, remaining = self._steps_left(travelled)
        if len(self.nodes) == 0:
            return np.zeros(2), np.zeros(2)
        q, d = self._q(np.array([state], dtype=float), steps, remaining, 0)
        return q[0], d[0]

    def _q(self, states, steps, remaining, level):
        """(N, 2) twice: success probability (and its discounted value) of bevel +1, -1 for
        the next interval from ``states``, ``steps`` intervals (``remaining`` mm) left, then
        acting by the policy."""
        q, d = np.zeros((len(states), 2)), np.zeros((len(states), 2))
        if steps == 0 or len(states) == 0:
            return q, d
        length = min(self.step, remaining)
        noise = self.lookahead_noise[level]
        for column, b in enumerate((1, -1)):
            hit, failed, ends = self.outcomes(states, b, noise, length)
            value, disc = hit.astype(float), hit.astype(float)
            go = ~hit & ~failed
            if go.any() and steps > 1:
                if level + 1 < len(self.lookahead_noise):
                    q2, d2 = self._q(ends[go], steps - 1, remaining - length, level + 1)
                    pick = _choose(q2, d2)
                    rows = np.arange(len(pick))
                    value[go], disc[go] = q2[rows, pick], DISCOUNT * d2[rows, pick]
                else:
                    node = self.nearest(ends[go], NEIGHBOURS).reshape(int(go.sum()), -1)
                    k = min(steps - 1, self.horizon)
                    value[go] = self.values[k][node].mean(axis=1)
                    disc[go] = DISCOUNT * self.discounted[k][node].mean(axis=1)
            q[:, column], d[:, column] = value.mean(axis=1), disc.mean(axis=1)
        return q, d

    def action(self, state, bevel, travelled=0.0):
        """``(bevel to use next, its success probability)``: the most probable; within
        :data:`TIE` of each other the sooner success; no flip if that is still a tie."""
        q, d = self._q_both(state, travelled)
        order = (0, 1) if bevel == 1 else (1, 0)        # the current bevel first
        pick = order[_choose(q[list(order)][None], d[list(order)][None])[0]]
        best = 1 if pick == 0 else -1
        return best, float(q[pick])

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


def _choose(q, d):
    """Column (0 or 1) per row of the better action: higher probability, and within TIE the
    higher discounted value (the sooner success); column 0 when both tie."""
    close = np.abs(q[:, 0] - q[:, 1]) <= TIE
    by_probability = np.where(q[:, 1] > q[:, 0], 1, 0)
    by_discount = np.where(d[:, 1] > d[:, 0] + 1e-12, 1, 0)
    return np.where(close, by_discount, by_probability)
