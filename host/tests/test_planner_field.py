"""The hop distance field heuristic (astar.HopField) and path reuse between trips."""

from __future__ import annotations

import numpy as np

from milabot.planner import make_plan
from milabot.planner.astar import HopField, MoveSet, search
from milabot.planner.boxes import box_structure
from milabot.planner.poses import World
from milabot.planner.robot_model import load_robot_model
from milabot.planner.simulate import simulate


def _world_with_step():
    m = load_robot_model()
    w = World((30, 14, 8), m)
    # a 2-high platform the robot must climb onto, and a wall to walk around
    w.solidify(np.array([[i, j, k] for i in range(18, 26) for j in range(3, 11) for k in range(2)]))
    w.solidify(np.array([[10, j, k] for j in range(0, 10) for k in range(6)]))
    return m, w, MoveSet(w)


def test_field_is_admissible_and_finds_the_same_cost():
    m, w, ms = _world_with_step()
    goal = ((21, 7, 2), (23, 7, 2))
    assert w.valid_stance(*goal)
    tmin = min(ms.cost.values())
    for start in (((2, 4, 0), (4, 4, 0)), ((4, 12, 0), (4, 10, 0)), ((14, 2, 0), (14, 6, 0))):
        assert w.valid_stance(*start)
        plain = search(ms, start, lambda p: p == goal, tuple(float(v) for v in goal[1]), 0.0, weight=1.0)
        field = HopField(ms, [start[0], start[1]], {goal[0]}, {goal[1]})
        assert plain.path
        # admissible: never more moves than the cheapest path has (each move costs >= tmin)
        for _mv, p in plain.path:
            assert field.cost_s(p) is not None
        got = field.cost_s(start)
        assert tmin <= got <= plain.cost_s + 1e-9
        assert field.cost_s(goal) == 0
        fast = search(
            ms,
            start,
            lambda p: p == goal,
            tuple(float(v) for v in goal[1]),
            0.0,
            weight=1.0,
            feet_goal=lambda: ({goal[0]}, {goal[1]}),
            field_after=0,
            field_weight=1.0,
        )
        assert fast.heuristic == "field"
        assert abs(fast.cost_s - plain.cost_s) < 1e-6
        assert fast.expanded <= plain.expanded


def test_field_and_manhattan_plans_both_pass_simulate():
    model = load_robot_model()
    s = box_structure(8, 8, 8)
    got = {}
    for heuristic in ("field", "manhattan"):
        res = make_plan(s, robots=2, carry=3, heuristic=heuristic)
        assert not res.infeasible
        assert res.metrics["heuristic"] == heuristic
        assert simulate(res.plan, model).violations == []
        got[heuristic] = res.metrics
    assert got["manhattan"]["searches"]["field"] == 0
    assert got["field"]["placements"] == got["manhattan"]["placements"]
    assert got["field"]["states_expanded"] <= got["manhattan"]["states_expanded"]


def test_shared_stairs_use_fewer_stair_blocks_and_pass_simulate():
    model = load_robot_model()
    s = box_structure(8, 8, 8)
    own = make_plan(s, robots=2, carry=3)
    shared = make_plan(s, robots=2, carry=3, share_stairs=True)
    for res in (own, shared):
        assert not res.infeasible and res.metrics["placements"] == own.metrics["placements"]
        assert simulate(res.plan, model).violations == []
    assert 0 < shared.metrics["stairs_blocks"] < own.metrics["stairs_blocks"]
    stairs = {b.id for b in shared.plan.structure.blocks if b.role == 1}
    assert sorted(shared.plan.stair_removal_order) == sorted(stairs)
    # the one stair is the candidate with the least walk, and every stair block lies in its lane
    info = shared.metrics["shared_stair"]
    assert info["side"] in ("-y", "+y", "-x", "+x") and own.metrics["shared_stair"] is None
    walk = shared.metrics["stair_walk_voxels"]
    assert walk["shared"] > 0 and walk["own"] > 0
    axis = 0 if info["side"] in ("-y", "+y") else 1
    lo, hi = info["lane"]
    for b in shared.plan.structure.blocks:
        if b.role == 1:
            o = (b.origin.x, b.origin.y)[axis]
            assert lo <= o < hi


def test_shared_stair_minimises_the_walk():
    from milabot.planner import plan as planmod

    s = box_structure(8, 8, 4)
    picked = []
    orig = planmod._robot_walk

    def spy(st, *a):
        w = orig(st, *a)
        picked.append((st.side, st.lane, w))
        return w

    planmod._robot_walk = spy
    try:
        res = make_plan(s, robots=2, carry=3, share_stairs=True)
    finally:
        planmod._robot_walk = orig
    totals: dict = {}
    for side, lane, w in picked[2:]:  # the first two are the own stairs' walks
        totals[(side, tuple(lane))] = totals.get((side, tuple(lane)), 0.0) + w
    assert len(totals) > 2
    info = res.metrics["shared_stair"]
    best = min(totals.values())
    side = {v: k for k, v in planmod.SIDE_NAMES.items()}[info["side"]]
    assert totals[(side, tuple(info["lane"]))] == best
    assert simulate(res.plan, load_robot_model()).violations == []
