"""Step programs (docs/steps.md): build them, validate them, cut them into jobs, read and write them.

A step program is `milabot.v1.StepProgram` (protocol/proto/milabot.proto): the ordered steps one
robot runs, from a start pose, in lattice units (x, y: lattice vertex of a foot; z: level of the
voxel tops it stands on). The same message is the binary form the robot receives (inside `Job`
chunks) and, through protobuf's JSON mapping, the form in plan files.

`validate(program)` replays a program on a model of the robot's feet and carriers and returns
every rule it breaks as a one-line problem (empty list: valid). The rules are those of
docs/steps.md, "Rules"; stance limits (how far apart the feet may stand) come from the robot
model file protocol/robot/milabot_robot.json (docs/robot-model.md).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from google.protobuf import json_format
from google.protobuf.message import DecodeError, Message

from .errors import MilabotError
from .proto import milabot_pb2, plan_pb2
from .structure import load_proto_json, write_json_atomic

PROTOCOL_VERSION = milabot_pb2.PROTOCOL_VERSION
FILE_VERSION = plan_pb2.FILE_VERSION
FOOT_A = milabot_pb2.FOOT_A
FOOT_B = milabot_pb2.FOOT_B
FOOT_NAMES = {FOOT_A: "A", FOOT_B: "B"}
CARRIERS = (1, 2, 3)
# nanopb static limits the robot decodes with (protocol/proto/milabot.options).
JOB_MAX_STEPS = 32
ROBOT_ID_MAX_BYTES = 31  # max_size 32 includes the terminating NUL
ROBOT_MODEL_PATH = Path(__file__).resolve().parents[2] / "protocol" / "robot" / "milabot_robot.json"

# Heading enum value -> unit vector (x, y); a left turn adds one (counter-clockwise seen from +z).
HEADING_VECTORS = {
    milabot_pb2.HEADING_PLUS_X: (1, 0),
    milabot_pb2.HEADING_PLUS_Y: (0, 1),
    milabot_pb2.HEADING_MINUS_X: (-1, 0),
    milabot_pb2.HEADING_MINUS_Y: (0, -1),
}
_VECTOR_HEADINGS = {v: k for k, v in HEADING_VECTORS.items()}
STEP_KINDS = (milabot_pb2.MOVE_STEP_FULL, milabot_pb2.MOVE_STEP_HALF)
TURN_KINDS = {milabot_pb2.MOVE_TURN_LEFT: 1, milabot_pb2.MOVE_TURN_RIGHT: -1}
CLIMB_KINDS = {milabot_pb2.MOVE_CLIMB_UP: 1, milabot_pb2.MOVE_CLIMB_DOWN: -1}
TURN_CLIMB_KINDS = {milabot_pb2.MOVE_TURN_CLIMB_UP: 1, milabot_pb2.MOVE_TURN_CLIMB_DOWN: -1}
MAX_SWING_DISPLACEMENT = 2  # voxels along the heading for steps and climbs

Vec = tuple[int, int, int]


# --- stance limits ----------------------------------------------------------------------------
@dataclass(frozen=True)
class StanceLimits:
    """Which stances are allowed: pairs (d, |dz|) of horizontal foot spacing and level difference."""

    allowed: frozenset[tuple[int, int]]
    max_climb: int

    def allows(self, spacing: int, dz: int) -> bool:
        return (spacing, abs(dz)) in self.allowed

    def describe(self) -> str:
        by_dz: dict[int, list[int]] = {}
        for d, dz in sorted(self.allowed):
            by_dz.setdefault(dz, []).append(d)
        return "; ".join(f"dz={dz}: d in {ds}" for dz, ds in sorted(by_dz.items()))

    @classmethod
    def from_robot_model(cls, model: dict) -> StanceLimits:
        """The stance rule of docs/robot-model.md, "Derived limits", from a robot model dict."""
        try:
            pitch = float(model["pitch_mm"])
            geo = model["geometry"]
            la, lb = float(geo["link_a_mm"]), float(geo["link_b_mm"])
            margin = float(geo["reach_margin_mm"])
            footprint = max(int(v) for v in geo["foot_footprint_voxels"])
            max_climb = int(geo["max_climb_voxels"])
            mid = next(j for j in model["joints"] if j["name"] == "pitch_mid")
            bend = float(mid["max_rad"])
        except (KeyError, TypeError, ValueError, StopIteration) as error:
            raise MilabotError(f"robot model is missing or has a bad key: {error}") from None
        reach_max = la + lb - margin
        reach_min = math.sqrt(la * la + lb * lb + 2.0 * la * lb * math.cos(bend))
        allowed = set()
        for dz in range(max_climb + 1):
            for d in range(footprint, int(reach_max // pitch) + 2):
                dist = pitch * math.hypot(d, dz)
                if reach_min - 1e-9 <= dist <= reach_max + 1e-9:
                    allowed.add((d, dz))
        return cls(frozenset(allowed), max_climb)


@lru_cache(maxsize=1)
def default_limits() -> StanceLimits:
    """Stance limits of the robot model shipped in protocol/robot/milabot_robot.json."""
    try:
        model = json.loads(ROBOT_MODEL_PATH.read_text())
    except OSError as error:
        raise MilabotError(f"cannot read the robot model {ROBOT_MODEL_PATH}: {error.strerror}") from None
    except json.JSONDecodeError as error:
        raise MilabotError(f"robot model {ROBOT_MODEL_PATH} is not valid JSON: {error}") from None
    return StanceLimits.from_robot_model(model)


# --- the robot model the rules are checked on -------------------------------------------------
def _vec(v) -> Vec:
    return (int(v.x), int(v.y), int(v.z))


def _axis(dx: int, dy: int) -> tuple[int, int] | None:
    """(heading, spacing) when (dx, dy) lies on one lattice axis and is not zero, else None."""
    if (dx == 0) == (dy == 0):
        return None
    length = abs(dx) + abs(dy)
    return _VECTOR_HEADINGS[(dx // length, dy // length)], length


def _other(foot: int) -> int:
    return FOOT_B if foot == FOOT_A else FOOT_A


def _name(foot: int) -> str:
    return f"foot {FOOT_NAMES.get(foot, foot)}"


def _heading_name(heading: int) -> str:
    try:
        return milabot_pb2.Heading.Name(heading)
    except ValueError:
        return str(heading)


@dataclass
class RobotState:
    """Feet, grips and carriers while a program is replayed. Programs start with both feet gripped
    and empty carriers."""

    feet: dict[int, Vec]
    anchored: int
    gripped: dict[int, bool] = field(default_factory=lambda: {FOOT_A: True, FOOT_B: True})
    carriers: dict[int, int] = field(default_factory=dict)  # carrier -> block id

    @classmethod
    def from_pose(cls, pose) -> RobotState:
        anchored = pose.anchored if pose.anchored in FOOT_NAMES else FOOT_A
        return cls(feet={FOOT_A: _vec(pose.foot_a), FOOT_B: _vec(pose.foot_b)}, anchored=anchored)

    @property
    def heading(self) -> int | None:
        """Direction from the anchored foot to the other one; None when they are not on an axis."""
        a, s = self.feet[self.anchored], self.feet[_other(self.anchored)]
        found = _axis(s[0] - a[0], s[1] - a[1])
        return None if found is None else found[0]

    def pose(self):
        pose = milabot_pb2.Pose(anchored=self.anchored)
        pose.foot_a.x, pose.foot_a.y, pose.foot_a.z = self.feet[FOOT_A]
        pose.foot_b.x, pose.foot_b.y, pose.foot_b.z = self.feet[FOOT_B]
        pose.heading = self.heading if self.heading is not None else 0
        return pose


def _stance_problems(state: RobotState, limits: StanceLimits) -> list[str]:
    a = state.feet[state.anchored]
    s = state.feet[_other(state.anchored)]
    found = _axis(s[0] - a[0], s[1] - a[1])
    if found is None:
        return [f"feet at {list(a)} and {list(s)} do not lie on one lattice axis"]
    spacing, dz = found[1], s[2] - a[2]
    if not limits.allows(spacing, dz):
        return [
            f"stance with feet {spacing} apart and {abs(dz)} levels apart is outside the robot's "
            f"reach ({limits.describe()})"
        ]
    return []


def _check_move(state: RobotState, move, limits: StanceLimits) -> list[str]:
    problems: list[str] = []
    kind = move.kind
    if kind not in milabot_pb2.MoveKind.values() or kind == milabot_pb2.MOVE_UNSPECIFIED:
        return [f"move kind {kind} is not a known MoveKind"]
    swing = move.swing_foot
    if swing not in FOOT_NAMES:
        return [f"move swing_foot {swing} is not FOOT_A or FOOT_B"]
    anchor = _other(swing)
    if state.gripped[swing]:
        problems.append(f"move swings {_name(swing)} but it is gripped (release it first)")
    if not state.gripped[anchor]:
        problems.append(f"foot rule: move swings {_name(swing)} while {_name(anchor)} is not gripped")
    if not move.HasField("target"):
        return problems + ["move has no target"]
    heading_before = state.heading
    a, s, t = state.feet[anchor], state.feet[swing], _vec(move.target)
    after = _axis(t[0] - a[0], t[1] - a[1])
    if after is None:
        return problems + [
            f"target {list(t)} is not on a lattice axis through the anchored foot at {list(a)}"
        ]
    heading_after, spacing = after
    if move.heading != heading_after:
        problems.append(
            f"move heading {_heading_name(move.heading)} does not match the target, which "
            f"lies {_heading_name(heading_after)} of the anchored foot"
        )
    if not limits.allows(spacing, t[2] - a[2]):
        problems.append(
            f"target stance, feet {spacing} apart and {abs(t[2] - a[2])} levels apart, is "
            f"outside the robot's reach ({limits.describe()})"
        )
    dz = t[2] - s[2]
    disp = abs(t[0] - s[0]) + abs(t[1] - s[1])
    label = milabot_pb2.MoveKind.Name(kind)
    if heading_before is None:
        return problems  # the start pose is already reported as broken
    if kind in STEP_KINDS or kind in CLIMB_KINDS:
        if heading_after != heading_before:
            problems.append(
                f"{label} changes the heading from {_heading_name(heading_before)} to "
                f"{_heading_name(heading_after)}; use a turn"
            )
    if kind in STEP_KINDS:
        want = 2 if kind == milabot_pb2.MOVE_STEP_FULL else 1
        if dz != 0:
            problems.append(f"{label} changes the level by {dz}; use a climb")
        if disp != want:
            problems.append(f"{label} moves the swing foot {disp} voxels; it must move {want}")
    elif kind in TURN_KINDS:
        rel = (s[0] - a[0], s[1] - a[1])
        rot = (-rel[1], rel[0]) if TURN_KINDS[kind] > 0 else (rel[1], -rel[0])
        pivot = (a[0] + rot[0], a[1] + rot[1], s[2])
        if t != pivot:
            problems.append(
                f"{label} must pivot the swing foot 90 degrees about the anchored foot to "
                f"{list(pivot)}, not to {list(t)}"
            )
    else:
        sign = CLIMB_KINDS.get(kind) or TURN_CLIMB_KINDS[kind]
        if dz * sign <= 0 or abs(dz) > limits.max_climb:
            direction = "up" if sign > 0 else "down"
            problems.append(
                f"{label} changes the level by {dz}; it must go {direction} by 1 to {limits.max_climb}"
            )
        if kind in CLIMB_KINDS and disp > MAX_SWING_DISPLACEMENT:
            problems.append(
                f"{label} moves the swing foot {disp} voxels along the heading; at most "
                f"{MAX_SWING_DISPLACEMENT}"
            )
        if kind in TURN_CLIMB_KINDS and (heading_after - heading_before) % 4 not in (1, 3):
            problems.append(
                f"{label} must turn the heading by a quarter turn, from "
                f"{_heading_name(heading_before)}, not to {_heading_name(heading_after)}"
            )
    state.feet[swing] = t
    return problems


def _check_pose(expected, state: RobotState) -> list[str]:
    got = state.pose()
    diffs = []
    for name in ("foot_a", "foot_b"):
        if _vec(getattr(expected, name)) != _vec(getattr(got, name)):
            diffs.append(
                f"{name} {list(_vec(getattr(expected, name)))} (replay: {list(_vec(getattr(got, name)))})"
            )
    if state.heading is not None and expected.heading != got.heading:
        diffs.append(f"heading {_heading_name(expected.heading)} (replay: {_heading_name(got.heading)})")
    if expected.anchored != got.anchored:
        diffs.append(f"anchored {_name(expected.anchored)} (replay: {_name(got.anchored)})")
    return [f"expected pose differs: {', '.join(diffs)}"] if diffs else []


class _Replay:
    """Applies steps one at a time to a RobotState and collects what each one breaks."""

    def __init__(self, start, limits: StanceLimits):
        self.state = RobotState.from_pose(start)
        self.limits = limits
        self.picked: set[int] = set()
        self.placed: set[int] = set()
        self.tokens: set[int] = set()

    def start_problems(self, start) -> list[str]:
        problems = []
        if start.anchored not in FOOT_NAMES:
            problems.append("start pose has no anchored foot (FOOT_A or FOOT_B)")
        stance = _stance_problems(self.state, self.limits)
        problems += stance
        if not stance and start.heading != self.state.heading:
            problems.append(
                f"start heading {_heading_name(start.heading)} does not point from the "
                f"anchored foot to the other one ({_heading_name(self.state.heading)})"
            )
        return problems

    def _carrier(self, carrier: int) -> list[str]:
        if carrier not in CARRIERS:
            return [f"carrier {carrier} does not exist (carriers are 1 to 3)"]
        return []

    def _carrier_leg_free(self, what: str) -> list[str]:
        # The carriers ride on leg A: picking and placing are swings of leg A about foot B.
        problems = []
        if self.state.gripped[FOOT_A]:
            problems.append(f"{what} needs foot A released (the carriers ride on leg A)")
        if not self.state.gripped[FOOT_B]:
            problems.append(f"{what} needs foot B gripped")
        return problems

    def apply(self, step) -> list[str]:
        st = self.state
        action = step.WhichOneof("action")
        if action is None:
            return ["step has no action"]
        body = getattr(step, action)
        problems: list[str] = []
        if action == "move":
            problems += _check_move(st, body, self.limits)
            if body.swing_foot in FOOT_NAMES:
                st.anchored = _other(body.swing_foot)
        elif action == "release":
            if body.foot not in FOOT_NAMES:
                return [f"release of foot {body.foot}, which is not FOOT_A or FOOT_B"]
            other = _other(body.foot)
            if not st.gripped[body.foot]:
                problems.append(f"{_name(body.foot)} is already released")
            if not st.gripped[other]:
                problems.append(
                    f"foot rule: releasing {_name(body.foot)} while {_name(other)} is not gripped"
                )
            st.gripped[body.foot] = False
            st.anchored = other
        elif action == "grip":
            if body.foot not in FOOT_NAMES:
                return [f"grip of foot {body.foot}, which is not FOOT_A or FOOT_B"]
            if st.gripped[body.foot]:
                problems.append(f"{_name(body.foot)} is already gripped")
            st.gripped[body.foot] = True
        elif action == "pick":
            problems += self._carrier(body.carrier) + self._carrier_leg_free("pick")
            if body.block_id == 0:
                problems.append("pick has no block_id")
            elif body.block_id in self.picked:
                problems.append(f"block {body.block_id} is picked a second time")
            if not body.HasField("feed"):
                problems.append("pick has no feed cell")
            if body.carrier in CARRIERS:
                if body.carrier in st.carriers:
                    problems.append(f"carrier {body.carrier} already holds block {st.carriers[body.carrier]}")
                else:
                    st.carriers[body.carrier] = body.block_id
            self.picked.add(body.block_id)
        elif action == "place":
            problems += self._carrier(body.carrier) + self._carrier_leg_free("place")
            if body.rotation > 3:
                problems.append(f"place rotation {body.rotation} is not 0..3 quarter turns")
            if not body.HasField("origin"):
                problems.append("place has no origin")
            size = (body.size.x, body.size.y, body.size.z)
            if any(size) and min(size) < 1:
                problems.append(f"place size {list(size)} is neither all zero (unknown) nor all >= 1")
            if body.block_id in self.placed:
                problems.append(f"block {body.block_id} is placed a second time")
            self.placed.add(body.block_id)
            if body.carrier in CARRIERS:
                held = st.carriers.pop(body.carrier, None)
                if held is None:
                    problems.append(f"carrier {body.carrier} holds no block to place")
                elif held != body.block_id:
                    problems.append(f"carrier {body.carrier} holds block {held}, not block {body.block_id}")
        elif action == "stomp":
            if body.foot not in FOOT_NAMES:
                return [f"stomp with foot {body.foot}, which is not FOOT_A or FOOT_B"]
            if st.gripped[body.foot]:
                problems.append(f"stomp with {_name(body.foot)}, which is gripped (release it first)")
            if not st.gripped[_other(body.foot)]:
                problems.append(
                    f"foot rule: stomp with {_name(body.foot)} while {_name(_other(body.foot))} "
                    "is not gripped"
                )
        elif action == "wait_sync":
            if body.token == 0:
                problems.append("wait_sync token 0 is reserved (tokens start at 1)")
            elif body.token in self.tokens:
                problems.append(f"wait_sync token {body.token} is waited for twice")
            if body.parties < 2:
                problems.append(f"wait_sync with {body.parties} parties; a sync needs at least 2")
            self.tokens.add(body.token)
        elif action == "home":
            for foot in (FOOT_A, FOOT_B):
                if not st.gripped[foot]:
                    problems.append(f"home needs both feet gripped; {_name(foot)} is released")
        return problems

    def end_problems(self) -> list[str]:
        problems = [
            f"program ends with {_name(f)} released" for f in (FOOT_A, FOOT_B) if not self.state.gripped[f]
        ]
        problems += [
            f"program ends with carrier {c} still holding block {b}"
            for c, b in sorted(self.state.carriers.items())
        ]
        return problems


def validate(program, limits: StanceLimits | None = None) -> list[str]:
    """Every rule of docs/steps.md that `program` (a StepProgram) breaks; an empty list if none."""
    limits = limits or default_limits()
    problems: list[str] = []
    if program.version != PROTOCOL_VERSION:
        problems.append(f"program version {program.version} is not {PROTOCOL_VERSION}")
    if not program.robot_id:
        problems.append("program has no robot_id")
    elif len(program.robot_id.encode()) > ROBOT_ID_MAX_BYTES:
        problems.append(f"robot_id {program.robot_id!r} is longer than {ROBOT_ID_MAX_BYTES} bytes")
    if not program.HasField("start"):
        return problems + ["program has no start pose"]
    replay = _Replay(program.start, limits)
    problems += [f"start: {p}" for p in replay.start_problems(program.start)]
    last_id = 0
    for index, step in enumerate(program.steps):
        where = f"step {step.id} (#{index}, {step.WhichOneof('action') or 'empty'})"
        if step.id == 0:
            problems.append(f"{where}: id 0 is reserved (ids start at 1)")
        elif step.id <= last_id:
            problems.append(f"{where}: id {step.id} does not increase (previous id {last_id})")
        last_id = max(last_id, step.id)
        found = replay.apply(step)
        if step.HasField("expected"):
            found += _check_pose(step.expected, replay.state)
        problems += [f"{where}: {p}" for p in found]
    problems += [f"end: {p}" for p in replay.end_problems()]
    return problems


def check(program, limits: StanceLimits | None = None) -> None:
    """Raise MilabotError naming the first problem (and how many more) when `program` is not valid."""
    problems = validate(program, limits)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise MilabotError(f"step program {program.robot_id or '?'}: {problems[0]}{more}")


# --- building programs ------------------------------------------------------------------------
def pose(foot_a: Vec, foot_b: Vec, anchored: int = FOOT_A):
    """A Pose with its heading derived from the anchored foot towards the other one."""
    state = RobotState(feet={FOOT_A: tuple(foot_a), FOOT_B: tuple(foot_b)}, anchored=anchored)
    return state.pose()


class ProgramBuilder:
    """Appends steps with increasing ids and fills each step's expected pose by replaying it.

    b = ProgramBuilder("r1", pose((0, 0, 0), (2, 0, 0)))
    b.release(FOOT_B); b.move(MOVE_STEP_FULL, (4, 0, 0)); b.grip(FOOT_B)
    program = b.build()   # validate(program) == []
    """

    def __init__(
        self,
        robot_id: str,
        start,
        durations_ms: dict[str, int] | None = None,
        limits: StanceLimits | None = None,
        first_id: int = 1,
    ):
        self.program = milabot_pb2.StepProgram(version=PROTOCOL_VERSION, robot_id=robot_id)
        self.program.start.CopyFrom(start)
        self._replay = _Replay(start, limits or default_limits())
        self._next_id = first_id
        self._durations = durations_ms or {}

    def _add(self, action: str, timing: str, **fields):
        step = self.program.steps.add(id=self._next_id)
        getattr(step, action).SetInParent()
        for key, value in fields.items():
            target = getattr(step, action)
            if isinstance(value, tuple):
                sub = getattr(target, key)
                sub.x, sub.y, sub.z = value
            else:
                setattr(target, key, value)
        self._next_id += 1
        self._replay.apply(step)
        step.expected.CopyFrom(self._replay.state.pose())
        step.duration_ms = int(self._durations.get(timing, 0))
        return step

    @property
    def state(self) -> RobotState:
        return self._replay.state

    def move(self, kind: int, target: Vec):
        """Swing the released foot to `target`; the heading follows from the anchored foot."""
        released = [f for f in (FOOT_A, FOOT_B) if not self.state.gripped[f]]
        swing = released[0] if released else _other(self.state.anchored)
        anchor = self.state.feet[_other(swing)]
        found = _axis(target[0] - anchor[0], target[1] - anchor[1])
        heading = found[0] if found else 0
        timing = milabot_pb2.MoveKind.Name(kind).removeprefix("MOVE_").lower()
        timing = "turn" if timing in ("turn_left", "turn_right") else timing
        return self._add("move", timing, kind=kind, swing_foot=swing, target=tuple(target), heading=heading)

    def release(self, foot: int):
        return self._add("release", "release", foot=foot)

    def grip(self, foot: int):
        return self._add("grip", "grip", foot=foot)

    def pick(self, carrier: int, block_id: int, feed: Vec):
        return self._add("pick", "pick", carrier=carrier, block_id=block_id, feed=tuple(feed))

    def place(self, carrier: int, block_id: int, origin: Vec, rotation: int = 0, size: Vec | None = None):
        """`size` = the block's extent in voxels after rotation (the master aims at its centre)."""
        extra = {} if size is None else {"size": tuple(int(v) for v in size)}
        return self._add(
            "place",
            "place",
            carrier=carrier,
            block_id=block_id,
            origin=tuple(origin),
            rotation=rotation,
            **extra,
        )

    def stomp(self, foot: int):
        return self._add("stomp", "stomp", foot=foot)

    def wait_sync(self, token: int, parties: int):
        return self._add("wait_sync", "wait_sync", token=token, parties=parties)

    def home(self):
        return self._add("home", "home")

    def build(self):
        out = milabot_pb2.StepProgram()
        out.CopyFrom(self.program)
        return out


