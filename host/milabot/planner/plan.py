"""The whole chain: structure -> feeds, partition, sequence, stairs, paths, schedule -> Plan.

`make_plan(structure, robots, carry, ...)` returns a PlanResult with the `milabot.v1.Plan`
message (docs/plan.md) and the metrics `milabot plan --json` prints. The plan's structure is
the input re-expressed in the world grid (the structure grid padded on every side to hold
feeds, stairs and robots; `grid.origin_mm` moves accordingly) plus the stair blocks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import MilabotError
from ..proto import plan_pb2
from ..structure import ROLE_STAIR, ROLE_STRUCTURE, Block, Structure, VoxelGrid
from . import feeds as feedmod
from .multi import RobotRun, Scheduler
from .poses import Pose, World, body_cells
from .programs import build_program, start_pose
from .robot_model import RobotModel, load_robot_model
from .sequence import analyse, order
from .stairs import Stair
from .timing import throughput_mm3_per_min

MAX_WORLD_CELLS = 60_000_000  # ~0.5 GB of planner arrays; larger structures are refused
REPO = Path(__file__).resolve().parents[3]


@dataclass
class PlanResult:
    plan: object
    metrics: dict
    infeasible: list[dict] = field(default_factory=list)


def _home_pose(world: World, model: RobotModel, feed: tuple[int, int], avoid: set[tuple[int, int]], toward):
    """A floor stance beside `feed` with foot B within pick reach and foot A pointing away."""
    fx, fy = feed
    cands = []
    for x in range(fx - 4, fx + 6):
        for y in range(fy - 4, fy + 6):
            v = (x, y, 0)
            if not model.pick_in_reach(fx + 0.5 - x, fy + 0.5 - y, 0.0) or not world.can_stand(v):
                continue
            for dx, dy in ((1, 0), (0, 1), (-1, 0), (0, -1)):
                for d in model.spacings(0):
                    a = (x + dx * d, y + dy * d, 0)
                    if not world.valid_stance(a, v):
                        continue
                    cols = {(c[0], c[1]) for c in body_cells(a, v, model.foot_clearance)}
                    if cols & avoid:
                        continue
                    dist_b = abs(x - fx - 0.5) + abs(y - fy - 0.5)
                    cands.append((dist_b, d, -toward(a), (a, v)))
    if not cands:
        raise MilabotError(f"no room for a robot to stand beside the feed at {list(feed)}")
    cands.sort()
    return cands[0][3]


def tight_bounds(grid: VoxelGrid, blocks: list[Block]) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) cell bounds of the voxels and blocks (hi exclusive); the floor (z 0) stays in."""
    parts = [grid.indices()] + [b.cells() for b in blocks]
    parts = [c for c in parts if len(c)]
    if not parts:
        raise MilabotError("the structure has no voxels and no blocks to build")
    cells = np.concatenate(parts)
    lo, hi = cells.min(axis=0), cells.max(axis=0) + 1
    lo[2] = 0
    return lo.astype(np.int64), hi.astype(np.int64)


def crop_structure(structure: Structure, keep_stairs: bool = False) -> tuple[Structure, tuple[int, int, int]]:
    """The structure in the smallest grid holding its structure blocks (all its voxels when it has
    no blocks), and the shift applied (subtract it from structure-grid coordinates).

    Planning depends only on the blocks, never on how much empty grid surrounds them: a plan's
    own structure (padded for feeds and stairs) plans like the tight one it came from.
    """
    blocks = [b for b in structure.blocks if keep_stairs or b.role == ROLE_STRUCTURE]
    g = structure.grid
    if blocks:
        lo, hi = tight_bounds(VoxelGrid(np.zeros((0, 0, 0), dtype=bool)), blocks)
    else:
        lo, hi = tight_bounds(g, [])
    shape = np.asarray(g.shape)
    filled = np.zeros(tuple(int(v) for v in hi - lo), dtype=bool)
    s0, s1 = np.maximum(lo, 0), np.minimum(hi, shape)
    if np.all(s1 > s0):
        filled[tuple(slice(int(a - o), int(b - o)) for a, b, o in zip(s0, s1, lo, strict=True))] = g.filled[
            tuple(slice(int(a), int(b)) for a, b in zip(s0, s1, strict=True))
        ]
    out = [
        Block(
            b.id,
            b.type,
            tuple(int(v) for v in np.asarray(b.origin) - lo),
            b.rotation,
            b.role,
            b.overhang,
            list(b.rests_on),
        )
        for b in blocks
    ]
    grid = VoxelGrid(filled, g.pitch_mm, np.asarray(g.origin_mm, dtype=float) + lo * g.pitch_mm)
    return Structure(grid, out, structure.source, structure.pattern), tuple(int(v) for v in lo)


