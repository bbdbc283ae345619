"""Make a small bench-like plan by hand, for the twin's tests (no planner needed).

A 6x4x3 grid: a seat of two 4x2x2 blocks, a back of a 2x4, a 2x2 and a 1x1 on top, one stair
block (2x2x2, temporary) by the structure, two feeds and two robots with a few steps each (picks,
foot releases and grips, full steps, a turn, a climb up and down, places and stomps, one
WaitSync). Usage: python make_plan.py OUT.json
"""

from __future__ import annotations

import sys

from milabot.proto import milabot_pb2 as m
from milabot.proto import plan_pb2 as p
from milabot.structure import BLOCK_TYPES, Block, Structure, VoxelGrid, proto_to_dict, write_json_atomic

PITCH = 65.0
BLOCKS = [
    # id, type, origin, rotation, role
    (1, "4x2x2", (0, 0, 0), 0, "structure"),
    (2, "4x2x2", (2, 0, 0), 0, "structure"),
    (3, "2x2x2", (4, 0, 0), 0, "stair"),
    (4, "2x4", (0, 0, 2), 1, "structure"),
    (5, "2x2", (0, 2, 2), 0, "structure"),
    (6, "1x1", (2, 2, 2), 0, "structure"),
]


def structure() -> Structure:
    import numpy as np

    blocks = [Block(id=i, type=t, origin=o, rotation=r, role=role) for i, t, o, r, role in BLOCKS]
    filled = np.zeros((6, 4, 3), dtype=bool)
    for b in blocks:
        if b.role == "structure":
            c = b.cells()
            filled[c[:, 0], c[:, 1], c[:, 2]] = True
    for b in blocks:
        below = {o.id for o in blocks if o is not b and o.origin[2] + o.extent[2] == b.origin[2]}
        b.rests_on = sorted(below) if b.origin[2] else []
    return Structure(
        grid=VoxelGrid(filled, pitch_mm=PITCH),
        blocks=blocks,
        source="twin test bench",
        pattern="hierarchical",
    )


def pose(a, b, heading, anchored):
    out = m.Pose(heading=heading, anchored=anchored)
    out.foot_a.x, out.foot_a.y, out.foot_a.z = a
    out.foot_b.x, out.foot_b.y, out.foot_b.z = b
    return out


class ProgramWriter:
    """Appends steps to one robot's program, tracking its pose, clock and schedule."""

    def __init__(self, plan, robot_id, start, feed_id, start_s=0.0):
        self.plan = plan
        self.program = plan.programs.add(version=m.PROTOCOL_VERSION, robot_id=robot_id)
        self.program.start.CopyFrom(start)
        setup = plan.robots.add(id=robot_id, feed=feed_id)
        setup.start.CopyFrom(start)
        self.pose = m.Pose()
        self.pose.CopyFrom(start)
        self.clock = start_s
        self.next_id = 1

    def step(self, duration_ms, block_id=0, **action):
        s = self.program.steps.add(id=self.next_id, duration_ms=duration_ms, **action)
        kind = s.WhichOneof("action")
        if kind == "move":
            mv = s.move
            foot = self.pose.foot_a if mv.swing_foot == m.FOOT_A else self.pose.foot_b
            foot.CopyFrom(mv.target)
            self.pose.heading = mv.heading
        elif kind == "release":
            self.pose.anchored = m.FOOT_B if s.release.foot == m.FOOT_A else m.FOOT_A
        s.expected.CopyFrom(self.pose)
        end = self.clock + duration_ms / 1000.0
        self.plan.schedule.add(
            robot=self.program.robot_id, step_id=s.id, start_s=self.clock, end_s=end, block_id=block_id
        )
        self.clock = end
        self.next_id += 1
        return s

    def move(self, kind, foot, target, heading, ms=2500):
        self.step(
            ms,
            move=m.Move(
                kind=kind,
                swing_foot=foot,
                target=m.Vec3i(x=target[0], y=target[1], z=target[2]),
                heading=heading,
            ),
        )

    def walk_swing(self, foot, target, heading, kind=m.MOVE_STEP_FULL, ms=2500):
        other = m.FOOT_B if foot == m.FOOT_A else m.FOOT_A
        self.step(400, release=m.Release(foot=foot))
        self.move(kind, foot, target, heading, ms)
        self.step(400, grip=m.Grip(foot=foot))
        return other


