"""Generalized winding number (Jacobson et al. 2013): the fallback inside test for open meshes.

w(p) = sum over triangles of the solid angle they subtend at p, over 4 pi (van Oosterom and
Strackee's formula). It is 1 inside and 0 outside a closed outward mesh, and degrades smoothly
where faces are missing, so `w > 0.5` is a robust inside test. Cost is points x triangles, so the
voxelizer calls it only for the cells of the few columns where ray parity is unreliable.
"""

from __future__ import annotations

import numpy as np


def winding_numbers(points: np.ndarray, triangles: np.ndarray, chunk: int = 4_000_000) -> np.ndarray:
    """Winding number of each point (n, 3) with respect to triangles (m, 3, 3)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    triangles = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
    out = np.zeros(len(points))
    if len(points) == 0 or len(triangles) == 0:
        return out
    step = max(1, chunk // len(triangles))
    for s in range(0, len(points), step):
        p = points[s : s + step, None, None, :]
        d = triangles[None, :, :, :] - p  # (k, m, 3, 3)
        a, b, c = d[:, :, 0], d[:, :, 1], d[:, :, 2]
        la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
        num = np.einsum("kmi,kmi->km", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("kmi,kmi->km", a, b) * lc
            + np.einsum("kmi,kmi->km", b, c) * la
            + np.einsum("kmi,kmi->km", c, a) * lb
        )
        out[s : s + step] = np.arctan2(num, den).sum(axis=1) / (2.0 * np.pi)
    return out
