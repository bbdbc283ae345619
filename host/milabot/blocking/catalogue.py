"""Which block types a blocking pattern may use, and how pattern names map to the catalogue.

Single-type patterns are named as in the paper's comparison, footprint then layers: "2x2x1",
"2x3x1", "2x4x1" (also "4x2x1"), "2x2x2", "2x3x2" (also "3x2x2"), "4x2x2" (also "2x4x2"),
"1x1x1"; the catalogue's own names ("2x2", "2x4", "4x2x2", "1x1", ...) are accepted too. A name
maps to the standard (not base-plate) catalogue type with that footprint (in either order) and
height.
"""

from __future__ import annotations

from ..errors import MilabotError
from ..structure import BLOCK_TYPES, BlockType

HIERARCHICAL = "hierarchical"
# Largest first, as the paper's hierarchy: two-layer blocks, then single-layer ones, then units.
HIERARCHY = ("4x2x2", "2x3x2", "2x2x2", "2x4", "2x3", "2x2", "1x1")
# The paper's single-type comparison, in the order the figure draws them.
SINGLE_PATTERNS = ("4x2x2", "2x3x2", "2x2x2", "2x4x1", "2x3x1", "2x2x1", "1x1x1")


def base_variant(name: str) -> str | None:
    base = f"{name}-base"
    return base if base in BLOCK_TYPES else None


def pattern_types(pattern: str) -> list[str]:
    """Catalogue type names a pattern may place, largest first."""
    if pattern == HIERARCHICAL:
        return list(HIERARCHY)
    return [resolve_type(pattern)]


def resolve_type(name: str) -> str:
    text = str(name).strip().lower()
    if text in BLOCK_TYPES and not BLOCK_TYPES[text].base_plate:
        return text
    parts = text.split("x")
    try:
        dims = [int(p) for p in parts]
    except ValueError:
        dims = []
    if len(dims) in (2, 3) and all(d > 0 for d in dims):
        a, b = sorted(dims[:2])
        layers = dims[2] if len(dims) == 3 else 1
        for t in BLOCK_TYPES.values():
            if not t.base_plate and (t.size_x, t.size_y, t.layers) == (a, b, layers):
                return t.name
    choices = ", ".join([HIERARCHICAL, *SINGLE_PATTERNS])
    raise MilabotError(f"unknown pattern {name!r}: use one of {choices}")


def rotations(t: BlockType) -> tuple[int, ...]:
    return (0,) if t.size_x == t.size_y else (0, 1)


def extent(t: BlockType, rotation: int) -> tuple[int, int, int]:
    if rotation % 2 == 0:
        return t.size_x, t.size_y, t.layers
    return t.size_y, t.size_x, t.layers
