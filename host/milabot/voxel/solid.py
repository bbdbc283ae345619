"""Solid voxelization by column-wise ray crossings: cost grows with triangles + cells.

Each cell-centre column (i, j) is a vertical ray x = (i+.5)p, y = (j+.5)p (grid coordinates, origin
at the mesh's bounding-box minimum). Every triangle is rasterised onto the columns its XY projection
covers (vectorised: one row per (triangle, column) pair), giving the z of the hit and the sign of the
crossing (+1 where the face's normal points up). For each cell the crossings above its centre are
summed: the signed sum is the winding number along the ray, exact for a closed oriented mesh.

Exact ties (a ray through an edge or a vertex, as for meshes aligned to the lattice: the diagonal of
a 260 mm cube's top face passes through cell centres) use a symbolic perturbation: the ray is moved
to (x + e, y + e^2) with e -> 0. Each edge function is evaluated once per edge in a canonical
direction (from its lexicographically smaller end), so the two triangles sharing an edge see
bit-identical values with opposite signs and exactly one of them claims the ray. A cell centre
exactly at the height of a hit counts as above it (the centre is perturbed to z + e).

Columns where crossings do not balance (an odd number, or a non-zero signed total: the ray went
through a hole) are unreliable; their cells use the generalized winding number (w > 0.5).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import MilabotError
from ..structure import VoxelGrid
from .repair import Cleaned, clean
from .winding import winding_numbers

DEFAULT_PITCH_MM = 65.0
DEFAULT_MAX_CELLS = 20_000_000  # about 20 MB of grid, 160 MB of per-cell counts


@dataclass
class Crossings:
    column: np.ndarray  # flat column index i * ny + j
    z: np.ndarray
    sign: np.ndarray  # +1 normal up, -1 normal down


def grid_shape(extent: np.ndarray, pitch: float) -> tuple[int, int, int]:
    n = np.maximum(1, np.ceil(np.asarray(extent, dtype=float) / pitch - 1e-6)).astype(np.int64)
    return int(n[0]), int(n[1]), int(n[2])


def check_grid_size(shape: tuple[int, int, int], pitch: float, max_cells: int) -> None:
    cells = shape[0] * shape[1] * shape[2]
    if cells > max_cells:
        suggest = pitch * (cells / max_cells) ** (1.0 / 3.0)
        raise MilabotError(
            f"grid {shape[0]}x{shape[1]}x{shape[2]} = {cells:,} cells at pitch {pitch:g} mm is over the "
            f"limit of {max_cells:,} cells (~{max_cells * 9 // 1_000_000} MB); use --pitch "
            f"{np.ceil(suggest * 10) / 10:g} or more, or raise --max-cells"
        )


def column_crossings(tri: np.ndarray, nx: int, ny: int, pitch: float) -> Crossings:
    """Crossings of the column rays with triangles (m, 3, 3) given in grid coordinates."""
    x, y = tri[:, :, 0], tri[:, :, 1]
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    live = area != 0.0
    i_lo = np.maximum(np.ceil(x.min(axis=1) / pitch - 0.5 - 1e-9), 0).astype(np.int64)
    i_hi = np.minimum(np.floor(x.max(axis=1) / pitch - 0.5 + 1e-9), nx - 1).astype(np.int64)
    j_lo = np.maximum(np.ceil(y.min(axis=1) / pitch - 0.5 - 1e-9), 0).astype(np.int64)
    j_hi = np.minimum(np.floor(y.max(axis=1) / pitch - 0.5 + 1e-9), ny - 1).astype(np.int64)
    ni = np.where(live, i_hi - i_lo + 1, 0).clip(min=0)
    nj = np.where(live, j_hi - j_lo + 1, 0).clip(min=0)
    per = ni * nj
    t = np.repeat(np.arange(len(tri)), per)
    if len(t) == 0:
        empty = np.zeros(0)
        return Crossings(empty.astype(np.int64), empty, empty.astype(np.int64))
    start = np.cumsum(per) - per
    off = np.arange(len(t)) - start[t]
    ci = i_lo[t] + off // nj[t]
    cj = j_lo[t] + off % nj[t]
    px = (ci + 0.5) * pitch
    py = (cj + 0.5) * pitch
    s = np.sign(area[t])

    inside = np.ones(len(t), dtype=bool)
    w = np.empty((3, len(t)))
    for k in range(3):
        ax, ay = x[:, k], y[:, k]
        bx, by = x[:, (k + 1) % 3], y[:, (k + 1) % 3]
        swap = (bx < ax) | ((bx == ax) & (by < ay))
        cax, cay = np.where(swap, bx, ax), np.where(swap, by, ay)
        cbx, cby = np.where(swap, ax, bx), np.where(swap, ay, by)
        flip = np.where(swap, -1.0, 1.0)
        dx, dy = cbx - cax, cby - cay
        tie = np.where(dy != 0.0, -np.sign(dy), np.sign(dx))  # sign of the perturbation term
        e = dx[t] * (py - cay[t]) - dy[t] * (px - cax[t])
        eff = np.where(e != 0.0, np.sign(e), tie[t]) * flip[t]
        inside &= eff * s > 0
        w[k] = e * flip[t]
    t, s, w, ci, cj = t[inside], s[inside], w[:, inside], ci[inside], cj[inside]
    z0, z1, z2 = tri[t, 0, 2], tri[t, 1, 2], tri[t, 2, 2]
    a = area[t]
    z = z0 + (w[2] / a) * (z1 - z0) + (w[0] / a) * (z2 - z0)
    return Crossings(ci * ny + cj, z, s.astype(np.int64))


def fill(
    cr: Crossings, shape: tuple[int, int, int], pitch: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-cell winding number and crossing parity from the crossings, and the unreliable columns."""
    nx, ny, nz = shape
    ncol = nx * ny
    zc = (np.arange(nz) + 0.5) * pitch
    m = np.searchsorted(zc, cr.z, side="left")  # the hit is above cells k < m
    idx = cr.column * (nz + 1) + m
    signed = np.bincount(idx, weights=cr.sign, minlength=ncol * (nz + 1)).reshape(ncol, nz + 1)
    counts = np.bincount(idx, minlength=ncol * (nz + 1)).reshape(ncol, nz + 1)
    # Cell k sees the hits with m > k: a reversed cumulative sum over m = k+1 .. nz.
    wind = np.cumsum(signed[:, ::-1], axis=1)[:, ::-1][:, 1:]
    par = np.cumsum(counts[:, ::-1], axis=1)[:, ::-1][:, 1:]
    total_sign = signed.sum(axis=1)
    total_count = counts.sum(axis=1)
    bad_col = (total_sign != 0) | (total_count % 2 == 1)
    return (
        np.rint(wind).astype(np.int32).reshape(nx, ny, nz),
        par.astype(np.int32).reshape(nx, ny, nz),
        bad_col.reshape(nx, ny),
    )


