"""Setup files to `milabot plan`, and the robot model the twin draws."""

from __future__ import annotations

import json

import pytest

from milabot.errors import MilabotError
from milabot.proto import plan_pb2
from milabot.structure import load_proto_json
from milabot.twin.model import load_model, twin_model
from milabot.twin.replan import crop, plan_arguments, replan


def _box_setup(tmp_path, keep_blocks: bool):
    from milabot.cli import main

    plan = tmp_path / "box.json"
    assert main(["plan", "--box", "4x4x4", "--robots", "2", "-o", str(plan)]) == 0
    data = json.loads(plan.read_text())
    for k in ("programs", "schedule", "metrics", "stairRemovalOrder"):
        data.pop(k)
    if not keep_blocks:
        data["structure"].pop("blocks")
    setup = tmp_path / "setup.json"
    setup.write_text(json.dumps(data))
    return setup, data


@pytest.mark.parametrize("keep_blocks", [True, False])
def test_a_plans_own_setup_replans(tmp_path, keep_blocks):
    setup, data = _box_setup(tmp_path, keep_blocks)
    out = tmp_path / "out.json"
    assert replan(str(setup), str(out)) == 0
    plan = load_proto_json(out, plan_pb2.Plan())
    assert len(plan.programs) == 2 and plan.metrics.placements > 0
    assert (
        sum(1 for b in plan.structure.blocks if b.role == plan_pb2.BLOCK_STRUCTURE) == plan.metrics.placements
    )


def test_crop_shifts_blocks_and_feeds_into_a_tight_grid(tmp_path):
    setup_path, _ = _box_setup(tmp_path, True)
    from milabot.structure import Structure

    setup = load_proto_json(setup_path, plan_pb2.Plan())
    structure = Structure.from_proto(setup.structure)
    structure.blocks = [b for b in structure.blocks if b.role == "structure"]
    tight, shift = crop(structure)
    assert tight.grid.shape == (4, 4, 4) and tight.grid.count == 64
    assert min(b.origin[0] for b in tight.blocks) == 0 and shift[2] == 0
    args = plan_arguments(setup, tmp_path / "s.json", tmp_path / "o.json", shift[:2])
    feeds = next(a for a in args if a.startswith("--feeds="))[len("--feeds=") :].split(";")
    assert [tuple(int(v) for v in f.split(",")) for f in feeds] == [
        (f.cell.x - shift[0], f.cell.y - shift[1]) for f in setup.feeds
    ]
    assert args[args.index("--robots") + 1] == "2"


def test_setup_without_robots_is_refused(tmp_path):
    setup, data = _box_setup(tmp_path, True)
    data["robots"] = []
    setup.write_text(json.dumps(data))
    with pytest.raises(MilabotError, match="places no robot"):
        replan(str(setup), str(tmp_path / "o.json"))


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
