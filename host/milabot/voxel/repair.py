"""Mesh clean-up before the inside test: what real, dirty meshes need, each repair reported.

Works on plain arrays (vertices (n, 3) float64, faces (m, 3) int64) and returns a `Cleaned` with
the repaired arrays and the list of repairs done, in words, for the report.

Rules (docs/voxelization.md, "Robustness"):
- vertices at bit-identical positions are merged (STL stores every corner separately);
- faces with a repeated vertex or zero area are dropped;
- a face listed twice with the same winding is kept once;
- a face listed twice with opposite windings (a two-sided export) is kept once when removing the
  second copy leaves its edges manifold; otherwise the pair is a wall between two touching parts
  and both copies stay (their crossings cancel in the winding number and pair up in parity);
- inconsistent winding inside a part is fixed by propagation (trimesh.repair.fix_winding);
- a part (edge-connected set of faces) whose signed volume is negative is turned inside out.
After this the mesh is "closed" when every edge has as many uses in one direction as in the other
(an oriented cycle); then the winding number along a ray is exact. Edges where that fails are
holes, and columns that see an unbalanced set of crossings fall back to the generalized winding
number (milabot.voxel.winding).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


@dataclass
class Cleaned:
    vertices: np.ndarray
    faces: np.ndarray
    repairs: list[str] = field(default_factory=list)
    closed: bool = True  # every edge balanced: the winding number is exact
    open_edges: int = 0
    parts: int = 0
    signed_volume: float = 0.0


def _edges(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edge id per face corner (m, 3), its direction sign (m, 3), and the edge count."""
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2)
    sign = np.where(directed[:, 0] < directed[:, 1], 1, -1)
    key = np.sort(directed, axis=1)
    _, edge_id = np.unique(key[:, 0] * (int(key.max(initial=0)) + 1) + key[:, 1], return_inverse=True)
    edge_id = edge_id.reshape(-1)
    n_edges = int(edge_id.max()) + 1 if len(edge_id) else 0
    return edge_id.reshape(-1, 3), sign.reshape(-1, 3), np.asarray(n_edges)


def _net_and_count(edge_id: np.ndarray, sign: np.ndarray, n_edges: int) -> tuple[np.ndarray, np.ndarray]:
    net = np.bincount(edge_id.ravel(), weights=sign.ravel(), minlength=n_edges).astype(np.int64)
    count = np.bincount(edge_id.ravel(), minlength=n_edges)
    return net, count


def _signed_volumes(v: np.ndarray, f: np.ndarray, label: np.ndarray, n: int) -> np.ndarray:
    tri = v[f]
    six = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2]))
    return np.bincount(label, weights=six, minlength=n) / 6.0


def _row_keys(rows: np.ndarray, n: int) -> np.ndarray:
    """One int64 per row of small non-negative ints (< max(n, 2)), or a void view when too big."""
    base = max(int(n), 2)
    if base ** rows.shape[1] < 2**62:
        key = np.zeros(len(rows), dtype=np.int64)
        for c in range(rows.shape[1]):
            key = key * base + rows[:, c]
        return key
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    return rows.view(np.dtype((np.void, 8 * rows.shape[1]))).ravel()


