import numpy as np
import pytest

from milabot import shapes


@pytest.mark.parametrize("name", sorted(shapes.SHAPES))
def test_shapes_are_on_the_floor_and_closed(name):
    mesh = shapes.SHAPES[name]()
    assert np.allclose(mesh.bounds[0], 0.0)
    if name not in ("touching", "overlapping"):
        assert mesh.is_watertight and mesh.volume > 0


def test_bench_size():
    assert np.allclose(shapes.bench().extents, [780, 260, 520])


def test_variants():
    box = shapes.box()
    assert len(shapes.doubled(box).faces) == 24
    assert len(shapes.open_mesh(box, 2).faces) == 10 and not shapes.open_mesh(box).is_watertight
    assert shapes.inverted(box).volume < 0
