"""Voxels to blocks: `block_structure(grid, pattern) -> Structure`.

Layer by layer from the floor up. A layer's free cells (filled, not covered by a two-layer block
from below) are first covered by the fast whole-layer greedy (milabot.blocking.layer.greedy_layer).
Then the integer program re-solves the cells where the greedy may have done badly:
- small grids (at most `full_ip_voxels` voxels: every real mesh at the paper's 65 mm) and
  single-type patterns: every cell;
- larger grids: only around blocks that are not a supported 4x2x2 (boundaries, overhangs, odd
  corners), `RELEASE_RADIUS` cells wide, widened to whole greedy blocks. Interiors keep the
  greedy's staggered 4x2x2 lattice, which no program improves.
Re-solved cells are cut into connected components and tiles of at most `max_ip_cells` cells; each
component keeps the cheaper of the greedy's blocks and the programs' (so the result is never worse
than the greedy). Identical tiles (same cells, cells above, pattern of blocks below) reuse the first
answer. Each program has `time_limit_s`; all programs of one call share `time_budget_s`, after which
the greedy answer stands (reported in `stats`: "budget_exhausted", "skipped").

Then every block gets `rests_on` (the blocks directly under its bottom face) and `overhang`
(nothing at all under it above the floor). A block resting on anything, even one cell, is supported.
A hanging single-layer block of the hierarchical mix becomes the base-plate variant of its
footprint; a hanging two-layer block is the paper's layer-shifted two-voxel stack, kept whole
(`overhang_style="base-plate"` forbids those, so overhangs are base plates only).
"""

from __future__ import annotations

import time

import numpy as np
from scipy import ndimage

from ..errors import MilabotError
from ..structure import BLOCK_TYPES, Block, Structure, VoxelGrid
from . import layer as layer_mod
from .catalogue import HIERARCHICAL, base_variant, extent, pattern_types

DEFAULT_MAX_IP_CELLS = 400
DEFAULT_TIME_LIMIT_S = 2.0
DEFAULT_TIME_BUDGET_S = 10.0
DEFAULT_FULL_IP_VOXELS = 12_000
RELEASE_RADIUS = 2
DEFAULT_LOOKAHEAD = 1  # layers above layer k each hierarchical program sees
OVERHANG_STYLES = ("stack", "base-plate")
HANG_PENALTY_ALTERNATIVE = 1.0  # the second price small grids are blocked with (see block_structure)


def _tiles(mask: np.ndarray, size: int, shift: int) -> list[tuple[slice, slice]]:
    """Tiles (slices into mask) of at most size x size cells covering mask's cells."""
    nx, ny = mask.shape
    if nx * ny <= size * size or mask.sum() <= size * size:
        return [(slice(0, nx), slice(0, ny))]
    out = []
    for a in range(-shift, nx, size):
        for b in range(-shift, ny, size):
            sa, sb = slice(max(a, 0), min(a + size, nx)), slice(max(b, 0), min(b + size, ny))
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


class _Budget:
    def __init__(self, seconds: float, per_program: float):
        self.left = float(seconds)
        self.per_program = float(per_program)

    def limit(self) -> float:
        return max(0.0, min(self.per_program, self.left))

    def spend(self, seconds: float) -> None:
        self.left -= seconds


