"""Planner benchmark: cubes of 8, 16, 32, 64 voxels with 1, 2, 4, 8 robots, and the meshes.

Prints, per case, planning seconds (wall and CPU), A* states expanded, peak memory (RSS of the process that
planned it), makespan and whether the simulator accepts the plan. Each case runs in its own
process (so peak memory is its own) with a time limit. Meshes come from the folder given by
--meshes, else $MILABOT_MESHES, else ../shared/meshes relative to the repository.

    .venv/bin/python bench/bench_plan.py                       # everything (long)
    .venv/bin/python bench/bench_plan.py --sizes 16 --robots 4 # the 16-cube target
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _case(
    kind: str,
    arg: str,
    robots: int,
    carry: int,
    heuristic: str,
    queue,
    share: bool = False,
) -> None:
    import psutil
    from milabot.planner import make_plan
    from milabot.planner.boxes import box_structure
    from milabot.planner.robot_model import load_robot_model
    from milabot.planner.simulate import simulate

    try:
        if kind == "cube":
            n = int(arg)
            structure = box_structure(n, n, n)
        elif kind == "shape":  # milabot.shapes.<arg>(), voxelized at 65 mm and blocked
            from milabot import shapes
            from milabot.blocking import block_structure
            from milabot.voxel import voxelize

            grid, _ = voxelize(getattr(shapes, arg)(), pitch_mm=65.0)
            structure = block_structure(grid, pattern="hierarchical")
        else:
            from milabot.blocking import block_structure
            from milabot.meshio import load_mesh
            from milabot.voxel import voxelize

            grid, _ = voxelize(load_mesh(arg), pitch_mm=65.0)
            structure = block_structure(grid)
        t0, c0 = time.perf_counter(), time.process_time()
        res = make_plan(
            structure,
            robots=robots,
            carry=carry,
            heuristic=heuristic,
            share_stairs=share,
        )
        seconds = time.perf_counter() - t0
        # the planner's own CPU time: steadier than wall time under load
        cpu = time.process_time() - c0
        rep = simulate(res.plan, load_robot_model())
        m = res.metrics
        queue.put(
            {
                "seconds": seconds,
                "cpu": cpu,
                "states": m["states_expanded"],
                "makespan_s": m["makespan_s"],
                "placements": m["placements"],
                "stairs": m["stairs_blocks"],
                "infeasible": len(m["infeasible"]),
                "violations": len(rep.violations),
                "peak_mb": psutil.Process().memory_info().rss / 2**20,
                "bound": m["bound_hit"],
                "field": m["searches"]["field"],
                "searches": sum(m["searches"].values()),
                "reused": m["paths_reused"],
            }
        )
    except Exception as error:  # noqa: BLE001  (reported in the table; the bench goes on)
        queue.put({"error": f"{type(error).__name__}: {error}"})


def run_case(kind, arg, robots, carry, timeout, heuristic="field", share=False):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_case, args=(kind, arg, robots, carry, heuristic, q, share))
    p.start()
    p.join(timeout)
    if p.is_alive():
        p.terminate()
        p.join()
        return {"error": f"timeout after {timeout:.0f} s"}
    return q.get() if not q.empty() else {"error": f"exit code {p.exitcode}"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="8,16,32,64")
    ap.add_argument("--robots", default="1,2,4,8")
    ap.add_argument("--carry", type=int, default=3)
    ap.add_argument(
        "--meshes",
        default=os.environ.get(
            "MILABOT_MESHES", str(REPO.parent / "shared" / "meshes")
        ),
    )
    ap.add_argument("--no-meshes", action="store_true")
    ap.add_argument(
        "--shapes",
        default="bench",
        help="milabot.shapes planned with 2 robots (default bench)",
    )
    ap.add_argument(
        "--share-stairs", action="store_true", help="plan with one shared stair"
    )
    ap.add_argument(
        "--heuristic",
        default="field",
        choices=("field", "manhattan"),
        help="A* heuristic (milabot plan --heuristic)",
    )
    ap.add_argument(
        "--timeout", type=float, default=900.0, help="seconds per case (default 900)"
    )
    args = ap.parse_args()
    cases = [
        ("cube", s, r)
        for s in args.sizes.split(",")
        if s
        for r in map(int, args.robots.split(","))
    ]
    cases += [("shape", s, 2) for s in args.shapes.split(",") if s]
    folder = Path(args.meshes)
    if not args.no_meshes:
        if folder.is_dir():
            cases += [
                ("mesh", str(p), r)
                for p in sorted(folder.glob("*.stl"))
                for r in (1, 4)
            ]
        else:
            print(f"(no meshes: {folder} is not a folder)")
    print(
        f"{'case':>22} {'robots':>6} {'seconds':>8} {'cpu s':>8} {'states':>9} {'peak MB':>8} {'makespan h':>10} "
        f"{'placed':>6} {'stairs':>6} {'infeas':>6} {'viol':>5} {'field/searches':>14} {'reused':>6}"
    )
    for kind, arg, robots in cases:
        name = (
            f"cube {arg}"
            if kind == "cube"
            else arg
            if kind == "shape"
            else Path(arg).stem
        )
        r = run_case(
            kind,
            arg,
            robots,
            args.carry,
            args.timeout,
            args.heuristic,
            args.share_stairs,
        )
        if "error" in r:
            print(f"{name:>22} {robots:>6} {r['error']}")
        else:
            print(
                f"{name:>22} {robots:>6} {r['seconds']:>8.2f} {r['cpu']:>8.2f} {r['states']:>9} {r['peak_mb']:>8.0f} "
                f"{r['makespan_s'] / 3600:>10.2f} {r['placements']:>6} {r['stairs']:>6} {r['infeasible']:>6} "
                f"{r['violations']:>5} {str(r['field']) + '/' + str(r['searches']):>14} {r['reused']:>6}"
                + (f"  {r['bound']}" if r["bound"] else "")
            )
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
