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

from .poses import DIRS, Pose, Vec, World, axis_of
from .timing import move_cost_s

FOOT_A, FOOT_B = 0, 1


@dataclass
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

    def _ok(self, a: Vec, t: Vec, spacing: int) -> bool:
        if (spacing, abs(t[2] - a[2])) not in self.allowed:
            return False
        w = self.world
        return w.can_stand(t) and w.body_clear(a, t)

    def successors(self, pose: Pose):
        for swing in (FOOT_A, FOOT_B):
            s = pose[swing]
            a = pose[1 - swing]
            found = axis_of(a, s)
            if found is None:
                continue
            h, d = found
            hx, hy = DIRS[h]
            # steps and climbs along the heading
            for k in (-2, -1, 1, 2):
                nd = d + k
                if nd < 1:
                    continue
                t = (s[0] + k * hx, s[1] + k * hy, s[2])
                if self._ok(a, t, nd):
                    yield self._mk(pose, swing, "MOVE_STEP_FULL" if abs(k) == 2 else "MOVE_STEP_HALF", t)
            for k in (-2, -1, 0, 1, 2):
                nd = d + k
                if nd < 1:
                    continue
                for dz in range(1, self.max_climb + 1):
                    for sgn, kind in ((1, "MOVE_CLIMB_UP"), (-1, "MOVE_CLIMB_DOWN")):
                        t = (s[0] + k * hx, s[1] + k * hy, s[2] + sgn * dz)
                        if t[2] >= 0 and self._ok(a, t, nd):
                            yield self._mk(pose, swing, kind, t)
            # turns and turn-and-climbs
            for sgn, kind, ckind in (
                (1, "MOVE_TURN_LEFT", "MOVE_TURN_CLIMB_"),
                (-1, "MOVE_TURN_RIGHT", "MOVE_TURN_CLIMB_"),
            ):
                rx, ry = _rot((hx, hy), sgn)
                t = (a[0] + rx * d, a[1] + ry * d, s[2])
                if self._ok(a, t, d):
                    yield self._mk(pose, swing, kind, t)
                for nd in self.spacings:
                    for dz in range(1, self.max_climb + 1):
                        for zs, suffix in ((1, "UP"), (-1, "DOWN")):
                            t = (a[0] + rx * nd, a[1] + ry * nd, s[2] + zs * dz)
                            if t[2] >= 0 and self._ok(a, t, nd):
                                yield self._mk(pose, swing, ckind + suffix, t)

    def _mk(self, pose: Pose, swing: int, kind: str, t: Vec):
        new = (t, pose[1]) if swing == FOOT_A else (pose[0], t)
        return Move(swing, kind, t, self.cost[kind]), new


def search(
    moves: MoveSet,
    start: Pose,
    is_goal: Callable[[Pose], bool],
    target: tuple[float, float, float],
    radius: float,
    bound: int | None = None,
    blocked: Callable[[Pose], bool] | None = None,
) -> SearchResult:
    """Cheapest move sequence from `start` to a pose with is_goal(pose).

    Heuristic: the Manhattan distance from the nearer foot to `target`, less `radius` (the
    reach around the target within which a goal can lie), over the 2 voxels a full step gains,
    times the cheapest move.
    """
    if bound is None:
        nx, ny, nz = moves.world.shape
        bound = max(200_000, 4 * (nx + 1) * (ny + 1) * 4)
    tmin = min(moves.cost.values())
    tx, ty, tz = target

    def h(p: Pose) -> float:
        best = math.inf
        for f in p:
            dist = abs(f[0] - tx) + abs(f[1] - ty) + abs(f[2] - tz) - radius
            best = min(best, dist)
        return max(0.0, best) / 2.0 * tmin

    if is_goal(start):
        return SearchResult([], 0)
    counter = 0
    open_heap: list = [(h(start), 0.0, counter, start)]
    g = {start: 0.0}
    parent: dict[Pose, tuple[Pose, Move]] = {}
    closed: set[Pose] = set()
    expanded = 0
    while open_heap:
        _, gc, _, pose = heapq.heappop(open_heap)
        if pose in closed:
            continue
        if is_goal(pose):
            path = []
            p = pose
            while p in parent:
                prev, mv = parent[p]
                path.append((mv, p))
                p = prev
            path.reverse()
            return SearchResult(path, expanded, cost_s=gc)
        closed.add(pose)
        expanded += 1
        if expanded >= bound:
            return SearchResult(None, expanded, bound_hit=True)
        for mv, nxt in moves.successors(pose):
            if nxt in closed or (blocked is not None and blocked(nxt)):
                continue
            ng = gc + mv.cost_s
            if ng < g.get(nxt, math.inf):
                g[nxt] = ng
                parent[nxt] = (pose, mv)
                counter += 1
                heapq.heappush(open_heap, (ng + h(nxt), ng, counter, nxt))
    return SearchResult(None, expanded)
