"""One block layer: candidate placements and the choice among them (integer program or greedy).

A candidate is (type, rotation, i, j) with its footprint on cells of layer k that are filled and not
yet covered (a two-layer type also needs those cells free in layer k+1). Its cost:
  1 per block (few blocks), less TWO_LAYER_SAVING for a two-layer block (it saves a block above),
  less BRIDGE_BONUS when it rests on two or more distinct blocks below (stagger: bridge the seams),
  plus OVERHANG_PENALTY when nothing at all is under it above the floor.
Hierarchical layers must cover every cell once (units make that always feasible); single-type
layers cover as many cells as they can (cost = -cells + small bonuses).

The integer program (scipy.optimize.milp, HiGHS) is solved per connected region of the layer, in
tiles of at most `max_ip_cells` cells (tile seams move by two cells from layer to layer so the
tiles' seams are bridged as well); a tile with no solution in the time limit is done greedily.
Identical sub-problems (same free cells, same pattern of blocks below) reuse the first solution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import csr_matrix

from ..structure import BLOCK_TYPES
from .catalogue import extent, rotations

TWO_LAYER_SAVING = 0.45
BRIDGE_BONUS = 0.25
SUPPORT_BONUS = 0.02  # per supported bottom cell, per cell of the block (prefers full support)
OVERHANG_PENALTY = 3.0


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
    names: list[str]

    def __len__(self) -> int:
        return len(self.i)

    def subset(self, keep: np.ndarray) -> Candidates:
        return Candidates(
            *(getattr(self, f)[keep] for f in ("type", "rotation", "i", "j", "ex", "ey", "layers", "cost")),
            self.supported[keep],
            self.names,
        )


def _window_all(mask: np.ndarray, ex: int, ey: int) -> np.ndarray:
    """fits[i, j]: the ex x ey window at (i, j) lies in mask (shape (nx-ex+1, ny-ey+1))."""
    nx, ny = mask.shape
    if ex > nx or ey > ny:
        return np.zeros((max(nx - ex + 1, 0), max(ny - ey + 1, 0)), dtype=bool)
    s = np.zeros((nx + 1, ny + 1), dtype=np.int64)
    s[1:, 1:] = np.cumsum(np.cumsum(mask, axis=0), axis=1)
    total = s[ex:, ey:] - s[:-ex, ey:] - s[ex:, :-ey] + s[:-ex, :-ey]
    return total == ex * ey


def candidates(
    free: np.ndarray,
    free_above: np.ndarray | None,
    below: np.ndarray | None,
    names: list[str],
    cover_all: bool,
) -> Candidates:
    """All placements on `free` (nx, ny); `below` is the owner grid of the layer under (-1: none)."""
    cols: dict[str, list[np.ndarray]] = {k: [] for k in ("type", "rotation", "i", "j", "ex", "ey", "layers")}
    costs, sup = [], []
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
                win = np.stack(
                    [below[ii + a, jj + b] for a in range(ex) for b in range(ey)], axis=1
                )  # (n, ex*ey)
                n_sup = (win >= 0).sum(axis=1)
                srt = np.sort(win, axis=1)
                distinct = ((srt[:, 1:] != srt[:, :-1]) & (srt[:, 1:] >= 0)).sum(axis=1) + (srt[:, 0] >= 0)
            supported = n_sup > 0
            if ez == 2 and cover_all:
                keep = supported  # hierarchical: a two-layer block never hangs (base plates do)
                ii, jj, n_sup, distinct, supported = (
                    ii[keep],
                    jj[keep],
                    n_sup[keep],
                    distinct[keep],
                    supported[keep],
                )
                n = len(ii)
                if n == 0:
                    continue
            cost = np.where(distinct >= 2, -BRIDGE_BONUS, 0.0) - SUPPORT_BONUS * n_sup / (ex * ey)
            cost = cost + np.where(supported, 0.0, OVERHANG_PENALTY)
            if cover_all:
                cost = cost + 1.0 - (TWO_LAYER_SAVING if ez == 2 else 0.0)
            else:
                cost = cost * 0.1 - cells
            for key, val in (("type", ti), ("rotation", r), ("ex", ex), ("ey", ey), ("layers", ez)):
                cols[key].append(np.full(n, val, dtype=np.int64))
            cols["i"].append(ii.astype(np.int64))
            cols["j"].append(jj.astype(np.int64))
            costs.append(cost)
            sup.append(supported)
    if not costs:
        z = np.zeros(0, dtype=np.int64)
        return Candidates(z, z, z, z, z, z, z, np.zeros(0), np.zeros(0, dtype=bool), names)
    return Candidates(
        *(np.concatenate(cols[k]) for k in ("type", "rotation", "i", "j", "ex", "ey", "layers")),
        np.concatenate(costs),
        np.concatenate(sup),
        names,
    )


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
    """Cheapest first (largest, bridging, supported), skipping overlaps. Returns chosen indices."""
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
    res = milp(
        c.cost,
        constraints=constraints,
        integrality=np.ones(len(c)),
        bounds=Bounds(0, 1),
        options={"time_limit": time_limit, "disp": False},
    )
    if res.x is not None and res.status in (0, 1):
        return np.nonzero(res.x > 0.5)[0], "ip"
    return greedy(c, shape), "greedy"


def regions(free: np.ndarray) -> list[np.ndarray]:
    """Masks (full layer shape) of the 4-connected regions of a layer's free cells."""
    labels, n = ndimage.label(free)
    return [labels == index + 1 for index in range(n)]
