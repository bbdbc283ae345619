"""Re-plan a twin setup file with `milabot plan` (python -m milabot.twin.replan SETUP OUT).

A setup (docs/twin.md, "Setup files") is a milabot.v1.Plan holding the structure (voxels, and
blocks when the user kept them), feeds, robots and carry. Until `milabot plan` reads setups
itself, this hands it what it reads today: the structure as a Structure file (voxels blocked
hierarchically first when the setup has no blocks), `--robots` = the number of robots placed,
`--carry`, and `--feeds` = the feed cells. The planner chooses the robots' start poses.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from ..errors import MilabotError
from ..structure import Structure, load_proto_json


def plan_arguments(setup, structure_path: Path, out: Path, shift=(0, 0)) -> list[str]:
    args = ["plan", str(structure_path), "-o", str(out), "--robots", str(len(setup.robots))]
    if setup.carry:
        args += ["--carry", str(setup.carry)]
    if setup.feeds:
        cells = ";".join(f"{f.cell.x - shift[0]},{f.cell.y - shift[1]}" for f in setup.feeds)
        args.append(f"--feeds={cells}")
    return args


def crop(structure: Structure) -> tuple[Structure, tuple[int, int, int]]:
    """The structure in the smallest grid holding its voxels and blocks, and the shift applied.

    A plan's structure sits in a grid padded around it for stairs and feeds; the planner pads
    again from what it is given, so it gets the tight grid.
    """
    import numpy as np

    from ..structure import VoxelGrid

    cells = [structure.grid.indices()] + [b.cells() for b in structure.blocks]
    cells = np.concatenate([c for c in cells if len(c)]) if any(len(c) for c in cells) else None
    if cells is None:
        raise MilabotError("the setup has no voxels and no blocks to build")
    lo, hi = cells.min(axis=0), cells.max(axis=0) + 1
    lo[2] = 0  # the floor stays the floor
    filled = structure.grid.filled[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
    pitch = structure.grid.pitch_mm
    grid = VoxelGrid(filled.copy(), pitch_mm=pitch, origin_mm=structure.grid.origin_mm + lo * pitch)
    for b in structure.blocks:
        b.origin = tuple(int(v) for v in np.asarray(b.origin) - lo)
    return Structure(grid, structure.blocks, structure.source, structure.pattern), tuple(int(v) for v in lo)


def replan(setup_path: str, out_path: str) -> int:
    from ..cli import main
    from ..proto import plan_pb2

    setup = load_proto_json(setup_path, plan_pb2.Plan())
    if not setup.robots:
        raise MilabotError("the setup places no robot")
    if setup.structure.version == 0:
        setup.structure.version = 1
    if not setup.structure.grid.shape:
        raise MilabotError("the setup's structure has no grid")
    structure = Structure.from_proto(setup.structure)
    structure.blocks = [b for b in structure.blocks if b.role == "structure"]  # stairs are re-planned
    if not structure.blocks:
        from ..blocking import block_structure

        source = structure.source
        structure = block_structure(structure.grid, pattern="hierarchical")
        structure.source = source or "milabot twin"
    structure, shift = crop(structure)
    with tempfile.TemporaryDirectory(prefix="milabot-replan-") as tmp:
        path = Path(tmp) / "structure.json"
        structure.save(path)
        return main(plan_arguments(setup, path, Path(out_path), shift[:2]))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: python -m milabot.twin.replan SETUP.json OUT_PLAN.json", file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(replan(sys.argv[1], sys.argv[2]))
    except MilabotError as error:
        print(f"milabot plan: error: {error}", file=sys.stderr)
        sys.exit(2)
