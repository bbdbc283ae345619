"""Mesh to solid voxels: `voxelize(mesh, pitch_mm) -> (VoxelGrid, VoxelReport)`.

One module per concept: repair (clean-up of dirty meshes), solid (column crossings and fill),
winding (generalized winding number fallback), components (connected parts), report.
"""

from .report import VoxelReport
from .solid import DEFAULT_MAX_CELLS, DEFAULT_PITCH_MM, voxelize

__all__ = ["DEFAULT_MAX_CELLS", "DEFAULT_PITCH_MM", "VoxelReport", "voxelize"]
