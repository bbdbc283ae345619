"""The lattice world the robots walk on, and robot poses (stances) on it.

World coordinates are unit voxels; cell (i, j, k) spans [i, i+1] x [j, j+1] x [k, k+1]. A foot
position is a lattice vertex (x, y) with the level z of the voxel tops it stands on: it covers
the 2x2 patch of cells x-1..x, y-1..y. A foot may stand at (x, y, z) when the four cells below
the patch are `solid` (a placed block) or z == 0 (the floor), and the `clearance` cells above
each of them are free (no block, finished or about to be placed, and no feed).

A pose is the pair of foot positions (foot A, foot B). It is a valid stance when the feet lie on
one lattice axis with an allowed (spacing, level difference) from the robot model and the cells
between the two patches, from the higher foot's level up `clearance` cells, are free (the body).
"""

from __future__ import annotations

import numpy as np

from .robot_model import RobotModel

Vec = tuple[int, int, int]
Pose = tuple[Vec, Vec]  # (foot A, foot B)
DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))  # index = milabot.v1.Heading value


def _patch_and(a: np.ndarray) -> np.ndarray:
    return a[:-1, :-1] & a[1:, :-1] & a[:-1, 1:] & a[1:, 1:]


def _buffered(shape: tuple[int, ...]) -> tuple[np.ndarray, bytearray]:
    buf = bytearray(int(np.prod(shape)))
    return np.frombuffer(buf, dtype=bool).reshape(shape), buf


