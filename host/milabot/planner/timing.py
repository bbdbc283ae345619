"""The time model: one documented duration per step kind, from the robot model's `timing_ms`.

A locomotion move costs release + move + grip; a pick of k blocks costs release + k picks +
grip; a placement costs release + place + stomp + grip. The durations are calibrated so that
one robot carrying two 4x2x2 blocks a trip builds the 4x4x4 cube (four 4x2x2, feed next to it)
at the paper's 4,394,000 mm3/min (docs/planner.md, "Time model").
"""

from __future__ import annotations

from .robot_model import RobotModel

PAPER_THROUGHPUT_MM3_PER_MIN = 4_394_000.0

MOVE_KEYS = {
    "MOVE_STEP_FULL": "step_full",
    "MOVE_STEP_HALF": "step_half",
    "MOVE_TURN_LEFT": "turn",
    "MOVE_TURN_RIGHT": "turn",
    "MOVE_CLIMB_UP": "climb_up",
    "MOVE_CLIMB_DOWN": "climb_down",
    "MOVE_TURN_CLIMB_UP": "turn_climb_up",
    "MOVE_TURN_CLIMB_DOWN": "turn_climb_down",
}


def move_cost_s(model: RobotModel, kind_name: str) -> float:
    """Seconds for one swing: release the foot, move it, grip it."""
    t = model.timing_ms
    return (t["release"] + t[MOVE_KEYS[kind_name]] + t["grip"]) / 1000.0


def pick_cost_s(model: RobotModel, count: int) -> float:
    t = model.timing_ms
    return (t["release"] + count * t["pick"] + t["grip"]) / 1000.0


def place_cost_s(model: RobotModel) -> float:
    t = model.timing_ms
    return (t["release"] + t["place"] + t["stomp"] + t["grip"]) / 1000.0


def min_move_cost_s(model: RobotModel) -> float:
    return min(move_cost_s(model, k) for k in MOVE_KEYS)


def throughput_mm3_per_min(voxels: int, pitch_mm: float, makespan_s: float) -> float:
    if makespan_s <= 0:
        return 0.0
    return voxels * pitch_mm**3 / makespan_s * 60.0
