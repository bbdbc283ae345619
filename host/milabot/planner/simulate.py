"""Replay a plan event by event and check every invariant (`milabot simulate`).

The replay is independent of the planner's own bookkeeping: it takes only the Plan message
(structure with stair blocks, feeds, robots, step programs) and the robot model, runs every
program with its step durations, WaitSync tokens as rendezvous (a robot waits until all
`parties` robots have reached the token), and checks:

- the programs themselves (milabot.programs.validate: foot rule, ids, carriers, expected poses);
- supported feet: every foot lands and grips on a 2x2 patch of blocks placed by then (or the
  floor) with free cells above, in a stance the robot model allows, body clear of blocks;
- reach: every pick and place is within the arm's reach of the anchored foot B;
- support: every block rests on blocks placed before it (or the floor), or is an overhang held
  by a placed neighbour, or completes a together-group placed in one go;
- at most the robot's carriers (3) are carried, each block picked and placed once, where the
  structure says;
- collisions: no two robots' bodies share a cell at the same time, no body is inside a block
  after it is placed, and no block is dropped onto a robot;
- syncs: every token is reached by its parties (no deadlock); stairs meet the structure at a seam
  and their removal order keeps every remaining stair block supported; every structure block not
  reported infeasible is placed.

Each violation names the robot, the step id and the cell.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np

from .. import programs as steps
from ..proto import milabot_pb2
from ..structure import ROLE_STAIR, ROLE_STRUCTURE, Structure
from .poses import World, body_cells
from .robot_model import RobotModel
from .sequence import analyse, supported_now

INF = float("inf")


@dataclass
class Violation:
    robot: str
    step: int
    cell: tuple[int, int, int] | None
    message: str

    def line(self) -> str:
        where = f" at cell {list(self.cell)}" if self.cell is not None else ""
        return f"robot {self.robot or '-'} step {self.step}{where}: {self.message}"

    def to_dict(self) -> dict:
        return {
            "robot": self.robot,
            "step": self.step,
            "cell": list(self.cell) if self.cell else None,
            "message": self.message,
        }


@dataclass
class SimReport:
    violations: list[Violation] = field(default_factory=list)
    placed: int = 0
    steps: int = 0
    makespan_s: float = 0.0

    def to_dict(self) -> dict:
        return {
            "violations": [v.to_dict() for v in self.violations],
            "placed": self.placed,
            "steps": self.steps,
            "makespan_s": self.makespan_s,
            "ok": not self.violations,
        }


def _v(p) -> tuple[int, int, int]:
    return (int(p.x), int(p.y), int(p.z))


class _Robot:
    def __init__(self, rid: str, program):
        self.id = rid
        self.steps = list(program.steps)
        self.i = 0
        self.t = 0.0
        st = program.start
        self.feet = {steps.FOOT_A: _v(st.foot_a), steps.FOOT_B: _v(st.foot_b)}
        self.gripped = {steps.FOOT_A: True, steps.FOOT_B: True}
        self.carriers: dict[int, int] = {}
        self.waiting: int | None = None
        self.pending_group: tuple[int, int] | None = None  # (group, step id of its first placement)


def simulate(plan, model: RobotModel) -> SimReport:
    rep = SimReport()
    out = rep.violations
    structure = Structure.from_proto(plan.structure)
    blocks = {b.id: b for b in structure.blocks}
    a = analyse(structure)
    for bid, why in a.infeasible.items():
        if any(i.block_id == bid for i in plan.infeasible):
            continue
        out.append(Violation("", 0, tuple(int(v) for v in blocks[bid].origin), f"block {bid}: {why}"))
    shape = structure.grid.shape
    world = World(shape, model)
    clr = model.foot_clearance
    for f in plan.feeds:
        world.occupy(np.array([[f.cell.x, f.cell.y, 0], [f.cell.x, f.cell.y, 1]]))
    feed_of = {r.id: r.feed for r in plan.robots}
    feed_cell = {f.id: _v(f.cell) for f in plan.feeds}
    # the seam: structure and stairs never rest on each other
    for b in structure.blocks:
        for below in a.rests_on.get(b.id, ()):
            if blocks[below].role != b.role:
                out.append(
                    Violation(
                        "",
                        0,
                        tuple(b.origin),
                        f"{b.role} block {b.id} rests on {blocks[below].role} "
                        f"block {below}: stairs must meet the structure at a seam",
                    )
                )
    for prog in plan.programs:
        for p in steps.validate(prog, model.stances):
            out.append(Violation(prog.robot_id, 0, None, p))
    robots = [_Robot(r.id, p) for r, p in zip(plan.robots, plan.programs, strict=True)]
    placed_at: dict[int, float] = {}
    placed_set: set[int] = set()
    picked: set[int] = set()
    intervals: list[tuple[float, float, int, int, list]] = []  # t0, t1, robot index, step, cells
    arrivals: dict[int, list[tuple[int, float]]] = {}
    parties: dict[int, int] = {}
    pending_solid: list[tuple[float, int]] = []

    def solid_until(t: float) -> None:
        while pending_solid and pending_solid[0][0] <= t + 1e-9:
            _, bid = heapq.heappop(pending_solid)
            world.solidify(a.cells[bid])

    heap = [(0.0, k) for k in range(len(robots))]
    heapq.heapify(heap)
    while heap:
        t, k = heapq.heappop(heap)
        r = robots[k]
        if r.i >= len(r.steps):
            continue
        solid_until(t)
        st = r.steps[r.i]
        act = st.WhichOneof("action")
        dur = st.duration_ms / 1000.0
        sid = st.id
        pose_before = (r.feet[steps.FOOT_A], r.feet[steps.FOOT_B])
        if act == "wait_sync":
            tok = st.wait_sync.token
            parties[tok] = st.wait_sync.parties
            arrivals.setdefault(tok, []).append((k, t))
            r.waiting = tok
            if len(arrivals[tok]) >= parties[tok]:
                t_go = max(tt for _, tt in arrivals[tok])
                for kk, tt in arrivals[tok]:
                    rr = robots[kk]
                    intervals.append(
                        (tt, t_go, kk, rr.steps[rr.i].id, body_cells(rr.feet[1], rr.feet[2], clr))
                    )
                    rr.waiting = None
                    rr.i += 1
                    rr.t = t_go
                    heapq.heappush(heap, (t_go, kk))
            continue
        t1 = t + dur
        if act == "move":
            mv = st.move
            swing = mv.swing_foot
            anchor = steps.FOOT_B if swing == steps.FOOT_A else steps.FOOT_A
            tgt = _v(mv.target)
            if not world.can_stand(tgt):
                out.append(
                    Violation(
                        r.id,
                        sid,
                        tgt,
                        "foot lands where it is not supported (2x2 of placed blocks "
                        "or floor) or not clear above",
                    )
                )
            elif not world.valid_stance(r.feet[anchor], tgt) and swing in r.feet:
                out.append(
                    Violation(r.id, sid, tgt, "stance outside the robot's reach or body inside a block")
                )
            r.feet[swing] = tgt
        elif act == "grip":
            f = r.feet.get(st.grip.foot)
            if f is not None and not world.can_stand(f):
                out.append(
                    Violation(r.id, sid, f, "grips a foot that is not on a supported, clear 2x2 patch")
                )
        elif act == "pick":
            c = st.pick.carrier
            bid = st.pick.block_id
            fc = feed_cell.get(feed_of.get(r.id, ""), _v(st.pick.feed))
            fb = r.feet[steps.FOOT_B]
            if not model.pick_in_reach(fc[0] + 0.5 - fb[0], fc[1] + 0.5 - fb[1], -fb[2]):
                out.append(Violation(r.id, sid, fc, "feed is out of the arm's reach from foot B"))
            if bid in picked:
                out.append(Violation(r.id, sid, None, f"block {bid} picked twice"))
            picked.add(bid)
            if bid not in blocks:
                out.append(Violation(r.id, sid, None, f"picks block {bid}, which is not in the plan"))
            if len(r.carriers) >= model.carriers:
                out.append(Violation(r.id, sid, None, f"carries more than {model.carriers} blocks"))
            r.carriers[c] = bid
        elif act == "place":
            pl = st.place
            bid = pl.block_id
            b = blocks.get(bid)
            held = r.carriers.pop(pl.carrier, None)
            if held != bid:
                out.append(
                    Violation(
                        r.id, sid, None, f"places block {bid} from carrier {pl.carrier}, which holds {held}"
                    )
                )
            if b is None:
                out.append(Violation(r.id, sid, _v(pl.origin), f"block {bid} is not in the plan's structure"))
            else:
                origin = tuple(int(v) for v in b.origin)
                size = _v(pl.size)
                if _v(pl.origin) != origin or pl.rotation != b.rotation or size not in ((0, 0, 0), b.extent):
                    out.append(
                        Violation(
                            r.id,
                            sid,
                            _v(pl.origin),
                            f"block {bid} placed at {list(_v(pl.origin))} "
                            f"rot {pl.rotation} size {list(size)}, the structure has {list(origin)} "
                            f"rot {b.rotation} size {list(b.extent)}",
                        )
                    )
                if bid in placed_set:
                    out.append(Violation(r.id, sid, origin, f"block {bid} placed twice"))
                ex, ey, ez = b.extent
                fb = r.feet[steps.FOOT_B]
                if not model.drop_in_reach(
                    origin[0] + ex / 2 - fb[0], origin[1] + ey / 2 - fb[1], origin[2] + ez - fb[2]
                ):
                    out.append(
                        Violation(
                            r.id,
                            sid,
                            origin,
                            f"block {bid} is out of the arm's reach from foot B at {list(fb)}",
                        )
                    )
                cells = a.cells[bid]
                taken = ~world.free[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2]]
                if taken.any():
                    c = tuple(int(v) for v in cells[np.argmax(taken)])
                    out.append(
                        Violation(r.id, sid, c, f"block {bid} dropped into a cell that is already taken")
                    )
                g = a.groups.get(bid)
                if not supported_now(a, bid, placed_set | {bid}) or (
                    g is None and not supported_now(a, bid, placed_set)
                ):
                    if g is None:
                        out.append(Violation(r.id, sid, origin, f"block {bid} is not supported when placed"))
                if g is not None:
                    short = sorted(n for n in a.group_border[g] if n not in placed_set)
                    if short:
                        out.append(
                            Violation(
                                r.id,
                                sid,
                                origin,
                                f"block {bid} of together-group {g} placed before block {short[0]} "
                                "it hangs from",
                            )
                        )
                    done = all(m in placed_set or m == bid for m in a.group_members[g])
                    if r.pending_group is None and not done:
                        r.pending_group = (g, sid)
                    elif r.pending_group is not None and done:
                        r.pending_group = None
                placed_set.add(bid)
                placed_at[bid] = t
                heapq.heappush(pending_solid, (t1, bid))
                world.occupy(cells)
                rep.placed += 1
        if act == "move" and r.pending_group is not None:
            out.append(
                Violation(
                    r.id,
                    sid,
                    None,
                    f"moves away before together-group {r.pending_group[0]} is complete "
                    "(its blocks must go in at once)",
                )
            )
            r.pending_group = None
        pose_after = (r.feet[steps.FOOT_A], r.feet[steps.FOOT_B])
        cells = body_cells(*pose_before, clr)
        if pose_after != pose_before:
            cells = cells + body_cells(*pose_after, clr)
        intervals.append((t, t1, k, sid, cells))
        r.i += 1
        r.t = t1
        rep.steps += 1
        if r.i < len(r.steps):
            heapq.heappush(heap, (t1, k))
        else:
            intervals.append((t1, INF, k, sid, body_cells(*pose_after, clr)))
    for r in robots:
        if r.pending_group is not None:
            g, sid0 = r.pending_group
            missing = [m for m in a.group_members[g] if m not in placed_set]
            out.append(
                Violation(
                    r.id,
                    sid0,
                    None,
                    f"together-group {g} is never completed (block {missing[0]} is not placed): "
                    "its blocks hold only once all are in",
                )
            )
        if r.i < len(r.steps):
            tok = r.waiting
            out.append(
                Violation(
                    r.id,
                    r.steps[r.i].id,
                    None,
                    f"deadlock: waits for sync token {tok} that its other parties never reach",
                )
            )
    rep.makespan_s = max((r.t for r in robots), default=0.0)
    # collisions: robot against robot, and robot against blocks placed into it
    by_cell: dict[tuple, list[tuple[float, float, int, int]]] = {}
    for t0, t1, k, sid, cells in intervals:
        if t1 <= t0:
            continue
        for c in set(cells):
            by_cell.setdefault(c, []).append((t0, t1, k, sid))
    reported = 0
    for c, ivs in by_cell.items():
        if len({k for _, _, k, _ in ivs}) < 2:
            continue
        ivs.sort()
        for i, (_t0, t1, k, sid) in enumerate(ivs):
            for u0, _u1, kk, _ in ivs[i + 1 :]:
                if u0 >= t1:
                    break
                if kk != k and reported < 100:
                    out.append(Violation(robots[k].id, sid, c, f"collides with robot {robots[kk].id}"))
                    reported += 1
    for bid, tp in placed_at.items():
        for c in a.cells[bid]:
            for _t0, t1, k, sid in by_cell.get(tuple(int(v) for v in c), ()):
                if t1 > tp + 1e-6 and reported < 100:
                    out.append(
                        Violation(
                            robots[k].id,
                            sid,
                            tuple(int(v) for v in c),
                            f"robot body inside block {bid} after it is placed",
                        )
                    )
                    reported += 1
    # completion, stairs removal
    infeasible = {i.block_id for i in plan.infeasible}
    for b in structure.blocks:
        if b.role == ROLE_STRUCTURE and b.id not in placed_set and b.id not in infeasible:
            out.append(Violation("", 0, tuple(b.origin), f"structure block {b.id} is never placed"))
    stair_ids = [b.id for b in structure.blocks if b.role == ROLE_STAIR and b.id in placed_set]
    removal = list(plan.stair_removal_order)
    if sorted(removal) != sorted(stair_ids):
        out.append(Violation("", 0, None, "stair removal order does not list every placed stair block once"))
    remaining = set(placed_set)
    for bid in removal:
        above = [o for o in remaining if bid in a.rests_on.get(o, ()) and o != bid]
        if above:
            out.append(
                Violation(
                    "",
                    0,
                    tuple(blocks[bid].origin) if bid in blocks else None,
                    f"stair block {bid} removed while block {above[0]} still rests on it",
                )
            )
        remaining.discard(bid)
    return rep


def move_kind_name(kind: int) -> str:
    return milabot_pb2.MoveKind.Name(kind)