def make_plan(
    structure: Structure,
    robots: int = 1,
    carry: int = 2,
    feeds: list[feedmod.Feed] | None = None,
    share_stairs: bool = False,
    shared_feed: bool = False,
    model: RobotModel | None = None,
    starts: list[Pose] | None = None,
    robot_feed: list[int] | None = None,
    heuristic: str = "field",
) -> PlanResult:
    """Plan `robots` robots building `structure`.

    `feeds` (structure-grid floor cells) default to one per robot (one in all with
    `shared_feed`); `robot_feed[r]` is the index of robot r's feed (default: its own, or the
    feeds in turn when shared); `starts[r]` is robot r's start and home pose in structure-grid
    coordinates (default: chosen beside its feed). The structure is first cropped to its blocks.
    """
    t_start = time.perf_counter()
    model = model or load_robot_model()
    if heuristic not in ("field", "manhattan"):
        raise MilabotError(f"heuristic {heuristic!r}: use 'field' or 'manhattan'")
    if robots < 1:
        raise MilabotError(f"--robots {robots}: at least one robot is needed")
    if not 1 <= carry <= model.carriers:
        raise MilabotError(f"--carry {carry}: the robot has carriers for 1 to {model.carriers} blocks")
    if not any(b.role == ROLE_STRUCTURE for b in structure.blocks):
        raise MilabotError("the structure has no blocks to build (block it first: milabot voxelize)")
    structure, shift = crop_structure(structure)
    if feeds is not None:
        feeds = [
            feedmod.Feed(f.id, (f.cell[0] - shift[0], f.cell[1] - shift[1]), f.side, f.lane, list(f.robots))
            for f in feeds
        ]
    if starts is not None:
        if len(starts) != robots:
            raise MilabotError(f"{len(starts)} start poses for {robots} robots")
        starts = [
            tuple(tuple(int(v) - int(s) for v, s in zip(f, shift, strict=True)) for f in p) for p in starts
        ]
    nx, ny, nz = structure.grid.shape
    footprint = structure.grid.filled.any(axis=2)
    for b in structure.blocks:
        ex, ey, _ = b.extent
        footprint[max(b.origin[0], 0) : b.origin[0] + ex, max(b.origin[1], 0) : b.origin[1] + ey] = True

    # feeds
    if robot_feed is not None and len(set(robot_feed)) < len(robot_feed):
        shared_feed = True
    if feeds is None:
        feeds = feedmod.default_feeds(1 if shared_feed else robots, nx, ny)
    if not shared_feed and len(feeds) < robots:
        raise MilabotError(
            f"{robots} robots but only {len(feeds)} feeds: each robot needs its own feed "
            "(give more with --feeds, or use --shared-feed)"
        )
    if robot_feed is None:
        feeds = feeds[: robots if not shared_feed else len(feeds)]
    feedmod.check_feeds(feeds, footprint)

    # the world: the structure grid padded for stairs, feeds and robots
    max_top = int(2 * math.ceil(nz / 2))
    stair_len = max_top
    far = max([0] + [max(-f.cell[0], -f.cell[1], f.cell[0] - nx + 1, f.cell[1] - ny + 1) for f in feeds])
    margin = max(stair_len + 8, far + 8)
    # Levels: the structure's, up to the stair's highest top (even, so one above an odd-height
    # structure), plus room for a robot standing on the top (its body and clearance above).
    shape = (nx + 2 * margin, ny + 2 * margin, max_top + 2)
    if shape[0] * shape[1] * (shape[2] + 4) > MAX_WORLD_CELLS:
        raise MilabotError(
            f"structure {nx}x{ny}x{nz} needs a {shape[0]}x{shape[1]}x{shape[2]} planning world, more than "
            f"this planner holds in memory ({MAX_WORLD_CELLS} cells)"
        )
    off = np.array([margin, margin, 0])
    world = World(shape, model)
    filled = np.zeros(shape, dtype=bool)
    filled[margin : margin + nx, margin : margin + ny, :nz] = structure.grid.filled
    wblocks = [
        Block(
            b.id,
            b.type,
            tuple(int(v) for v in np.asarray(b.origin) + off),
            b.rotation,
            b.role,
            b.overhang,
            list(b.rests_on),
        )
        for b in structure.blocks
        if b.role == ROLE_STRUCTURE
    ]
    wstruct = Structure(
        VoxelGrid(
            filled,
            structure.grid.pitch_mm,
            np.asarray(structure.grid.origin_mm, dtype=float) - off * structure.grid.pitch_mm,
        ),
        wblocks,
        structure.source,
        structure.pattern,
    )
    a = analyse(wstruct)
    for bid in a.infeasible:
        a.rests_on.setdefault(bid, set())

    # feeds and homes in the world
    wfeeds = [(f.cell[0] + margin, f.cell[1] + margin) for f in feeds]
    for fx, fy in wfeeds:
        world.occupy(np.array([[fx, fy, 0], [fx, fy, 1]]))
    stair_cols: set[tuple[int, int]] = set()
    stairs: list[Stair] = []
    for i, f in enumerate(feeds):
        side, lane = _side_and_lane(f, nx, ny)
        axis, sign = feedmod.SIDES[side]
        face = margin if sign < 0 else margin + (ny if axis == 1 else nx)
        st = Stair(i + 1, (axis, sign), face, (lane[0] + margin, lane[1] + margin), max_top)
        stairs.append(st)
        for x0, x1, y0, y1 in st.footprint(max_top):
            stair_cols |= {(x, y) for x in range(x0, x1) for y in range(y0, y1)}
    centre = (margin + nx / 2.0, margin + ny / 2.0)

    def toward(p):  # farther from the structure is better for a parked robot
        return abs(p[0] - centre[0]) + abs(p[1] - centre[1])

    sched = Scheduler(world, model, a, carry, max([b.id for b in structure.blocks] + [0]) + 1)
    sched.heuristic = heuristic
    # partition
    ids = [b.id for b in wblocks if b.id not in a.infeasible]
    cen = np.array(
        [
            [b.origin[0] + b.extent[0] / 2.0 - margin, b.origin[1] + b.extent[1] / 2.0 - margin]
            for b in (a.blocks[i] for i in ids)
        ]
    ).reshape(-1, 2)
    which = feedmod.partition(cen, feeds) if ids else np.zeros(0, dtype=int)
    robot_blocks: list[list[int]] = [[] for _ in range(robots)]
    if robot_feed is None:
        robot_feed = [r % len(feeds) for r in range(robots)] if shared_feed else list(range(robots))
    if len(robot_feed) != robots or any(not 0 <= i < len(feeds) for i in robot_feed):
        raise MilabotError(f"robot feeds {robot_feed} do not name one of the {len(feeds)} feeds per robot")
    if len(set(robot_feed)) < robots:
        shared_feed = True
    if shared_feed:
        per = [
            [r for r in range(robots) if robot_feed[r] == fi] for fi in range(len(feeds))
        ]  # robots of each feed
        for fi, rs in enumerate(per):
            mask = which == fi
            sub = np.nonzero(mask)[0]
            part = feedmod.split_shared(cen[sub], feeds[fi], len(rs)) if len(rs) else []
            for j, k in zip(sub, part, strict=False):
                robot_blocks[rs[k]].append(ids[j])
    else:
        robot_of = {fi: r for r, fi in enumerate(robot_feed)}
        for j, fi in enumerate(which):
            robot_blocks[robot_of[int(fi)]].append(ids[j])
    # a together-group goes to one robot (the owner of its first member): it rides in one trip
    owner_of = {bid: r for r, bl in enumerate(robot_blocks) for bid in bl}
    for members in a.group_members.values():
        live = [m for m in members if m in owner_of]
        if not live:
            continue
        keep = owner_of[live[0]]
        for m in live[1:]:
            if owner_of[m] != keep:
                robot_blocks[owner_of[m]].remove(m)
                robot_blocks[keep].append(m)
                owner_of[m] = keep
    shared_stair = None
    stair_walk = {
        "own": _stair_walk(stairs, list(range(robots)), robot_feed, wfeeds, robot_blocks, a, margin, nx, ny)
    }
    if share_stairs:
        shared_stair, stair_walk["shared"] = _choose_shared_stair(
            stairs, robot_feed, wfeeds, robot_blocks, a, margin, nx, ny, max_top
        )
        stair_cols = {
            (x, y)
            for x0, x1, y0, y1 in shared_stair.footprint(max_top)
            for x in range(x0, x1)
            for y in range(y0, y1)
        }
    avoid = set(stair_cols)
    avoid |= {
        (x, y)
        for x in range(margin, margin + nx)
        for y in range(margin, margin + ny)
        if footprint[x - margin, y - margin]
    }
    for r in range(robots):
        fi = robot_feed[r]
        fx, fy = wfeeds[fi]
        avoid |= {(fx, fy)}
        if starts is None:
            home = _home_pose(world, model, (fx, fy), avoid, toward)
        else:
            home = tuple(tuple(int(v) + int(o) for v, o in zip(f, off, strict=True)) for f in starts[r])
            if not world.valid_stance(home[0], home[1]):
                raise MilabotError(
                    f"robot r{r + 1}: start pose {[list(f) for f in starts[r]]} is not a valid stance "
                    "on the floor beside the structure"
                )
        avoid |= {(c[0], c[1]) for c in body_cells(home[0], home[1], model.foot_clearance)}
        st = shared_stair if share_stairs else stairs[fi]
        rid = f"r{r + 1}"
        st.users.append(rid)
        feeds[fi].robots.append(rid)
        run = RobotRun(rid, r, (fx, fy, 0), home, st, order(a, robot_blocks[r], (fx, fy)))
        sched.add_robot(run)

    def needed_top(run, trip, last):
        b = max(a.blocks[i].origin[2] for i in trip)
        need = max(b - 2, 0) if last else b
        return int(2 * math.ceil(need / 2))

    sched.run(needed_top)
    infeasible = dict(a.infeasible)
    infeasible.update(sched.infeasible)

    # --- the Plan message --------------------------------------------------------------------
    all_blocks = {b.id: b for b in wblocks}
    placed_stairs = [b for b in sched.stair_blocks if b.id in sched.place_end]
    for b in placed_stairs:
        all_blocks[b.id] = b
    out_struct = Structure(wstruct.grid, list(all_blocks.values()), structure.source, structure.pattern)
    plan = plan_pb2.Plan(version=1, carry=carry)
    plan.structure.CopyFrom(out_struct.to_proto())
    try:
        plan.robot_model = str(Path(model.path).resolve().relative_to(REPO))
    except ValueError:
        plan.robot_model = Path(model.path).name
    for fi, f in enumerate(feeds):
        pf = plan.feeds.add(id=f.id, robots=f.robots)
        pf.cell.x, pf.cell.y, pf.cell.z = wfeeds[fi][0], wfeeds[fi][1], 0
    parties: dict[int, int] = {}
    for run in sched.robots:
        for act in run.timeline:
            if act.kind == "wait":
                parties[act.token] = parties.get(act.token, 0) + 1
    schedule = []
    for run in sched.robots:
        rs = plan.robots.add(id=run.id, feed=feeds[robot_feed[run.index]].id)
        rs.start.CopyFrom(start_pose(run))
        program, sch = build_program(
            run, model, {**a.blocks, **{b.id: b for b in sched.stair_blocks}}, parties
        )
        plan.programs.append(program)
        schedule.extend(sch)
    schedule.sort(key=lambda s: (s.start_s, s.robot, s.step_id))
    plan.schedule.extend(schedule)
    order_placed = sorted(placed_stairs, key=lambda b: sched.place_end[b.id])
    plan.stair_removal_order.extend(b.id for b in reversed(order_placed))
    for bid, why in sorted(infeasible.items()):
        plan.infeasible.add(block_id=bid, reason=why)

    placed_struct = [i for i in ids if i in sched.place_end and a.blocks[i].role != ROLE_STAIR]
    voxels = int(sum(a.blocks[i].block_type.voxels for i in placed_struct))
    makespan = max((r.t for r in sched.robots), default=0.0)
    seconds = time.perf_counter() - t_start
    metrics = {
        "robots": robots,
        "carry": carry,
        "placements": len(placed_struct),
        "stairs_blocks": len(placed_stairs),
        "trips": sum(r.trips for r in sched.robots),
        "makespan_s": round(makespan, 3),
        "throughput_mm3_per_min": round(throughput_mm3_per_min(voxels, structure.grid.pitch_mm, makespan), 1),
        "states_expanded": sched.expanded,
        "seconds": round(seconds, 3),
        "syncs": sched.next_token - 1,
        "bound_hit": sched.bound_hit,
        "heuristic": heuristic,
        "searches": dict(sched.searches),
        "paths_reused": sched.reused,
        "shared_stair": (
            None
            if shared_stair is None
            else {"side": SIDE_NAMES[shared_stair.side], "lane": list(shared_stair.lane)}
        ),
        "stair_walk_voxels": stair_walk,
        "infeasible": [{"block": bid, "reason": why} for bid, why in sorted(infeasible.items())],
    }
    m = plan.metrics
    m.placements = metrics["placements"]
    m.stairs_blocks = metrics["stairs_blocks"]
    m.trips = metrics["trips"]
    m.makespan_s = makespan
    m.throughput_mm3_per_min = metrics["throughput_mm3_per_min"]
    m.states_expanded = sched.expanded
    m.seconds = seconds
    m.bound_hit = sched.bound_hit
    return PlanResult(plan, metrics, metrics["infeasible"])


