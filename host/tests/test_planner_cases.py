"""Small hand-checked structures for the planner tests (no tests here: builders only)."""

from __future__ import annotations

import numpy as np

from milabot.structure import Block, Structure, VoxelGrid


def structure_from_blocks(shape, specs) -> Structure:
    """specs: [(type, (x, y, z), rotation)]; ids from 1 in order."""
    blocks = [Block(i + 1, t, tuple(o), rot) for i, (t, o, rot) in enumerate(specs)]
    filled = np.zeros(shape, dtype=bool)
    for b in blocks:
        c = b.cells()
        filled[c[:, 0], c[:, 1], c[:, 2]] = True
    return Structure(VoxelGrid(filled), blocks, source="test")


def staircase() -> Structure:
    """Three 4-wide steps along y, 2, 4 and 6 voxels high."""
    s = []
    for j in range(3):
        for k in range(j + 1):
            s.append(("4x2x2", (0, 2 * j, 2 * k), 1))
    return structure_from_blocks((4, 6, 6), s)


def overhang() -> Structure:
    """A 4x2 pillar two blocks high with a block cantilevered off its top layer (block 3)."""
    return structure_from_blocks(
        (4, 4, 4), [("4x2x2", (0, 0, 0), 1), ("4x2x2", (0, 0, 2), 1), ("4x2x2", (0, 2, 2), 1)]
    )


def bridge() -> Structure:
    """Two low legs (x 0-2 and x 10-12) and a seat of 2x2 plates across them: the plates next to
    the legs' own (blocks 4 and 7) are cantilevers one block out and hold alone; the middle two
    (blocks 5 and 6) are two out and hold only once both are in (a together-group)."""
    specs = [("2x2", (0, 0, 0), 0), ("2x2", (10, 0, 0), 0)]
    specs += [("2x2", (x, 0, 1), 0) for x in (0, 2, 4, 6, 8, 10)]
    return structure_from_blocks((12, 2, 2), specs)


def bench() -> Structure:
    """A bench 16 long: two legs 4 long, a seat of 4x2x2 across the top resting on both legs
    and on a middle post; built by two robots from opposite ends, their fronts meet mid-seat."""
    specs = []
    for x in (0, 12):
        specs.append(("4x2x2", (x, 0, 0), 1))
        specs.append(("4x2x2", (x, 2, 0), 1))
    specs.append(("4x2x2", (6, 0, 0), 1))
    specs.append(("4x2x2", (6, 2, 0), 1))
    for x in (0, 4, 8, 12):
        specs.append(("4x2x2", (x, 0, 2), 1))
        specs.append(("4x2x2", (x, 2, 2), 1))
    return structure_from_blocks((16, 4, 4), specs)


def floating() -> Structure:
    """A block in the air with nothing under or beside it (block 2)."""
    return structure_from_blocks((8, 4, 6), [("4x2x2", (0, 0, 0), 1), ("4x2x2", (4, 0, 4), 1)])