def clean(vertices: np.ndarray, faces: np.ndarray) -> Cleaned:
    repairs: list[str] = []
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)

    order = np.lexsort((v[:, 2], v[:, 1], v[:, 0]))
    sv = v[order]
    new = np.ones(len(sv), dtype=bool)
    new[1:] = np.any(sv[1:] != sv[:-1], axis=1)
    uv = sv[new]
    inverse = np.empty(len(v), dtype=np.int64)
    inverse[order] = np.cumsum(new) - 1
    if len(uv) < len(v):
        f = inverse.reshape(-1)[f]
        v = uv
    # Degenerate faces: a repeated vertex or zero area.
    tri = v[f]
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    bad = repeated | (area2 == 0.0)
    if bad.any():
        repairs.append(f"dropped {int(bad.sum())} degenerate faces")
        f = f[~bad]
    if len(f) == 0:
        return Cleaned(v, f, repairs, closed=False, parts=0, signed_volume=0.0)

    # Duplicates. A face's orientation relative to its sorted vertex triple: even or odd permutation.
    key = np.sort(f, axis=1)
    rot = np.argmin(f, axis=1)
    lead = np.take_along_axis(f, np.stack([rot, (rot + 1) % 3], axis=1), axis=1)
    parity = (lead[:, 1] == key[:, 1]).astype(np.int64)  # 1: same cyclic order as sorted
    _, first, group = np.unique(
        _row_keys(np.concatenate([key, parity[:, None]], axis=1), len(v)),
        return_index=True,
        return_inverse=True,
    )
    group = group.reshape(-1)
    keep = np.zeros(len(f), dtype=bool)
    keep[first] = True
    if (~keep).any():
        repairs.append(f"dropped {int((~keep).sum())} duplicate faces with the same winding")
        f, key, parity = f[keep], key[keep], parity[keep]
    _, tri_group, tri_count = np.unique(_row_keys(key, len(v)), return_inverse=True, return_counts=True)
    tri_group = tri_group.reshape(-1)
    paired = tri_count[tri_group] > 1  # an opposite-winding pair (exactly two faces now)
    if paired.any():
        edge_id, sign, n_edges = _edges(f)
        _, count = _net_and_count(edge_id, sign, int(n_edges))
        # Under "keep one" the later copy of each pair goes (an exporter appends the back faces).
        last = np.zeros(len(tri_count), dtype=np.int64)
        np.maximum.at(last, tri_group, np.arange(len(f)))
        second = paired & (np.arange(len(f)) == last[tri_group])
        removed = np.bincount(edge_id[second].ravel(), minlength=int(n_edges))
        after = count - removed
        kept_ok = np.all(after[edge_id] == 2, axis=1) & paired & ~second
        pair_ok = np.zeros(len(tri_count), dtype=bool)
        pair_ok[tri_group[kept_ok]] = True
        drop = second & pair_ok[tri_group]
        if drop.any():
            repairs.append(f"kept one copy of {int(drop.sum())} faces doubled with opposite winding")
            f = f[~drop]
        walls = int(paired.sum() - 2 * drop.sum())
        if walls:
            repairs.append(f"kept {walls // 2} opposite-winding face pairs as walls between touching parts")

    edge_id, sign, n_edges = _edges(f)
    net, count = _net_and_count(edge_id, sign, int(n_edges))
    flipped_order = np.any((count[edge_id] == 2) & (np.abs(net[edge_id]) == 2), axis=1)
    if flipped_order.any():
        import trimesh

        mesh = trimesh.Trimesh(v, f, process=False)
        before = mesh.faces.copy()
        trimesh.repair.fix_winding(mesh)
        f = np.asarray(mesh.faces, dtype=np.int64)
        changed = int(np.any(f != before, axis=1).sum())
        repairs.append(f"fixed inconsistent winding ({changed} faces reversed)")
        edge_id, sign, n_edges = _edges(f)
        net, count = _net_and_count(edge_id, sign, int(n_edges))

    # Parts: faces connected through shared edges.
    m = len(f)
    rows = np.repeat(np.arange(m), 3)
    graph = coo_matrix(
        (np.ones(3 * m, dtype=np.int8), (rows, m + edge_id.ravel())), shape=(m + int(n_edges),) * 2
    )
    n_parts, labels = connected_components(graph, directed=False)
    face_label = labels[:m]
    _, face_label = np.unique(face_label, return_inverse=True)
    n_parts = int(face_label.max()) + 1
    vol = _signed_volumes(v, f, face_label, n_parts)
    inverted = vol < 0
    if inverted.any():
        flip = inverted[face_label]
        f = f.copy()
        f[flip] = f[flip][:, ::-1]
        repairs.append(f"turned {int(inverted.sum())} inside-out parts (negative volume) the right way out")
        vol = np.abs(vol)
        edge_id, sign, n_edges = _edges(f)
        net, count = _net_and_count(edge_id, sign, int(n_edges))
    open_edges = int(np.count_nonzero(net))
    if open_edges:
        repairs.append(f"mesh is open ({open_edges} unbalanced edges): winding-number fallback where needed")
    return Cleaned(
        v,
        f,
        repairs,
        closed=open_edges == 0,
        open_edges=open_edges,
        parts=n_parts,
        signed_volume=float(vol.sum()),
    )
