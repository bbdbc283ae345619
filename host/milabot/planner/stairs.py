"""Temporary support stairs: a lane of 2-high steps from a robot's feed side up to the structure.

A stair runs straight out from a side of the structure's bounding box (its seam): step j is the
2-voxel-deep slab j..j+1 cells out from the face, across the 4-voxel lane, and stands
T - 2j voxels high when the stair's top is T. Stair blocks are 4x2x2 laid across the lane (a
2x2x2 where the lane is narrower); they rest only on stair blocks or the floor and never on the
structure, so the finished object lifts off at the seam (the planner checks it: a stair block
never overlaps a structure cell, and no block rests across the seam).

Stairs are raised on demand: when a robot cannot reach its next placement, or get back to its
feed, its stair rises by one step (2 voxels): one new block on every step, outer steps first,
each placed by the robot itself like any other block. Removal is the reverse of placement
(top and inner blocks first), which keeps every remaining stair block supported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..structure import ROLE_STAIR, Block

STEP_RISE = 2
STEP_DEPTH = 2


@dataclass
class Stair:
    id: int
    side: tuple[int, int]  # (axis of the face normal, direction) as feeds.SIDES
    face: int  # world coordinate of the face plane along `axis` (first cell outside it is face-1 or face)
    lane: tuple[int, int]  # world lateral range [lo, hi)
    max_top: int
    top: int = 0
    blocks: list[int] = field(default_factory=list)  # in placement order
    users: list[str] = field(default_factory=list)

    def steps_for(self, top: int) -> int:
        return (top + STEP_RISE - 1) // STEP_RISE

    def footprint(self, top: int) -> list[tuple[int, int, int, int]]:
        """(x0, x1, y0, y1) of each step column for a stair of the given top."""
        axis, sign = self.side
        out = []
        for j in range(self.steps_for(top)):
            if sign < 0:
                a0, a1 = self.face - STEP_DEPTH * (j + 1), self.face - STEP_DEPTH * j
            else:
                a0, a1 = self.face + STEP_DEPTH * j, self.face + STEP_DEPTH * (j + 1)
            lo, hi = self.lane
            out.append((lo, hi, a0, a1) if axis == 1 else (a0, a1, lo, hi))
        return out

    def raise_blocks(self, next_id: int) -> list[Block]:
        """The blocks that raise the stair by one step, outer step first; updates `top`."""
        new_top = self.top + STEP_RISE
        cols = self.footprint(new_top)
        blocks = []
        for j in reversed(range(len(cols))):
            x0, x1, y0, y1 = cols[j]
            z0 = new_top - STEP_RISE * j - STEP_RISE
            if z0 < 0:
                continue
            ex, ey = x1 - x0, y1 - y0
            if (ex, ey) == (2, 4):
                btype, rot = "4x2x2", 0
            elif (ex, ey) == (4, 2):
                btype, rot = "4x2x2", 1
            else:
                btype, rot = "2x2x2", 0
            for ox in range(x0, x1, 2 if btype == "2x2x2" else ex):
                for oy in range(y0, y1, 2 if btype == "2x2x2" else ey):
                    blocks.append(Block(next_id, btype, (ox, oy, z0), rot, role=ROLE_STAIR))
                    next_id += 1
        self.top = new_top
        return blocks