class _Run:
    """One blocking pass over a grid: settings, the tile cache, solver counts and the time budget."""

    def __init__(self, names, cover_all, hang, hang_penalty, full_ip, tile, depth, budget):
        self.names = names
        self.cover_all = cover_all
        self.hang = hang
        self.hang_penalty = hang_penalty
        self.full_ip = full_ip
        self.tile = tile
        self.depth = depth
        self.budget = budget
        self.cache: dict = {}
        self.counts: dict = {"ip": 0, "greedy": 0, "cached": 0, "improved": 0, "skipped": 0}

    def candidates(self, free, above, below) -> layer_mod.Candidates:
        return layer_mod.candidates(
            free, above, below, self.names, self.cover_all, self.hang, self.hang_penalty
        )

    def program(self, sub, above, below, view) -> tuple[layer_mod.Candidates, np.ndarray, str, float]:
        """One tile: candidates of layer k, the chosen ones, how they were chosen, and the
        objective over the layers in view (the layer-k cost when there is no view)."""
        c = self.candidates(sub, above, below)
        limit = self.budget.limit()
        if limit <= 0:
            self.counts["skipped"] += 1
        t0 = time.perf_counter()
        if view is not None and above is not None:
            # The layers above as if the ones under were all covered: supported where filled.
            frees = [sub, above] + [view[:, :, m] for m in range(2, min(self.depth + 1, view.shape[2]))]
            views = []
            for m in range(1, len(frees)):
                up = frees[m + 1] if m + 1 < len(frees) else None
                if up is None and m + 1 < view.shape[2]:
                    up = view[:, :, m + 1]
                views.append(self.candidates(frees[m], up, np.where(view[:, :, m - 1], 0, -1)))
            picked, method, objective = layer_mod.solve_lookahead(c, views, sub.shape, frees, limit)
        else:
            picked, method = layer_mod.solve(c, sub, self.cover_all, limit)
            objective = float(c.cost[picked].sum())
        self.budget.spend(time.perf_counter() - t0)
        return c, picked, method, objective

    def resolve(self, release, above, below, view, shift) -> tuple[list[tuple[int, int, int, int]], float]:
        """Programs over one connected component (cropped arrays): placements and the programs'
        summed objective (inf when a tile fell back to the greedy)."""
        placed: list[tuple[int, int, int, int]] = []
        total = 0.0
        for si, sj in _tiles(release, self.tile, shift):
            sub = release[si, sj]
            sub_above = above[si, sj] if above is not None else None
            sub_below = below[si, sj] if below is not None else None
            sub_view = view[si, sj] if view is not None else None
            key = (
                sub.shape,
                sub.tobytes(),
                b"" if sub_above is None else sub_above.tobytes(),
                _relabel(sub_below),
                b"" if sub_view is None else sub_view.tobytes(),
            )
            hit = self.cache.get(key)
            if hit is None:
                c, picked, method, objective = self.program(sub, sub_above, sub_below, sub_view)
                self.counts[method] += 1
                chosen = [(int(c.type[n]), int(c.rotation[n]), int(c.i[n]), int(c.j[n])) for n in picked]
                hit = (chosen, objective if method == "ip" else float("inf"))
                if method == "ip":
                    self.cache[key] = hit
            else:
                self.counts["cached"] += 1
            placed.extend((t, r, si.start + i, sj.start + j) for t, r, i, j in hit[0])
            total += hit[1]
        return placed, total

    def layer(self, free, above, below, view, shift) -> np.ndarray:
        """Placements (n, 4: type index, rotation, i, j) covering one layer's free cells."""
        labels, _ = ndimage.label(free)
        c = self.candidates(free, above, below)
        g = layer_mod.greedy_layer(c, free.shape, labels, free)
        gid = np.full(free.shape, -1, dtype=np.int64)
        layer_mod.mark(gid, c, g, np.arange(len(g)))
        good = (c.type[g] == 0) & c.supported[g]
        if self.full_ip:
            release = free.copy()
        else:
            bad = np.zeros(free.shape, dtype=bool)
            layer_mod.mark(bad, c, g[~good])
            bad |= free & (gid < 0)  # single types: cells the greedy left
            zone = ndimage.binary_dilation(bad, np.ones((3, 3), dtype=bool), iterations=RELEASE_RADIUS) & free
            freed = np.unique(gid[zone])
            release = np.isin(gid, freed[freed >= 0]) | (free & (gid < 0))
        rows = np.stack([c.type[g], c.rotation[g], c.i[g], c.j[g]], axis=1)
        if not release.any():
            return rows
        if self.budget.left <= 0:  # budget spent: the greedy stands
            self.counts["skipped"] += 1
            return rows
        keep_rows = ~release[c.i[g], c.j[g]]
        above_left = above
        if above is not None:
            above_left = above.copy()
            kept = g[keep_rows]
            layer_mod.mark(above_left, c, kept[c.layers[kept] == 2], False)
        comp, _ = ndimage.label(release)
        greedy_comp = comp[c.i[g], c.j[g]]
        out = []
        for n, (sx, sy) in enumerate(ndimage.find_objects(comp), start=1):
            part = comp[sx, sy] == n
            win = [a[sx, sy] if a is not None else None for a in (above_left, below, view)]
            placed, cost = self.resolve(part, *win, shift)
            mine = g[greedy_comp == n]
            if cost < self.greedy_objective(c, mine, win[0], win[2], (sx.start, sy.start)) - 1e-9:
                self.counts["improved"] += 1
                if placed:
                    p = np.asarray(placed, dtype=np.int64)
                    p[:, 2] += sx.start
                    p[:, 3] += sy.start
                    out.append(p)
            else:
                keep_rows |= greedy_comp == n
        return np.concatenate([rows[keep_rows], *out])

    def greedy_objective(self, c, mine, above, view, corner) -> float:
        """The greedy's blocks `mine` of one component priced as the programs price them: with a
        view, their two-layer blocks at full price and a greedy cover of the next layer added."""
        if view is None or above is None or self.depth == 0:
            return float(c.cost[mine].sum())
        two = c.layers[mine] == 2
        total = float(c.cost[mine].sum() + layer_mod.TWO_LAYER_SAVING * two.sum())
        sub = layer_mod.Candidates(*(getattr(c, f)[mine] for f in layer_mod._FIELDS), c.names)
        sub.i = sub.i - corner[0]
        sub.j = sub.j - corner[1]
        free1 = above.copy()
        layer_mod.mark(free1, sub, np.nonzero(two)[0], False)
        up = view[:, :, 2] if view.shape[2] > 2 else None
        c1 = self.candidates(free1, up, np.where(view[:, :, 0], 0, -1))
        return total + float(c1.cost[layer_mod.greedy_layer(c1, free1.shape)].sum())

    def cover(self, filled: np.ndarray, progress=None) -> tuple[np.ndarray, np.ndarray]:
        """Every layer from the floor up: the owner grid and the block rows
        (type index, rotation, i, j, k, ex, ey, ez, id)."""
        nx, ny, nz = filled.shape
        owner = np.full(filled.shape, -1, dtype=np.int64)
        dims = np.array(
            [extent(BLOCK_TYPES[n], r) for n in self.names for r in (0, 1)], dtype=np.int64
        ).reshape(len(self.names), 2, 3)
        per_layer: list[np.ndarray] = []
        next_id = 1
        for k in range(nz):
            if progress is not None:
                progress(k)
            free = filled[:, :, k] & (owner[:, :, k] < 0)
            if not free.any():
                continue
            above = filled[:, :, k + 1] & (owner[:, :, k + 1] < 0) if k + 1 < nz else None
            below = owner[:, :, k - 1] if k > 0 else None
            view = filled[:, :, k : k + self.depth + 2] if self.cover_all and self.depth > 0 else None
            p = self.layer(free, above, below, view, 2 * (k % 2))
            if not len(p):
                continue
            p = p[np.lexsort((p[:, 3], p[:, 2]))]
            ext = dims[p[:, 0], p[:, 1]]
            ids = np.arange(next_id, next_id + len(p), dtype=np.int64)
            next_id += len(p)
            for a in range(int(ext[:, 0].max())):
                for b in range(int(ext[:, 1].max())):
                    m = (ext[:, 0] > a) & (ext[:, 1] > b)
                    owner[p[m, 2] + a, p[m, 3] + b, k] = ids[m]
                    m2 = m & (ext[:, 2] == 2)
                    if m2.any():
                        owner[p[m2, 2] + a, p[m2, 3] + b, k + 1] = ids[m2]
            per_layer.append(np.column_stack([p, np.full(len(p), k), ext, ids]))
        rows = np.concatenate(per_layer) if per_layer else np.zeros((0, 9), dtype=np.int64)
        return owner, rows


