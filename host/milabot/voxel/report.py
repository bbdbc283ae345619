"""What the voxelizer tells the user: the grid, the paper's precision, the error and the parts.

precision = n_voxel * pitch^3 / V_mesh (the paper's metric; 1.0 is a perfect volume match).
volume_outside_mm3: voxel volume that lies outside the mesh; volume_missed_mm3: mesh volume in no
voxel. Both are estimated by sampling every cell at s^3 sub-cell centres (s = 4, or 2 on big grids;
`estimate_subsamples` says which) with the same inside test, so n*p^3 - outside + missed is the
sampled mesh volume.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..structure import VoxelGrid
from .components import Part, parts
from .repair import Cleaned

ESTIMATE_BUDGET_CELLS = 4_000_000


@dataclass
class VoxelReport:
    pitch_mm: float
    grid: list[int]
    origin_mm: list[float]
    voxels: int
    faces: int
    mesh_volume_mm3: float
    precision: float
    volume_outside_mm3: float | None
    volume_missed_mm3: float | None
    estimate_subsamples: int
    parts: list[Part]
    repairs: list[str] = field(default_factory=list)
    unreliable_columns: int = 0
    winding_fallback_cells: int = 0
    seconds: float = 0.0

    @property
    def components(self) -> int:
        return len(self.parts)

    @property
    def floating(self) -> list[Part]:
        return [p for p in self.parts if not p.on_floor]

    def to_dict(self) -> dict:
        return {
            "pitch_mm": self.pitch_mm,
            "grid": list(self.grid),
            "origin_mm": list(self.origin_mm),
            "voxels": self.voxels,
            "faces": self.faces,
            "mesh_volume_mm3": self.mesh_volume_mm3,
            "precision": self.precision,
            "volume_outside_mm3": self.volume_outside_mm3,
            "volume_missed_mm3": self.volume_missed_mm3,
            "estimate_subsamples": self.estimate_subsamples,
            "components": self.components,
            "parts": [p.to_dict() for p in self.parts],
            "floating": [p.to_dict() for p in self.floating],
            "repairs": list(self.repairs),
            "unreliable_columns": self.unreliable_columns,
            "winding_fallback_cells": self.winding_fallback_cells,
            "voxelize_seconds": self.seconds,
        }


def estimate_volumes(
    grid: VoxelGrid, cleaned: Cleaned, max_cells: int
) -> tuple[float | None, float | None, int]:
    from .solid import solid_cells

    cells = grid.filled.size
    for s in (4, 3, 2):
        if cells * s**3 <= min(ESTIMATE_BUDGET_CELLS, max_cells):
            break
    else:
        return None, None, 0
    nx, ny, nz = grid.shape
    fine, _, _ = solid_cells(cleaned, grid.origin_mm, (nx * s, ny * s, nz * s), grid.pitch_mm / s)
    frac = fine.reshape(nx, s, ny, s, nz, s).mean(axis=(1, 3, 5))
    v = grid.pitch_mm**3
    outside = float(((1.0 - frac) * grid.filled).sum() * v)
    missed = float((frac * ~grid.filled).sum() * v)
    return outside, missed, s


def build_report(
    grid: VoxelGrid,
    cleaned: Cleaned,
    unreliable_columns: int,
    fallback_cells: int,
    seconds: float,
    estimate: bool = True,
    max_cells: int = 20_000_000,
) -> VoxelReport:
    volume = abs(float(cleaned.signed_volume))
    n = grid.count
    outside = missed = None
    s = 0
    if estimate:
        outside, missed, s = estimate_volumes(grid, cleaned, max_cells)
    return VoxelReport(
        pitch_mm=float(grid.pitch_mm),
        grid=list(grid.shape),
        origin_mm=[float(v) for v in np.asarray(grid.origin_mm)],
        voxels=n,
        faces=int(len(cleaned.faces)),
        mesh_volume_mm3=volume,
        precision=n * grid.pitch_mm**3 / volume if volume > 0 else 0.0,
        volume_outside_mm3=outside,
        volume_missed_mm3=missed,
        estimate_subsamples=s,
        parts=parts(grid),
        repairs=list(cleaned.repairs),
        unreliable_columns=unreliable_columns,
        winding_fallback_cells=fallback_cells,
        seconds=seconds,
    )
