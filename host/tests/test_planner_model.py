"""Robot model file: derived stances and reach, and one-line errors for bad files."""

import json

import numpy as np
import pytest

from milabot.errors import MilabotError
from milabot.planner.astar import MoveSet, search
from milabot.planner.poses import DIRS, World, axis_of, body_cells
from milabot.planner.robot_model import DEFAULT_PATH, load_robot_model, parse_robot_model


def test_stances_derive_from_link_lengths():
    m = load_robot_model()
    assert m.reach_max_mm == pytest.approx(260.0)
    assert m.reach_min_mm == pytest.approx(127.0, abs=0.5)
    assert m.spacings(0) == [2, 3, 4]
    assert m.spacings(1) == [2, 3]
    assert m.spacings(2) == [2, 3]
    assert m.spacings(3) == []  # capped by max_climb_voxels
    assert m.carriers == 3


def test_longer_links_allow_longer_stances():
    data = json.loads(DEFAULT_PATH.read_text())
    data["geometry"]["link_a_mm"] = data["geometry"]["link_b_mm"] = 200.0
    m = parse_robot_model(data, "test")
    assert 5 in m.spacings(0)


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.pop("timing_ms"), "timing_ms"),
        (lambda d: d["timing_ms"].pop("stomp"), "stomp"),
        (lambda d: d.update(format="x"), "format"),
        (lambda d: d["geometry"].pop("link_a_mm"), "link_a_mm"),
    ],
)
def test_bad_model_is_named(edit, message):
    data = json.loads(DEFAULT_PATH.read_text())
    edit(data)
    with pytest.raises(MilabotError, match=message):
        parse_robot_model(data, "bad.json")


def _random_world(seed, size=22):
    m = load_robot_model()
    w = World((size, size, 8), m)
    rng = np.random.default_rng(seed)
    for _ in range(40 * (size // 22) ** 2):
        x, y = rng.integers(2, size - 4, 2)
        z = int(rng.integers(0, 4))
        ex, ey, ez = rng.integers(1, 4, 3)
        cells = np.array(
            [[i, j, k] for i in range(x, x + ex) for j in range(y, y + ey) for k in range(z + ez)]
        )
        w.solidify(cells)
    return w, rng


@pytest.mark.parametrize("size", [22, 44])  # 44: most poses take the flat-offset path
def test_vectorised_successors_match_the_reference_rules(size):
    w, rng = _random_world(3, size)
    ms = MoveSet(w)
    checked = 0
    for _ in range(20000):
        a = (int(rng.integers(1, size)), int(rng.integers(1, size)), int(rng.integers(0, 7)))
        h, d, dz = int(rng.integers(0, 4)), int(rng.integers(2, 5)), int(rng.integers(-2, 3))
        b = (a[0] + DIRS[h][0] * d, a[1] + DIRS[h][1] * d, a[2] + dz)
        if not w.valid_stance(a, b):
            continue
        checked += 1
        pose = (a, b)
        got = {(mv.swing, mv.kind, mv.target) for mv, _ in ms.successors(pose)}
        ref = set()
        for swing in (0, 1):
            s, an = pose[swing], pose[1 - swing]
            hh, dd = axis_of(an, s)
            off, kinds, _, _, sp = ms._candidates(hh, dd, s[2] - an[2])
            for o, k, spc in zip(off.tolist(), kinds, sp.tolist(), strict=True):
                t = (an[0] + o[0], an[1] + o[1], an[2] + o[2])
                if t[2] >= 0 and ms._ok(an, t, spc):
                    ref.add((swing, k, t))
        assert got == ref
        for _mv, nxt in ms.successors(pose):
            assert w.valid_stance(*nxt)
    assert checked > 30


def test_astar_walks_and_reports_unreachable_without_a_bound():
    m = load_robot_model()
    w = World((30, 12, 6), m)
    ms = MoveSet(w)
    start = ((2, 4, 0), (4, 4, 0))
    res = search(ms, start, lambda p: p[1][0] >= 24, (24.0, 4.0, 0.0), 0.0)
    assert res.path and res.path[-1][1][1][0] >= 24 and not res.bound_hit
    # a wall four voxels high across the world: no way over it
    wall = np.array([[14, j, k] for j in range(12) for k in range(6)])
    w.solidify(wall)
    res = search(ms, start, lambda p: p[1][0] >= 24, (24.0, 4.0, 0.0), 0.0)
    assert res.path is None and not res.bound_hit and res.expanded > 0


def test_body_cells_cover_both_feet_and_the_span():
    cells = body_cells((2, 2, 0), (6, 2, 0), 2)
    xs = {c[0] for c in cells}
    assert xs == {1, 2, 3, 4, 5, 6}


def test_search_proves_an_unreachable_goal_instead_of_exhausting_the_world():
    m = load_robot_model()
    w = World((40, 40, 10), m)
    ms = MoveSet(w)
    # a pillar 6 high: its top is a stand-able patch no swing (at most 2 up) can reach
    w.solidify(np.array([[i, j, k] for i in (20, 21) for j in (20, 21) for k in range(6)]))
    top = (21, 21, 6)
    assert w.can_stand(top)
    start = ((2, 4, 0), (4, 4, 0))

    def goal(p):
        return p[1] == top

    full = search(ms, start, goal, (21.0, 21.0, 6.0), 0.0)
    fast = search(ms, start, goal, (21.0, 21.0, 6.0), 0.0, prove_after=50, feet_goal=lambda: (None, {top}))
    assert full.path is None and fast.path is None and fast.proved and not full.proved
    assert fast.expanded == 50 < full.expanded
    # a reachable goal is not cut short by the check
    near = (30, 4, 0)
    res = search(
        ms,
        start,
        lambda p: p[1] == near,
        (30.0, 4.0, 0.0),
        0.0,
        prove_after=2,
        feet_goal=lambda: (None, {near}),
    )
    assert res.path is not None and not res.proved


def test_search_path_moves_are_successor_moves_and_sum_to_its_cost():
    # The search keeps plain (pose, cost, swing, kind) parents and builds Moves along the path
    # only: each must be a move MoveSet.successors offers from the pose before it.
    w, _ = _random_world(5, 44)
    ms = MoveSet(w)
    start = ((2, 4, 0), (4, 4, 0))
    res = search(ms, start, lambda p: p[1][0] >= 38, (38.0, 4.0, 0.0), 0.0)
    assert res.path
    prev, total = start, 0.0
    for mv, pose in res.path:
        offered = {(m.swing, m.kind, m.target, m.cost_s, nxt) for m, nxt in ms.successors(prev)}
        assert (mv.swing, mv.kind, mv.target, mv.cost_s, pose) in offered
        assert pose[mv.swing] == mv.target
        total += mv.cost_s
        prev = pose
    assert total == pytest.approx(res.cost_s)
