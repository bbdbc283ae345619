"""Procedural shapes for tests and demos: trimesh meshes in millimetres, Z up, bounding-box minimum
at the origin (on the floor). Sizes default to whole numbers of 65 mm cells so expected voxel sets
are easy to state; curved shapes are fine polygons (see each function for its sections).

Dirty variants of any shape, as real exporters produce them: `doubled` (every face twice, opposite
windings: a two-sided export), `open_mesh` (faces removed), `inverted` (inside out), `touching`
(two boxes sharing a face, each a closed part of its own).
"""

from __future__ import annotations

import manifold3d
import numpy as np
import trimesh

PITCH = 65.0


def _to_mesh(m: manifold3d.Manifold) -> trimesh.Trimesh:
    out = m.to_mesh()
    mesh = trimesh.Trimesh(np.asarray(out.vert_properties)[:, :3], np.asarray(out.tri_verts), process=False)
    return _on_floor(mesh)


def _on_floor(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    mesh.apply_translation(-mesh.bounds[0])
    return mesh


def _cube(lo, hi) -> manifold3d.Manifold:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return manifold3d.Manifold.cube(list(hi - lo)).translate(list(lo))


def box(size=(260.0, 260.0, 260.0)) -> trimesh.Trimesh:
    """An axis-aligned box (12 triangles); 260 mm is 4 cells at 65 mm."""
    return _on_floor(trimesh.creation.box(extents=size))


def l_shape(p: float = PITCH) -> trimesh.Trimesh:
    """An L: a 4x2x2-cell foot and a 2x2x4-cell post at its x=0 end (cells, at pitch p)."""
    foot = _cube((0, 0, 0), (4 * p, 2 * p, 2 * p))
    post = _cube((0, 0, 0), (2 * p, 2 * p, 4 * p))
    return _to_mesh(foot + post)


def arch(p: float = PITCH, radius_cells: float = 2.0, sections: int = 256) -> trimesh.Trimesh:
    """A 6x2x4-cell block with a half-cylinder tunnel along y, axis at x=3p, z=0."""
    body = _cube((0, 0, 0), (6 * p, 2 * p, 4 * p))
    tunnel = (
        manifold3d.Manifold.cylinder(4 * p, radius_cells * p, radius_cells * p, sections)
        .rotate([-90.0, 0.0, 0.0])
        .translate([3 * p, -p, 0.0])
    )
    return _to_mesh(body - tunnel)


def torus(major: float = 2.5 * PITCH, minor: float = 1.5 * PITCH, sections: int = 128) -> trimesh.Trimesh:
    """A torus around the z axis (major and minor radius in mm)."""
    mesh = trimesh.creation.torus(major, minor, major_sections=sections, minor_sections=sections // 2)
    return _on_floor(mesh)


def sphere(radius: float = 3 * PITCH, subdivisions: int = 4) -> trimesh.Trimesh:
    """An icosphere (subdivisions=4: 5120 faces)."""
    return _on_floor(trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius))


def bench(p: float = PITCH) -> trimesh.Trimesh:
    """The paper's Rounded_Bench as blocks: 780 x 260 x 520 mm, 12 x 4 x 8 cells at 65 mm.

    Two 2x4-cell legs four layers high, a 12x4-cell seat slab two layers thick on them, and an
    8x2-cell back two layers high along the rear half of the seat (as the real mesh voxelizes).
    """
    legs = _cube((0, 0, 0), (2 * p, 4 * p, 4 * p)) + _cube((10 * p, 0, 0), (12 * p, 4 * p, 4 * p))
    seat = _cube((0, 0, 4 * p), (12 * p, 4 * p, 6 * p))
    back = _cube((2 * p, 2 * p, 6 * p), (10 * p, 4 * p, 8 * p))
    return _to_mesh(legs + seat + back)


# --- dirty variants ---------------------------------------------------------------------------
def doubled(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Every face twice, the second copy with the opposite winding (a two-sided export)."""
    f = np.asarray(mesh.faces)
    return trimesh.Trimesh(mesh.vertices.copy(), np.concatenate([f, f[:, ::-1]]), process=False)


def open_mesh(mesh: trimesh.Trimesh, faces: int = 1) -> trimesh.Trimesh:
    """The mesh with its `faces` highest triangles (by centroid z) removed: a hole in the top."""
    order = np.argsort(-mesh.triangles_center[:, 2], kind="stable")
    keep = np.ones(len(mesh.faces), dtype=bool)
    keep[order[:faces]] = False
    return trimesh.Trimesh(mesh.vertices.copy(), np.asarray(mesh.faces)[keep], process=False)


def inverted(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Inside out: every face's winding reversed (normals point in)."""
    return trimesh.Trimesh(mesh.vertices.copy(), np.asarray(mesh.faces)[:, ::-1], process=False)


def touching(p: float = PITCH) -> trimesh.Trimesh:
    """Two closed boxes sharing a face: 4x4x2 cells under 2x2x2 cells, as separate parts."""
    a = trimesh.creation.box(bounds=[[0, 0, 0], [4 * p, 4 * p, 2 * p]])
    b = trimesh.creation.box(bounds=[[0, 0, 2 * p], [2 * p, 2 * p, 4 * p]])
    return trimesh.util.concatenate([a, b])


def overlapping(p: float = PITCH) -> trimesh.Trimesh:
    """Two closed boxes that overlap by a 2x4x2-cell slab (their union is 4x4x2 cells)."""
    a = trimesh.creation.box(bounds=[[0, 0, 0], [3 * p, 4 * p, 2 * p]])
    b = trimesh.creation.box(bounds=[[p, 0, 0], [4 * p, 4 * p, 2 * p]])
    return trimesh.util.concatenate([a, b])


SHAPES = {
    "box": box,
    "l-shape": l_shape,
    "arch": arch,
    "torus": torus,
    "sphere": sphere,
    "bench": bench,
    "touching": touching,
    "overlapping": overlapping,
}
