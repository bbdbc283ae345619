"""Several robots in one timeline: trips in time order, reservations, syncs, stairs on demand.

The scheduler always plans the next trip of the robot that is free earliest and whose next
blocks are ready (their supports are already scheduled), so planning times never go back and
every dependency points to the past. A trip is planned in space with A* on the world as it is
(every scheduled block is already an obstacle; feet may stand on it), then placed in time:

- reservations: each step of a trip reserves the columns its body covers over the step's time
  interval (and the levels it spans); a block reserves its cells from its placement on. A trip
  that would overlap another robot's body, stand on a block before it is placed, or drop a
  block where another robot is, is delayed (the robot waits at its feed) until it does not;
- syncs: each such cross-robot constraint (and every support on another robot's block) becomes
  a WaitSync token in both programs unless an earlier token already orders the two robots: the
  waiting robot's token is at the start of the trip, the other's at its first step boundary at
  or after the awaited time, where it never waits. Tokens are ordered by time in every program,
  so the waits cannot form a cycle (deadlock-free);
- robots never park on the structure between trips: each trip ends back at the robot's home
  pose beside its feed (a single robot may stay where its last trip ends).

When a placement or the way home cannot be found, the robot's stair is raised one step (blocks
it then places itself) and the trip is tried again; when the stair cannot help, the block is
reported infeasible with the reason, and so is everything resting on it.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from dataclasses import dataclass, field

import numpy as np

from ..structure import ROLE_STAIR, Block
from .astar import FOOT_A, HEURISTIC_WEIGHT, Move, MoveSet, search
from .carrying import deps, next_trip
from .poses import Pose, Vec, World, body_cells
from .robot_model import RobotModel
from .sequence import Analysis
from .stairs import Stair
from .timing import pick_cost_s

INF = math.inf
# The way home is first searched directly with this small bound (cheap near the feed); past it
# the robot goes back along its way out (a fallback, never a failure: not a reported bound).
DIRECT_HOME_BOUND = 150
# Plain A* for this many expansions, then weighted (HEURISTIC_WEIGHT). 300 against 1500: same
# makespans on the 16- and 32-cube x4 (10581.7 s, 122364.7 s), 23 % / 13 % fewer states.
EXACT_BOUND = 300
# Path reuse between trips: a trip's first search leaves from the last LOCAL_SEEDS poses of the
# last trip's way out, bounded by LOCAL_BOUND expansions, before any search from home.
LOCAL_SEEDS = 12
LOCAL_BOUND = 1000
LOCAL_WHOLE_ONLY = False
# The direct search home is tried only from a foot this close (Manhattan voxels) to home's foot
# B: from farther up, the way back along the trail is the one it finds anyway.
DIRECT_HOME_NEAR = 20
REVERSE = {
    "MOVE_STEP_FULL": "MOVE_STEP_FULL",
    "MOVE_STEP_HALF": "MOVE_STEP_HALF",
    "MOVE_TURN_LEFT": "MOVE_TURN_RIGHT",
    "MOVE_TURN_RIGHT": "MOVE_TURN_LEFT",
    "MOVE_CLIMB_UP": "MOVE_CLIMB_DOWN",
    "MOVE_CLIMB_DOWN": "MOVE_CLIMB_UP",
    "MOVE_TURN_CLIMB_UP": "MOVE_TURN_CLIMB_DOWN",
    "MOVE_TURN_CLIMB_DOWN": "MOVE_TURN_CLIMB_UP",
}


@dataclass
class Action:
    kind: str  # release grip move pick place stomp wait home
    t0: float
    t1: float
    pose: Pose  # after the action
    foot: int = 0  # FOOT_A / FOOT_B (0 / 1)
    move: str = ""
    target: Vec | None = None
    carrier: int = 0
    block: int = 0
    token: int = 0
    parties: int = 2
    stable: bool = False  # both feet gripped before this action (a sync point)


@dataclass
class RobotRun:
    id: str
    index: int
    feed: Vec  # world feed cell (x, y, 0)
    home: Pose
    stair: Stair | None
    queue: list[int]
    pose: Pose = None  # type: ignore[assignment]
    t: float = 0.0
    timeline: list[Action] = field(default_factory=list)
    trips: int = 0
    last_out: list = field(default_factory=list)  # (pose, move) from home to the last trip's first placement
    next_out: list = field(default_factory=list)
    placed: int = 0
    stair_placed: int = 0

    def __post_init__(self):
        self.pose = self.home


@dataclass
class TripFailure:
    block: int
    reason: str
    bound_hit: bool = False


class Scheduler:
    def __init__(self, world: World, model: RobotModel, analysis: Analysis, carry: int, next_block_id: int):
        self.world = world
        self.model = model
        self.a = analysis
        self.carry = carry
        self.moves = MoveSet(world)
        self.robots: list[RobotRun] = []
        self.place_end: dict[int, float] = {}
        self.placed_by: dict[int, int] = {}
        self.cell_block = np.full(world.shape, -1, dtype=np.int64)
        self.infeasible: dict[int, str] = {}
        self.expanded = 0
        self.bound_hit = ""
        self.next_block_id = next_block_id
        self.stair_blocks: list[Block] = []
        self.next_token = 1
        # reservations: column (x, y) -> list of (t0, t1, z0, z1, robot)
        self.columns: dict[tuple[int, int], list[tuple[float, float, int, int, int]]] = {}
        self.last_sync: dict[tuple[int, int], float] = {}  # (waiter, other) -> other's time
        self.home_cols: list[set[tuple[int, int]]] = []
        self._blocked_cache: dict = {}
        self.events = 0
        # "field": searches that get expensive switch to the hop distance field (astar.HopField);
        # "manhattan": the Manhattan heuristic alone
        self.heuristic = "field"
        self.searches = {"manhattan": 0, "field": 0}
        self.reused = 0  # trips whose way out reused the last trip's
        self._cols_cache: dict = {}
        self._iv_cache = None
        self._cf_cache = None

    # --- setup -----------------------------------------------------------------------------
    def add_robot(self, run: RobotRun) -> None:
        run.index = len(self.robots)
        self.robots.append(run)
        cols = {(c[0], c[1]) for c in body_cells(run.home[0], run.home[1], self.model.foot_clearance)}
        self.home_cols.append(cols)
        self._blocked_cache.clear()

    # --- helpers ---------------------------------------------------------------------------
    def scheduled(self, bid: int) -> bool:
        return bid in self.place_end

    def _blocked_for(self, r: int):
        """blocked(pose) for robot r: its body would touch another robot's home (cached: homes
        are fixed once the robots are added)."""
        got = self._blocked_cache.get(r, False)
        if got is False:
            got = self._blocked_cache[r] = self._make_blocked(r)
        return got

    def _make_blocked(self, r: int):
        others = set()
        for i, cols in enumerate(self.home_cols):
            if i != r:
                others |= cols
        if not others:
            return None

        # A body's columns always form one rectangle: from (min foot - 1) to (max foot) on each
        # axis (the two 2x2 patches and the columns between). A summed-area table of the other
        # robots' home columns answers "does it touch one" in O(1).
        nx, ny, _ = self.world.shape
        mask = np.zeros((nx + 2, ny + 2), dtype=np.int64)
        for x, y in others:
            if -1 <= x <= nx and -1 <= y <= ny:
                mask[x + 1, y + 1] = 1
        sat = np.zeros((nx + 3, ny + 3), dtype=np.int64)
        sat[1:, 1:] = mask.cumsum(axis=0).cumsum(axis=1)
        table = sat.tolist()

        def blocked(p: Pose) -> bool:
            a, b = p
            x0 = (a[0] if a[0] < b[0] else b[0]) - 1
            x1 = a[0] if a[0] > b[0] else b[0]
            y0 = (a[1] if a[1] < b[1] else b[1]) - 1
            y1 = a[1] if a[1] > b[1] else b[1]
            # padded indices: cell c at c + 1; sat[i][j] = sum of mask[:i, :j]
            r0, r1 = x0 + 1, x1 + 2
            c0, c1 = y0 + 1, y1 + 2
            return table[r1][c1] - table[r0][c1] - table[r1][c0] + table[r0][c0] > 0

        return blocked

    def _goal_for_block(self, bid: int):
        """is_goal for placing `bid`: foot B anchored within reach of its top, no foot or body in it."""
        b = self.a.blocks[bid]
        cells = self.a.cells[bid]
        cellset = {tuple(int(v) for v in c) for c in cells}
        ex, ey, ez = b.extent
        cx, cy = b.origin[0] + ex / 2.0, b.origin[1] + ey / 2.0
        top = b.origin[2] + ez
        m = self.model
        clr = m.foot_clearance
        cache: dict[Vec, bool] = {}

        def b_ok(v: Vec) -> bool:
            got = cache.get(v)
            if got is None:
                got = m.drop_in_reach(cx - v[0], cy - v[1], top - v[2]) and not any(
                    c in cellset for c in body_cells(v, v, clr)
                )
                cache[v] = got
            return got

        def is_goal(p: Pose) -> bool:
            if not b_ok(p[1]):
                return False
            return not any(c in cellset for c in body_cells(p[0], p[1], clr))

        radius = m.reach_max * 1.5

        def feet_goal():
            # foot-B goal vertices: stand-able, within reach of the block's top, not in it
            w = self.world
            rr = int(math.ceil(m.reach_max)) + 1
            goal_b = set()
            for x in range(int(cx) - rr, int(cx) + rr + 2):
                for y in range(int(cy) - rr, int(cy) + rr + 2):
                    for z in range(max(top - rr, 0), top + rr + 1):
                        v = (x, y, z)
                        if w.can_stand(v) and b_ok(v):
                            goal_b.add(v)
            return None, goal_b

        self._feet_goal = feet_goal
        return is_goal, (cx, cy, float(top)), radius

    def _group_goal(self, members: list[int]):
        """is_goal for a together-group: one stance from which every member can be placed (each
        within reach of foot B, no foot or body in any of them); feet goals intersected."""
        goals, feet = [], []
        for bid in members:
            goals.append(self._goal_for_block(bid))
            feet.append(self._feet_goal)
        tests = [gl[0] for gl in goals]

        def is_goal(p: Pose) -> bool:
            return all(test(p) for test in tests)

        def feet_goal():
            sets = [f()[1] for f in feet]
            return None, set.intersection(*sets)

        self._feet_goal = feet_goal
        xs = [gl[1] for gl in goals]
        target = tuple(sum(v[i] for v in xs) / len(xs) for i in range(3))
        spread = max(sum(abs(v[i] - target[i]) for i in range(3)) for v in xs)
        return is_goal, target, goals[0][2] + spread

    def _search(self, r: RobotRun, start: Pose, is_goal, target, radius, seeds=None, feet_goal=None):
        blocked = self._blocked_for(r.index)
        # Plain A* (optimal) while it is cheap; past EXACT_BOUND expansions the same search goes
        # on as weighted A* (HEURISTIC_WEIGHT), keeping what it has expanded.
        res = search(
            self.moves,
            start,
            is_goal,
            target,
            radius,
            blocked=blocked,
            seeds=seeds,
            weight=1.0,
            escalate=(EXACT_BOUND, HEURISTIC_WEIGHT),
            feet_goal=feet_goal if self.heuristic == "field" else None,
        )
        self.expanded += res.expanded
        self.searches[res.heuristic] += 1
        return res

    # --- one trip --------------------------------------------------------------------------
    def plan_trip(self, r: RobotRun, blocks: list[int], go_home: bool):
        """Actions (times from 0) for one trip, or a TripFailure; the world is left with the trip's
        blocks in place on success and untouched on failure."""
        m = self.model
        acts: list[Action] = []
        t = 0.0
        pose = r.pose
        placed: list[int] = []

        def add(kind, dur, new_pose, stable=False, **kw):
            nonlocal t, pose
            acts.append(Action(kind, t, t + dur, new_pose, stable=stable, **kw))
            t += dur
            pose = new_pose

        trail: list[tuple[Pose, Move | None]] = [(pose, None)]
        out_trail: list = []

        def walk(path: list[tuple[Move, Pose]]):
            for mv, nxt in path:
                trail.append((nxt, mv))
                add("release", m.duration_s("release"), pose, stable=True, foot=mv.swing)
                key = {
                    "MOVE_TURN_LEFT": "turn",
                    "MOVE_TURN_RIGHT": "turn",
                }.get(mv.kind, mv.kind.removeprefix("MOVE_").lower())
                add("move", m.duration_s(key), nxt, foot=mv.swing, move=mv.kind, target=mv.target)
                add("grip", m.duration_s("grip"), nxt, foot=mv.swing)

        def place(k: int, bid: int):
            nonlocal out_trail
            add("release", m.duration_s("release"), pose, stable=True, foot=FOOT_A)
            add("place", m.duration_s("place"), pose, carrier=k, block=bid)
            add("stomp", m.duration_s("stomp"), pose, foot=FOOT_A)
            add("grip", m.duration_s("grip"), pose, foot=FOOT_A)
            self.world.solidify(self.a.cells[bid])
            placed.append(bid)
            if k == 1:
                out_trail = list(trail)

        def fail(bid: int, reason: str, bound: bool = False):
            for p in placed:
                self.world.remove(self.a.cells[p])
            return TripFailure(bid, reason, bound)

        # pick every block at the feed (leg A swings to the feed, foot B holds)
        add("release", m.duration_s("release"), pose, stable=True, foot=FOOT_A)
        for k, bid in enumerate(blocks, start=1):
            add("pick", m.duration_s("pick"), pose, carrier=k, block=bid)
        add("grip", m.duration_s("grip"), pose, foot=FOOT_A)
        group_done: set[int] = set()
        for k, bid in enumerate(blocks, start=1):
            g = self.a.groups.get(bid)
            if g is not None and g in group_done:
                # a together-group goes in from one stance: no move between its placements
                is_goal, _t, _r = self._goal_for_block(bid)
                if not is_goal(pose):
                    return fail(bid, "together-group cannot be placed from one stance (no move between)")
                place(k, bid)
                continue
            if g is not None:
                group_done.add(g)
                is_goal, target, radius = self._group_goal([m for m in blocks if self.a.groups.get(m) == g])
            else:
                is_goal, target, radius = self._goal_for_block(bid)
            seeds, seed_at = None, {}
            if k == 1 and r.last_out:
                # the last trip's way out, as far as it is still valid, as extra starts
                cost, seeds = 0.0, []
                for i in range(1, len(r.last_out)):
                    p, mv = r.last_out[i]
                    if not self.world.valid_stance(p[0], p[1]):
                        break
                    cost += mv.cost_s
                    seeds.append((p, cost))
                    seed_at[p] = i
            res = None
            whole = seeds is not None and len(seeds) == len(r.last_out) - 1
            if seeds and len(seeds) > LOCAL_SEEDS and (whole or not LOCAL_WHOLE_ONLY):
                # Path reuse: the way out changes little between trips, so first search only
                # from the last few poses of the last way out (still valid: checked above); the
                # full search from home (with every seed) runs when that finds nothing cheaply.
                local = seeds[-LOCAL_SEEDS:]
                base = local[0][1]
                res = search(
                    self.moves,
                    local[0][0],
                    is_goal,
                    target,
                    radius,
                    bound=LOCAL_BOUND,
                    blocked=self._blocked_for(r.index),
                    weight=1.0,
                    seeds=[(p, c - base) for p, c in local[1:]],
                    feet_goal=self._feet_goal if self.heuristic == "field" else None,
                )
                self.expanded += res.expanded
                self.searches[res.heuristic] += 1
                if res.path is None:
                    res = None
                else:
                    self.reused += 1
            if res is None:
                res = self._search(r, pose, is_goal, target, radius, seeds, self._feet_goal)
            if res.path is not None and res.seed in seed_at:
                j = seed_at[res.seed]
                res.path = [(mv, p) for p, mv in r.last_out[1 : j + 1]] + res.path
            if res.path is None:
                why = "no stance within reach of it" if not res.bound_hit else "search bound hit"
                if res.proved:
                    why = "no stance within reach of it that foot B can get to on what is built"
                return fail(bid, f"unreachable: {why} ({res.expanded} states expanded)", res.bound_hit)
            walk(res.path)
            place(k, bid)
        if go_home and pose != r.home:
            # Back along the way out: A* to the nearest pose of this trip's trail that is still a
            # valid stance (with every pose before it), then the trail reversed.
            valid = 0
            for i in range(1, len(trail)):
                p = trail[i][0]
                if not self.world.valid_stance(p[0], p[1]):
                    break
                valid = i
            goals = {trail[i][0]: i for i in range(valid + 1)}

            def on_trail(p: Pose) -> bool:
                return p in goals

            home = r.home
            near = min(sum(abs(f[i] - home[1][i]) for i in range(3)) for f in pose) <= DIRECT_HOME_NEAR
            res = (
                None
                if not near
                else search(
                    self.moves,
                    pose,
                    lambda p: p == home,
                    tuple(float(v) for v in home[1]),
                    0.0,
                    bound=DIRECT_HOME_BOUND,
                    blocked=self._blocked_for(r.index),
                    feet_goal=(lambda: ({home[0]}, {home[1]})) if self.heuristic == "field" else None,
                )
            )
            if res is not None:
                self.expanded += res.expanded
                self.searches[res.heuristic] += 1
            if res is None or res.path is None:
                aim = trail[valid][0][1]
                trail_feet = ({p[0] for p in goals}, {p[1] for p in goals})
                res = self._search(
                    r, pose, on_trail, tuple(float(v) for v in aim), 0.0, feet_goal=lambda: trail_feet
                )
            elif res.path:
                goals = {}
            if res.path is not None and goals:
                j = goals[res.path[-1][1] if res.path else pose]
                back = list(res.path)
                for i in range(j, 0, -1):
                    mv = trail[i][1]
                    prev = trail[i - 1][0]
                    kind = REVERSE[mv.kind]
                    back.append((Move(mv.swing, kind, prev[mv.swing], self.moves.cost[kind]), prev))
                res.path = back
            if res.path is None:
                why = "search bound hit" if res.bound_hit else "no way back down"
                return fail(
                    blocks[-1], f"robot cannot return to its feed after placing it: {why}", res.bound_hit
                )
            walk(res.path)
        r.next_out = out_trail
        return acts

    # --- time placement --------------------------------------------------------------------
    def _pose_cols(self, p: Pose) -> dict[tuple[int, int], tuple[int, int]]:
        """The columns a body at pose p covers, each with its lowest and highest level (cached)."""
        got = self._cols_cache.get(p)
        if got is None:
            cols: dict[tuple[int, int], tuple[int, int]] = {}
            for c in body_cells(p[0], p[1], self.model.foot_clearance):
                key = (c[0], c[1])
                lo_hi = cols.get(key)
                cols[key] = (c[2], c[2]) if lo_hi is None else (min(lo_hi[0], c[2]), max(lo_hi[1], c[2]))
            if len(self._cols_cache) > 200_000:
                self._cols_cache.clear()
            got = self._cols_cache[p] = cols
        return got

    def _intervals(self, acts: list[Action], start_pose: Pose, shift: float):
        """(t0, t1, {column: (z0, z1)}) per action, merged over runs of one pose (the relative
        intervals of one trip are computed once, then shifted)."""
        cached = self._iv_cache
        if cached is not None and cached[0] is acts and cached[1] == start_pose:
            rel = cached[2]
        else:
            rel = self._intervals_rel(acts, start_pose)
            self._iv_cache = (acts, start_pose, rel)
        return [(t0 + shift, t1 + shift, cols, pose, kind, poses) for t0, t1, cols, pose, kind, poses in rel]

    def _intervals_rel(self, acts: list[Action], start_pose: Pose):
        out = []
        prev = start_pose
        for act in acts:
            if act.kind == "move":
                poses = (prev, act.pose)
                cols = dict(self._pose_cols(prev))
                for key, (z0, z1) in self._pose_cols(act.pose).items():
                    got = cols.get(key)
                    cols[key] = (z0, z1) if got is None else (min(got[0], z0), max(got[1], z1))
            else:
                poses = (act.pose,)
                cols = self._pose_cols(act.pose)
            if out and act.kind != "move" and out[-1][3] == act.pose and out[-1][4] != "move":
                last = out[-1]
                out[-1] = (last[0], act.t1, last[2], act.pose, act.kind, last[5])
            else:
                out.append((act.t0, act.t1, cols, act.pose, act.kind, poses))
            prev = act.pose
        return out

    def _trip_static(self, r: RobotRun, acts: list[Action]):
        """What a trip's conflict test needs that does not depend on its shift (computed once per
        trip): per column its merged relative occupancy [(t0, t1, z0, z1)] (contiguous intervals
        joined, levels widened: a little conservative, never less), the feet on blocks
        [(t0, block)], and the drops [(t0, block, cell columns and levels)]."""
        cached = self._cf_cache
        if cached is not None and cached[0] is acts and cached[1] == r.pose:
            return cached[2]
        rel = self._intervals(acts, r.pose, 0.0)
        cols_rel = _merge_cols(rel)
        feet: dict[int, float] = {}
        cb = self.cell_block
        for t0, _t1, _cols, _pose, _kind, poses in rel:
            for pz in poses:
                for f in pz:
                    if f[2] == 0:
                        continue
                    x, y, z = f[0], f[1], f[2] - 1
                    for bid in {int(v) for v in cb[x - 1 : x + 1, y - 1 : y + 1, z].ravel()}:
                        if bid >= 0 and (bid not in feet or t0 < feet[bid]):
                            feet[bid] = t0
        drops = []
        for act in acts:
            if act.kind == "place":
                cells = self.a.cells[act.block]
                drops.append((act.t0, act.block, [(int(c[0]), int(c[1]), int(c[2])) for c in cells]))
        data = (cols_rel, sorted((t0, b) for b, t0 in feet.items()), drops)
        self._cf_cache = (acts, r.pose, data)
        return data

    def _conflicts(self, r: RobotRun, acts: list[Action], shift: float):
        """Cross-robot constraints the trip breaks at this shift: list of (needed shift, robot, its time)."""
        found = []
        base = r.t + shift
        me = r.index
        cols_rel, feet, drops = self._trip_static(r, acts)
        columns = self.columns
        for col, mine in cols_rel.items():
            theirs = columns.get(col)
            if not theirs:
                continue
            for o0, o1, oz0, oz1, orob in theirs:
                if orob == me:
                    continue
                for t0, t1, z0, z1 in mine:
                    t0 += base
                    if o1 <= t0 or o0 >= t1 + base or oz1 < z0 or oz0 > z1:
                        continue
                    found.append((shift + (o1 - t0) + 1e-6, orob, o1))
        # feet standing on blocks must stand on blocks already placed
        for t0, bid in feet:
            te = self.place_end.get(bid)
            if te is not None and te > t0 + base and self.placed_by.get(bid) != me:
                found.append((shift + (te - t0 - base) + 1e-6, self.placed_by[bid], te))
        # blocks this trip drops: supports in before, no other robot in their cells afterwards
        for t0, block, cells in drops:
            tp = t0 + base
            for d in deps(self.a, block):
                te = self.place_end.get(d)
                if te is not None and te > tp:
                    found.append((shift + (te - tp) + 1e-6, self.placed_by[d], te))
            for cx, cy, cz in cells:
                for _o0, o1, oz0, oz1, orob in columns.get((cx, cy), ()):
                    if orob != me and o1 > tp and oz0 <= cz <= oz1:
                        if o1 == INF:
                            return None  # a robot parked there for good: delay cannot help
                        found.append((shift + (o1 - tp) + 1e-6, orob, o1))
        return found

    def _boundary(self, other: RobotRun, tau: float) -> int | None:
        """Index in other's timeline of its first stable step boundary at or after tau."""
        # bisect on the actions' t0 directly (the same probes as on a list of them, without
        # building that list: a long timeline made it 14 ms a call on the 32-cube)
        i = bisect_left(other.timeline, tau, key=_t0)
        while i < len(other.timeline):
            if other.timeline[i].stable:
                return i
            i += 1
        return None

    def place_in_time(
        self, r: RobotRun, acts: list[Action], shift: float = 0.0, need: dict[int, float] | None = None
    ) -> tuple[float, list[tuple[int, float]]] | None:
        """Least shift >= `shift` (a wait before the trip) without conflicts, and the robots the
        trip must sync with: [(robot, its awaited time)]. `need` collects the constraints."""
        need = {} if need is None else need
        for d_blocks in (a.block for a in acts if a.kind == "place"):
            for d in deps(self.a, d_blocks):
                o = self.placed_by.get(d)
                if o is not None and o != r.index:
                    need[o] = max(need.get(o, 0.0), self.place_end[d])
        for _ in range(400):
            found = self._conflicts(r, acts, shift)
            if found is None:
                return None
            found = [f for f in found if f[1] != r.index]
            for _s, o, tau in found:
                need[o] = max(need.get(o, 0.0), tau)
            if not found:
                break
            shift = max(s for s, _, _ in found)
        else:
            return None
        syncs = []
        for o, tau in sorted(need.items()):
            if self.last_sync.get((r.index, o), -1.0) >= tau:
                continue  # an earlier token already orders us after that time
            syncs.append((o, tau))
        return shift, syncs

    # --- commit ----------------------------------------------------------------------------
    def _plan_syncs(self, r: RobotRun, syncs: list[tuple[int, float]]):
        """Where each token goes, in order: [(other, index in its timeline or None, release time)]
        and the time the last one releases. Our tokens sit one after another at our trip start,
        so we reach each when the one before releases; the other party's token is at its first
        stable boundary at or after max(awaited time, our arrival), so it never waits for us (or,
        when its timeline ends earlier, at its end, where it waits for us)."""
        cur = r.t
        out = []
        for o, tau in sorted(syncs, key=lambda s: s[1]):
            other = self.robots[o]
            i = self._boundary(other, max(tau, cur))
            release = max(other.t, cur) if i is None else other.timeline[i].t0
            out.append((o, i, release))
            cur = max(cur, release)
        return out, cur

    def commit(self, r: RobotRun, acts: list[Action], shift: float, syncs: list[tuple[int, float]]):
        placed_syncs, release = self._plan_syncs(r, syncs)
        arrival = r.t
        for o, i, t_o in placed_syncs:
            other = self.robots[o]
            token = self.next_token
            self.next_token += 1
            if i is None:
                other.timeline.append(Action("wait", t_o, t_o, other.pose, token=token, stable=True))
                other.t = t_o
            else:
                pose = other.timeline[i - 1].pose if i else other.home
                other.timeline.insert(i, Action("wait", t_o, t_o, pose, token=token, stable=True))
            self.last_sync[(r.index, o)] = t_o
            self.last_sync[(o, r.index)] = max(self.last_sync.get((o, r.index), -1.0), arrival)
            r.timeline.append(Action("wait", arrival, arrival, r.pose, token=token, stable=True))
            arrival = max(arrival, t_o)
        shift = max(shift, release - r.t)
        base = r.t + shift
        # the trip's merged columns at shift 0 (computed for its conflict test), shifted: the
        # same spans as merging the shifted intervals (contiguous ones touch exactly)
        merged = self._trip_static(r, acts)[0] if len(self.robots) > 1 else {}
        for act in acts:
            act.t0 += base
            act.t1 += base
            r.timeline.append(act)
            if act.kind == "place":
                self.place_end[act.block] = act.t1
                self.placed_by[act.block] = r.index
                c = self.a.cells[act.block]
                self.cell_block[c[:, 0], c[:, 1], c[:, 2]] = act.block
                if self.a.blocks[act.block].role == ROLE_STAIR:
                    r.stair_placed += 1
                else:
                    r.placed += 1
        if len(self.robots) > 1:
            for col, spans in merged.items():
                lst = self.columns.setdefault(col, [])
                lst.extend((t0 + base, t1 + base, z0, z1, r.index) for t0, t1, z0, z1 in spans)
            # waiting at home before the trip (between trips) also occupies the home columns
            for col in self.home_cols[r.index]:
                self.columns.setdefault(col, []).append(
                    (r.t, base, 0, self.model.foot_clearance - 1, r.index)
                )
        if acts:
            r.t = acts[-1].t1
            r.pose = acts[-1].pose
        r.trips += 1
        r.last_out = r.next_out

    def prune(self) -> None:
        """Drop reservations that end before every robot's clock (they can never conflict)."""
        tmin = min(r.t for r in self.robots)
        for col in list(self.columns):
            kept = [iv for iv in self.columns[col] if iv[1] > tmin]
            if kept:
                self.columns[col] = kept
            else:
                del self.columns[col]

    # --- stairs and failures ----------------------------------------------------------------
    def add_stair_blocks(self, r: RobotRun) -> list[int]:
        st = r.stair
        new = st.raise_blocks(self.next_block_id)
        self.next_block_id += len(new)
        ids = []
        for b in new:
            self.a.blocks[b.id] = b
            c = b.cells()
            self.a.cells[b.id] = c
            below = set()
            if b.origin[2] > 0:
                below = {
                    int(v) for v in self.cell_block_or_planned(c[c[:, 2] == b.origin[2]], b.origin[2] - 1)
                }
            b.rests_on = sorted(below)
            self.a.rests_on[b.id] = below
            self.a.lateral[b.id] = set()
            self.a.depth[b.id] = 0
            st.blocks.append(b.id)
            self.stair_blocks.append(b)
            ids.append(b.id)
        return ids

    def _queue_stairs(self, r: RobotRun) -> None:
        """Raise r's stair one step: its new blocks go after the stair blocks already queued
        (they rest on them) and before the structure blocks."""
        new = self.add_stair_blocks(r)
        stairs = [q for q in r.queue if self.a.blocks[q].role == ROLE_STAIR]
        rest = [q for q in r.queue if self.a.blocks[q].role != ROLE_STAIR]
        r.queue = stairs + new + rest

    def cell_block_or_planned(self, bottom: np.ndarray, z: int) -> set[int]:
        out = set()
        for c in bottom:
            for bid in self._stair_owner(int(c[0]), int(c[1]), z):
                out.add(bid)
        return out

    def _stair_owner(self, x: int, y: int, z: int):
        for b in self.stair_blocks:
            o = b.origin
            ex, ey, ez = b.extent
            if o[0] <= x < o[0] + ex and o[1] <= y < o[1] + ey and o[2] <= z < o[2] + ez:
                yield b.id

    def mark_infeasible(self, bid: int, reason: str) -> None:
        self.infeasible[bid] = reason
        g = self.a.groups.get(bid)
        for other in self.a.group_members.get(g, ()) if g is not None else ():
            if other != bid and other not in self.infeasible:
                self.infeasible[other] = f"goes in together with block {bid}, which cannot be built"
        changed = True
        while changed:
            changed = False
            for r in self.robots:
                keep = []
                for q in r.queue:
                    if q == bid:
                        continue
                    bad = [d for d in deps(self.a, q) if d in self.infeasible]
                    if bad and q not in self.infeasible:
                        self.infeasible[q] = f"rests on block {bad[0]}, which cannot be built"
                        changed = True
                        continue
                    if q in self.infeasible:
                        continue
                    keep.append(q)
                r.queue = keep

    # --- the loop --------------------------------------------------------------------------
    def run(self, needed_top) -> None:
        """needed_top(robot, trip blocks, last_trip) -> stair top the trip needs."""
        single = len(self.robots) == 1
        raises: dict[int, int] = {}
        while True:
            waiting = [r for r in self.robots if r.queue]
            if not waiting:
                break
            waiting.sort(key=lambda r: (r.t, r.index))
            chosen = None
            for r in waiting:
                trip, why = next_trip(r.queue, self.carry, self.a, self.scheduled)
                if why:
                    self.mark_infeasible(r.queue[0], why)
                    chosen = "retry"
                    break
                if trip:
                    chosen = (r, trip)
                    break
            if chosen == "retry":
                continue
            if chosen is None:
                for r in waiting:
                    for q in list(r.queue):
                        if q not in self.infeasible:
                            self.infeasible[q] = "waits for blocks that are never placed"
                    r.queue = []
                break
            r, trip = chosen
            last = len(r.queue) == len(trip)
            go_home = not (single and last)
            st = r.stair
            is_stair = all(self.a.blocks[b].role == ROLE_STAIR for b in trip)
            if st is not None and not is_stair:
                want = needed_top(r, trip, not go_home)
                if st.top < min(want, st.max_top):
                    self._queue_stairs(r)
                    continue
            acts = self.plan_trip(r, trip, go_home)
            if isinstance(acts, TripFailure):
                if acts.bound_hit and not self.bound_hit:
                    self.bound_hit = f"A* state bound hit for robot {r.id} at block {acts.block}"
                n = raises.get(acts.block, 0)
                if st is not None and not is_stair and st.top + 2 <= st.max_top and n < 2:
                    raises[acts.block] = n + 1
                    self._queue_stairs(r)
                    continue
                self.mark_infeasible(acts.block, acts.reason)
                continue
            placed = self._time_and_commit(r, acts)
            if not placed:
                for b in trip:
                    self.world.remove(self.a.cells[b])
                self.mark_infeasible(trip[0], "collides with another robot that stays in the way")
                continue
            r.queue = r.queue[len(trip) :]
            self.events += 1
            if self.events % 64 == 0 and len(self.robots) > 1:
                self.prune()
        for r in self.robots:
            r.timeline.append(Action("home", r.t, r.t + self.model.duration_s("home"), r.pose, stable=True))
            r.t += self.model.duration_s("home")

    def _time_and_commit(self, r: RobotRun, acts: list[Action]) -> bool:
        if len(self.robots) == 1:
            self.commit(r, acts, 0.0, [])
            return True
        shift = 0.0
        need: dict[int, float] = {}
        for _ in range(100):
            got = self.place_in_time(r, acts, shift, need)
            if got is None:
                return False
            shift, syncs = got
            t_rv = self._rendezvous(r, syncs)
            if t_rv <= r.t + shift + 1e-9:
                break
            shift = t_rv - r.t
        else:
            return False
        self.commit(r, acts, shift, syncs)
        return True

    def _rendezvous(self, r: RobotRun, syncs: list[tuple[int, float]]) -> float:
        """When the last of the trip's tokens releases."""
        return self._plan_syncs(r, syncs)[1]


def _merge_cols(ivs) -> dict[tuple[int, int], list[tuple[float, float, int, int]]]:
    """Per column, the intervals of `ivs` (from _intervals/_intervals_rel) that cover it, contiguous
    ones joined into one with the union of their levels."""
    out: dict[tuple[int, int], list[list]] = {}
    for t0, t1, cols, _pose, _kind, _poses in ivs:
        for col, (z0, z1) in cols.items():
            spans = out.get(col)
            if spans is None:
                out[col] = [[t0, t1, z0, z1]]
                continue
            last = spans[-1]
            if t0 <= last[1] + 1e-9:
                if t1 > last[1]:
                    last[1] = t1
                if z0 < last[2]:
                    last[2] = z0
                if z1 > last[3]:
                    last[3] = z1
            else:
                spans.append([t0, t1, z0, z1])
    return {col: [tuple(s) for s in spans] for col, spans in out.items()}


def _t0(act: Action) -> float:
    return act.t0


def pick_time(model: RobotModel, n: int) -> float:
    return pick_cost_s(model, n)
