"""The robot model the twin draws: read from protocol/robot/milabot_robot.json (the planner's file).

The page needs only a few numbers, so this module reduces the file to the twin's own small view
(docs/twin.md, "Robot model"): pitch_mm, geometry.ankle_height_mm, geometry.link_a_mm and
link_b_mm, the joint names in chain order and the carriers on leg A (docs/robot-model.md).
Missing fields fall back to the documented robot (65 mm pitch, 50 mm ankles, 140 + 140 mm links,
joints yaw_a pitch_a pitch_mid pitch_b yaw_b, three carriers).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import MilabotError

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_MODEL_PATH = REPO_ROOT / "protocol" / "robot" / "milabot_robot.json"

DEFAULT_MODEL = {
    "pitch_mm": 65.0,
    "ankle_height_mm": 50.0,
    "links_mm": [140.0, 140.0],
    "joints": ["yaw_a", "pitch_a", "pitch_mid", "pitch_b", "yaw_b"],
    "carriers": [{"leg": "a", "along": 0.25}, {"leg": "a", "along": 0.5}, {"leg": "a", "along": 0.75}],
}


def _number(value, name: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or value <= 0:
        raise MilabotError(f"robot model {source}: {name} must be a positive number, not {value!r}")
    return float(value)


def _lookup(data: dict, *names):
    """The first of `names` present in `data`; a dotted name looks into nested objects."""
    for name in names:
        node = data
        for part in name.split("."):
            if not isinstance(node, dict) or part not in node:
                node = None
                break
            node = node[part]
        if node is not None:
            return node
    return None


def twin_model(data: dict, source: str = "built-in") -> dict:
    """Reduce a robot model file's JSON to the fields the page uses."""
    model = {k: (list(v) if isinstance(v, list) else v) for k, v in DEFAULT_MODEL.items()}
    model["source"] = source
    pitch = _lookup(data, "pitch_mm", "lattice.pitch_mm")
    if pitch is not None:
        model["pitch_mm"] = _number(pitch, "pitch_mm", source)
    ankle = _lookup(data, "geometry.ankle_height_mm", "ankle_height_mm")
    if ankle is not None:
        model["ankle_height_mm"] = _number(ankle, "ankle_height_mm", source)
    links = _lookup(data, "links_mm")
    la, lb = _lookup(data, "geometry.link_a_mm"), _lookup(data, "geometry.link_b_mm")
    if la is not None or lb is not None:
        links = [la, lb]
    if links is not None:
        if not isinstance(links, list) or len(links) != 2:
            raise MilabotError(f"robot model {source}: expected two link lengths, got {links!r}")
        model["links_mm"] = [_number(v, "link length", source) for v in links]
    joints = data.get("joints")
    if joints is not None:
        names = [j.get("name") if isinstance(j, dict) else j for j in joints]
        if len(names) != 5 or not all(isinstance(n, str) for n in names):
            raise MilabotError(f"robot model {source}: expected five named joints, got {names!r}")
        model["joints"] = names
    carriers = data.get("carriers")
    if carriers is not None:
        if not isinstance(carriers, list) or not carriers:
            raise MilabotError(f"robot model {source}: carriers must be a non-empty list")
        out = []
        for n, c in enumerate(carriers):
            c = c if isinstance(c, dict) else {}
            offset = c.get("offset_pitches")
            if isinstance(offset, int | float) and not isinstance(offset, bool) and offset >= 0:
                # distance from the ankle A pitch axis along link A, drawn clear of the joints
                along = min(0.92, max(0.14, offset * model["pitch_mm"] / model["links_mm"][0]))
            else:
                along = c.get("along", (n + 1) / (len(carriers) + 1))
            if not isinstance(along, int | float) or not 0.0 <= along <= 1.0:
                along = (n + 1) / (len(carriers) + 1)
            out.append({"leg": str(c.get("leg", "a")).lower(), "along": float(along)})
        model["carriers"] = out
    return model


def load_model(path: str | Path | None = None) -> dict:
    """The twin's robot model from `path`, the repository's model file, or the built-in default."""
    if path is None:
        if not DEFAULT_MODEL_PATH.is_file():
            return twin_model({})
        path = DEFAULT_MODEL_PATH
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as error:
        raise MilabotError(f"cannot read robot model {path}: {error.strerror}") from None
    except json.JSONDecodeError as error:
        raise MilabotError(f"robot model {path} is not JSON: {error.msg} at line {error.lineno}") from None
    if not isinstance(data, dict):
        raise MilabotError(f"robot model {path} must be a JSON object")
    return twin_model(data, source=path.name)