def block_structure(
    grid: VoxelGrid,
    pattern: str = HIERARCHICAL,
    max_ip_cells: int = DEFAULT_MAX_IP_CELLS,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    stats: dict | None = None,
    progress=None,
    time_budget_s: float = DEFAULT_TIME_BUDGET_S,
    full_ip_voxels: int = DEFAULT_FULL_IP_VOXELS,
    overhang_style: str = "stack",
    lookahead: int = DEFAULT_LOOKAHEAD,
) -> Structure:
    """Cover the grid's voxels with blocks of `pattern` ("hierarchical" or one block type).

    Hierarchical covers every voxel; a single type covers what it can and the structure's grid
    keeps only the covered voxels. `stats`, if given, receives solver counts: tiles solved by
    integer program ("ip"), by greedy after a program found nothing ("greedy"), reused ("cached"),
    components where the programs replaced the greedy ("improved"), tiles left to the greedy
    because the time budget was spent ("skipped", and "budget_exhausted"), "ip_seconds", and the
    passes run ("passes"). `progress`, if given, is called with the number of layers done.
    """
    names = pattern_types(pattern)
    cover_all = pattern == HIERARCHICAL
    if max_ip_cells < 4:
        raise MilabotError(f"max_ip_cells must be at least 4, not {max_ip_cells}")
    if not time_limit_s >= 0 or not time_budget_s >= 0:
        raise MilabotError(f"time limits must be zero or positive, not {time_limit_s} and {time_budget_s}")
    if overhang_style not in OVERHANG_STYLES:
        raise MilabotError(
            f"unknown overhang style {overhang_style!r}: use one of {', '.join(OVERHANG_STYLES)}"
        )
    if lookahead not in (0, 1):
        raise MilabotError(f"lookahead must be 0 or 1 layer, not {lookahead}")
    filled = np.asarray(grid.filled, dtype=bool)
    if filled.ndim != 3:
        raise MilabotError(f"voxel grid must be 3-dimensional, not shape {filled.shape}")
    hang = overhang_style == "stack"
    full_ip = not cover_all or int(filled.sum()) <= full_ip_voxels
    tile = max(4, int(np.sqrt(max_ip_cells)) // 2 * 2)
    budget = _Budget(time_budget_s, time_limit_s)
    # A hanging two-layer stack against a base plate plus a block above is decided by what lies
    # past the programs' view; small grids are blocked with both prices and the better kept.
    prices = [layer_mod.HANG_TWO_LAYER_PENALTY]
    if cover_all and hang and full_ip:
        prices.append(HANG_PENALTY_ALTERNATIVE)
    best = None
    counts: dict = {"ip": 0, "greedy": 0, "cached": 0, "improved": 0, "skipped": 0}
    passes = 0
    for price in prices:
        run = _Run(names, cover_all, hang, price, full_ip, tile, lookahead if cover_all else 0, budget)
        owner, rows = run.cover(filled, progress if passes == 0 else None)
        passes += 1
        for key, v in run.counts.items():
            counts[key] += v
        rests = _rests_on(owner, rows)
        score = (len(rows), -sum(len(r) >= 2 for r in rests) / max(len(rows), 1))
        if best is None or score < best[0]:
            best = (score, owner, rows, rests)
        hung = any(
            row[7] == 2 and row[4] > 0 and not on for row, on in zip(rows.tolist(), rests, strict=True)
        )
        if not hung or budget.left <= 0:
            break  # no hanging stack: a dearer one changes no program's optimum
    _, owner, rows, rests = best
    counts["budget_exhausted"] = counts["skipped"] > 0
    counts["ip_seconds"] = round(time_budget_s - budget.left, 3)
    counts["passes"] = passes
    blocks: list[Block] = []
    for (ti, rot, i, j, k, _ex, _ey, _ez, bid), on in zip(rows.tolist(), rests, strict=True):
        b = Block(int(bid), names[ti], (int(i), int(j), int(k)), rotation=int(rot), rests_on=on)
        if k > 0 and not on:
            b.overhang = True
            if cover_all and BLOCK_TYPES[b.type].layers == 1 and base_variant(b.type):
                b.type = base_variant(b.type)
        blocks.append(b)
    covered = owner >= 0
    if not cover_all:
        grid = VoxelGrid(covered, pitch_mm=grid.pitch_mm, origin_mm=np.asarray(grid.origin_mm).copy())
    elif not np.array_equal(covered, filled):  # a bug, never a user error
        raise AssertionError("hierarchical blocking left voxels uncovered")
    if stats is not None:
        stats.update(counts)
        stats["dropped_voxels"] = int(filled.sum() - covered.sum())
    return Structure(grid=grid, blocks=blocks, pattern=pattern)


def _rests_on(owner: np.ndarray, rows: np.ndarray) -> list[list[int]]:
    """Per block row (type, rot, i, j, k, ex, ey, ez, id): sorted ids of the blocks under it."""
    out: list[list[int]] = [[] for _ in range(len(rows))]
    up = rows[rows[:, 4] > 0]
    if not len(up):
        return out
    pos = {int(b): n for n, b in enumerate(rows[:, 8])}
    pairs = []
    for a in range(int(up[:, 5].max())):
        for b in range(int(up[:, 6].max())):
            m = (up[:, 5] > a) & (up[:, 6] > b)
            under = owner[up[m, 2] + a, up[m, 3] + b, up[m, 4] - 1]
            pairs.append(np.stack([up[m, 8], under], axis=1))
    pr = np.concatenate(pairs)
    pr = np.unique(pr[pr[:, 1] >= 0], axis=0)
    for bid, under in pr.tolist():
        out[pos[bid]].append(under)
    return out
