"""Files from a blocked structure: a GLB of the blocks coloured by type, and a bill of materials.

Both are built in memory (`glb_bytes`, `bom_csv`) so a command can write every output only after
everything has succeeded; `write_atomic` puts bytes in place through a temporary file and rename.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from ..structure import BLOCK_TYPES, Structure

# RGBA per type, largest blocks darkest; base plates lighter than their full-height type.
TYPE_COLOURS = {
    "4x2x2": (31, 119, 180, 255),
    "2x3x2": (44, 160, 44, 255),
    "2x2x2": (148, 103, 189, 255),
    "2x4": (255, 127, 14, 255),
    "2x3": (214, 39, 40, 255),
    "2x2": (140, 86, 75, 255),
    "1x1": (127, 127, 127, 255),
    "2x4-base": (255, 187, 120, 255),
    "2x3-base": (255, 152, 150, 255),
    "2x2-base": (196, 156, 148, 255),
    "1x1-base": (199, 199, 199, 255),
}
GAP_MM = 1.0  # blocks are drawn this much smaller on each side so their seams show


def glb_bytes(structure: Structure) -> bytes:
    import trimesh

    pitch = structure.grid.pitch_mm
    origin = np.asarray(structure.grid.origin_mm, dtype=float)
    scene = trimesh.Scene()
    by_type: dict[str, list] = {}
    for b in structure.blocks:
        ext = np.asarray(b.extent, dtype=float) * pitch
        lo = origin + np.asarray(b.origin, dtype=float) * pitch + GAP_MM
        box = trimesh.creation.box(bounds=[lo, lo + ext - 2 * GAP_MM])
        by_type.setdefault(b.type, []).append(box)
    for name, boxes in by_type.items():
        mesh = trimesh.util.concatenate(boxes)
        mesh.visual.face_colors = TYPE_COLOURS.get(name, (200, 200, 200, 255))
        scene.add_geometry(mesh, node_name=f"blocks_{name}", geom_name=f"blocks_{name}")
    return scene.export(file_type="glb")


def bom_csv(structure: Structure) -> str:
    """type, count, unit voxels each, mass each (g), mass total (g); a TOTAL row last."""
    out = io.StringIO()
    out.write("type,count,voxels_each,mass_each_g,mass_total_g\n")
    total_n = total_v = 0
    total_m = 0.0
    for name, n in structure.block_counts().items():
        t = BLOCK_TYPES[name]
        out.write(f"{name},{n},{t.voxels},{t.mass_g:g},{n * t.mass_g:g}\n")
        total_n += n
        total_v += n * t.voxels
        total_m += n * t.mass_g
    out.write(f"TOTAL,{total_n},{total_v},,{total_m:g}\n")
    return out.getvalue()


def write_atomic(path: str | os.PathLike, data: bytes | str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode() if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
