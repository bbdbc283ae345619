"""Voxels to interlocking blocks: `block_structure(grid, pattern="hierarchical") -> Structure`.

Modules: catalogue (pattern names, types), layer (candidates, integer program, greedy),
hierarchical (the layer-by-layer driver), metrics (interlock, overhangs, connectivity).
"""

from .catalogue import HIERARCHICAL, HIERARCHY, SINGLE_PATTERNS, resolve_type
from .hierarchical import block_structure
from .metrics import summarize

__all__ = ["HIERARCHICAL", "HIERARCHY", "SINGLE_PATTERNS", "block_structure", "resolve_type", "summarize"]