def solid_cells(
    cleaned: Cleaned, origin: np.ndarray, shape: tuple[int, int, int], pitch: float
) -> tuple[np.ndarray, int, int]:
    """The filled grid, the number of unreliable columns and of cells decided by winding number."""
    tri = cleaned.vertices[cleaned.faces] - origin
    cr = column_crossings(tri, shape[0], shape[1], pitch)
    wind, _par, bad_col = fill(cr, shape, pitch)
    filled = wind > 0
    n_bad = int(bad_col.sum())
    fallback = 0
    if n_bad:
        bi, bj = np.nonzero(bad_col)
        k = np.arange(shape[2])
        ii = np.repeat(bi, shape[2])
        jj = np.repeat(bj, shape[2])
        kk = np.tile(k, n_bad)
        pts = (np.stack([ii, jj, kk], axis=1) + 0.5) * pitch
        gw = winding_numbers(pts, tri)
        filled[ii, jj, kk] = gw > 0.5
        fallback = len(pts)
    return filled, n_bad, fallback


def prepare(mesh) -> Cleaned:
    v = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=np.float64)
    f = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), dtype=np.int64)
    if len(v) == 0 or len(f) == 0:
        raise MilabotError("the mesh has no triangles")
    if not np.all(np.isfinite(v)):
        raise MilabotError("the mesh has NaN or infinite vertex coordinates")
    cleaned = clean(v, f)
    if len(cleaned.faces) == 0:
        raise MilabotError("the mesh has no triangles with area (zero volume)")
    ext = cleaned.vertices.max(axis=0) - cleaned.vertices.min(axis=0)
    if np.any(ext <= 0) or abs(cleaned.signed_volume) <= 1e-9 * float(np.prod(np.maximum(ext, 1e-300))):
        raise MilabotError("the mesh encloses zero volume (flat or empty shape)")
    return cleaned


def voxelize(
    mesh,
    pitch_mm: float = DEFAULT_PITCH_MM,
    max_cells: int = DEFAULT_MAX_CELLS,
    estimate: bool = True,
):
    """Solid voxels of `mesh` at `pitch_mm`: a cell is in when its centre is inside the solid.

    Returns (VoxelGrid, VoxelReport). Raises MilabotError for every bad input.
    """
    from .report import build_report

    start = time.perf_counter()
    try:
        pitch = float(pitch_mm)
    except (TypeError, ValueError):
        raise MilabotError(f"pitch {pitch_mm!r} is not a number") from None
    if not np.isfinite(pitch) or pitch <= 0:
        raise MilabotError(f"pitch must be a positive number of millimetres, not {pitch_mm!r}")
    cleaned = prepare(mesh)
    lo = cleaned.vertices.min(axis=0)
    hi = cleaned.vertices.max(axis=0)
    shape = grid_shape(hi - lo, pitch)
    check_grid_size(shape, pitch, max_cells)
    filled, bad_cols, fallback = solid_cells(cleaned, lo, shape, pitch)
    grid = VoxelGrid(filled, pitch_mm=pitch, origin_mm=lo.copy())
    seconds = time.perf_counter() - start
    report = build_report(grid, cleaned, bad_cols, fallback, seconds, estimate=estimate, max_cells=max_cells)
    return grid, report