def axis_of(a: Vec, b: Vec) -> tuple[int, int] | None:
    """(heading index, spacing) from a to b when they lie on one lattice axis, else None."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    if (dx == 0) == (dy == 0):
        return None
    n = abs(dx) + abs(dy)
    return DIRS.index((dx // n, dy // n)), n


class World:
    """Occupancy of the build volume and where a foot can stand, updated block by block."""

    def __init__(self, shape: tuple[int, int, int], model: RobotModel):
        self.shape = tuple(int(v) for v in shape)
        self.model = model
        self.c = model.foot_clearance
        nx, ny, nz = self.shape
        # Padded arrays: cell (i, j, k) is at [i+1, j+1, k]; the border is never free or solid.
        self.free = np.zeros((nx + 2, ny + 2, nz + self.c + 1), dtype=bool)
        self.free[1:-1, 1:-1, :] = True
        self.support = np.zeros((nx + 2, ny + 2, nz + 1), dtype=bool)  # [.., k] = solid at k-1
        self.support[1:-1, 1:-1, 0] = True  # the floor
        # stand, bx and by are numpy views of bytearrays: vectorised updates through numpy,
        # and single lookups in the A* inner loop through the buffers (`stand_buf[flat index]`).
        self.stand, self.stand_buf = _buffered((nx + 1, ny + 1, nz + 1))
        # Body-between tests: BX[px, vy, z] = padded cell column px, lateral cells vy-1 and vy,
        # free from level z up `clearance` cells (for stances along x); BY likewise along y.
        self.bx, self.bx_buf = _buffered((nx + 2, ny + 1, nz + 1))
        self.by, self.by_buf = _buffered((nx + 1, ny + 2, nz + 1))
        self.version = 0
        # Change stamps of 8x8-vertex tiles: caches keyed by a region check them (astar.MoveSet).
        self.tile = 8
        self.tile_ver = np.zeros(((nx + 1) // self.tile + 1, (ny + 1) // self.tile + 1), dtype=np.int64)
        self._tiles = self.tile_ver.tolist()  # the same stamps as lists: `stamp` reads a few of them
        self._update(0, nx + 1, 0, ny + 1)

    # --- updates ---------------------------------------------------------------------------
    def _update(self, x0: int, x1: int, y0: int, y1: int) -> None:
        """Recompute standability of vertices x0..x1-1, y0..y1-1 (clipped)."""
        nx, ny, nz = self.shape
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, nx + 1), min(y1, ny + 1)
        if x0 >= x1 or y0 >= y1:
            return
        sup = _patch_and(self.support[x0 : x1 + 1, y0 : y1 + 1, :])
        fr = _patch_and(self.free[x0 : x1 + 1, y0 : y1 + 1, :])
        clear = fr[:, :, : nz + 1].copy()
        for k in range(1, self.c):
            clear &= fr[:, :, k : nz + 1 + k]
        self.stand[x0:x1, y0:y1, :] = sup & clear
        # column frees on padded cells [x0, x1+1) x [y0, y1+1)
        cf = self.free[x0 : x1 + 1, y0 : y1 + 1, : nz + 1].copy()
        for k in range(1, self.c):
            cf &= self.free[x0 : x1 + 1, y0 : y1 + 1, k : nz + 1 + k]
        self.bx[x0 : x1 + 1, y0:y1, :] = cf[:, :-1] & cf[:, 1:]
        self.by[x0:x1, y0 : y1 + 1, :] = cf[:-1, :] & cf[1:, :]
        self.version += 1
        t = self.tile
        tx0, tx1 = max(x0 - 1, 0) // t, x1 // t + 1
        ty0, ty1 = max(y0 - 1, 0) // t, y1 // t + 1
        self.tile_ver[tx0:tx1, ty0:ty1] = self.version
        for row in self._tiles[tx0:tx1]:
            row[ty0:ty1] = [self.version] * len(row[ty0:ty1])

    def stamp(self, x0: int, x1: int, y0: int, y1: int) -> int:
        """Latest change stamp of the tiles covering vertices x0..x1, y0..y1."""
        t = self.tile
        ty0, ty1 = max(y0, 0) // t, max(y1, 0) // t + 1
        best = 0
        for row in self._tiles[max(x0, 0) // t : max(x1, 0) // t + 1]:
            for v in row[ty0:ty1]:
                if v > best:
                    best = v
        return best

    def _touch(self, cells: np.ndarray) -> None:
        lo, hi = cells.min(axis=0), cells.max(axis=0)
        self._update(int(lo[0]), int(hi[0]) + 3, int(lo[1]), int(hi[1]) + 3)

    def occupy(self, cells: np.ndarray) -> None:
        """Cells become taken (a block about to be placed, a feed): no foot or body may be there."""
        self.free[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2]] = False
        self._touch(cells)

    def solidify(self, cells: np.ndarray) -> None:
        """Cells become a finished block: taken, and bearing feet on top."""
        self.free[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2]] = False
        self.support[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2] + 1] = True
        self._touch(cells)

    def remove(self, cells: np.ndarray) -> None:
        self.free[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2]] = True
        self.support[cells[:, 0] + 1, cells[:, 1] + 1, cells[:, 2] + 1] = False
        self._touch(cells)

    # --- queries ---------------------------------------------------------------------------
    def in_bounds_cell(self, c: Vec) -> bool:
        return all(0 <= c[i] < self.shape[i] for i in range(3))

    def can_stand(self, v: Vec) -> bool:
        x, y, z = v
        nx, ny, nz = self.shape
        if not (0 <= x <= nx and 0 <= y <= ny and 0 <= z <= nz):
            return False
        return bool(self.stand[x, y, z])

    def body_clear(self, a: Vec, b: Vec) -> bool:
        """The cells between the two feet patches, from the higher level up, are free."""
        found = axis_of(a, b)
        if found is None:
            return False
        h, d = found
        if d <= 2:
            return True
        top = max(a[2], b[2])
        dx, dy = DIRS[h]
        # Columns strictly between the patches: along the axis at a+1 .. b-2 (in cell units).
        if dx:
            lo = min(a[0], b[0]) + 1
            hi = max(a[0], b[0]) - 1
            sl = self.free[lo + 1 : hi + 1, a[1] : a[1] + 2, top : top + self.c]
        else:
            lo = min(a[1], b[1]) + 1
            hi = max(a[1], b[1]) - 1
            sl = self.free[a[0] : a[0] + 2, lo + 1 : hi + 1, top : top + self.c]
        return bool(sl.all())

    def valid_stance(self, a: Vec, b: Vec) -> bool:
        found = axis_of(a, b)
        if found is None or not self.model.allows(found[1], b[2] - a[2]):
            return False
        return self.can_stand(a) and self.can_stand(b) and self.body_clear(a, b)


def body_cells(a: Vec, b: Vec, clearance: int) -> list[Vec]:
    """Cells a robot standing on feet a and b fills: both foot patches up `clearance` cells from
    their level, and the columns between them from the higher level up (the body)."""
    cells: list[Vec] = []
    for f in (a, b):
        for i in (f[0] - 1, f[0]):
            for j in (f[1] - 1, f[1]):
                for k in range(f[2], f[2] + clearance):
                    cells.append((i, j, k))
    found = axis_of(a, b)
    if found is not None and found[1] > 2:
        h, _ = found
        top = max(a[2], b[2])
        if DIRS[h][0]:
            for i in range(min(a[0], b[0]) + 1, max(a[0], b[0]) - 1):
                for j in (a[1] - 1, a[1]):
                    for k in range(top, top + clearance):
                        cells.append((i, j, k))
        else:
            for j in range(min(a[1], b[1]) + 1, max(a[1], b[1]) - 1):
                for i in (a[0] - 1, a[0]):
                    for k in range(top, top + clearance):
                        cells.append((i, j, k))
    return cells


def foot_patch_cells(f: Vec, clearance: int) -> list[Vec]:
    return [
        (i, j, k) for i in (f[0] - 1, f[0]) for j in (f[1] - 1, f[1]) for k in range(f[2], f[2] + clearance)
    ]