def make_plan() -> p.Plan:
    plan = p.Plan(version=1, robot_model="milabot_robot.json", carry=3)
    plan.structure.CopyFrom(structure().to_proto())
    plan.feeds.add(id="feed-1", cell=m.Vec3i(x=8, y=0, z=0), robots=["r1"])
    plan.feeds.add(id="feed-2", cell=m.Vec3i(x=1, y=7, z=0), robots=["r2"])

    # r1: picks both seat blocks and the stair, walks in along -x, places them, walks back.
    r1 = ProgramWriter(plan, "r1", pose((7, 1, 0), (9, 1, 0), m.HEADING_PLUS_X, m.FOOT_A), "feed-1")
    r1.step(1500, block_id=1, pick=m.Pick(carrier=1, block_id=1, feed=m.Vec3i(x=8, y=0, z=0)))
    r1.step(1500, block_id=2, pick=m.Pick(carrier=2, block_id=2, feed=m.Vec3i(x=8, y=0, z=0)))
    r1.step(1500, block_id=3, pick=m.Pick(carrier=3, block_id=3, feed=m.Vec3i(x=8, y=0, z=0)))
    r1.step(400, grip=m.Grip(foot=m.FOOT_B))
    r1.walk_swing(m.FOOT_A, (5, 1, 0), m.HEADING_MINUS_X)  # B anchored, A swings to x=5
    r1.step(2000, block_id=1, place=m.Place(carrier=1, block_id=1, origin=m.Vec3i(x=0, y=0, z=0)))
    r1.step(2000, block_id=2, place=m.Place(carrier=2, block_id=2, origin=m.Vec3i(x=2, y=0, z=0)))
    r1.step(800, stomp=m.Stomp(foot=m.FOOT_A))
    r1.step(2000, block_id=3, place=m.Place(carrier=3, block_id=3, origin=m.Vec3i(x=4, y=0, z=0)))
    r1.walk_swing(m.FOOT_A, (7, 1, 0), m.HEADING_PLUS_X, kind=m.MOVE_STEP_FULL)
    r1.step(300, wait_sync=m.WaitSync(token=1, parties=2))
    r1.step(1000, home=m.Home())

    # r2: waits for the seat, picks the back, climbs the stair, places on top, climbs down.
    r2 = ProgramWriter(plan, "r2", pose((1, 5, 0), (3, 5, 0), m.HEADING_PLUS_X, m.FOOT_A), "feed-2")
    r2.step(300, wait_sync=m.WaitSync(token=1, parties=2))
    r2.clock = r1.clock  # the sync releases once r1 reaches it
    r2.program.steps[-1].duration_ms = int(round((r1.clock - 0.0) * 1000))
    plan.schedule[-1].end_s = r2.clock
    r2.step(1500, block_id=4, pick=m.Pick(carrier=1, block_id=4, feed=m.Vec3i(x=1, y=7, z=0)))
    r2.step(1500, block_id=5, pick=m.Pick(carrier=2, block_id=5, feed=m.Vec3i(x=1, y=7, z=0)))
    r2.step(1500, block_id=6, pick=m.Pick(carrier=3, block_id=6, feed=m.Vec3i(x=1, y=7, z=0)))
    r2.walk_swing(m.FOOT_B, (3, 3, 0), m.HEADING_MINUS_Y, kind=m.MOVE_TURN_RIGHT, ms=3000)
    r2.walk_swing(m.FOOT_A, (5, 3, 0), m.HEADING_PLUS_X, kind=m.MOVE_TURN_LEFT, ms=3000)
    r2.walk_swing(m.FOOT_B, (5, 1, 2), m.HEADING_MINUS_Y, kind=m.MOVE_CLIMB_UP, ms=3500)
    r2.step(2000, block_id=4, place=m.Place(carrier=1, block_id=4, origin=m.Vec3i(x=0, y=0, z=2), rotation=1))
    r2.step(2000, block_id=5, place=m.Place(carrier=2, block_id=5, origin=m.Vec3i(x=0, y=2, z=2)))
    r2.step(2000, block_id=6, place=m.Place(carrier=3, block_id=6, origin=m.Vec3i(x=2, y=2, z=2)))
    r2.step(800, stomp=m.Stomp(foot=m.FOOT_B))
    r2.walk_swing(m.FOOT_B, (5, 5, 0), m.HEADING_PLUS_Y, kind=m.MOVE_CLIMB_DOWN, ms=3500)
    r2.step(1000, home=m.Home())

    plan.stair_removal_order.append(3)
    makespan = max(r1.clock, r2.clock)
    volume_mm3 = sum(BLOCK_TYPES[t].voxels for _, t, _, _, role in BLOCKS if role == "structure") * PITCH**3
    plan.metrics.placements = 5
    plan.metrics.stairs_blocks = 1
    plan.metrics.trips = 2
    plan.metrics.makespan_s = makespan
    plan.metrics.throughput_mm3_per_min = volume_mm3 / (makespan / 60.0)
    plan.metrics.seconds = 0.01
    return plan


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: make_plan.py OUT.json", file=sys.stderr)
        return 2
    write_json_atomic(argv[1], proto_to_dict(make_plan()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
