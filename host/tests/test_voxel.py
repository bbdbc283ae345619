import numpy as np
import pytest
import trimesh

from milabot import shapes
from milabot.errors import MilabotError
from milabot.voxel import voxelize
from milabot.voxel.winding import winding_numbers

P = 65.0


def centres(shape, pitch=P, origin=(0.0, 0.0, 0.0)):
    ijk = np.indices(shape).reshape(3, -1).T
    return np.asarray(origin) + (ijk + 0.5) * pitch


def expected(shape, inside, margin_fn=None):
    """Expected filled grid from an analytic inside test; checks no centre is near the surface."""
    c = centres(shape)
    if margin_fn is not None:
        assert np.all(np.abs(margin_fn(c)) > 2.0), "a cell centre is too close to the surface to be exact"
    return inside(c).reshape(shape)


def test_lattice_aligned_cube_counts_every_cell_once():
    # The 260 mm cube's face diagonals pass exactly through cell centres: the tie rule must count
    # each ray once.
    grid, report = voxelize(shapes.box(), pitch_mm=P)
    assert grid.shape == (4, 4, 4)
    assert grid.filled.all()
    assert report.voxels == 64
    assert report.precision == pytest.approx(1.0)
    assert report.components == 1


def test_centres_exactly_on_faces_follow_the_tie_rule():
    # 97.5 mm box: the centres at 97.5 lie on the +x, +y and +z faces; perturbed to (x+e, y+e^2, z+e)
    # they are outside, so only cell (0, 0, 0) is in.
    grid, _ = voxelize(shapes.box((97.5, 97.5, 97.5)), pitch_mm=P)
    assert grid.shape == (2, 2, 2)
    assert np.argwhere(grid.filled).tolist() == [[0, 0, 0]]


def test_l_shape_exact():
    grid, _ = voxelize(shapes.l_shape(), pitch_mm=P)
    want = np.zeros((4, 2, 4), dtype=bool)
    want[:, :, :2] = True
    want[:2, :, :] = True
    assert grid.shape == want.shape
    assert np.array_equal(grid.filled, want)


def arch_expected():
    def inside(c):
        return np.hypot(c[:, 0] - 3 * P, c[:, 2]) > 2 * P

    def margin(c):
        return np.hypot(c[:, 0] - 3 * P, c[:, 2]) - 2 * P

    return expected((6, 2, 4), inside, margin)


def torus_expected(mesh):
    major, minor = 2.5 * P, 1.5 * P
    cx, cy = mesh.bounds[1][:2] / 2.0
    shape = (8, 8, 3)

    def dist(c):
        ring = np.hypot(c[:, 0] - cx, c[:, 1] - cy) - major
        return np.hypot(ring, c[:, 2] - minor) - minor

    return expected(shape, lambda c: dist(c) < 0, dist)


def sphere_expected():
    r = 3 * P

    def dist(c):
        return np.linalg.norm(c - r, axis=1) - r

    return expected((6, 6, 6), lambda c: dist(c) < 0, dist)


def test_arch_torus_sphere_exact():
    grid, _ = voxelize(shapes.arch(), pitch_mm=P)
    assert np.array_equal(grid.filled, arch_expected())
    assert grid.count == 36
    t = shapes.torus()
    grid, _ = voxelize(t, pitch_mm=P)
    assert np.array_equal(grid.filled, torus_expected(t))
    grid, _ = voxelize(shapes.sphere(), pitch_mm=P)
    assert np.array_equal(grid.filled, sphere_expected())
    assert grid.count == 136


def test_bench_is_twelve_by_four_by_eight():
    grid, report = voxelize(shapes.bench(), pitch_mm=P)
    assert grid.shape == (12, 4, 8)
    f = grid.filled
    assert f[:2, :, :4].all() and f[10:, :, :4].all() and not f[2:10, :, :4].any()
    assert f[:, :, 4:6].all()
    assert f[2:10, 2:, 6:].all() and not f[2:10, :2, 6:].any() and not f[:2, :, 6:].any()
    assert report.voxels == 192


@pytest.mark.parametrize("name", ["box", "l-shape", "arch", "torus", "sphere", "bench"])
@pytest.mark.parametrize("variant", ["doubled", "open_mesh", "inverted"])
def test_dirty_variants_give_the_clean_voxels(name, variant):
    clean = shapes.SHAPES[name]()
    want, _ = voxelize(clean, pitch_mm=P)
    dirty = getattr(shapes, variant)(clean)
    got, report = voxelize(dirty, pitch_mm=P)
    assert np.array_equal(got.filled, want.filled)
    assert report.repairs, "the report must say what was repaired"
    if variant == "open_mesh":
        assert any("open" in r for r in report.repairs)
    if variant == "inverted":
        assert any("inside-out" in r for r in report.repairs)
    if variant == "doubled":
        assert any("doubled" in r for r in report.repairs)


