"""Times voxelization and blocking on the real meshes and on a large synthetic mesh.

usage: python bench/bench_voxel.py [MESH_DIR] [--pitches 65,13] [--no-block-fine]
MESH_DIR defaults to $MILABOT_MESHES, else ../shared/meshes relative to the repo root.
For each mesh and pitch: voxelize time (best of several runs, report estimates off), voxel count,
the count from an independent inside test (trimesh ray `contains`, on every cell at 65 mm, on a
random sample of cells at finer pitches: "agree" is the share of sampled cells that match), and
hierarchical blocking time, block count, interlock, and how the blocker got there: integer
programs solved ("ip") and whether the time budget ran out ("budget!": the rest was greedy).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from functools import partial
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from milabot import shapes
from milabot.blocking import block_structure, summarize
from milabot.meshio import load_mesh
from milabot.voxel import voxelize


def best_time(fn, runs: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def independent(mesh, grid, sample: int, rng) -> tuple[int, float]:
    ijk = np.indices(grid.shape).reshape(3, -1).T
    if len(ijk) > sample:
        ijk = ijk[rng.choice(len(ijk), size=sample, replace=False)]
    pts = grid.origin_mm + (ijk + 0.5) * grid.pitch_mm
    # In chunks: trimesh's ray test holds every candidate ray-triangle pair at once, which for a
    # mesh of hundreds of thousands of faces runs to tens of GB for a few thousand points.
    step = max(1, int(2e7 // max(len(mesh.faces), 1)))
    ref = np.concatenate(
        [mesh.contains(pts[n : n + step]) for n in range(0, len(pts), step)]
    )
    mine = grid.filled[ijk[:, 0], ijk[:, 1], ijk[:, 2]]
    return int(ref.sum()), float((ref == mine).mean())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "meshes",
        nargs="?",
        default=os.environ.get(
            "MILABOT_MESHES", str(ROOT / ".." / "shared" / "meshes")
        ),
    )
    ap.add_argument("--pitches", default="65,13")
    ap.add_argument(
        "--no-block-fine", action="store_true", help="skip blocking below 65 mm"
    )
    ap.add_argument(
        "--sample",
        type=int,
        default=4000,
        help="cells for the independent test on big grids",
    )
    args = ap.parse_args()
    pitches = [float(p) for p in args.pitches.split(",")]
    rng = np.random.default_rng(0)
    cases = [
        (p.stem, lambda p=p: load_mesh(p))
        for p in sorted(Path(args.meshes).glob("*.stl"))
    ]
    if not cases:
        print(f"no .stl files in {args.meshes}", file=sys.stderr)
    cases.append(("sphere-327k", lambda: shapes.sphere(radius=1000.0, subdivisions=7)))
    cases.append(
        ("torus-393k", lambda: shapes.torus(major=800.0, minor=300.0, sections=512))
    )
    head = f"{'mesh':<16}{'faces':>8}{'pitch':>6}{'grid':>14}{'voxels':>9}{'indep':>9}{'agree':>7}"
    head += f"{'vox ms':>9}{'+report ms':>11}{'block s':>9}{'blocks':>8}{'inter':>7}{'ip':>6}  budget"
    print(head)
    for name, make in cases:
        mesh = make()
        for pitch in pitches:
            cells = np.prod(np.ceil(mesh.extents / pitch))
            runs = 7 if cells < 1e6 else 2
            t_vox, (grid, _) = best_time(
                partial(voxelize, mesh, pitch_mm=pitch, estimate=False), runs
            )
            t_rep, _ = best_time(
                partial(voxelize, mesh, pitch_mm=pitch, estimate=True), 1
            )
            sample = (
                grid.filled.size
                if pitch >= 65 and grid.filled.size <= 20000
                else args.sample
            )
            if len(mesh.faces) > 100_000:
                sample = min(
                    sample, 400
                )  # trimesh's ray test: ~50 ms a point on such meshes
            ref, agree = independent(mesh, grid, sample, rng)
            t_blk, blocks, inter, stats = float("nan"), -1, float("nan"), {}
            if pitch >= 65 or not args.no_block_fine:
                t_blk, s = best_time(partial(block_structure, grid, stats=stats), 1)
                blocks = len(s.blocks)
                inter = summarize(s)["interlock"]
            g = "x".join(str(n) for n in grid.shape)
            exact = "" if sample == grid.filled.size else "~"
            print(
                f"{name:<16}{len(mesh.faces):>8}{pitch:>6g}{g:>14}{grid.count:>9}{exact + str(ref):>9}{agree:>7.4f}"
                f"{t_vox * 1e3:>9.1f}{t_rep * 1e3:>11.1f}{t_blk:>9.2f}{blocks:>8}{inter:>7.3f}"
                f"{stats.get('ip', 0):>6}  {'budget!' if stats.get('budget_exhausted') else ''}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
