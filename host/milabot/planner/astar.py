"""A* over robot poses: a binary heap (heapq) and a Manhattan heuristic.

A state is a pose (foot A, foot B); a move swings one foot about the other (which stays
gripped) with one of the move kinds of milabot.v1.MoveKind and the rules of docs/steps.md:
steps move the swing foot 1 or 2 voxels along the heading on one level, climbs change its level
by 1..max_climb and move it at most 2 along the heading, turns pivot it a quarter turn about the
anchored foot on its level, turn-and-climbs do both. Every move must end in a valid stance
(poses.World.valid_stance). The cost of a move is its duration in the time model.

There is no fixed state cap: the search stops only when the open set is empty, or when it has
expanded `bound` states (default: every pose of the world could be expanded several times),
which is reported (SearchResult.bound_hit) and never silently treated as "unreachable".
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from .poses import DIRS, Pose, Vec, World, axis_of
from .timing import move_cost_s

FOOT_A, FOOT_B = 0, 1
# The heuristic is weighted (weighted A*) once a search gets long: 2.0 times the Manhattan
# estimate (and 1.6 x 2.0 the field's) cut the 32-cube x4's states 454k -> 330k for the same
# makespan (-0.3 %) against 1.5 and 1.25 (bench/bench_plan.py measures them).
HEURISTIC_WEIGHT = 2.0
# Past this many expansions on the Manhattan heuristic a search computes the hop distance field
# (HopField) and goes on with it: cheap searches never pay for the field.
FIELD_AFTER = 100
# The field bound is weighted by this much (bounded-suboptimal A*: a path found is at most this
# factor above the cheapest; the relaxation undercounts real costs by about a third, measured,
# so 1.6 still rarely overestimates).
FIELD_WEIGHT = 1.6
# The field's window: the box of the start feet, seeds and goal feet, this many vertices wider.
FIELD_MARGIN = 12
# A search with foot goals that has expanded this many states checks, once, whether foot B can
# reach a goal vertex at all (MoveSet.components, the stance graph): when not, it stops rather
# than exhausting every pose (Arche's far leg: 166k expansions a block).
PROVE_AFTER = 20_000


@dataclass(slots=True)
class Move:
    swing: int  # FOOT_A or FOOT_B
    kind: str  # MoveKind name
    target: Vec
    cost_s: float


@dataclass
class SearchResult:
    path: list[tuple[Move, Pose]] | None  # moves and the pose after each
    expanded: int
    bound_hit: bool = False
    cost_s: float = 0.0
    seed: Pose | None = None  # which start the path leaves from (see `seeds`)
    heuristic: str = "manhattan"  # "manhattan", or "field" when the hop field took over
    proved: bool = False  # no path: foot B cannot reach any goal vertex (MoveSet.components)


def _rot(d: tuple[int, int], sign: int) -> tuple[int, int]:
    return (-d[1], d[0]) if sign > 0 else (d[1], -d[0])


class MoveSet:
    """Successor poses on a World, with per-kind costs from the time model."""

    def __init__(self, world: World):
        self.world = world
        m = world.model
        self.cost = {
            k: move_cost_s(m, k)
            for k in (
                "MOVE_STEP_FULL",
                "MOVE_STEP_HALF",
                "MOVE_TURN_LEFT",
                "MOVE_TURN_RIGHT",
                "MOVE_CLIMB_UP",
                "MOVE_CLIMB_DOWN",
                "MOVE_TURN_CLIMB_UP",
                "MOVE_TURN_CLIMB_DOWN",
            )
        }
        self.max_climb = m.max_climb
        self.allowed = m.stances.allowed
        self.spacings = sorted({d for d, _ in self.allowed})
        self._tpl: dict = {}
        self._flat: dict = {}
        self._cache: dict = {}
        # (dx, dy) from anchor to swing foot -> (heading, spacing), for feet on one lattice axis
        reach = max(self.spacings) + 2 * self.max_climb + 8
        self._axes = {}
        for dx in range(-reach, reach + 1):
            for dy in range(-reach, reach + 1):
                self._axes[(dx, dy)] = axis_of((0, 0, 0), (dx, dy, 0))

    def _ok(self, a: Vec, t: Vec, spacing: int) -> bool:
        if (spacing, abs(t[2] - a[2])) not in self.allowed:
            return False
        w = self.world
        return w.can_stand(t) and w.body_clear(a, t)

    def _candidates(self, h: int, d: int, rz: int):
        """Every move of a swing foot at spacing d and level rz (relative to the anchor) along
        heading h that the robot model allows, as offsets from the anchor (static part)."""
        hx, hy = DIRS[h]
        rows = []  # (dx, dy, dz, kind, new heading, spacing)
        sx, sy = d * hx, d * hy
        for k in (-2, -1, 1, 2):
            nd = d + k
            if nd >= 1:
                rows.append(
                    (
                        sx + k * hx,
                        sy + k * hy,
                        rz,
                        "MOVE_STEP_FULL" if abs(k) == 2 else "MOVE_STEP_HALF",
                        h,
                        nd,
                    )
                )
        for k in (-2, -1, 0, 1, 2):
            nd = d + k
            if nd < 1:
                continue
            for dz in range(1, self.max_climb + 1):
                rows.append((sx + k * hx, sy + k * hy, rz + dz, "MOVE_CLIMB_UP", h, nd))
                rows.append((sx + k * hx, sy + k * hy, rz - dz, "MOVE_CLIMB_DOWN", h, nd))
        for sgn, kind in ((1, "MOVE_TURN_LEFT"), (-1, "MOVE_TURN_RIGHT")):
            rx, ry = _rot((hx, hy), sgn)
            nh = DIRS.index((rx, ry))
            rows.append((rx * d, ry * d, rz, kind, nh, d))
            for nd in self.spacings:
                for dz in range(1, self.max_climb + 1):
                    rows.append((rx * nd, ry * nd, rz + dz, "MOVE_TURN_CLIMB_UP", nh, nd))
                    rows.append((rx * nd, ry * nd, rz - dz, "MOVE_TURN_CLIMB_DOWN", nh, nd))
        rows = [r for r in rows if (r[5], abs(r[2])) in self.allowed]
        off = np.array([r[:3] for r in rows], dtype=np.int64).reshape(-1, 3)
        kinds = [r[3] for r in rows]
        cost = np.array([self.cost[k] for k in kinds])
        nh = np.array([r[4] for r in rows], dtype=np.int64)
        sp = np.array([r[5] for r in rows], dtype=np.int64)
        return off, kinds, cost, nh, sp

    def components(self) -> np.ndarray:
        """Connected-component label of every vertex of the world's stand grid (flat, -1 where no
        foot can stand) in the stance graph: two vertices are joined when they can be the two feet
        of a stance the robot model allows (body clearance ignored). Every pose along any path
        has its feet joined, and each move keeps one foot, so feet with different labels are
        never joined by any path (a sound relaxation). Cached until the world changes."""
        w = self.world
        got = getattr(self, "_comp", None)
        if got is not None and got[0] == w.version:
            return got[1]
        st = w.stand
        sx, sy, sz = st.shape
        nodes = np.argwhere(st)
        n = len(nodes)
        offs = np.array(
            sorted({(hx * d, hy * d, s * dz) for hx, hy in DIRS for d, dz in self.allowed for s in (1, -1)}),
            dtype=np.int64,
        ).reshape(-1, 3)
        pad = np.abs(offs).max(axis=0)
        padded = np.full((sx + 2 * pad[0], sy + 2 * pad[1], sz + 2 * pad[2]), -1, dtype=np.int64)
        padded[pad[0] + nodes[:, 0], pad[1] + nodes[:, 1], pad[2] + nodes[:, 2]] = np.arange(n)
        psy, psz = padded.shape[1], padded.shape[2]
        flat_nodes = ((nodes[:, 0] + pad[0]) * psy + nodes[:, 1] + pad[1]) * psz + nodes[:, 2] + pad[2]
        flat_offs = (offs[:, 0] * psy + offs[:, 1]) * psz + offs[:, 2]
        labels = np.full(sx * sy * sz, -1, dtype=np.int64)
        if n:
            dst = padded.ravel()[flat_nodes[:, None] + flat_offs[None, :]]
            src, k = np.nonzero(dst >= 0)
            graph = csr_matrix((np.ones(len(src)), (src, dst[src, k])), shape=(n, n))
            _, lab = connected_components(graph, directed=False)
            labels[(nodes[:, 0] * sy + nodes[:, 1]) * sz + nodes[:, 2]] = lab
        self._comp = (w.version, labels)
        return labels

    def reachable_vertex(self, frm: list[Vec], goals: set[Vec]) -> bool:
        """Whether a foot on any of `frm` could ever swing onto any of `goals` (see components)."""
        labels = self.components()
        _, sy, sz = self.world.stand.shape
        have = {int(labels[(x * sy + y) * sz + z]) for x, y, z in frm}
        have.discard(-1)
        w = self.world
        return any(w.can_stand(g) and int(labels[(g[0] * sy + g[1]) * sz + g[2]]) in have for g in goals)

    def hop_offsets(self) -> tuple[np.ndarray, np.ndarray]:
        """Every displacement one move gives its swing foot (either sign), as an (n, 3) array, and
        the cheapest move that gives each (either way round: the field's graph is undirected)."""
        got = getattr(self, "_hops", None)
        if got is None:
            best: dict[tuple[int, int, int], float] = {}
            for h in range(4):
                hx, hy = DIRS[h]
                for d, dz in self.allowed:
                    for rz in {dz, -dz}:
                        for r in self._rows((h, d, rz)):
                            for sgn in (1, -1):
                                o = (sgn * (r[0] - d * hx), sgn * (r[1] - d * hy), sgn * (r[2] - rz))
                                best[o] = min(best.get(o, math.inf), r[4])
            keys = sorted(best)
            got = self._hops = (
                np.array(keys, dtype=np.int64).reshape(-1, 3),
                np.array([best[k] for k in keys], dtype=float),
            )
        return got

    def successors(self, pose: Pose):
        """Successor moves of `pose` as (Move, next pose), cached until the world changes near it."""
        return [(Move(sw, kind, nxt[sw], cost), nxt) for cost, nxt, sw, kind in self.raw_successors(pose)]

    def raw_successors(self, pose: Pose):
        """Successors of `pose` as plain tuples (cost, next pose, swing foot, kind) for the A*
        inner loop (no Move object per edge: `search` builds Moves only along the path found),
        cached until the world changes near it."""
        got = self._cache.get(pose)
        if got is not None:
            a, b = pose
            ax, bx = a[0], b[0]
            ay, by = a[1], b[1]
            x0, x1 = (ax, bx) if ax < bx else (bx, ax)
            y0, y1 = (ay, by) if ay < by else (by, ay)
            if got[0] >= self.world.stamp(x0 - 6, x1 + 6, y0 - 6, y1 + 6):
                return got[1]
        out = self._successors(pose)
        if len(self._cache) > 400_000:
            self._cache.clear()
        self._cache[pose] = (self.world.version, out)
        return out

    def _rows(self, key):
        """The candidate rows of one (heading, spacing, level) as plain tuples for the inner loop:
        (dx, dy, dz, kind, cost, along x, spacing)."""
        rows = self._tpl.get(key)
        if rows is None:
            off, kinds, cost, nh, sp = self._candidates(*key)
            rows = [
                (
                    int(off[i, 0]),
                    int(off[i, 1]),
                    int(off[i, 2]),
                    kinds[i],
                    float(cost[i]),
                    DIRS[int(nh[i])][0] != 0,
                    int(sp[i]),
                )
                for i in range(len(off))
            ]
            self._tpl[key] = rows
        return rows

    def _flat_rows(self, key):
        """The rows of `key` with their flat offsets into the world's buffers, relative to the
        anchor (for the inner loop away from the world's border): (stand offset, dz, kind, cost,
        spacing, along x, first body offset, second body offset, dx, dy)."""
        rows = self._flat.get(key)
        if rows is None:
            w = self.world
            sy, sz = w.stand.shape[1], w.stand.shape[2]
            bx1 = w.bx.shape[1]
            rows = []
            for dx, dy, dz, kind, cost, alongx, sp in self._rows(key):
                up = dz if dz > 0 else 0
                if alongx:
                    fo = 2 if dx > 0 else dx + 2
                    b1 = fo * bx1 * sz + up
                    b2 = b1 + bx1 * sz
                else:
                    fo = 2 if dy > 0 else dy + 2
                    b1 = fo * sz + up
                    b2 = b1 + sz
                rows.append(((dx * sy + dy) * sz + dz, dz, kind, cost, sp, alongx, b1, b2, dx, dy))
            self._flat[key] = rows
        return rows

    def _successors(self, pose: Pose):
        """Every move of either foot about the other that ends in a valid stance: the foot lands
        on a stand-able vertex and, for spacings above 2, the body columns between are free."""
        w = self.world
        sx, sy, sz = w.stand.shape
        a, b = pose
        if not (8 <= a[0] < sx - 8 and 8 <= b[0] < sx - 8 and 8 <= a[1] < sy - 8 and 8 <= b[1] < sy - 8):
            return self._successors_border(pose)
        stand = w.stand_buf
        bx, by = w.bx_buf, w.by_buf
        bx1, by1 = w.bx.shape[1], w.by.shape[1]
        out = []
        append = out.append
        axes = self._axes
        flat = self._flat
        for swing in (FOOT_A, FOOT_B):
            s = pose[swing]
            anchor = pose[1 - swing]
            ax, ay, az = anchor
            d = (s[0] - ax, s[1] - ay)
            found = axes[d] if d in axes else axis_of(anchor, s)
            if found is None:
                continue
            key = (found[0], found[1], s[2] - az)
            rows = flat.get(key)
            if rows is None:
                rows = self._flat_rows(key)
            base = (ax * sy + ay) * sz + az
            bxb = (ax * bx1 + ay) * sz + az
            byb = (ax * by1 + ay) * sz + az
            for foff, dz, kind, cost, sp, alongx, b1, b2, dx, dy in rows:
                tz = az + dz
                if tz < 0 or tz >= sz or not stand[base + foff]:
                    continue
                if sp > 2:
                    if alongx:
                        if not bx[bxb + b1] or (sp >= 4 and not bx[bxb + b2]):
                            continue
                    elif not by[byb + b1] or (sp >= 4 and not by[byb + b2]):
                        continue
                tgt = (ax + dx, ay + dy, tz)
                append((cost, (tgt, anchor) if swing == FOOT_A else (anchor, tgt), swing, kind))
        return out

    def _successors_border(self, pose: Pose):
        """_successors with every bound checked (a pose near the world's border)."""
        w = self.world
        sx, sy, sz = w.stand.shape
        stand = w.stand_buf
        bx, by = w.bx_buf, w.by_buf
        bx0, bx1 = w.bx.shape[0], w.bx.shape[1]
        by1 = w.by.shape[1]
        out = []
        for swing in (FOOT_A, FOOT_B):
            s = pose[swing]
            a = pose[1 - swing]
            found = axis_of(a, s)
            if found is None:
                continue
            ax, ay, az = a
            other = pose[1 - swing]
            for dx, dy, dz, kind, cost, alongx, sp in self._rows((found[0], found[1], s[2] - az)):
                tx, ty, tz = ax + dx, ay + dy, az + dz
                if not (0 <= tx < sx and 0 <= ty < sy and 0 <= tz < sz):
                    continue
                if not stand[(tx * sy + ty) * sz + tz]:
                    continue
                if sp > 2:
                    top = tz if tz > az else az
                    if alongx:
                        first = (ax + 1 if tx > ax else tx + 1) + 1
                        second = first + 1 if first + 1 < bx0 else bx0 - 1
                        if not bx[(first * bx1 + ay) * sz + top]:
                            continue
                        if sp >= 4 and not bx[(second * bx1 + ay) * sz + top]:
                            continue
                    else:
                        first = (ay + 1 if ty > ay else ty + 1) + 1
                        second = first + 1 if first + 1 < by1 else by1 - 1
                        if not by[(ax * by1 + first) * sz + top]:
                            continue
                        if sp >= 4 and not by[(ax * by1 + second) * sz + top]:
                            continue
                tgt = (tx, ty, tz)
                new = (tgt, other) if swing == FOOT_A else (other, tgt)
                out.append((cost, new, swing, kind))
        return out

    def _mk(self, pose: Pose, swing: int, kind: str, t: Vec):
        new = (t, pose[1]) if swing == FOOT_A else (pose[0], t)
        return Move(swing, kind, t, self.cost[kind]), new


class HopField:
    """Admissible lower bound, in seconds, on how far each foot is from the goal stance.

    Every move swings one foot by one of the MoveSet's displacements (`hop_offsets`) onto a
    stand-able vertex, at the cost of the cheapest move giving that displacement. Dijkstra over
    the stand-able vertices of the world as it is (within a window), backwards from the goal's
    foot-B vertices, gives the least time foot B's swings need (hB); likewise foot A to the
    vertices a goal stance can have its foot A on (hA). Each move swings one foot, so a path
    costs at least hA(a) + hB(b). A path that leaves the window needs at least the swings to its
    edge plus those from the edge to a goal (at the cheapest move each), so each field is capped
    by that bound and stays admissible (the window never lies)."""

    def __init__(self, moves: MoveSet, feet: list[Vec], goal_a: set[Vec] | None, goal_b: set[Vec]):
        w = moves.world
        nx, ny, nz = w.shape
        xs = [f[0] for f in feet] + [g[0] for g in goal_b]
        ys = [f[1] for f in feet] + [g[1] for g in goal_b]
        self.x0, self.x1 = max(min(xs) - FIELD_MARGIN, 0), min(max(xs) + FIELD_MARGIN + 1, nx + 1)
        self.y0, self.y1 = max(min(ys) - FIELD_MARGIN, 0), min(max(ys) + FIELD_MARGIN + 1, ny + 1)
        st = w.stand[self.x0 : self.x1, self.y0 : self.y1, :]
        self.shape = st.shape
        sx, sy, sz = st.shape
        nodes = np.argwhere(st)
        n = len(nodes)
        idx = np.full(st.shape, -1, dtype=np.int64)
        idx[nodes[:, 0], nodes[:, 1], nodes[:, 2]] = np.arange(n)
        offs, cost = moves.hop_offsets()
        # Edges by flat index into an index grid padded by the largest displacement (so no
        # bounds test per edge): padding cells hold -1, like vertices one cannot stand on.
        pad = np.abs(offs).max(axis=0)
        padded = np.full((sx + 2 * pad[0], sy + 2 * pad[1], sz + 2 * pad[2]), -1, dtype=np.int64)
        padded[pad[0] : pad[0] + sx, pad[1] : pad[1] + sy, pad[2] : pad[2] + sz] = idx
        psy, psz = padded.shape[1], padded.shape[2]
        flat_nodes = ((nodes[:, 0] + pad[0]) * psy + nodes[:, 1] + pad[1]) * psz + nodes[:, 2] + pad[2]
        flat_offs = (offs[:, 0] * psy + offs[:, 1]) * psz + offs[:, 2]
        dst = padded.ravel()[flat_nodes[:, None] + flat_offs[None, :]]
        src, k = np.nonzero(dst >= 0)
        graph = csr_matrix((cost[k], (src, dst[src, k])), shape=(n, n))
        cheb = int(np.abs(offs[:, :2]).max())
        self.tmin = float(cost.min())
        # swings from each vertex to the nearest window side that opens onto more world
        big = 10**6
        gx = np.arange(sx)[:, None]
        gy = np.arange(sy)[None, :]
        edge = np.full((sx, sy), big, dtype=np.int64)
        if self.x0 > 0:
            edge = np.minimum(edge, gx + 1)
        if self.x1 < nx + 1:
            edge = np.minimum(edge, sx - gx)
        if self.y0 > 0:
            edge = np.minimum(edge, gy + 1)
        if self.y1 < ny + 1:
            edge = np.minimum(edge, sy - gy)
        exit_hops = -(-edge // cheb)
        if goal_a is None:
            goal_a = set()
            for g in goal_b:
                for hx, hy in DIRS:
                    for d, dz in moves.allowed:
                        for z in {g[2] + dz, g[2] - dz}:
                            goal_a.add((g[0] + hx * d, g[1] + hy * d, z))
        self.ha = self._field(graph, idx, nodes, goal_a, exit_hops)
        self.hb = self._field(graph, idx, nodes, goal_b, exit_hops)

    def _field(self, graph, idx, nodes, goals: set[Vec], exit_hops) -> list[float]:
        sx, sy, sz = self.shape
        gi = []
        reach_out = math.inf  # swings from the window's open sides to the nearest goal
        for g in goals:
            x, y, z = g[0] - self.x0, g[1] - self.y0, g[2]
            if 0 <= x < sx and 0 <= y < sy and 0 <= z < sz:
                j = int(idx[x, y, z])
                if j >= 0:
                    gi.append(j)
                    reach_out = min(reach_out, float(exit_hops[x, y]))
            else:
                reach_out = 0.0
        out = np.full(self.shape, np.inf)
        if gi:
            dist = dijkstra(graph, directed=True, indices=gi, min_only=True)
            out[nodes[:, 0], nodes[:, 1], nodes[:, 2]] = dist
        cap = ((exit_hops.astype(float) + reach_out) * self.tmin)[:, :, None]
        out = np.minimum(out, cap)
        # vertices not stand-able never hold a foot; leave them at the cap (unused)
        return out.ravel().tolist()

    def cost_s(self, p: Pose) -> float | None:
        """Lower bound on the seconds from pose p to a goal, or None when a foot is outside the window."""
        (ax, ay, az), (bx, by, bz) = p
        ax, ay, bx, by = ax - self.x0, ay - self.y0, bx - self.x0, by - self.y0
        sx, sy, sz = self.shape
        if not (0 <= ax < sx and 0 <= ay < sy and 0 <= bx < sx and 0 <= by < sy):
            return None
        return self.ha[(ax * sy + ay) * sz + az] + self.hb[(bx * sy + by) * sz + bz]


def search(
    moves: MoveSet,
    start: Pose,
    is_goal: Callable[[Pose], bool],
    target: tuple[float, float, float],
    radius: float,
    bound: int | None = None,
    blocked: Callable[[Pose], bool] | None = None,
    weight: float = HEURISTIC_WEIGHT,
    seeds: list[tuple[Pose, float]] | None = None,
    escalate: tuple[int, float] | None = None,
    feet_goal: Callable[[], tuple[set[Vec] | None, set[Vec]]] | None = None,
    field_after: int = FIELD_AFTER,
    field_weight: float = FIELD_WEIGHT,
    prove_after: int = PROVE_AFTER,
) -> SearchResult:
    """Cheapest move sequence from `start` to a pose with is_goal(pose).

    Heuristic: the Manhattan distance from the nearer foot to `target`, less `radius` (the
    reach around the target within which a goal can lie), over the 2 voxels a full step gains,
    times the cheapest move. With `feet_goal` (returning the goal's foot-A vertices, None for
    "any stance partner of a foot-B goal", and its foot-B vertices), a search that has expanded
    `field_after` states builds a HopField and goes on with the larger of the two bounds
    (SearchResult.heuristic says which was used).
    """
    if bound is None:
        nx, ny, nz = moves.world.shape
        bound = max(200_000, 4 * (nx + 1) * (ny + 1) * 4)
    tmin = min(moves.cost.values())
    per_voxel = tmin / 2.0 * weight
    tx, ty, tz = target

    field: HopField | None = None
    field_weight = weight * field_weight

    def h(p: Pose) -> float:
        a, b = p
        da = abs(a[0] - tx) + abs(a[1] - ty) + abs(a[2] - tz)
        db = abs(b[0] - tx) + abs(b[1] - ty) + abs(b[2] - tz)
        best = (da if da < db else db) - radius
        hm = best * per_voxel if best > 0.0 else 0.0
        if field is not None:
            n = field.cost_s(p)
            if n is not None and n * field_weight > hm:
                return n * field_weight
        return hm

    if is_goal(start):
        return SearchResult([], 0, seed=start)
    counter = 0
    open_heap: list = [(h(start), 0.0, counter, start)]  # ties: deeper first
    g = {start: 0.0}
    # Extra starts (poses already known to be reachable at a cost: the last trip's way out), so
    # a search can leave from the best of them (multi-source A*).
    for pose, cost in seeds or ():
        if cost < g.get(pose, math.inf):
            g[pose] = cost
            counter += 1
            heapq.heappush(open_heap, (cost + h(pose), -cost, counter, pose))
    # parent[pose] = (previous pose, cost, swing foot, kind): Moves are built along the path only
    parent: dict[Pose, tuple[Pose, float, int, str]] = {}
    closed: set[Pose] = set()
    expanded = 0
    heappush, heappop = heapq.heappush, heapq.heappop
    succ = moves.raw_successors
    g_get = g.get
    inf = math.inf
    while open_heap:
        _, neg_g, _, pose = heappop(open_heap)
        gc = -neg_g
        if pose in closed:
            continue
        if is_goal(pose):
            path = []
            p = pose
            while p in parent:
                prev, mc, msw, mk = parent[p]
                path.append((Move(msw, mk, p[msw], mc), p))
                p = prev
            path.reverse()
            used = "field" if field else "manhattan"
            return SearchResult(path, expanded, cost_s=gc, seed=p, heuristic=used)
        closed.add(pose)
        expanded += 1
        if expanded >= bound:
            return SearchResult(None, expanded, bound_hit=True)
        rekey = False
        if feet_goal is not None and expanded == prove_after:
            # Can foot B reach a goal vertex at all? If not, no pose sequence can: stop here.
            feet_b = [start[1]] + [q[1] for q, _ in (seeds or ())]
            if not moves.reachable_vertex(feet_b, feet_goal()[1]):
                return SearchResult(None, expanded, heuristic="field" if field else "manhattan", proved=True)
        if feet_goal is not None and field is None and expanded >= field_after:
            # The hop field takes over (computed once, on the world as it is now).
            goal_a, goal_b = feet_goal()
            feet = [start[0], start[1]] + [f for q, _ in (seeds or ()) for f in q]
            field = HopField(moves, feet, goal_a, goal_b)
            rekey = True
        if escalate is not None and expanded == escalate[0]:
            # Past this many expansions the search goes on weighted (weighted A*): the open set
            # is re-keyed with the new weight and nothing expanded so far is thrown away.
            per_voxel = tmin / 2.0 * escalate[1]
            field_weight = max(escalate[1], field_weight)
            rekey = True
        if rekey:
            open_heap = [(-ng_ + h(p_), ng_, c_, p_) for _, ng_, c_, p_ in open_heap]
            heapq.heapify(open_heap)
        if field is None:
            hf = None
        else:
            hf = (field.ha, field.hb, field.x0, field.y0, field.shape[0], field.shape[1], field.shape[2])
        for mc, nxt, msw, mk in succ(pose):
            if nxt in closed:
                continue
            ng = gc + mc
            # a blocked pose never enters g, so testing it only for improving edges is the same
            if ng < g_get(nxt, inf) and (blocked is None or not blocked(nxt)):
                g[nxt] = ng
                parent[nxt] = (pose, mc, msw, mk)
                counter += 1
                # h(nxt), inlined (the same arithmetic in the same order: identical keys)
                a, b = nxt
                da = abs(a[0] - tx) + abs(a[1] - ty) + abs(a[2] - tz)
                db = abs(b[0] - tx) + abs(b[1] - ty) + abs(b[2] - tz)
                best = (da if da < db else db) - radius
                hv = best * per_voxel if best > 0.0 else 0.0
                if hf is not None:
                    ha, hb, fx0, fy0, fsx, fsy, fsz = hf
                    fax, fay, fbx, fby = a[0] - fx0, a[1] - fy0, b[0] - fx0, b[1] - fy0
                    if 0 <= fax < fsx and 0 <= fay < fsy and 0 <= fbx < fsx and 0 <= fby < fsy:
                        fa = ha[(fax * fsy + fay) * fsz + a[2]]
                        fw = (fa + hb[(fbx * fsy + fby) * fsz + b[2]]) * field_weight
                        if fw > hv:
                            hv = fw
                heappush(open_heap, (ng + hv, -ng, counter, nxt))
    return SearchResult(None, expanded, heuristic="field" if field else "manhattan")