# --- jobs -------------------------------------------------------------------------------------
def chunk(program, job_id: int, max_steps: int = JOB_MAX_STEPS) -> list:
    """Cut a program into the `Job` messages sent to the robot (docs/steps.md, "Jobs").

    Every chunk has the job id; the first one carries the start pose; the last one has
    `last_chunk` set. An empty program is one empty last chunk.
    """
    if job_id <= 0:
        raise MilabotError(f"job id {job_id} must be at least 1")
    if not 1 <= max_steps <= JOB_MAX_STEPS:
        raise MilabotError(f"chunk size {max_steps} must be 1 to {JOB_MAX_STEPS} steps (the robot's limit)")
    steps = list(program.steps)
    jobs = []
    for begin in range(0, max(len(steps), 1), max_steps):
        job = milabot_pb2.Job(job_id=job_id)
        if begin == 0:
            job.start.CopyFrom(program.start)
        job.steps.extend(steps[begin : begin + max_steps])
        jobs.append(job)
    jobs[-1].last_chunk = True
    return jobs


def join(jobs, robot_id: str = "") -> object:
    """The StepProgram a sequence of Job chunks carries; checks their order and job id."""
    if not jobs:
        raise MilabotError("no job chunks to join")
    program = milabot_pb2.StepProgram(version=PROTOCOL_VERSION, robot_id=robot_id)
    for index, job in enumerate(jobs):
        if job.job_id != jobs[0].job_id:
            raise MilabotError(f"chunk {index} belongs to job {job.job_id}, not job {jobs[0].job_id}")
        if index == 0:
            if not job.HasField("start"):
                raise MilabotError(f"first chunk of job {job.job_id} has no start pose")
            program.start.CopyFrom(job.start)
        elif job.HasField("start"):
            raise MilabotError(f"chunk {index} of job {job.job_id} repeats the start pose")
        if job.last_chunk != (index == len(jobs) - 1):
            raise MilabotError(f"chunk {index} of job {job.job_id} has last_chunk={job.last_chunk}")
        if len(job.steps) > JOB_MAX_STEPS:
            raise MilabotError(
                f"chunk {index} of job {job.job_id} has {len(job.steps)} steps (at most {JOB_MAX_STEPS})"
            )
        program.steps.extend(job.steps)
    return program


