"""Build order and the checks that make a structure buildable at all.

`analyse(structure)` works out, from geometry alone (not from the file's rests_on), what every
block rests on, which blocks are overhangs (nothing below, held by a neighbour beside them: one
block out holds as a cantilever), which overhangs must go in together (a run of deeper ones
bridging between holding blocks, which only holds once complete), and which blocks can never be
supported (floating parts). `order(...)` gives each robot its blocks
layer by layer from the floor up, and within a layer outward from its feed: supported blocks
first, then overhangs by their distance (in blocks) from a supported neighbour.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..structure import Block, Structure


@dataclass
class Analysis:
    blocks: dict[int, Block]
    cells: dict[int, np.ndarray]
    rests_on: dict[int, set[int]]
    lateral: dict[int, set[int]]
    depth: dict[int, int]  # 0: rests on something (or the floor); n: n overhangs from support
    groups: dict[int, int] = field(default_factory=dict)  # block -> together-group id
    group_members: dict[int, list[int]] = field(default_factory=dict)
    group_border: dict[int, set[int]] = field(default_factory=dict)  # what a group hangs between
    infeasible: dict[int, str] = field(default_factory=dict)
    owner: np.ndarray | None = None


def analyse(structure: Structure) -> Analysis:
    shape = np.asarray(structure.grid.shape)
    owner = np.full(tuple(shape), -1, dtype=np.int64)
    blocks = {b.id: b for b in structure.blocks}
    cells: dict[int, np.ndarray] = {}
    infeasible: dict[int, str] = {}
    for b in structure.blocks:
        c = b.cells()
        cells[b.id] = c
        if np.any(c < 0) or np.any(c >= shape):
            infeasible[b.id] = "lies outside the structure grid"
            continue
        prev = owner[c[:, 0], c[:, 1], c[:, 2]]
        clash = sorted({int(v) for v in prev if v >= 0})
        if clash:
            infeasible[b.id] = f"overlaps block {clash[0]}"
            continue
        owner[c[:, 0], c[:, 1], c[:, 2]] = b.id
    rests_on: dict[int, set[int]] = {}
    lateral: dict[int, set[int]] = {}
    nx, ny, _ = (int(v) for v in shape)
    for bid, c in cells.items():
        if bid in infeasible:
            continue
        z0 = int(c[:, 2].min())
        bottom = c[c[:, 2] == z0]
        below = set()
        if z0 > 0:
            below = {int(v) for v in owner[bottom[:, 0], bottom[:, 1], z0 - 1] if v >= 0 and v != bid}
        rests_on[bid] = below
        side = set()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = c + np.array([dx, dy, 0])
            ok = (n[:, 0] >= 0) & (n[:, 0] < nx) & (n[:, 1] >= 0) & (n[:, 1] < ny)
            n = n[ok]
            side |= {int(v) for v in owner[n[:, 0], n[:, 1], n[:, 2]] if v >= 0 and v != bid}
        lateral[bid] = side
    a = Analysis(blocks, cells, rests_on, lateral, {}, infeasible=infeasible, owner=owner)
    _supports(a)
    return a


def _supports(a: Analysis) -> None:
    """Depth of every block from support; floating parts and too-long overhang chains."""
    ids = sorted(a.rests_on, key=lambda i: (a.blocks[i].origin[2], i))
    reached: set[int] = set()
    by_layer: dict[int, list[int]] = {}
    for i in ids:
        by_layer.setdefault(a.blocks[i].origin[2], []).append(i)
    for z in sorted(by_layer):
        layer = by_layer[z]
        queue: deque[int] = deque()
        for i in layer:
            if z == 0 or a.rests_on[i] & reached:
                a.depth[i] = 0
                reached.add(i)
                queue.append(i)
        # Blocks of mixed heights: a block with nothing below is held by a supported block of a
        # lower layer beside it whose levels it shares (a plate beside a 2-high block), one out.
        for i in layer:
            if i in reached or a.rests_on[i]:
                continue
            if any(n in reached and a.depth.get(n) == 0 and a.blocks[n].origin[2] < z for n in a.lateral[i]):
                a.depth[i] = 1
                reached.add(i)
                queue.append(i)
        while queue:
            i = queue.popleft()
            for n in a.lateral[i]:
                if n in reached or n not in a.rests_on or a.blocks[n].origin[2] != z:
                    continue
                if a.rests_on[n] and not (a.rests_on[n] & reached):
                    continue
                a.depth[n] = a.depth[i] + 1
                reached.add(n)
                queue.append(n)
    for i in ids:
        if i not in reached:
            below = a.rests_on[i]
            if below and not (below & reached):
                a.infeasible[i] = f"rests only on blocks that cannot be built ({sorted(below)[0]})"
            else:
                a.infeasible[i] = (
                    "floating: nothing below it and no supported block beside it" + _support_hint(a, i)
                )
    # An overhang one block out from a supported block (depth 1) is a cantilever: it holds alone.
    # Deeper overhangs hold only as part of a bridge: a run of deep blocks (depth >= 2) whose
    # chain touches two or more holding blocks (depth 0 or 1) around it holds once the whole run
    # is in, so the run goes in as one together-group, after the blocks it hangs between (the
    # group's `border`). A bench seat of two cantilevers meeting in the middle needs no group; a
    # seat of four between two legs (depths 1, 2, 2, 1) has its middle pair as one. Deep blocks
    # with fewer than two holding neighbours are infeasible.
    seen: set[int] = set()
    gid = 0
    for i in ids:
        if i in seen or a.depth.get(i, 0) < 2:
            continue
        z = a.blocks[i].origin[2]
        run = []
        queue = deque([i])
        seen.add(i)
        while queue:
            j = queue.popleft()
            run.append(j)
            for n in a.lateral[j]:
                if n not in seen and a.depth.get(n, 0) >= 2 and a.blocks[n].origin[2] == z:
                    seen.add(n)
                    queue.append(n)
        border = {
            n
            for j in run
            for n in a.lateral[j]
            if n not in run and a.depth.get(n, -1) in (0, 1) and a.blocks[n].origin[2] == z
        }
        if len(border) >= 2:
            gid += 1
            a.group_members[gid] = sorted(run)
            a.group_border[gid] = border
            for j in run:
                a.groups[j] = gid
        else:
            for j in run:
                a.infeasible[j] = (
                    f"overhang {a.depth[j]} blocks out from any support (at most 1, or a bridge)"
                )


def _support_hint(a: Analysis, bid: int) -> str:
    """Where a temporary support would have to go under a block nothing holds: the gap below its
    bottom (down to the structure's nearest cell under it, or the floor)."""
    c = a.cells[bid]
    z0 = int(c[:, 2].min())
    if a.owner is None or z0 == 0:
        return ""
    bottom = c[c[:, 2] == z0]
    col = a.owner[bottom[:, 0], bottom[:, 1], :z0]  # (cells, levels below)
    filled = col >= 0
    tops = [int(np.nonzero(f)[0].max()) + 1 if f.any() else 0 for f in filled]
    base = max(tops)
    return f" (a temporary support {z0 - base} voxels high from level {base} would hold it)"


def supported_now(a: Analysis, bid: int, placed: set[int]) -> bool:
    """Whether block `bid` is held once the blocks in `placed` are in (its own group counts)."""
    b = a.blocks[bid]
    if b.origin[2] == 0 or a.rests_on.get(bid, set()) & placed:
        return True
    g = a.groups.get(bid)
    if g is not None:
        members = all(m in placed or m == bid for m in a.group_members[g])
        return members and all(n in placed for n in a.group_border[g])
    return any(n in placed and a.depth.get(n, 1) == 0 for n in a.lateral.get(bid, ()))


def order(a: Analysis, block_ids: list[int], feed: tuple[int, int]) -> list[int]:
    """Layers up; within a layer supported blocks before overhangs; outward from the feed
    (Manhattan distance of the block's nearest cell); together-groups kept adjacent."""

    def key(i: int):
        c = a.cells[i]
        dist = int(np.min(np.abs(c[:, 0] - feed[0]) + np.abs(c[:, 1] - feed[1])))
        g = a.groups.get(i)
        depth = min(a.depth[m] for m in a.group_members[g]) if g is not None else a.depth.get(i, 0)
        return (a.blocks[i].origin[2], depth, g or 0, dist, i)

    return sorted(block_ids, key=key)
