import numpy as np
import pytest

from milabot.errors import MilabotError
from milabot.structure import BLOCK_TYPES, Block, Structure, VoxelGrid


def make_structure():
    filled = np.zeros((4, 4, 2), dtype=bool)
    filled[:, :, :] = True
    blocks = [
        Block(1, "4x2x2", (0, 0, 0), rotation=0),
        Block(2, "4x2x2", (2, 0, 0), rotation=0),
    ]
    return Structure(
        VoxelGrid(filled, pitch_mm=65.0, origin_mm=np.array([1.0, 2.0, 0.0])),
        blocks,
        source="test",
        pattern="hierarchical",
    )


def test_block_cells_follow_rotation():
    b = Block(1, "2x3", (1, 2, 0), rotation=0)
    assert b.extent == (2, 3, 1)
    assert len(b.cells()) == 6
    assert tuple(b.cells().max(axis=0)) == (2, 4, 0)
    r = Block(2, "2x3", (1, 2, 0), rotation=1)
    assert r.extent == (3, 2, 1)
    assert tuple(r.cells().max(axis=0)) == (3, 3, 0)


def test_catalogue_masses():
    assert BLOCK_TYPES["4x2x2"].voxels == 16
    assert BLOCK_TYPES["4x2x2"].mass_g == pytest.approx(360.0)
    assert BLOCK_TYPES["1x1"].mass_g == pytest.approx(22.5)


def test_round_trip_through_json(tmp_path):
    s = make_structure()
    path = tmp_path / "s.json"
    s.save(path)
    back = Structure.load(path)
    assert np.array_equal(back.grid.filled, s.grid.filled)
    assert back.grid.pitch_mm == 65.0
    assert list(back.grid.origin_mm) == [1.0, 2.0, 0.0]
    assert [(b.id, b.type, b.origin, b.rotation) for b in back.blocks] == [
        (b.id, b.type, b.origin, b.rotation) for b in s.blocks
    ]
    assert back.block_counts() == {"4x2x2": 2}
    owner = back.owner_grid()
    assert (owner >= 0).all()


def test_bad_files_give_one_line_errors(tmp_path):
    empty = tmp_path / "empty.json"
    empty.write_text("")
    with pytest.raises(MilabotError, match="empty"):
        Structure.load(empty)
    junk = tmp_path / "junk.json"
    junk.write_text("{not json")
    with pytest.raises(MilabotError, match="not a valid Structure"):
        Structure.load(junk)
    with pytest.raises(MilabotError, match="cannot read"):
        Structure.load(tmp_path / "missing.json")
    wrong = tmp_path / "wrong.json"
    wrong.write_text('{"version": 7, "grid": {"shape": [1,1,1]}}')
    with pytest.raises(MilabotError, match="version 7"):
        Structure.load(wrong)
