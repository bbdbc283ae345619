"""`milabot plan` and `milabot simulate` end to end, and the paper's calibration case."""

import json

import pytest
from test_planner_cases import bench, bridge, floating, overhang, staircase

from milabot.cli import main
from milabot.errors import MilabotError
from milabot.planner import make_plan
from milabot.planner.boxes import box_structure, parse_box
from milabot.planner.feeds import Feed, partition
from milabot.planner.robot_model import load_robot_model
from milabot.planner.simulate import simulate
from milabot.planner.timing import PAPER_THROUGHPUT_MM3_PER_MIN
from milabot.programs import validate

MODEL = load_robot_model()


def checked(structure, **kw):
    res = make_plan(structure, **kw)
    rep = simulate(res.plan, MODEL)
    assert [v.line() for v in rep.violations] == []
    assert rep.makespan_s == pytest.approx(res.metrics["makespan_s"], abs=1e-3)
    for p in res.plan.programs:
        assert validate(p, MODEL.stances) == []
    return res


def test_cube_calibration_cli(capsys, tmp_path):
    out = tmp_path / "plan.json"
    assert main(["plan", "--box", "4x4x4", "--robots", "1", "--carry", "2", "--json", "-o", str(out)]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["placements"] == 4 and m["trips"] == 2 and m["stairs_blocks"] == 0
    assert m["throughput_mm3_per_min"] == pytest.approx(PAPER_THROUGHPUT_MM3_PER_MIN, rel=0.05)
    for key in ("robots", "makespan_s", "states_expanded", "seconds", "infeasible"):
        assert key in m
    assert m["infeasible"] == []
    assert main(["simulate", str(out)]) == 0


def test_box_blocker():
    s = box_structure(4, 4, 4)
    assert [b.type for b in s.blocks] == ["4x2x2"] * 4
    assert [b.rotation for b in s.blocks] == [0, 0, 1, 1]  # layers cross
    from milabot.planner.sequence import analyse

    for only in (None, "1x1", "2x2x2", "4x2x2"):
        s = box_structure(5, 3, 3, only=only)
        assert s.grid.count == 45 and sum(b.block_type.voxels for b in s.blocks) == 45
        assert analyse(s).infeasible == {}  # no overlaps, nothing floating
    with pytest.raises(MilabotError, match="4x4"):
        parse_box("4x4")


def test_staircase_is_built_in_order():
    res = checked(staircase(), robots=1, carry=2)
    assert res.metrics["placements"] == 6 and res.infeasible == []


def test_overhang_goes_after_its_anchor():
    res = checked(overhang(), robots=1, carry=1)
    placed = [s.block_id for s in res.plan.schedule if s.block_id and s.end_s - s.start_s > 0]
    order = [b for i, b in enumerate(placed) if b not in placed[:i]]
    assert res.infeasible == [] and order.index(3) > order.index(2)


def test_bridge_goes_in_together():
    res = checked(bridge(), robots=1, carry=2)
    assert res.infeasible == []
    prog = res.plan.programs[0]
    kinds = [(s.WhichOneof("action"), s.place.block_id if s.HasField("place") else 0) for s in prog.steps]
    i3 = kinds.index(("place", 5))
    i4 = kinds.index(("place", 6))
    between = {k for k, _ in kinds[min(i3, i4) + 1 : max(i3, i4)]}
    assert "move" not in between and "pick" not in between
    # the cantilevers beside the legs' plates (4 and 7) are placed before the pair hanging between
    placed = [b for _, b in kinds if b]
    assert placed.index(4) < placed.index(5) and placed.index(7) < placed.index(5)
    # one block a trip cannot close the seat: both blocks of the pair reported, not planned
    res = make_plan(bridge(), robots=1, carry=1)
    bad = {i["block"]: i["reason"] for i in res.infeasible}
    assert set(bad) == {5, 6} and "together" in bad[5] and "together" in bad[6]
    rep = simulate(res.plan, MODEL)
    assert [v.line() for v in rep.violations] == []


def test_simulate_catches_an_incomplete_together_group():
    res = make_plan(bridge(), robots=1, carry=2)
    prog = res.plan.programs[0]
    steps = list(prog.steps)
    i = next(k for k, s in enumerate(steps) if s.HasField("place") and s.place.block_id == 6)
    # drop the second placement of the pair (release, place, stomp, grip) and its pick
    del prog.steps[i - 1 : i + 3]
    rep = simulate(res.plan, MODEL)
    assert any("together-group" in v.message and "never completed" in v.message for v in rep.violations)


def test_the_demo_bench_with_two_robots_is_whole():
    """milabot.shapes.bench() (the structure `milabot demo` builds): each robot climbs its own
    stair against a leg, builds that leg's second tier and its half of the seat, and the two
    seat cantilevers meet in the middle."""
    from milabot import shapes
    from milabot.blocking import block_structure
    from milabot.voxel import voxelize

    grid, _ = voxelize(shapes.bench(), pitch_mm=65.0)
    res = checked(block_structure(grid, pattern="hierarchical"), robots=2, carry=2)
    assert res.infeasible == [] and res.metrics["placements"] == 12
    placer = {}
    for s in res.plan.schedule:
        if s.block_id:
            placer.setdefault(s.block_id, s.robot)
    blocks = {b.id: b for b in res.plan.structure.blocks if b.role == 0}
    xs = {r: [blocks[b].origin.x for b in placer if b in blocks and placer[b] == r] for r in ("r1", "r2")}
    assert xs["r1"] and xs["r2"]
    # one robot per end: r1 builds the -x half, r2 the +x half, and they meet mid-seat
    mid = min(blocks[b].origin.x for b in blocks) + 6
    assert max(xs["r1"]) < mid <= min(xs["r2"])


def test_reach_checks_the_hover_point_too():
    m = MODEL
    assert m.hover_lift == 0.5 and m.pick_height == 1.5
    # 4 pitches level is within reach, but the master comes down onto it from half a pitch above
    assert m.in_reach(4.0, 0.0, 0.0) and not m.drop_in_reach(4.0, 0.0, 0.0)
    assert m.drop_in_reach(3.0, 0.0, 2.0)
    # the pick point is 1.5 pitches over the feed floor, its hover 2.0
    assert m.pick_in_reach(3.0, 0.0, 0.0) and not m.pick_in_reach(3.6, 0.0, 0.0)


def test_two_robots_meet_in_the_middle_of_a_bench():
    res = checked(bench(), robots=2, carry=2)
    assert res.infeasible == []
    by_robot = {}
    for s in res.plan.schedule:
        if s.block_id:
            by_robot.setdefault(s.robot, set()).add(s.block_id)
    assert len(by_robot) == 2 and all(by_robot.values())


@pytest.mark.parametrize("robots", [2, 4])
def test_several_robots_on_a_box(robots):
    res = checked(box_structure(8, 8, 4), robots=robots, carry=2)
    assert res.metrics["placements"] == 16 and res.metrics["robots"] == robots
    assert len(res.plan.programs) == robots


def test_shared_feed_and_shared_stairs():
    res = checked(box_structure(8, 8, 4), robots=2, carry=2, shared_feed=True)
    assert len(res.plan.feeds) == 1 and len(res.plan.feeds[0].robots) == 2
    res = checked(box_structure(8, 8, 6), robots=2, carry=2, share_stairs=True)
    assert res.metrics["placements"] > 0


def test_stairs_are_built_and_removable():
    res = checked(box_structure(8, 8, 8), robots=1, carry=2)
    assert res.metrics["stairs_blocks"] > 0
    assert sorted(res.plan.stair_removal_order) == sorted(
        b.id for b in res.plan.structure.blocks if b.role == 1
    )


def test_partition_ties_alternate():
    import numpy as np

    feeds = [Feed("a", (-2, 0)), Feed("b", (4, 0))]
    centres = np.array([[1.5, 0.5], [1.5, 0.5], [1.5, 0.5], [0.5, 0.5]])
    assert partition(centres, feeds).tolist() == [0, 1, 0, 0]


def test_bad_inputs_are_reported_and_leave_no_file(tmp_path, capsys):
    s = floating()
    path = tmp_path / "s.json"
    s.save(path)
    out = tmp_path / "plan.json"
    assert main(["plan", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "block 2" in err and "floating" in err
    assert not out.exists()
    assert main(["plan", "--box", "4x4x4", "--feeds", "1,1"]) == 2
    assert "inside the structure" in capsys.readouterr().err
    assert main(["plan", "--box", "8x8x4", "--robots", "2", "--feeds=-3,1"]) == 2
    assert "feeds" in capsys.readouterr().err
    assert main(["plan", "--box", "4x4x4", "--carry", "4"]) == 2
    assert main(["plan"]) == 2


def test_simulate_catches_a_broken_plan(tmp_path, capsys):
    res = make_plan(box_structure(4, 4, 4), robots=1, carry=2)
    plan = res.plan
    prog = plan.programs[0]
    # drop the block of the first trip's first placement onto the second layer: unsupported
    for s in prog.steps:
        if s.HasField("place") and s.place.block_id == 3:
            s.place.block_id = 3
    places = [s for s in prog.steps if s.HasField("place")]
    places[0].place.block_id, places[2].place.block_id = places[2].place.block_id, places[0].place.block_id
    rep = simulate(plan, MODEL)
    assert rep.violations and any(
        "not supported" in v.message or "carrier" in v.message for v in rep.violations
    )
    from milabot.programs import save_plan

    path = tmp_path / "bad.json"
    save_plan(plan, path)
    assert main(["simulate", str(path)]) == 1
    assert "robot r1 step" in capsys.readouterr().out


def test_a_plate_beside_a_taller_block_is_a_cantilever_and_floating_blocks_name_their_support():
    from test_planner_cases import structure_from_blocks

    from milabot.planner.sequence import analyse

    # a 2-high block on the floor and a 1-high plate beside its upper level (the arch's steps)
    s = structure_from_blocks((4, 4, 2), [("4x2x2", (0, 0, 0), 1), ("2x4", (0, 2, 1), 1)])
    a = analyse(s)
    assert a.infeasible == {} and a.depth[2] == 1
    res = checked(s, robots=1, carry=1)
    assert res.infeasible == []
    # the floating block of floating(): the support it would need under it
    a = analyse(floating())
    assert "temporary support 4 voxels high from level 0" in a.infeasible[2]


def test_eval_carrying_prints_its_table(tmp_path, capsys):
    assert (
        main(["eval", "carrying", "--size", "4", "--types", "4x2x2", "--out", str(tmp_path / "c.png")]) == 0
    )
    out = capsys.readouterr().out
    assert "infeas" in out and (tmp_path / "c.png").exists()
    assert len([line for line in out.splitlines() if line.strip().startswith("4x2x2")]) == 3