# --- binary and JSON forms --------------------------------------------------------------------
def to_dict(msg: Message) -> dict:
    """protobuf's JSON mapping (lowerCamelCase names, enum names, default values left out)."""
    return json_format.MessageToDict(msg)


def to_json(msg: Message) -> str:
    """The JSON form as the shared vectors store it: two-space indent, a final newline."""
    return json.dumps(to_dict(msg), indent=2) + "\n"


def from_json(text: str, message_type: type[Message]) -> Message:
    try:
        return json_format.Parse(text, message_type())
    except json_format.ParseError as error:
        raise MilabotError(f"not a valid {message_type.DESCRIPTOR.name} in JSON: {error}") from None


def to_binary(msg: Message) -> bytes:
    return msg.SerializeToString(deterministic=True)


def from_binary(data: bytes, message_type: type[Message]) -> Message:
    msg = message_type()
    try:
        msg.ParseFromString(bytes(data))
    except DecodeError as error:
        raise MilabotError(f"not a valid binary {message_type.DESCRIPTOR.name}: {error}") from None
    return msg


def _is_binary(path: Path) -> bool:
    return path.suffix in (".bin", ".pb")


def load_message(path: str | os.PathLike, message_type: type[Message]) -> Message:
    """Read a message from a `.bin`/`.pb` (binary) or any other (JSON) file."""
    path = Path(path)
    if _is_binary(path):
        try:
            data = path.read_bytes()
        except OSError as error:
            raise MilabotError(f"cannot read {path}: {error.strerror}") from None
        try:
            return from_binary(data, message_type)
        except MilabotError as error:
            raise MilabotError(f"{path}: {error}") from None
    return load_proto_json(path, message_type())