def test_open_top_of_box_uses_the_winding_fallback():
    grid, report = voxelize(shapes.open_mesh(shapes.box(), faces=2), pitch_mm=P)
    assert grid.filled.all()
    assert report.unreliable_columns == 16
    assert report.winding_fallback_cells == 64


def test_touching_and_overlapping_parts():
    grid, report = voxelize(shapes.touching(), pitch_mm=P)
    want = np.zeros((4, 4, 4), dtype=bool)
    want[:, :, :2] = True
    want[:2, :2, 2:] = True
    assert np.array_equal(grid.filled, want)
    assert report.components == 1
    grid, _ = voxelize(shapes.overlapping(), pitch_mm=P)
    assert grid.filled.all() and grid.shape == (4, 4, 2)


def test_random_rotations_agree_with_an_independent_inside_test():
    rng = np.random.default_rng(3)
    for mesh in (shapes.torus(sections=32), shapes.sphere(subdivisions=2), shapes.arch(sections=32)):
        m = mesh.copy()
        m.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        m.apply_translation(-m.bounds[0])
        grid, _ = voxelize(m, pitch_mm=20.0)
        pts = centres(grid.shape, 20.0, grid.origin_mm)
        pick = rng.choice(len(pts), size=min(len(pts), 3000), replace=False)
        ref = m.contains(pts[pick])
        assert np.array_equal(grid.filled.reshape(-1)[pick], ref)
        assert ref.sum() > 300


def test_winding_number_of_a_closed_box():
    box = shapes.box()
    tri = box.vertices[box.faces]
    w = winding_numbers(np.array([[130.0, 130.0, 130.0], [400.0, 0.0, 0.0]]), tri)
    assert w == pytest.approx([1.0, 0.0], abs=1e-9)


def test_report_fields_and_volume_estimates():
    grid, report = voxelize(shapes.sphere(), pitch_mm=P)
    d = report.to_dict()
    for key in ("pitch_mm", "grid", "voxels", "mesh_volume_mm3", "precision", "components", "repairs"):
        assert key in d
    v = shapes.sphere().volume
    assert d["mesh_volume_mm3"] == pytest.approx(v)
    assert d["precision"] == pytest.approx(grid.count * P**3 / v)
    sampled = grid.count * P**3 - d["volume_outside_mm3"] + d["volume_missed_mm3"]
    assert sampled == pytest.approx(v, rel=0.03)
    assert d["volume_outside_mm3"] > 0 and d["volume_missed_mm3"] > 0


def test_floating_part_is_reported_with_its_location():
    base = trimesh.creation.box(bounds=[[0, 0, 0], [260, 260, 130]])
    floating = trimesh.creation.box(bounds=[[0, 0, 260], [130, 130, 390]])
    grid, report = voxelize(trimesh.util.concatenate([base, floating]), pitch_mm=P)
    assert report.components == 2
    assert len(report.floating) == 1
    part = report.floating[0]
    assert part.voxels == 8 and part.min_cell == [0, 0, 4] and part.max_cell == [1, 1, 5]
    assert part.centre_mm == pytest.approx([65.0, 65.0, 325.0])


def test_bad_inputs():
    box = shapes.box()
    with pytest.raises(MilabotError, match="pitch"):
        voxelize(box, pitch_mm=0)
    with pytest.raises(MilabotError, match="pitch"):
        voxelize(box, pitch_mm=-5)
    with pytest.raises(MilabotError, match=r"over the limit.*--pitch"):
        voxelize(box, pitch_mm=0.5)
    nan = box.copy()
    nan.vertices[0, 0] = np.nan
    with pytest.raises(MilabotError, match="NaN"):
        voxelize(nan)
    flat = trimesh.Trimesh(
        [[0, 0, 0], [100, 0, 0], [0, 100, 0], [100, 100, 0]], [[0, 1, 2], [1, 3, 2]], process=False
    )
    with pytest.raises(MilabotError, match="zero volume"):
        voxelize(flat)
    with pytest.raises(MilabotError, match="no triangles"):
        voxelize(trimesh.Trimesh())
