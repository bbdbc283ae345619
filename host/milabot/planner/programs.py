"""Robot timelines (multi.Action lists) -> milabot.v1.StepProgram, through milabot.programs.

The step layout honours the foot rule of docs/steps.md: every locomotion move is
Release(swing) -> Move -> Grip(swing) with the other foot gripped; picks and placements are
swings of leg A about foot B: Release(A) -> Pick k... -> Grip(A), and
Release(A) -> Place k -> Stomp(A) -> Grip(A); WaitSync tokens sit where both feet are gripped;
every program ends with Home. Step ids start at 1 and increase; each step carries its expected
pose and its duration from the time model.
"""

from __future__ import annotations

from .. import programs as steps
from ..proto import milabot_pb2, plan_pb2
from .multi import Action, RobotRun
from .robot_model import RobotModel

FEET = {0: steps.FOOT_A, 1: steps.FOOT_B}


def start_pose(run: RobotRun):
    return steps.pose(run.home[0], run.home[1], anchored=steps.FOOT_B)


def build_program(run: RobotRun, model: RobotModel, blocks: dict, parties: dict[int, int]):
    """(StepProgram, [ScheduledAction]) for one robot."""
    b = steps.ProgramBuilder(run.id, start_pose(run), durations_ms=model.timing_ms, limits=model.stances)
    schedule = []
    feed = run.feed
    for act in run.timeline:
        step = _emit(b, act, blocks, feed, parties)
        schedule.append(
            plan_pb2.ScheduledAction(
                robot=run.id,
                step_id=step.id,
                start_s=act.t0,
                end_s=act.t1,
                block_id=act.block if act.kind in ("pick", "place") else 0,
            )
        )
    return b.build(), schedule


def _emit(b: steps.ProgramBuilder, act: Action, blocks: dict, feed, parties: dict[int, int]):
    k = act.kind
    if k == "release":
        return b.release(FEET[act.foot])
    if k == "grip":
        return b.grip(FEET[act.foot])
    if k == "move":
        return b.move(milabot_pb2.MoveKind.Value(act.move), act.target)
    if k == "pick":
        return b.pick(act.carrier, act.block, (int(feed[0]), int(feed[1]), 0))
    if k == "place":
        blk = blocks[act.block]
        origin = tuple(int(v) for v in blk.origin)
        return b.place(act.carrier, act.block, origin, int(blk.rotation), size=blk.extent)
    if k == "stomp":
        return b.stomp(FEET[act.foot])
    if k == "wait":
        return b.wait_sync(act.token, parties.get(act.token, 2))
    if k == "home":
        return b.home()
    raise ValueError(f"unknown action {k}")
