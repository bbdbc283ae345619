"""The structure: a voxel grid and the blocks that cover it, as plain numpy-friendly data.

This is the data type between the voxelizer/blocker (milabot.voxel, milabot.blocking) and the
sequencer/planner (milabot.planner). On disk it is the JSON mapping of `milabot.v1.Structure`
(protocol/proto/plan.proto, documented in docs/structure.md).

Coordinates: voxel (i, j, k) is the cell whose centre is `origin_mm + (i+0.5, j+0.5, k+0.5)*pitch`;
k is the layer (0 on the floor). A block's `origin` is its minimum voxel; `rotation` 0 puts its
`size_x` along x, rotation 1 puts `size_x` along y.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MilabotError

UNIT_VOXEL_MASS_G = 22.5  # 81.85 kg/m3 lattice at 65 mm pitch (paper)
FILE_VERSION = 1


@dataclass(frozen=True)
class BlockType:
    """A compounded block: footprint size_x by size_y unit voxels (size_x <= size_y), `layers` high.

    Base-plate variants (`base_plate`) are the upper half of a standard block, laid on the
    protruding octets of a first layer or an overhang to make a flat base without extra height.
    """

    name: str
    size_x: int
    size_y: int
    layers: int
    base_plate: bool = False

    @property
    def voxels(self) -> int:
        return self.size_x * self.size_y * self.layers

    @property
    def mass_g(self) -> float:
        return self.voxels * UNIT_VOXEL_MASS_G * (0.5 if self.base_plate else 1.0)


# The catalogue, largest first: the order hierarchical blocking tries them in.
BLOCK_TYPES: dict[str, BlockType] = {
    t.name: t
    for t in (
        BlockType("4x2x2", 2, 4, 2),
        BlockType("2x3x2", 2, 3, 2),
        BlockType("2x2x2", 2, 2, 2),
        BlockType("2x4", 2, 4, 1),
        BlockType("2x3", 2, 3, 1),
        BlockType("2x2", 2, 2, 1),
        BlockType("1x1", 1, 1, 1),
        BlockType("2x4-base", 2, 4, 1, base_plate=True),
        BlockType("2x3-base", 2, 3, 1, base_plate=True),
        BlockType("2x2-base", 2, 2, 1, base_plate=True),
        BlockType("1x1-base", 1, 1, 1, base_plate=True),
    )
}

ROLE_STRUCTURE = "structure"
ROLE_STAIR = "stair"
_ROLE_TO_PROTO = {ROLE_STRUCTURE: "BLOCK_STRUCTURE", ROLE_STAIR: "BLOCK_STAIR"}
_PROTO_TO_ROLE = {v: k for k, v in _ROLE_TO_PROTO.items()}


@dataclass
class Block:
    id: int
    type: str
    origin: tuple[int, int, int]
    rotation: int = 0
    role: str = ROLE_STRUCTURE
    overhang: bool = False
    rests_on: list[int] = field(default_factory=list)

    @property
    def block_type(self) -> BlockType:
        return BLOCK_TYPES[self.type]

    @property
    def layer(self) -> int:
        return self.origin[2]

    @property
    def extent(self) -> tuple[int, int, int]:
        """Size along (x, y, z) in voxels, after rotation."""
        t = self.block_type
        if self.rotation % 2 == 0:
            return (t.size_x, t.size_y, t.layers)
        return (t.size_y, t.size_x, t.layers)

    def cells(self) -> np.ndarray:
        """The unit voxels the block fills, as an (n, 3) int array."""
        ex, ey, ez = self.extent
        i, j, k = np.meshgrid(np.arange(ex), np.arange(ey), np.arange(ez), indexing="ij")
        return np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) + np.asarray(self.origin)


@dataclass
class VoxelGrid:
    """Solid voxels: `filled[i, j, k]` is True when cell (i, j, k) is inside the shape."""

    filled: np.ndarray  # bool (nx, ny, nz)
    pitch_mm: float = 65.0
    origin_mm: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(n) for n in self.filled.shape)  # type: ignore[return-value]

    @property
    def count(self) -> int:
        return int(self.filled.sum())

    def indices(self) -> np.ndarray:
        """Filled cells as an (n, 3) int array sorted by (k, j, i)."""
        ijk = np.argwhere(self.filled)
        order = np.lexsort((ijk[:, 0], ijk[:, 1], ijk[:, 2]))
        return ijk[order]

    def centres_mm(self) -> np.ndarray:
        return self.origin_mm + (self.indices() + 0.5) * self.pitch_mm


@dataclass
class Structure:
    grid: VoxelGrid
    blocks: list[Block] = field(default_factory=list)
    source: str = ""
    pattern: str = "hierarchical"

    def block_counts(self, role: str | None = ROLE_STRUCTURE) -> dict[str, int]:
        counts: dict[str, int] = {}
        for b in self.blocks:
            if role is None or b.role == role:
                counts[b.type] = counts.get(b.type, 0) + 1
        return dict(sorted(counts.items(), key=lambda kv: list(BLOCK_TYPES).index(kv[0])))

    def owner_grid(self) -> np.ndarray:
        """int array of the grid's shape: the id of the block filling each cell, -1 where none."""
        owner = np.full(self.grid.shape, -1, dtype=np.int64)
        for b in self.blocks:
            c = b.cells()
            inside = np.all((c >= 0) & (c < np.asarray(self.grid.shape)), axis=1)
            c = c[inside]
            owner[c[:, 0], c[:, 1], c[:, 2]] = b.id
        return owner

    # --- files ------------------------------------------------------------------------------
    def to_proto(self):
        from .proto import plan_pb2

        msg = plan_pb2.Structure(version=FILE_VERSION, source=self.source, pattern=self.pattern)
        msg.grid.pitch_mm = float(self.grid.pitch_mm)
        msg.grid.origin_mm.extend(float(v) for v in self.grid.origin_mm)
        msg.grid.shape.extend(self.grid.shape)
        msg.voxels.extend(int(v) for v in self.grid.indices().ravel())
        used = {b.type for b in self.blocks}
        for name, t in BLOCK_TYPES.items():
            if name in used:
                msg.block_types.add(
                    name=name,
                    size_x=t.size_x,
                    size_y=t.size_y,
                    layers=t.layers,
                    base_plate=t.base_plate,
                    mass_g=t.mass_g,
                )
        for b in self.blocks:
            pb = msg.blocks.add(id=b.id, type=b.type, rotation=b.rotation, layer=b.layer, overhang=b.overhang)
            pb.role = plan_pb2.BlockRole.Value(_ROLE_TO_PROTO[b.role])
            pb.origin.x, pb.origin.y, pb.origin.z = (int(v) for v in b.origin)
            pb.rests_on.extend(b.rests_on)
        return msg

    @classmethod
    def from_proto(cls, msg) -> Structure:
        from .proto import plan_pb2

        if msg.version != FILE_VERSION:
            raise MilabotError(
                f"structure file version {msg.version} is not supported "
                f"(this milabot reads version {FILE_VERSION})"
            )
        shape = tuple(msg.grid.shape)
        if len(shape) != 3 or min(shape) <= 0:
            raise MilabotError(f"structure grid shape {list(shape)} is not three positive sizes")
        filled = np.zeros(shape, dtype=bool)
        ijk = np.asarray(msg.voxels, dtype=np.int64).reshape(-1, 3)
        if len(ijk) and (ijk.min() < 0 or np.any(ijk >= np.asarray(shape))):
            raise MilabotError("structure file has voxels outside its grid")
        filled[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = True
        origin = np.asarray(list(msg.grid.origin_mm) or [0.0, 0.0, 0.0], dtype=float)
        grid = VoxelGrid(filled, pitch_mm=msg.grid.pitch_mm or 65.0, origin_mm=origin)
        blocks = []
        for pb in msg.blocks:
            if pb.type not in BLOCK_TYPES:
                raise MilabotError(f"block {pb.id} has unknown type {pb.type!r}")
            blocks.append(
                Block(
                    id=pb.id,
                    type=pb.type,
                    origin=(pb.origin.x, pb.origin.y, pb.origin.z),
                    rotation=pb.rotation,
                    role=_PROTO_TO_ROLE[plan_pb2.BlockRole.Name(pb.role)],
                    overhang=pb.overhang,
                    rests_on=list(pb.rests_on),
                )
            )
        return cls(grid=grid, blocks=blocks, source=msg.source, pattern=msg.pattern)

    def save(self, path: str | os.PathLike) -> None:
        write_json_atomic(path, proto_to_dict(self.to_proto()))

    @classmethod
    def load(cls, path: str | os.PathLike) -> Structure:
        from .proto import plan_pb2

        return cls.from_proto(load_proto_json(path, plan_pb2.Structure()))


def proto_to_dict(msg) -> dict:
    from google.protobuf import json_format

    return json_format.MessageToDict(msg, always_print_fields_with_no_presence=False)


def load_proto_json(path: str | os.PathLike, msg):
    """Read a protobuf JSON file into `msg`, with one-line errors for every way it can be wrong."""
    from google.protobuf import json_format

    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise MilabotError(f"cannot read {path}: {error.strerror}") from None
    if not text.strip():
        raise MilabotError(f"{path} is empty")
    try:
        json_format.Parse(text, msg)
    except json_format.ParseError as error:
        raise MilabotError(f"{path} is not a valid {msg.DESCRIPTOR.name} file: {error}") from None
    return msg


def write_json_atomic(path: str | os.PathLike, data: dict) -> None:
    """Write JSON next to `path` and rename it into place, so a failure never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, separators=(",", ":"))
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
