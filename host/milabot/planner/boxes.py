"""A box of unit voxels covered by blocks, for `milabot plan --box AxBxC` and the tests.

Layers are two voxels high and alternate their 4x2x2 orientation (rotation 0, then 1), so
every block bridges a seam of the layer below (the staggering rule); edges that a 4x2x2 cannot
fill take 2x3x2, 2x2x2, then single-layer blocks and units. A 4x4x4 box is four 4x2x2 blocks.
"""

from __future__ import annotations

import numpy as np

from ..errors import MilabotError
from ..structure import BLOCK_TYPES, Block, Structure, VoxelGrid

_TALL = ("4x2x2", "2x3x2", "2x2x2")
_FLAT = ("2x4", "2x3", "2x2", "1x1")


def parse_box(text: str) -> tuple[int, int, int]:
    parts = text.lower().split("x")
    try:
        dims = tuple(int(p) for p in parts)
    except ValueError:
        dims = ()
    if len(dims) != 3 or min(dims) <= 0:
        raise MilabotError(f"--box {text!r} is not three positive sizes like 4x4x4")
    return dims  # type: ignore[return-value]


def box_structure(nx: int, ny: int, nz: int, only: str | None = None) -> Structure:
    """The box blocked hierarchically, or (`only`) with one block type where it fits and unit
    voxels ("1x1") for what it leaves."""
    if only is not None and only not in BLOCK_TYPES:
        raise MilabotError(f"unknown block type {only!r}")
    filled = np.ones((nx, ny, nz), dtype=bool)
    taken = np.zeros_like(filled)
    owner = np.full(filled.shape, -1, dtype=np.int64)
    blocks: list[Block] = []
    k = 0
    layer = 0
    while k < nz:
        tall = k + 2 <= nz
        names = _TALL + _FLAT if tall else _FLAT
        if only is not None:
            fits = BLOCK_TYPES[only].layers == 1 or tall
            names = ((only,) if fits else ()) + ("1x1",)
        flat = _FLAT if only is None else ((only,) if BLOCK_TYPES[only].layers == 1 else ()) + ("1x1",)
        pref = layer % 2
        for kk, j, i in (
            (kk, j, i) for kk in range(k, k + (2 if tall else 1)) for j in range(ny) for i in range(nx)
        ):
            if True:
                if taken[i, j, kk]:
                    continue
                for name in names if kk == k else flat:
                    t = BLOCK_TYPES[name]
                    done = False
                    for rot in (pref, 1 - pref):
                        ex, ey = (t.size_x, t.size_y) if rot == 0 else (t.size_y, t.size_x)
                        ez = t.layers
                        if i + ex > nx or j + ey > ny or kk + ez > nz:
                            continue
                        if taken[i : i + ex, j : j + ey, kk : kk + ez].any():
                            continue
                        bid = len(blocks) + 1
                        taken[i : i + ex, j : j + ey, kk : kk + ez] = True
                        owner[i : i + ex, j : j + ey, kk : kk + ez] = bid
                        below = set()
                        if kk > 0:
                            under = owner[i : i + ex, j : j + ey, kk - 1]
                            below = {int(v) for v in np.unique(under) if v > 0}
                        blocks.append(Block(bid, name, (i, j, kk), rot % 2, rests_on=sorted(below)))
                        done = True
                        break
                    if done:
                        break
        k += 2 if tall else 1
        layer += 1
    if not taken.all():
        raise MilabotError("box blocking left cells uncovered")  # cannot happen: 1x1 fills all
    return Structure(VoxelGrid(filled), blocks, source=f"box {nx}x{ny}x{nz}", pattern="hierarchical")
