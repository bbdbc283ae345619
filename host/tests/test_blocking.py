import numpy as np
import pytest

from milabot import shapes
from milabot.blocking import SINGLE_PATTERNS, block_structure, resolve_type, summarize
from milabot.blocking import layer as layer_mod
from milabot.errors import MilabotError
from milabot.structure import BLOCK_TYPES, Structure, VoxelGrid
from milabot.voxel import voxelize


def check_valid(structure: Structure, original: np.ndarray, cover_all: bool = True):
    """Blocks tile exactly what they claim; rests_on and overhang agree with the cells."""
    owner = np.full(original.shape, -1)
    for b in structure.blocks:
        c = b.cells()
        assert np.all(original[c[:, 0], c[:, 1], c[:, 2]]), f"block {b.id} covers an empty cell"
        assert np.all(owner[c[:, 0], c[:, 1], c[:, 2]] == -1), f"block {b.id} overlaps another"
        owner[c[:, 0], c[:, 1], c[:, 2]] = b.id
    if cover_all:
        assert np.array_equal(owner >= 0, original)
    assert np.array_equal(structure.grid.filled, owner >= 0)
    for b in structure.blocks:
        ex, ey, _ = b.extent
        if b.layer == 0:
            assert b.rests_on == [] and not b.overhang
            continue
        under = owner[b.origin[0] : b.origin[0] + ex, b.origin[1] : b.origin[1] + ey, b.layer - 1]
        ids = sorted({int(v) for v in under.ravel() if v >= 0})
        assert b.rests_on == ids
        assert b.overhang == (not ids)
    return owner


def test_four_cube_is_four_big_blocks():
    s = block_structure(VoxelGrid(np.ones((4, 4, 4), dtype=bool)))
    assert s.block_counts() == {"4x2x2": 4}
    check_valid(s, np.ones((4, 4, 4), dtype=bool))
    top = [b for b in s.blocks if b.layer == 2]
    assert len(top) == 2 and all(len(b.rests_on) == 2 for b in top)  # staggered: bridges the seam
    m = summarize(s)
    assert m["interlock"] == pytest.approx(0.5)
    assert m["interlock_above_floor"] == pytest.approx(1.0)
    assert m["block_count"] == 4 and m["unconnected"] == [] and m["overhangs"] == []


@pytest.mark.parametrize("name", ["sphere", "torus", "arch", "l-shape", "bench"])
def test_hierarchical_covers_every_voxel_once(name):
    grid, _ = voxelize(shapes.SHAPES[name]())
    s = block_structure(grid)
    check_valid(s, grid.filled)
    assert len(s.blocks) < grid.count
    assert summarize(s)["unconnected"] == []


def test_bench_blocks_well():
    grid, _ = voxelize(shapes.bench())
    s = block_structure(grid, overhang_style="base-plate")
    m = summarize(s)
    assert m["covered_voxels"] == 192
    assert m["block_count"] <= 192 // 8  # far fewer blocks than units
    assert m["blocks"].get("4x2x2", 0) >= 6
    # Only the seat span between the legs hangs, and it is made of base plates.
    for o in m["overhangs"]:
        assert o["type"].endswith("-base") and o["origin"][2] == 4 and 2 <= o["origin"][0] <= 9


def test_overhang_gets_base_plates():
    f = np.zeros((6, 2, 2), dtype=bool)
    f[:2, :, 0] = True
    f[:, :, 1] = True  # a cantilever over x = 2..5 at layer 1
    s = block_structure(VoxelGrid(f))
    check_valid(s, f)
    over = [b for b in s.blocks if b.overhang]
    assert over and all(BLOCK_TYPES[b.type].base_plate for b in over)


def test_large_layers_are_tiled_and_repeated_tiles_reused():
    f = np.ones((40, 40, 4), dtype=bool)
    stats: dict = {}
    s = block_structure(VoxelGrid(f), max_ip_cells=100, stats=stats)
    check_valid(s, f)
    assert stats["cached"] > 0
    assert summarize(s)["interlock_above_floor"] > 0.5


@pytest.mark.parametrize("pattern", SINGLE_PATTERNS)
def test_single_type_patterns(pattern):
    grid, _ = voxelize(shapes.sphere())
    s = block_structure(grid, pattern=pattern)
    name = resolve_type(pattern)
    assert set(s.block_counts()) <= {name}
    check_valid(s, grid.filled, cover_all=False)
    if name == "1x1":
        assert s.grid.count == grid.count
    else:
        assert 0 < s.grid.count < grid.count


def test_pattern_names():
    assert resolve_type("2x2x1") == "2x2"
    assert resolve_type("4x2x1") == "2x4"
    assert resolve_type("2x4x2") == "4x2x2"
    assert resolve_type("3x2x2") == "2x3x2"
    assert resolve_type("1x1x1") == "1x1"
    assert resolve_type("2x3") == "2x3"
    for bad in ("3x3x1", "banana", "2x4-base", "0x2x1"):
        with pytest.raises(MilabotError, match="unknown pattern"):
            resolve_type(bad)


def test_greedy_fallback_gives_a_valid_cover():
    free = np.ones((5, 7), dtype=bool)
    free[2, 3] = False
    c = layer_mod.candidates(free, None, None, ["2x4", "2x3", "2x2", "1x1"], cover_all=True)
    chosen = layer_mod.greedy(c, free.shape)
    cover = np.zeros(free.shape, dtype=int)
    for n in chosen:
        cover[c.i[n] : c.i[n] + c.ex[n], c.j[n] : c.j[n] + c.ey[n]] += 1
    assert np.array_equal(cover, free.astype(int))