SIDE_NAMES = {(1, -1): "-y", (1, 1): "+y", (0, -1): "-x", (0, 1): "+x"}


def _around(p: tuple[float, float], q: tuple[float, float], box: tuple[int, int, int, int]) -> float:
    """Floor walk (voxels) from p to q outside the footprint box (x0, x1, y0, y1): Manhattan, or
    around the box when p and q are on opposite sides of it."""
    x0, x1, y0, y1 = box
    d = abs(p[0] - q[0]) + abs(p[1] - q[1])
    for i, (lo, hi) in ((1, (y0, y1)), (0, (x0, x1))):
        j = 1 - i
        a, b = p[i], q[i]
        if (a < lo and b > hi) or (b < lo and a > hi):
            plo, phi = (x0, x1) if j == 0 else (y0, y1)
            if plo <= p[j] <= phi and plo <= q[j] <= phi:
                left = min(plo - 1, p[j], q[j])
                right = max(phi + 1, p[j], q[j])
                d = abs(a - b) + min(p[j] + q[j] - 2 * left, 2 * right - p[j] - q[j])
    return float(d)


def _stair_points(st: Stair, top: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """(foot, seam): the floor point where the stair starts (its outer end at `top`) and the middle
    of its top step against the face."""
    axis, sign = st.side
    mid = (st.lane[0] + st.lane[1]) / 2.0
    length = 2 * st.steps_for(top)
    along_foot = st.face - length - 1 if sign < 0 else st.face + length + 1
    if axis == 1:
        return (mid, float(along_foot)), (mid, float(st.face))
    return (float(along_foot), mid), (float(st.face), mid)


def _robot_walk(st: Stair, feed, blocks: list[int], a, box, top: int) -> float:
    """Voxels one robot walks to use stair `st`: from its feed round to the stair's foot on the
    floor, and from the stair's top across the structure to the middle of its blocks."""
    foot, seam = _stair_points(st, top)
    walk = _around((feed[0] + 0.5, feed[1] + 0.5), foot, box)
    if blocks:
        cen = np.mean([a.cells[b][:, :2].mean(axis=0) + 0.5 for b in blocks], axis=0)
        walk += abs(cen[0] - seam[0]) + abs(cen[1] - seam[1])
    return walk


def _stair_walk(stairs, users, robot_feed, wfeeds, robot_blocks, a, margin, nx, ny, stair=None) -> float:
    box = (margin, margin + nx, margin, margin + ny)
    total = 0.0
    for r in users:
        st = stair if stair is not None else stairs[robot_feed[r]]
        total += _robot_walk(st, wfeeds[robot_feed[r]], robot_blocks[r], a, box, st.max_top)
    return round(float(total), 1)


def _choose_shared_stair(stairs, robot_feed, wfeeds, robot_blocks, a, margin, nx, ny, max_top):
    """--share-stairs: the one stair every robot uses, chosen to minimise the robots' total walk
    (feed round to the stair's foot, stair top across to their blocks; the longest walk breaks
    ties). Candidates: every robot's own stair, and a lane at the middle and both ends of every
    side that keeps 2 voxels from every feed (room for the robots' homes)."""
    box = (margin, margin + nx, margin, margin + ny)
    cands = [stairs[fi] for fi in sorted(set(robot_feed))]
    for axis, sign in feedmod.SIDES:
        length = nx if axis == 1 else ny
        w = min(feedmod.LANE_WIDTH, length)
        face = margin if sign < 0 else margin + (ny if axis == 1 else nx)
        for lo in sorted({0, (length - w) // 2, length - w}):
            st = Stair(0, (axis, sign), face, (lo + margin, lo + w + margin), max_top)
            near = False
            for x0, x1, y0, y1 in st.footprint(max_top):
                for fx, fy in wfeeds:
                    if x0 - 2 <= fx < x1 + 2 and y0 - 2 <= fy < y1 + 2:
                        near = True
            if not near and all((c.side, c.lane) != (st.side, st.lane) for c in cands):
                cands.append(st)
    best = None
    for n, st in enumerate(cands):
        walks = [
            _robot_walk(st, wfeeds[robot_feed[r]], robot_blocks[r], a, box, max_top)
            for r in range(len(robot_feed))
        ]
        key = (round(sum(walks), 6), max(walks), n)
        if best is None or key < best[0]:
            best = (key, st, sum(walks))
    chosen = best[1]
    chosen.id = 1
    return chosen, round(float(best[2]), 1)


def _side_and_lane(f: feedmod.Feed, nx: int, ny: int) -> tuple[int, tuple[int, int]]:
    """The side of the structure a feed serves, and the 4-wide stair lane beside it."""
    if f.side >= 0:
        return f.side, f.lane
    x, y = f.cell
    dists = [-y, y - ny + 1, -x, x - nx + 1]  # outside distance past each face
    side = int(np.argmax(dists))
    axis, _ = feedmod.SIDES[side]
    length = nx if axis == 1 else ny
    lat = x if axis == 1 else y
    w = feedmod.LANE_WIDTH
    lo = min(max(lat - w - 1, 0), max(length - w, 0))
    return side, (lo, lo + min(w, length))
