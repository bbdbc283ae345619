"""Setup files to `milabot plan`, and the robot model the twin draws."""

from __future__ import annotations

import json
import subprocess

import pytest

from milabot.errors import MilabotError
from milabot.proto import plan_pb2
from milabot.structure import load_proto_json
from milabot.twin.model import load_model, twin_model
from milabot.twin.server import default_planner_cmd


def _box_setup(tmp_path, keep_blocks: bool):
    from milabot.cli import main

    plan = tmp_path / "box.json"
    assert main(["plan", "--box", "4x4x4", "--robots", "2", "-o", str(plan)]) == 0
    data = json.loads(plan.read_text())
    for k in ("programs", "schedule", "metrics", "stairRemovalOrder"):
        data.pop(k)
    if not keep_blocks:
        data["structure"].pop("blocks")
        data["structure"].pop("blockTypes", None)
    setup = tmp_path / "setup.json"
    setup.write_text(json.dumps(data))
    return setup, data


def _replan(setup, out):
    return subprocess.run(default_planner_cmd(setup, out), capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("keep_blocks", [True, False])
def test_a_plans_own_setup_replans_through_milabot_plan(tmp_path, keep_blocks):
    """The twin's setup (padded grid, stair blocks, or voxels only) goes to `milabot plan` as is."""
    setup, data = _box_setup(tmp_path, keep_blocks)
    data["carry"] = 1
    setup.write_text(json.dumps(data))
    out = tmp_path / "out.json"
    r = _replan(setup, out)
    assert r.returncode == 0, r.stderr
    plan = load_proto_json(out, plan_pb2.Plan())
    assert len(plan.programs) == 2 and plan.metrics.placements > 0 and plan.carry == 1
    assert (
        sum(1 for b in plan.structure.blocks if b.role == plan_pb2.BLOCK_STRUCTURE) == plan.metrics.placements
    )
    # the robots start where the setup put them, drawing from its feeds (compared in millimetres:
    # the planner may re-grid a voxel-only structure)
    given = load_proto_json(setup, plan_pb2.Plan())

    def world(p):
        g = p.structure.grid

        def mm(v):
            cell = (v.x, v.y, v.z)
            return tuple(round(o + c * g.pitch_mm, 3) for o, c in zip(g.origin_mm, cell, strict=True))

        robots = {r.id: (mm(r.start.foot_a), mm(r.start.foot_b), r.start.anchored, r.feed) for r in p.robots}
        return robots, {f.id: mm(f.cell) for f in p.feeds}

    assert world(plan) == world(given)


def test_planner_failure_reaches_the_page_as_its_last_line(tmp_path):
    setup, data = _box_setup(tmp_path, True)
    data["carry"] = 7
    setup.write_text(json.dumps(data))
    r = _replan(setup, tmp_path / "o.json")
    assert r.returncode == 2 and "carry" in r.stderr.strip().splitlines()[-1]


def test_model_reads_the_planners_file_and_checks_fields(tmp_path):
    model = load_model()
    assert model["pitch_mm"] == 65.0 and model["ankle_height_mm"] == 50.0
    assert model["links_mm"] == [140.0, 140.0]
    assert model["joints"] == ["yaw_a", "pitch_a", "pitch_mid", "pitch_b", "yaw_b"]
    assert len(model["carriers"]) == 3 and all(c["leg"] == "a" for c in model["carriers"])
    alongs = [c["along"] for c in model["carriers"]]
    assert alongs == sorted(alongs) and 0 < alongs[0] < alongs[-1] < 1
    assert twin_model({})["links_mm"] == [140.0, 140.0]
    with pytest.raises(MilabotError, match="two link lengths"):
        twin_model({"links_mm": [1, 2, 3]})
    with pytest.raises(MilabotError, match="ankle_height_mm must be a positive number"):
        twin_model({"geometry": {"ankle_height_mm": -1}})
    with pytest.raises(MilabotError, match="five named joints"):
        twin_model({"joints": ["a"]})
    bad = tmp_path / "m.json"
    bad.write_text("{nope")
    with pytest.raises(MilabotError, match="is not JSON"):
        load_model(bad)
