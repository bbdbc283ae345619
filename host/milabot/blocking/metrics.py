"""Figures of merit of a blocked structure: counts, interlock, overhangs, connectivity.

interlock = share of all blocks that rest on two or more blocks (the paper's stagger measure);
interlock_above_floor is the same share among blocks not on the floor (floor blocks cannot bridge).
A block is connected when it shares a face with another block; `unconnected` lists the others
(only a part made of one single block, or what a single-type pattern leaves isolated).
"""

from __future__ import annotations

import numpy as np

from ..structure import Structure


def connected_blocks(structure: Structure) -> np.ndarray:
    """Bool per block (in structure.blocks order): touches another block face to face."""
    owner = structure.owner_grid()
    ids = {b.id: n for n, b in enumerate(structure.blocks)}
    ok = np.zeros(len(structure.blocks), dtype=bool)
    for axis in range(3):
        a = np.moveaxis(owner, axis, 0)
        lo, hi = a[:-1], a[1:]
        touch = (lo >= 0) & (hi >= 0) & (lo != hi)
        for v in np.unique(np.concatenate([lo[touch], hi[touch]])):
            ok[ids[int(v)]] = True
    return ok


def summarize(structure: Structure) -> dict:
    blocks = structure.blocks
    n = len(blocks)
    multi = sum(1 for b in blocks if len(b.rests_on) >= 2)
    above = [b for b in blocks if b.layer > 0]
    pitch = structure.grid.pitch_mm
    origin = np.asarray(structure.grid.origin_mm)
    overhangs = []
    for b in blocks:
        if b.overhang:
            ex, ey, ez = b.extent
            centre = origin + (np.asarray(b.origin) + np.asarray([ex, ey, ez]) / 2.0) * pitch
            overhangs.append(
                {
                    "id": b.id,
                    "type": b.type,
                    "origin": list(b.origin),
                    "centre_mm": [round(float(c), 3) for c in centre],
                }
            )
    conn = connected_blocks(structure) if n else np.zeros(0, dtype=bool)
    return {
        "blocks": structure.block_counts(),
        "block_count": n,
        "covered_voxels": int(sum(b.block_type.voxels for b in blocks)),
        "interlock": multi / n if n else 0.0,
        "interlock_above_floor": multi / len(above) if above else 0.0,
        "overhangs": overhangs,
        "unconnected": [b.id for b, c in zip(blocks, conn, strict=True) if not c and n > 1],
        "mass_g": round(sum(b.block_type.mass_g for b in blocks), 3),
    }
