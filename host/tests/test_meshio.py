import numpy as np
import pytest

from milabot import shapes
from milabot.errors import MilabotError
from milabot.meshio import load_mesh
from milabot.voxel import voxelize


@pytest.mark.parametrize("ext", ["stl", "obj", "ply", "off"])
def test_formats_round_trip(tmp_path, ext):
    mesh = shapes.l_shape()
    path = tmp_path / f"l.{ext}"
    mesh.export(path)
    back = load_mesh(path)
    assert np.allclose(back.bounds, mesh.bounds)
    a, _ = voxelize(mesh)
    b, _ = voxelize(back)
    assert np.array_equal(a.filled, b.filled)


def test_ascii_stl(tmp_path):
    path = tmp_path / "box.stl"
    path.write_text(shapes.box().export(file_type="stl_ascii"))
    assert load_mesh(path).bounds.tolist() == [[0, 0, 0], [260, 260, 260]]


def test_units_up_scale_and_floor(tmp_path):
    mesh = shapes.box((2.0, 4.0, 6.0))
    mesh.apply_translation([1.0, 1.0, 5.0])  # above the floor
    path = tmp_path / "b.stl"
    mesh.export(path)
    cm = load_mesh(path, units="cm")
    assert np.allclose(cm.extents, [20, 40, 60]) and cm.bounds[0][2] == 0
    y_up = load_mesh(path, units="m", up="y")
    assert np.allclose(y_up.extents, [6000, 2000, 4000])  # (x, y, z) -> (z, x, y)
    x_up = load_mesh(path, up="x", scale=2.0, units="in")
    assert np.allclose(x_up.extents, np.array([4, 6, 2]) * 2 * 25.4)


def test_bad_files(tmp_path):
    def err(path, match, **kw):
        with pytest.raises(MilabotError, match=match) as e:
            load_mesh(path, **kw)
        assert "\n" not in str(e.value)

    empty = tmp_path / "empty.stl"
    empty.write_bytes(b"")
    err(empty, "empty")
    good = tmp_path / "good.stl"
    shapes.box().export(good)
    cut = tmp_path / "cut.stl"
    cut.write_bytes(good.read_bytes()[:-30])
    err(cut, "truncated")
    text = shapes.box().export(file_type="stl_ascii")
    cut_ascii = tmp_path / "cut_ascii.stl"
    cut_ascii.write_text(text[: len(text) // 2])
    err(cut_ascii, "truncated")
    junk = tmp_path / "junk.stl"
    junk.write_text("solid hello\nthis is not a mesh\n")
    err(junk, "not an STL")
    notmesh = tmp_path / "notes.obj"
    notmesh.write_text("hello world\n")
    err(notmesh, "no triangles|not a readable")
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    err(nan, "NaN")
    err(tmp_path / "missing.stl", "cannot read")
    other = tmp_path / "shape.step"
    other.write_text("x")
    err(other, "unsupported mesh format")
    err(good, "unknown units", units="furlong")
    err(good, "unknown up axis", up="w")
    err(good, "scale", scale=0)
