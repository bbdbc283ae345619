"""End to end on software robots: plans from the planner, run over the WebSocket by the real robot
client on milabot-sim (the real master, joint and gripper cores on simulated hardware). Skipped when
milabot-sim is not built (MILABOT_BUILD_DIR, default ./build).

Whatever happens (bus faults, dropped connections), no block may be placed twice, skipped or
misplaced and no robot may fall: a robot either finishes or holds safely on its gripped foot."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from milabot.commands import demo
from milabot.errors import MilabotError


def _build_dir() -> Path:
    return Path(os.environ.get("MILABOT_BUILD_DIR") or Path(__file__).resolve().parents[2] / "build")


try:
    demo.find_sim(_build_dir())
    HAVE_SIM = True
except MilabotError:
    HAVE_SIM = False

# Every run is bounded in wall-clock time: a robot that waits forever (a sync nobody releases, a
# lost event) fails the test instead of hanging the suite. The signal method raises in the test's
# own thread, so the software robots' context manager still stops milabot-sim. The bound catches
# hangs, not slowness: the bench takes about 40-60 s of wall time alone and hit 90 s on a machine
# loaded by other jobs, so it has room.
E2E_TIMEOUT_S = 300

pytestmark = [
    pytest.mark.skipif(not HAVE_SIM, reason="milabot-sim is not built (MILABOT_BUILD_DIR)"),
    pytest.mark.timeout(E2E_TIMEOUT_S, method="signal"),
]


@pytest.fixture(scope="module")
def cube_plan():
    from milabot.planner import make_plan
    from milabot.planner.boxes import box_structure

    return make_plan(box_structure(4, 4, 4), robots=1, carry=2).plan


def run(plan, tmp_path, **faults):
    return demo.run_on_sim(plan, tmp_path, faults=faults or None, build_dir=_build_dir())


def assert_safe(plan, rec):
    state = rec["state"]
    cmp = demo.compare(plan, state)
    assert cmp["placed_twice"] == [], cmp
    assert cmp["misplaced"] == [], cmp
    assert cmp["not_in_plan"] == [], cmp
    assert cmp["in_order"], cmp  # what each robot placed is the start of its placements
    assert state["falls"] == 0
    for r in state["robots"]:
        assert r["modules_found"] == 10
        assert not r["fallen"]
        if r["mode"] != "IDLE":  # stopped early: it holds, hanging on its gripped foot (a fault
            # in mid-swing holds the swinging foot open in the air: docs/master.md)
            assert r["mode"] in ("FAULT", "HOLDING", "PAUSED"), r["mode"]
            assert any(f["attached"] for f in r["feet"]), r["feet"]
    return cmp


def test_world_for_plan_lists_every_block_feed_and_robot(cube_plan):
    w = demo.world_for_plan(cube_plan)
    assert w["format"] == "milabot-sim-world"
    assert sorted(b["id"] for b in w["blocks"]) == sorted(b.id for b in cube_plan.structure.blocks)
    assert all(b["size"] == [2, 4, 2] for b in w["blocks"])  # the cube is four 4x2x2
    assert [r["id"] for r in w["robots"]] == [r.id for r in cube_plan.robots]
    assert len(w["feeds"]) == len(cube_plan.feeds)


def test_a_bad_world_file_is_one_clear_error(tmp_path):
    world = {"format": "milabot-sim-world", "version": 1, "robots": [{"id": "r", "foot_a": [0, 0]}]}
    with pytest.raises(MilabotError, match=r"robots\[0\]\.foot_a"):
        with demo.SoftwareRobots(world, bytes(16), tmp_path, build_dir=_build_dir()):
            pass


def test_cube_with_one_robot_is_built_as_planned(cube_plan, tmp_path):
    rec = run(cube_plan, tmp_path)
    cmp = assert_safe(cube_plan, rec)
    assert rec["errors"] == {r.id: "" for r in cube_plan.robots}, rec["errors"]
    assert cmp["matches"], cmp  # all four 4x2x2 placed once, where and how the plan says
    assert cmp["placed"] == cmp["planned"] == 4
    robot = rec["state"]["robots"][0]
    assert robot["mode"] == "IDLE", robot["mode"]
    assert all(f["attached"] for f in robot["feet"])


def test_cube_with_bus_faults_and_dropped_connections_holds_or_completes(cube_plan, tmp_path):
    rec = run(cube_plan, tmp_path, nack=0.01, corrupt=0.01, drop_per_min=3, seed=7)
    state = rec["state"]
    r = state["robots"][0]
    assert r["faults_injected"]["nacks"] > 0 and r["faults_injected"]["corruptions"] > 0
    assert r["master"]["rewrites"] + r["master"]["rereads"] > 0  # the master recovered them
    assert_safe(cube_plan, rec)
    assert state["blocks"], "the faults stopped the robot before its first block"


def test_module_resets_make_the_robot_hold(cube_plan, tmp_path):
    rec = run(cube_plan, tmp_path, reset_per_min=6, seed=3)
    state = rec["state"]
    assert_safe(cube_plan, rec)
    if state["robots"][0]["faults_injected"]["resets"]:
        assert state["robots"][0]["mode"] in ("FAULT", "IDLE")


def test_bench_with_two_robots_is_built_as_planned(tmp_path):
    from milabot import shapes
    from milabot.blocking import block_structure
    from milabot.planner import make_plan
    from milabot.voxel import voxelize

    grid, _ = voxelize(shapes.bench(), pitch_mm=65.0)
    plan = make_plan(block_structure(grid, pattern="hierarchical"), robots=2, carry=2).plan
    rec = run(plan, tmp_path, nack=0.005, corrupt=0.005, seed=11)
    cmp = assert_safe(plan, rec)
    assert len(rec["state"]["robots"]) == 2
    assert cmp["infeasible"] == [], cmp  # the planner plans the whole bench
    assert rec["errors"] == {r.id: "" for r in plan.robots}, rec["errors"]
    assert cmp["matches"], cmp  # every block, stairs too, placed once where the plan says
    assert [r["mode"] for r in rec["state"]["robots"]] == ["IDLE", "IDLE"]
