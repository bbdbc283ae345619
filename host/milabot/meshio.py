"""Mesh import: STL (binary, ASCII), OBJ, PLY, OFF with units, up axis and scale; on the floor.

`load_mesh(path, units="mm", up="z", scale=1.0)` returns a trimesh.Trimesh in millimetres, Z up,
with its lowest point at z = 0 (x and y are kept). Other up axes are turned by a cyclic
permutation of the axes (keeps handedness): up="y" maps (x, y, z) -> (z, x, y), up="x" maps
(x, y, z) -> (y, z, x). Every bad input raises MilabotError with one line naming the problem.
Vertices are not merged or cleaned here; the voxelizer does that and reports it.
"""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np
import trimesh

from .errors import MilabotError

UNITS_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}
UP_AXES = ("z", "y", "x")
FORMATS = ("stl", "obj", "ply", "off")


def _check_stl(path: Path, data: bytes) -> None:
    if len(data) < 84 and not data.lstrip().lower().startswith(b"solid"):
        raise MilabotError(f"{path} is truncated: {len(data)} bytes is too short for an STL file")
    if len(data) >= 84:
        (count,) = struct.unpack("<I", data[80:84])
        expected = 84 + 50 * count
        if len(data) == expected:
            return
        if not data.lstrip().lower().startswith(b"solid"):
            raise MilabotError(
                f"{path} is a truncated or corrupt binary STL: its header says {count} triangles "
                f"({expected} bytes) but the file has {len(data)} bytes"
            )
    text = data.decode("ascii", errors="replace").lower()
    if "facet" not in text:
        raise MilabotError(f"{path} is not an STL mesh: no facets found")
    if "endsolid" not in text:
        raise MilabotError(f"{path} is a truncated ASCII STL: no 'endsolid' line")


def load_mesh(
    path: str | os.PathLike, units: str = "mm", up: str = "z", scale: float = 1.0
) -> trimesh.Trimesh:
    path = Path(path)
    if units not in UNITS_MM:
        raise MilabotError(f"unknown units {units!r}: use one of {', '.join(UNITS_MM)}")
    if up not in UP_AXES:
        raise MilabotError(f"unknown up axis {up!r}: use one of {', '.join(UP_AXES)}")
    try:
        scale = float(scale)
    except (TypeError, ValueError):
        raise MilabotError(f"scale {scale!r} is not a number") from None
    if not np.isfinite(scale) or scale <= 0:
        raise MilabotError(f"scale must be a positive number, not {scale!r}")
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise MilabotError(
            f"{path}: unsupported mesh format {path.suffix or '(none)'!r}; use .stl, .obj, .ply or .off"
        )
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MilabotError(f"cannot read {path}: {error.strerror}") from None
    if not data.strip():
        raise MilabotError(f"{path} is empty")
    if fmt == "stl":
        _check_stl(path, data)
    try:
        loaded = trimesh.load(path, file_type=fmt, force="mesh", process=False)
    except Exception as error:  # trimesh raises many types for bad files
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise MilabotError(f"{path} is not a readable {fmt.upper()} mesh: {reason}") from None
    if isinstance(loaded, trimesh.Scene):
        geometries = [g for g in loaded.geometry.values() if isinstance(g, trimesh.Trimesh)]
        loaded = trimesh.util.concatenate(geometries) if geometries else None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MilabotError(f"{path} holds no triangles")
    v = np.asarray(loaded.vertices, dtype=np.float64)
    if not np.all(np.isfinite(v)):
        raise MilabotError(f"{path} has NaN or infinite vertex coordinates")
    f = np.asarray(loaded.faces, dtype=np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise MilabotError(f"{path} has faces that point at missing vertices")
    if up == "y":
        v = v[:, [2, 0, 1]]
    elif up == "x":
        v = v[:, [1, 2, 0]]
    v = v * (UNITS_MM[units] * scale)
    if not np.all(np.isfinite(v)):
        raise MilabotError(f"{path}: coordinates overflow after scaling")
    v[:, 2] -= v[:, 2].min()
    return trimesh.Trimesh(v, f, process=False)
