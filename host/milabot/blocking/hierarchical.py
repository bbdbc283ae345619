"""Voxels to blocks: `block_structure(grid, pattern) -> Structure`.

Layer by layer from the floor up, each layer's free cells (filled, not covered by a two-layer block
from below) are covered by the choice in milabot.blocking.layer. Then every block gets `rests_on`
(the blocks directly under its bottom face) and `overhang` (nothing under it above the floor; the
block is then the base-plate variant of its footprint, hanging from its neighbours).
"""

from __future__ import annotations

import numpy as np

from ..errors import MilabotError
from ..structure import BLOCK_TYPES, Block, Structure, VoxelGrid
from . import layer as layer_mod
from .catalogue import HIERARCHICAL, base_variant, pattern_types

DEFAULT_MAX_IP_CELLS = 400
DEFAULT_TIME_LIMIT_S = 2.0


def _tiles(mask: np.ndarray, size: int, shift: int) -> list[tuple[slice, slice]]:
    ii, jj = np.nonzero(mask)
    i0, i1, j0, j1 = ii.min(), ii.max() + 1, jj.min(), jj.max() + 1
    if (i1 - i0) * (j1 - j0) <= size * size or mask.sum() <= size * size:
        return [(slice(i0, i1), slice(j0, j1))]
    out = []
    for a in range(i0 - shift, i1, size):
        for b in range(j0 - shift, j1, size):
            sa, sb = slice(max(a, i0), min(a + size, i1)), slice(max(b, j0), min(b + size, j1))
            if mask[sa, sb].any():
                out.append((sa, sb))
    return out


def _relabel(below: np.ndarray | None) -> bytes:
    if below is None:
        return b""
    flat = below.ravel()
    _, first, inv = np.unique(flat, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))  # labels by first appearance
    lab = order[inv.reshape(-1)]
    lab[flat < 0] = -1
    return lab.astype(np.int32).tobytes()


def block_structure(
    grid: VoxelGrid,
    pattern: str = HIERARCHICAL,
    max_ip_cells: int = DEFAULT_MAX_IP_CELLS,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    stats: dict | None = None,
    progress=None,
) -> Structure:
    """Cover the grid's voxels with blocks of `pattern` ("hierarchical" or one block type).

    Hierarchical covers every voxel; a single type covers what it can and the structure's grid
    keeps only the covered voxels. `stats`, if given, receives solver counts.
    `progress`, if given, is called with the number of layers done.
    """
    names = pattern_types(pattern)
    cover_all = pattern == HIERARCHICAL
    if max_ip_cells < 4:
        raise MilabotError(f"max_ip_cells must be at least 4, not {max_ip_cells}")
    filled = np.asarray(grid.filled, dtype=bool)
    if filled.ndim != 3:
        raise MilabotError(f"voxel grid must be 3-dimensional, not shape {filled.shape}")
    nx, ny, nz = filled.shape
    owner = np.full(filled.shape, -1, dtype=np.int64)
    blocks: list[Block] = []
    cache: dict[tuple, list[tuple[int, int, int, int]]] = {}
    counts = {"ip": 0, "greedy": 0, "cached": 0}
    tile = max(4, int(np.sqrt(max_ip_cells)) // 2 * 2)
    for k in range(nz):
        free = filled[:, :, k] & (owner[:, :, k] < 0)
        if progress is not None:
            progress(k)
        if not free.any():
            continue
        above = filled[:, :, k + 1] & (owner[:, :, k + 1] < 0) if k + 1 < nz else None
        below = owner[:, :, k - 1] if k > 0 else None
        for region in layer_mod.regions(free):
            for si, sj in _tiles(region, tile, 2 * (k % 2)):
                sub = region[si, sj]
                sub_above = above[si, sj] if above is not None else None
                sub_below = below[si, sj] if below is not None else None
                key = (
                    sub.shape,
                    sub.tobytes(),
                    b"" if sub_above is None else sub_above.tobytes(),
                    _relabel(sub_below),
                )
                chosen = cache.get(key)
                if chosen is None:
                    c = layer_mod.candidates(sub, sub_above, sub_below, names, cover_all)
                    picked, method = layer_mod.solve(c, sub, cover_all, time_limit_s)
                    counts[method] += 1
                    chosen = [(int(c.type[n]), int(c.rotation[n]), int(c.i[n]), int(c.j[n])) for n in picked]
                    cache[key] = chosen
                else:
                    counts["cached"] += 1
                for ti, rot, i, j in chosen:
                    name = names[ti]
                    b = Block(len(blocks) + 1, name, (int(si.start + i), int(sj.start + j), k), rotation=rot)
                    ex, ey, ez = b.extent
                    if (
                        k > 0
                        and not (
                            owner[b.origin[0] : b.origin[0] + ex, b.origin[1] : b.origin[1] + ey, k - 1] >= 0
                        ).any()
                    ):
                        b.overhang = True
                        if cover_all and base_variant(name):
                            b.type = base_variant(name)
                    owner[b.origin[0] : b.origin[0] + ex, b.origin[1] : b.origin[1] + ey, k : k + ez] = b.id
                    blocks.append(b)
    for b in blocks:
        if b.layer == 0:
            continue
        ex, ey, _ = b.extent
        under = owner[b.origin[0] : b.origin[0] + ex, b.origin[1] : b.origin[1] + ey, b.layer - 1]
        b.rests_on = sorted(int(v) for v in np.unique(under) if v >= 0)
    covered = owner >= 0
    if not cover_all:
        grid = VoxelGrid(covered, pitch_mm=grid.pitch_mm, origin_mm=np.asarray(grid.origin_mm).copy())
    elif not np.array_equal(covered, filled):  # a bug, never a user error
        raise AssertionError("hierarchical blocking left voxels uncovered")
    if stats is not None:
        stats.update(counts)
        stats["dropped_voxels"] = int(filled.sum() - covered.sum())
    assert all(b.type in BLOCK_TYPES for b in blocks)
    return Structure(grid=grid, blocks=blocks, pattern=pattern)
