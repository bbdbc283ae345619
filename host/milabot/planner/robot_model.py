"""The robot model file (protocol/robot/milabot_robot.json, docs/robot-model.md) as a dataclass.

Every limit the planner uses (stances, moves, placement reach, durations) derives from it.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from ..errors import MilabotError
from ..programs import ROBOT_MODEL_PATH, StanceLimits

DEFAULT_PATH = ROBOT_MODEL_PATH

TIMING_KEYS = (
    "release",
    "grip",
    "step_full",
    "step_half",
    "turn",
    "climb_up",
    "climb_down",
    "turn_climb_up",
    "turn_climb_down",
    "pick",
    "place",
    "stomp",
    "wait_sync",
    "home",
)


@dataclass(frozen=True)
class RobotModel:
    pitch_mm: float
    link_a_mm: float
    link_b_mm: float
    ankle_height_mm: float
    reach_margin_mm: float
    mid_bend_rad: float
    foot_footprint: int
    foot_clearance: int
    max_climb: int
    hover_lift: float  # voxels: the master's hover above a drop point (and above the higher patch)
    pick_height: float  # voxels: the sole's height over the feed floor when it takes a block
    carriers: int
    timing_ms: dict[str, int]
    masses_g: dict[str, float]
    path: str = ""
    stances: StanceLimits = field(default=None, repr=False)  # type: ignore[assignment]

    @property
    def reach_max_mm(self) -> float:
        return self.link_a_mm + self.link_b_mm - self.reach_margin_mm

    @property
    def reach_min_mm(self) -> float:
        la, lb = self.link_a_mm, self.link_b_mm
        return math.sqrt(la * la + lb * lb + 2.0 * la * lb * math.cos(self.mid_bend_rad))

    @property
    def reach_max(self) -> float:
        """In pitches."""
        return self.reach_max_mm / self.pitch_mm

    @property
    def reach_min(self) -> float:
        return self.reach_min_mm / self.pitch_mm

    def allows(self, spacing: int, dz: int) -> bool:
        return self.stances.allows(spacing, dz)

    def spacings(self, dz: int) -> list[int]:
        return sorted(d for d, z in self.stances.allowed if z == abs(dz))

    def in_reach(self, dx: float, dy: float, dz: float) -> bool:
        """Whether a point (dx, dy, dz) pitches from the anchored ankle is within the arm's reach."""
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        return self.reach_min - 1e-9 <= dist <= self.reach_max + 1e-9

    def drop_in_reach(self, dx: float, dy: float, dz: float) -> bool:
        """Whether leg A can serve a point (dx, dy, dz) pitches from the anchored foot B's sole (a
        block's top centre, or the pick point over the feed): the master swings the sole over it
        at `hover_lift` above and comes down onto it, so both the hover point and the point itself
        must be within reach (the ankle heights cancel: both soles are flat)."""
        return self.in_reach(dx, dy, dz) and self.in_reach(dx, dy, dz + self.hover_lift)

    def pick_in_reach(self, dx: float, dy: float, dz_floor: float) -> bool:
        """Whether a feed cell whose centre is (dx, dy) from foot B, with its floor dz_floor below
        foot B's level (-z of foot B), can be picked from: the sole goes over the cell's centre at
        `pick_height` above the floor."""
        return self.drop_in_reach(dx, dy, dz_floor + self.pick_height)

    def duration_s(self, key: str) -> float:
        return self.timing_ms[key] / 1000.0


def _get(d: dict, key: str, where: str):
    try:
        return d[key]
    except (KeyError, TypeError):
        raise MilabotError(f"robot model: missing key {where}{key}") from None


def parse_robot_model(data: dict, path: str = "") -> RobotModel:
    if _get(data, "format", "") != "milabot-robot":
        raise MilabotError(f"robot model {path}: format is not 'milabot-robot'")
    if _get(data, "version", "") != 1:
        raise MilabotError(f"robot model {path}: version {data['version']} is not supported (1)")
    geo = _get(data, "geometry", "")
    names = [j.get("name") for j in _get(data, "joints", "")]
    if names != ["yaw_a", "pitch_a", "pitch_mid", "pitch_b", "yaw_b"]:
        raise MilabotError(f"robot model {path}: joints must be yaw_a, pitch_a, pitch_mid, pitch_b, yaw_b")
    timing = _get(data, "timing_ms", "")
    missing = [k for k in TIMING_KEYS if k not in timing]
    if missing:
        raise MilabotError(f"robot model {path}: timing_ms lacks {', '.join(missing)}")
    try:
        model = RobotModel(
            pitch_mm=float(_get(data, "pitch_mm", "")),
            link_a_mm=float(_get(geo, "link_a_mm", "geometry.")),
            link_b_mm=float(_get(geo, "link_b_mm", "geometry.")),
            ankle_height_mm=float(_get(geo, "ankle_height_mm", "geometry.")),
            reach_margin_mm=float(_get(geo, "reach_margin_mm", "geometry.")),
            mid_bend_rad=float(data["joints"][2]["max_rad"]),
            foot_footprint=max(int(v) for v in _get(geo, "foot_footprint_voxels", "geometry.")),
            foot_clearance=int(_get(geo, "foot_clearance_voxels", "geometry.")),
            max_climb=int(_get(geo, "max_climb_voxels", "geometry.")),
            hover_lift=float(_get(geo, "hover_lift_voxels", "geometry.")),
            pick_height=float(_get(geo, "pick_height_voxels", "geometry.")),
            carriers=len(_get(data, "carriers", "")),
            timing_ms={k: int(timing[k]) for k in TIMING_KEYS},
            masses_g={k: float(v) for k, v in _get(data, "masses_g", "").items()},
            path=str(path),
            stances=StanceLimits.from_robot_model(data),
        )
    except (TypeError, ValueError) as error:
        raise MilabotError(f"robot model {path}: bad value: {error}") from None
    if model.foot_footprint != 2:
        raise MilabotError(f"robot model {path}: only 2x2 feet are supported")
    if not model.stances.allowed:
        raise MilabotError(f"robot model {path}: the links allow no stance at all")
    return model


def load_robot_model(path: str | os.PathLike | None = None) -> RobotModel:
    """Load the robot model (default: $MILABOT_ROBOT or protocol/robot/milabot_robot.json)."""
    path = Path(path or os.environ.get("MILABOT_ROBOT") or DEFAULT_PATH)
    return _load(str(path))


@lru_cache(maxsize=8)
def _load(path: str) -> RobotModel:
    try:
        data = json.loads(Path(path).read_text())
    except OSError as error:
        raise MilabotError(f"cannot read robot model {path}: {error.strerror}") from None
    except json.JSONDecodeError as error:
        raise MilabotError(f"robot model {path} is not valid JSON: {error}") from None
    return parse_robot_model(data, path)
