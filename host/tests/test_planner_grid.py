"""Planning does not depend on the empty grid around a structure; setup files (docs/twin.md)."""

import json

import numpy as np
import pytest
from test_planner_plan import MODEL, checked

from milabot.cli import main
from milabot.planner import make_plan
from milabot.planner.boxes import box_structure
from milabot.planner.feeds import Feed
from milabot.planner.simulate import simulate
from milabot.programs import to_dict
from milabot.structure import Block, Structure, VoxelGrid, proto_to_dict

SAME = ("placements", "stairs_blocks", "trips", "makespan_s", "infeasible")


def padded(structure: Structure, pad=(9, 5, 0), extra=(7, 12, 3)) -> Structure:
    """The same blocks in a bigger grid: `pad` empty cells before them, `extra` after."""
    g = structure.grid
    shape = tuple(n + p + e for n, p, e in zip(g.shape, pad, extra, strict=True))
    filled = np.zeros(shape, dtype=bool)
    filled[pad[0] : pad[0] + g.shape[0], pad[1] : pad[1] + g.shape[1], : g.shape[2]] = g.filled
    blocks = [
        Block(b.id, b.type, tuple(int(v) + p for v, p in zip(b.origin, pad, strict=True)), b.rotation)
        for b in structure.blocks
    ]
    origin = np.asarray(g.origin_mm, dtype=float) - np.asarray(pad) * g.pitch_mm
    return Structure(VoxelGrid(filled, g.pitch_mm, origin), blocks, "padded")


def same(a, b):
    assert {k: a.metrics[k] for k in SAME} == {k: b.metrics[k] for k in SAME}


@pytest.mark.parametrize("robots", [1, 2])
def test_padded_grid_plans_like_the_tight_one(robots):
    tight = box_structure(4, 4, 4)
    ref = checked(tight, robots=robots, carry=2)
    same(ref, checked(padded(tight), robots=robots, carry=2))
    # the plan's own structure (padded for stairs and feeds, stairs included) plans the same
    again = Structure.from_proto(ref.plan.structure)
    assert again.grid.shape[0] > 4
    same(ref, checked(again, robots=robots, carry=2))
    # the world frame is the same in millimetres whatever the padding
    assert list(again.grid.origin_mm) == list(ref.plan.structure.grid.origin_mm)


def test_padded_feeds_follow_the_structure():
    tight = box_structure(4, 4, 4)
    ref = checked(tight, robots=1, carry=2, feeds=[Feed("f", (5, 1))])
    res = checked(padded(tight, pad=(3, 2, 0)), robots=1, carry=2, feeds=[Feed("f", (8, 3))])
    same(ref, res)


def test_voxel_only_padded_structure_is_blocked_tight(tmp_path, capsys):
    tight = box_structure(4, 4, 4)
    p = padded(tight, pad=(12, 12, 0), extra=(12, 12, 0))
    p.blocks = []
    path = tmp_path / "voxels.json"
    p.save(path)
    out = tmp_path / "plan.json"
    assert main(["plan", str(path), "--robots", "1", "--carry", "2", "--json", "-o", str(out)]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["placements"] >= 4 and m["infeasible"] == []
    assert main(["simulate", str(out)]) == 0


def test_setup_file_feeds_and_start_poses(tmp_path, capsys):
    """A setup (a Plan with structure, feeds and robots, no programs) in a padded grid: the plan
    uses its feeds, the robots' start poses and carry."""
    ref = checked(box_structure(4, 4, 4), robots=2, carry=2)
    setup = to_dict(ref.plan)
    for key in ("programs", "schedule", "metrics", "stairRemovalOrder", "infeasible"):
        setup.pop(key, None)
    setup["carry"] = 1
    # move robot r1 one vertex away from the feed, still on the floor
    r1 = setup["robots"][0]["start"]
    for foot in ("footA", "footB"):
        r1[foot]["x"] = r1[foot].get("x", 0) - 1
    path = tmp_path / "setup.json"
    path.write_text(json.dumps(setup))
    out = tmp_path / "plan.json"
    assert main(["plan", str(path), "--json", "-o", str(out)]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["robots"] == 2 and m["placements"] == 4
    assert m["trips"] == 4 + m["stairs_blocks"]  # carry 1 (the setup's): one block a trip
    assert main(["simulate", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert [f["cell"] for f in plan["feeds"]] == [f["cell"] for f in setup["feeds"]]
    assert plan["structure"]["grid"]["originMm"] == setup["structure"]["grid"]["originMm"]
    assert plan["robots"][0]["start"]["footA"] == r1["footA"]
    assert plan["robots"][1]["start"] == setup["robots"][1]["start"]


def test_setup_errors(tmp_path, capsys):
    setup = to_dict(make_plan(box_structure(4, 4, 4), robots=1, carry=2).plan)
    setup["robots"][0]["feed"] = "nowhere"
    path = tmp_path / "setup.json"
    path.write_text(json.dumps(setup))
    assert main(["plan", str(path)]) == 2
    assert "nowhere" in capsys.readouterr().err
    setup = to_dict(make_plan(box_structure(4, 4, 4), robots=1, carry=2).plan)
    setup["robots"][0]["start"]["footA"]["z"] = 3  # in the air
    path.write_text(json.dumps(setup))
    assert main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    assert "start pose" in capsys.readouterr().err and not (tmp_path / "p.json").exists()


def test_plan_structure_round_trip_simulates():
    res = make_plan(padded(box_structure(4, 4, 4)), robots=1, carry=2)
    again = Structure.from_proto(res.plan.structure)
    assert simulate(res.plan, MODEL).violations == []
    assert proto_to_dict(again.to_proto())["grid"]["shape"] == list(res.plan.structure.grid.shape)


def column(levels: int) -> Structure:
    """A 2x2 column `levels` voxels high (2x2x2 blocks, a 1-high 2x2 on top when odd)."""
    from test_planner_cases import structure_from_blocks

    specs = [("2x2x2", (0, 0, z), 0) for z in range(0, levels - 1, 2)]
    if levels % 2:
        specs.append(("2x2", (0, 0, levels - 1), 0))
    return structure_from_blocks((2, 2, levels), specs)


@pytest.mark.parametrize("levels", [5, 9])
def test_odd_height_column_touching_the_grid_top(levels):
    """Regression (Arche.stl, 41 levels: IndexError at level 42): a stair raised to its highest
    top (the height rounded up to even, one above an odd-height grid) must fit the planning
    world; and the stair lane of a face narrower than a lane must not cover the feed."""
    from milabot.planner.poses import World
    from milabot.planner.stairs import Stair

    res = checked(column(levels), robots=1, carry=1)
    assert res.metrics["placements"] == len(column(levels).blocks) and res.infeasible == []
    nz = res.plan.structure.grid.shape[2]
    top = 2 * ((levels + 1) // 2)
    assert nz >= top + 2
    # every block of a stair raised to its highest top fits the world (solidify did not)
    world = World((12, 12, nz), MODEL)
    st = Stair(1, (1, -1), 10, (2, 6), top)
    while st.top < top:
        for b in st.raise_blocks(100):
            world.solidify(b.cells())
    assert world.stand[:, :, top].any()
