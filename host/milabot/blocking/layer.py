"""One block layer: candidate placements and the choice among them (greedy, integer program).

A candidate is (type, rotation, i, j) with its footprint on cells of layer k that are filled and not
yet covered (a two-layer type also needs those cells free in layer k+1). Its cost:
  1 per block (few blocks), less TWO_LAYER_SAVING for a two-layer block (it saves a block above),
  less BRIDGE_BONUS when it rests on two or more distinct blocks below (stagger: bridge the seams),
  less SUPPORT_BONUS x its supported share, plus OVERHANG_PENALTY when nothing at all is under it
  above the floor. A block resting on anything below, even one cell of it, is supported.
Hierarchical layers must cover every cell once (units make that always feasible); single-type
layers cover as many cells as they can (cost = -cells + small bonuses).

Two ways to choose (hierarchical.py decides which cells get which):
- `greedy_layer`: whole layer at once in numpy. Types largest first, supported placements before
  hanging ones; within a type, every pass takes, per connected region, all the still-free
  placements of the one (rotation, phase) lattice that scores best (placements + bridging ones),
  so a pass never overlaps itself and layers stagger by themselves (a turned block bridges the
  seams of the layer pair below).
- `solve`: an integer program (scipy.optimize.milp, HiGHS): exact cover of a tile's cells at
  minimum total cost, at most one two-layer block per cell above; greedy when it finds nothing in
  its time limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csr_matrix, hstack, vstack

from ..structure import BLOCK_TYPES
from .catalogue import extent, rotations

TWO_LAYER_SAVING = 0.45
BRIDGE_BONUS = 0.25
SUPPORT_BONUS = 0.02  # per supported bottom cell, per cell of the block (prefers full support)
OVERHANG_PENALTY = 3.0
STRAND_WEIGHT = 1.0  # greedy: placements a stranded cell is worth
MIP_GAP = 1e-4  # relative optimality gap at which a program stops
HANG_TWO_LAYER_PENALTY = 0.5  # on top of OVERHANG_PENALTY for a hanging two-layer block
_FIELDS = ("type", "rotation", "i", "j", "ex", "ey", "layers", "cost", "supported", "bridges")


@dataclass
class Candidates:
    type: np.ndarray  # index into names
    rotation: np.ndarray
    i: np.ndarray
    j: np.ndarray
    ex: np.ndarray
    ey: np.ndarray
    layers: np.ndarray
    cost: np.ndarray
    supported: np.ndarray  # bool: something under it (or the floor)
    bridges: np.ndarray  # bool: rests on two or more distinct blocks
    names: list[str]

    def __len__(self) -> int:
        return len(self.i)

    def subset(self, keep: np.ndarray) -> Candidates:
        return Candidates(*(getattr(self, f)[keep] for f in _FIELDS), self.names)


def _window_all(mask: np.ndarray, ex: int, ey: int) -> np.ndarray:
    """fits[i, j]: the ex x ey window at (i, j) lies in mask (shape (nx-ex+1, ny-ey+1))."""
    nx, ny = mask.shape
    if ex > nx or ey > ny:
        return np.zeros((max(nx - ex + 1, 0), max(ny - ey + 1, 0)), dtype=bool)
    s = _integral(mask)
    total = s[ex:, ey:] - s[:-ex, ey:] - s[ex:, :-ey] + s[:-ex, :-ey]
    return total == ex * ey


def _integral(mask: np.ndarray) -> np.ndarray:
    nx, ny = mask.shape
    s = np.zeros((nx + 1, ny + 1), dtype=np.int32)
    np.cumsum(np.cumsum(mask, axis=0, dtype=np.int32), axis=1, out=s[1:, 1:])
    return s


def _window_empty(s: np.ndarray, i, j, ex, ey) -> np.ndarray:
    """The windows at (i, j) of size (ex, ey) hold no cell of the mask whose integral is s."""
    return (s[i + ex, j + ey] - s[i, j + ey] - s[i + ex, j] + s[i, j]) == 0


def candidates(
    free: np.ndarray,
    free_above: np.ndarray | None,
    below: np.ndarray | None,
    names: list[str],
    cover_all: bool,
    hang_two_layer: bool = True,
    hang_penalty: float | None = None,
) -> Candidates:
    """All placements on `free` (nx, ny); `below` is the owner grid of the layer under (-1: none).

    `hang_two_layer` False keeps hierarchical two-layer blocks off cells with nothing under them
    (overhangs then get single-layer base plates only). `hang_penalty` is what a hanging two-layer
    block costs on top of OVERHANG_PENALTY (default HANG_TWO_LAYER_PENALTY).
    """
    extra = HANG_TWO_LAYER_PENALTY if hang_penalty is None else float(hang_penalty)
    cols: dict[str, list[np.ndarray]] = {f: [] for f in _FIELDS}
    for ti, name in enumerate(names):
        t = BLOCK_TYPES[name]
        for r in rotations(t):
            ex, ey, ez = extent(t, r)
            if ez == 2:
                if free_above is None:
                    continue
                fits = _window_all(free & free_above, ex, ey)
            else:
                fits = _window_all(free, ex, ey)
            ii, jj = np.nonzero(fits)
            if len(ii) == 0:
                continue
            n = len(ii)
            cells = ex * ey * ez
            if below is None:
                n_sup = np.full(n, ex * ey)
                distinct = np.zeros(n, dtype=np.int64)
            else:
                win = np.stack([below[ii + a, jj + b] for a in range(ex) for b in range(ey)], axis=1)
                n_sup = (win >= 0).sum(axis=1)
                srt = np.sort(win, axis=1)
                distinct = ((srt[:, 1:] != srt[:, :-1]) & (srt[:, 1:] >= 0)).sum(axis=1) + (srt[:, 0] >= 0)
            supported = n_sup > 0
            if ez == 2 and cover_all and not hang_two_layer:
                ii, jj, n_sup, distinct, supported = (
                    v[supported] for v in (ii, jj, n_sup, distinct, supported)
                )
                n = len(ii)
                if n == 0:
                    continue
            cost = np.where(distinct >= 2, -BRIDGE_BONUS, 0.0) - SUPPORT_BONUS * n_sup / (ex * ey)
            hang_cost = OVERHANG_PENALTY + (extra if ez == 2 else 0.0)
            cost = cost + np.where(supported, 0.0, hang_cost)
            if cover_all:
                cost = cost + 1.0 - (TWO_LAYER_SAVING if ez == 2 else 0.0)
            else:
                cost = cost * 0.1 - cells
            for key, val in (("type", ti), ("rotation", r), ("ex", ex), ("ey", ey), ("layers", ez)):
                cols[key].append(np.full(n, val, dtype=np.int64))
            cols["i"].append(ii.astype(np.int64))
            cols["j"].append(jj.astype(np.int64))
            cols["cost"].append(cost)
            cols["supported"].append(supported)
            cols["bridges"].append(distinct >= 2)
    if not cols["cost"]:
        z = np.zeros(0, dtype=np.int64)
        zb = np.zeros(0, dtype=bool)
        return Candidates(z, z, z, z, z, z, z, np.zeros(0), zb, zb, names)
    return Candidates(*(np.concatenate(cols[f]) for f in _FIELDS), names)


def _cover_matrix(c: Candidates, shape: tuple[int, int], top: bool) -> csr_matrix:
    """Rows: cells of the layer (top=False) or of the layer above (two-layer blocks only)."""
    nx, ny = shape
    rows, cols = [], []
    sel = np.nonzero(c.layers == 2)[0] if top else np.arange(len(c))
    for a in range(int(c.ex.max(initial=0))):
        for b in range(int(c.ey.max(initial=0))):
            m = sel[(c.ex[sel] > a) & (c.ey[sel] > b)]
            rows.append((c.i[m] + a) * ny + (c.j[m] + b))
            cols.append(m)
    r = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    k = np.concatenate(cols) if cols else np.zeros(0, dtype=np.int64)
    return csr_matrix((np.ones(len(r)), (r, k)), shape=(nx * ny, len(c)))


def greedy(c: Candidates, shape: tuple[int, int]) -> np.ndarray:
    """Cheapest first (largest, bridging, supported), skipping overlaps. Returns chosen indices.

    One candidate at a time (the reference greedy); `greedy_layer` is the fast whole-layer one.
    """
    used = np.zeros(shape, dtype=bool)
    used_top = np.zeros(shape, dtype=bool)
    order = np.lexsort((c.j, c.i, c.cost))
    chosen = []
    for n in order:
        i, j, ex, ey = int(c.i[n]), int(c.j[n]), int(c.ex[n]), int(c.ey[n])
        if used[i : i + ex, j : j + ey].any():
            continue
        if c.layers[n] == 2 and used_top[i : i + ex, j : j + ey].any():
            continue
        used[i : i + ex, j : j + ey] = True
        if c.layers[n] == 2:
            used_top[i : i + ex, j : j + ey] = True
        chosen.append(n)
    return np.asarray(chosen, dtype=np.int64)


def mark(mask: np.ndarray, c: Candidates, idx: np.ndarray, value=True) -> None:
    """Set the footprint cells of candidates `idx` in `mask` to `value` (a scalar or one per idx)."""
    if len(idx) == 0:
        return
    ex, ey, i, j = c.ex[idx], c.ey[idx], c.i[idx], c.j[idx]
    per = np.ndim(value) > 0
    for a in range(int(ex.max())):
        for b in range(int(ey.max())):
            m = (ex > a) & (ey > b)
            mask[i[m] + a, j[m] + b] = value[m] if per else value


def _stranded(left: np.ndarray) -> np.ndarray:
    """Cells of `left` in no 2x2 window of `left`: only unit blocks can cover them."""
    fits = _window_all(left, 2, 2)
    ok = np.zeros_like(left)
    fx, fy = fits.shape
    for a in (0, 1):
        for b in (0, 1):
            ok[a : a + fx, b : b + fy] |= fits
    return left & ~ok


def greedy_layer(
    c: Candidates,
    shape: tuple[int, int],
    labels: np.ndarray | None = None,
    free: np.ndarray | None = None,
) -> np.ndarray:
    """Whole-layer greedy in lattice passes (see the module doc). Returns chosen indices.

    `labels` (the layer's connected regions, 0 outside) lets each region take its own phase.
    With `free` (the layer's free cells), the first pass of each two-layer type also counts,
    per lattice, the cells it would strand (in no 2x2 window of what is left: units only) and
    takes the lattice with the best placements less strandings (an odd-width band then gets
    its lattice shifted so both leftover strips are two or three cells wide, not one).
    """
    if len(c) == 0:
        return np.zeros(0, dtype=np.int64)
    if labels is None:
        labels = np.zeros(shape, dtype=np.int64)
    region = labels[c.i, c.j].astype(np.int64)
    n_reg = int(region.max()) + 1
    used = np.zeros(shape, dtype=bool)
    used_top = np.zeros(shape, dtype=bool)
    chosen: list[np.ndarray] = []
    period = int(c.ex.max()) * int(c.ey.max())
    n_opt = 2 * period
    two = c.layers == 2
    for hanging in (False, True):
        for ti in range(len(c.names)):
            grp = np.nonzero((c.type == ti) & (c.supported != hanging))[0]
            first = True
            while len(grp):
                ok = _window_empty(_integral(used), c.i[grp], c.j[grp], c.ex[grp], c.ey[grp])
                if two[grp].any():
                    top_ok = _window_empty(_integral(used_top), c.i[grp], c.j[grp], c.ex[grp], c.ey[grp])
                    ok &= top_ok | ~two[grp]
                grp = grp[ok]
                if not len(grp):
                    break
                ex, ey = c.ex[grp], c.ey[grp]
                option = c.rotation[grp] * period + (c.i[grp] % ex) * ey + (c.j[grp] % ey)
                weight = 1.0 + 0.5 * c.bridges[grp] - 0.01 * c.cost[grp]
                key = region[grp] * n_opt + option
                score = np.bincount(key, weights=weight, minlength=n_reg * n_opt).reshape(n_reg, n_opt)
                if free is not None and first and int(c.layers[grp[0]]) == 2:
                    left = free & ~used
                    for o in np.unique(option):
                        foot = np.zeros(shape, dtype=bool)
                        mark(foot, c, grp[option == o])
                        lost = np.bincount(labels[_stranded(left & ~foot)], minlength=n_reg)
                        score[:, o] -= STRAND_WEIGHT * lost[:n_reg]
                first = False
                best = score.argmax(axis=1)
                take = option == best[region[grp]]
                pick = grp[take]
                mark(used, c, pick)
                mark(used_top, c, pick[two[pick]])
                chosen.append(pick)
                grp = grp[~take]
    return np.concatenate(chosen) if chosen else np.zeros(0, dtype=np.int64)


def solve(c: Candidates, free: np.ndarray, cover_all: bool, time_limit: float) -> tuple[np.ndarray, str]:
    """Chosen candidate indices and the method used ("ip" or "greedy")."""
    if len(c) == 0:
        return np.zeros(0, dtype=np.int64), "ip"
    shape = free.shape
    a = _cover_matrix(c, shape, top=False)
    need = free.ravel()
    rows = np.nonzero(need)[0]
    constraints = [LinearConstraint(a[rows], 1.0 if cover_all else 0.0, 1.0)]
    if (c.layers == 2).any():
        t = _cover_matrix(c, shape, top=True)
        used_rows = np.nonzero(np.asarray(t.sum(axis=1)).ravel() > 1)[0]
        if len(used_rows):
            constraints.append(LinearConstraint(t[used_rows], 0.0, 1.0))
    if time_limit > 0:
        res = milp(
            c.cost,
            constraints=constraints,
            integrality=np.ones(len(c)),
            bounds=Bounds(0, 1),
            options={"time_limit": time_limit, "disp": False, "mip_rel_gap": MIP_GAP},
        )
        if res.x is not None and res.status in (0, 1):
            return np.nonzero(res.x > 0.5)[0], "ip"
    return greedy_layer(c, shape), "greedy"


def solve_lookahead(
    c0: Candidates,
    views: list[Candidates],
    shape: tuple[int, int],
    frees: list[np.ndarray],
    time_limit: float,
) -> tuple[np.ndarray, str, float]:
    """Hierarchical layer k with the layers above in view: chosen indices into c0, the method, and
    the program's objective (inf after a greedy fallback).

    c0 are layer k's candidates on frees[0]; views[m] those of layer k+1+m on frees[m+1], as if
    the layers under were all covered (supported where the layer under is filled). One program
    covers every layer in view exactly (a two-layer block covers its cells of two layers) and at
    most once the cells of the layer past the view that the last layer's two-layer blocks reach.
    Only layer k's choice is kept; the next layer is solved again with one more layer in view.
    Two-layer blocks lose TWO_LAYER_SAVING (their upper half is in the program) except on the
    last layer in view (theirs reaches beyond it).
    """
    if len(c0) == 0:
        return np.zeros(0, dtype=np.int64), "ip", 0.0
    if time_limit <= 0:
        return greedy_layer(c0, shape), "greedy", float("inf")
    layers = [c0, *views]
    offsets = np.cumsum([0] + [len(c) for c in layers])
    n = int(offsets[-1])
    costs = []
    for m, c in enumerate(layers):
        last = m == len(layers) - 1
        costs.append(c.cost + (0.0 if last else np.where(c.layers == 2, TWO_LAYER_SAVING, 0.0)))
    blocks, lower, upper = [], [], []

    def place(parts: list[tuple[int, csr_matrix]], n_rows: int) -> csr_matrix:
        cols = [csr_matrix((n_rows, len(c))) for c in layers]
        for m, mat in parts:
            cols[m] = mat
        return hstack(cols)

    for m, free in enumerate(frees):
        rows = np.nonzero(free.ravel())[0]
        if not len(rows):
            continue
        parts = []
        if len(layers[m]):
            parts.append((m, _cover_matrix(layers[m], shape, top=False)[rows]))
        if m > 0 and len(layers[m - 1]):
            parts.append((m - 1, _cover_matrix(layers[m - 1], shape, top=True)[rows]))
        blocks.append(place(parts, len(rows)))
        lower.append(np.ones(len(rows)))
        upper.append(np.ones(len(rows)))
    last = layers[-1]
    if len(frees) == len(layers) and len(last) and (last.layers == 2).any():
        t = _cover_matrix(last, shape, top=True)
        used = np.nonzero(np.asarray(t.sum(axis=1)).ravel() > 1)[0]
        if len(used):
            blocks.append(place([(len(layers) - 1, t[used])], len(used)))
            lower.append(np.zeros(len(used)))
            upper.append(np.ones(len(used)))
    a = vstack(blocks).tocsr()
    res = milp(
        np.concatenate(costs),
        constraints=[LinearConstraint(a, np.concatenate(lower), np.concatenate(upper))],
        integrality=np.ones(n),
        bounds=Bounds(0, 1),
        options={"time_limit": time_limit, "disp": False, "mip_rel_gap": MIP_GAP},
    )
    if res.x is not None and res.status in (0, 1):
        return np.nonzero(res.x[: len(c0)] > 0.5)[0], "ip", float(np.concatenate(costs) @ np.round(res.x))
    return greedy_layer(c0, shape), "greedy", float("inf")


def regions(free: np.ndarray) -> list[np.ndarray]:
    """Masks (full layer shape) of the 4-connected regions of a layer's free cells."""
    labels, n = ndimage.label(free)
    return [labels == index + 1 for index in range(n)]
