"""Connected parts of a voxel grid (face-adjacent cells), with where each one is.

A part that does not reach layer 0 is floating: it cannot be built from the floor. It is reported
with its location, never kept or dropped silently.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import ndimage

from ..structure import VoxelGrid

SIX_NEIGHBOURS = ndimage.generate_binary_structure(3, 1)


@dataclass
class Part:
    voxels: int
    min_cell: list[int]
    max_cell: list[int]  # inclusive
    centre_mm: list[float]
    on_floor: bool

    def to_dict(self) -> dict:
        return asdict(self)


def parts(grid: VoxelGrid) -> list[Part]:
    """Face-connected parts, largest first."""
    labels, n = ndimage.label(grid.filled, structure=SIX_NEIGHBOURS)
    if n == 0:
        return []
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    out = []
    for index, box in enumerate(ndimage.find_objects(labels)):
        lo = [int(s.start) for s in box]
        hi = [int(s.stop) - 1 for s in box]
        ijk = np.argwhere(labels[box] == index + 1) + np.asarray(lo)
        centre = grid.origin_mm + (ijk.mean(axis=0) + 0.5) * grid.pitch_mm
        out.append(
            Part(
                voxels=int(sizes[index]),
                min_cell=lo,
                max_cell=hi,
                centre_mm=[round(float(c), 3) for c in centre],
                on_floor=lo[2] == 0,
            )
        )
    out.sort(key=lambda p: (-p.voxels, p.min_cell))
    return out