def save_message(msg: Message, path: str | os.PathLike) -> None:
    """Write a message as binary (`.bin`, `.pb`) or JSON (anything else), atomically."""
    path = Path(path)
    if not _is_binary(path):
        write_json_atomic(path, to_dict(msg))
        return
    tmp = path.with_name(f".{path.name}.tmp")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        tmp.write_bytes(to_binary(msg))
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def convert(src: str | os.PathLike, dst: str | os.PathLike, message_type: type[Message]) -> Message:
    """Binary to JSON or JSON to binary, by the files' suffixes (docs/steps.md, "Forms")."""
    msg = load_message(src, message_type)
    save_message(msg, dst)
    return msg


def load_program(path: str | os.PathLike):
    program = load_message(path, milabot_pb2.StepProgram)
    if program.version != PROTOCOL_VERSION:
        raise MilabotError(
            f"{path}: step program version {program.version} is not supported "
            f"(this milabot reads version {PROTOCOL_VERSION})"
        )
    return program


def load_plan(path: str | os.PathLike):
    """A plan file (docs/plan.md), with its version and robots/programs pairing checked."""
    plan = load_message(path, plan_pb2.Plan)
    if plan.version != FILE_VERSION:
        raise MilabotError(
            f"{path}: plan file version {plan.version} is not supported "
            f"(this milabot reads version {FILE_VERSION})"
        )
    if len(plan.programs) != len(plan.robots):
        raise MilabotError(f"{path}: {len(plan.robots)} robots but {len(plan.programs)} step programs")
    for robot, program in zip(plan.robots, plan.programs, strict=True):
        if program.robot_id != robot.id:
            raise MilabotError(
                f"{path}: program for {program.robot_id!r} is in the place of robot {robot.id!r}"
            )
    return plan


def save_plan(plan, path: str | os.PathLike) -> None:
    if plan.version == 0:
        plan.version = FILE_VERSION
    save_message(plan, path)