def test_blocked_structure_round_trips(tmp_path):
    grid, _ = voxelize(shapes.bench())
    s = block_structure(grid)
    s.save(tmp_path / "s.json")
    back = Structure.load(tmp_path / "s.json")
    assert [(b.type, b.origin, b.rotation, b.rests_on, b.overhang) for b in back.blocks] == [
        (b.type, b.origin, b.rotation, b.rests_on, b.overhang) for b in s.blocks
    ]


def _single_type_best(grid):
    """Fewest blocks any single type needs to cover every voxel (None: none covers them all)."""
    counts = []
    for pattern in SINGLE_PATTERNS:
        s = block_structure(grid, pattern=pattern)
        if s.grid.count == grid.count:
            counts.append(len(s.blocks))
    return min(counts) if counts else None


def test_bench_mix_matches_the_best_single_type():
    grid, _ = voxelize(shapes.bench())
    s = block_structure(grid)
    owner = check_valid(s, grid.filled)
    m = summarize(s)
    assert m["block_count"] == 12 == _single_type_best(grid)  # 4x2x2 alone also needs 12
    assert m["blocks"] == {"4x2x2": 12}
    assert m["interlock"] > 0.15  # was 2 of 15 when stacks could not hang
    assert m["unconnected"] == []
    # The two stacks over the gap between the legs are the only overhangs; they hang from
    # their neighbours, which rest on the leg tops.
    assert len(m["overhangs"]) == 2
    for o in m["overhangs"]:
        assert o["type"] == "4x2x2" and o["origin"][2] == 4 and 2 <= o["origin"][0] <= 6
    assert (owner[:, :, 4] >= 0).all()


@pytest.mark.parametrize("name", ["bench", "sphere", "arch", "torus", "l-shape"])
def test_mix_is_not_beaten_by_a_single_type(name):
    grid, _ = voxelize(shapes.SHAPES[name]())
    s = block_structure(grid)
    best = _single_type_best(grid)
    assert best is None or len(s.blocks) <= best
    assert len(s.blocks) <= len(block_structure(grid, overhang_style="base-plate").blocks)


def test_partly_supported_stack_is_not_an_overhang():
    f = np.zeros((4, 2, 4), dtype=bool)
    f[:2, :, :2] = True  # a 2x2x2 post
    f[:, :, 2:] = True  # a 4x2x2 slab on it, half over air
    s = block_structure(VoxelGrid(f))
    check_valid(s, f)
    assert s.block_counts() == {"2x2x2": 1, "4x2x2": 1}
    top = next(b for b in s.blocks if b.layer == 2)
    assert top.rests_on == [next(b.id for b in s.blocks if b.layer == 0)] and not top.overhang
    assert summarize(s)["overhangs"] == []


def test_hanging_stack_is_reported_and_base_plate_style_avoids_it():
    f = np.zeros((12, 2, 4), dtype=bool)
    f[:2, :, :2] = True
    f[10:, :, :2] = True
    f[:, :, 2:] = True  # a two-layer span of 8 cells between two posts
    s = block_structure(VoxelGrid(f))
    check_valid(s, f)
    over = [b for b in s.blocks if b.overhang]
    assert over and all(b.type == "4x2x2" and b.layer == 2 for b in over)
    assert summarize(s)["unconnected"] == []
    p = block_structure(VoxelGrid(f), overhang_style="base-plate")
    check_valid(p, f)
    assert all(BLOCK_TYPES[b.type].base_plate for b in p.blocks if b.overhang)
    assert len(s.blocks) < len(p.blocks)


def test_big_box_takes_the_fast_path():
    f = np.ones((32, 32, 16), dtype=bool)  # 16,384 voxels: above the full-program size
    stats: dict = {}
    s = block_structure(VoxelGrid(f), stats=stats)
    check_valid(s, f)
    assert s.block_counts() == {"4x2x2": 1024}
    assert stats["ip"] == 0 and not stats["budget_exhausted"]
    assert summarize(s)["interlock_above_floor"] == pytest.approx(1.0)


@pytest.mark.parametrize("name", ["sphere", "torus", "arch", "bench"])
def test_boundary_programs_never_lose_to_the_greedy(name):
    grid, _ = voxelize(shapes.SHAPES[name]())
    stats: dict = {}
    s = block_structure(grid, full_ip_voxels=0, stats=stats)  # programs only near boundaries
    check_valid(s, grid.filled)
    assert summarize(s)["unconnected"] == []
    g = block_structure(grid, full_ip_voxels=0, time_budget_s=0.0, stats=(gstats := {}))
    check_valid(g, grid.filled)
    assert gstats["budget_exhausted"] and gstats["ip"] == 0
    assert len(s.blocks) <= len(g.blocks)
    assert stats["ip"] > 0


def test_greedy_layer_gives_a_valid_cover():
    free = np.ones((9, 13), dtype=bool)
    free[2, 3] = free[5, 5:9] = False
    c = layer_mod.candidates(free, None, None, ["2x4", "2x3", "2x2", "1x1"], cover_all=True)
    chosen = layer_mod.greedy_layer(c, free.shape)
    cover = np.zeros(free.shape, dtype=int)
    for n in chosen:
        cover[c.i[n] : c.i[n] + c.ex[n], c.j[n] : c.j[n] + c.ey[n]] += 1
    assert np.array_equal(cover, free.astype(int))


def test_bad_blocking_options():
    g = VoxelGrid(np.ones((2, 2, 2), dtype=bool))
    with pytest.raises(MilabotError, match="overhang style"):
        block_structure(g, overhang_style="glue")
    with pytest.raises(MilabotError, match="lookahead"):
        block_structure(g, lookahead=3)
    with pytest.raises(MilabotError, match="time limits"):
        block_structure(g, time_budget_s=-1)
