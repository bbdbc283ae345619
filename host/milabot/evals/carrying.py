"""The paper's carrying figure: build time of one cube when the robot carries 1, 2 or 3 blocks a
trip, for each block size (unit voxels, 2x2x2 and 4x2x2): larger blocks and more of them a trip
build faster.
"""

from __future__ import annotations

NAME = "carrying"
HELP = "build time against blocks carried a trip, for each block size (paper's figure)"

TYPES = ("1x1", "2x2x2", "4x2x2")


def add_arguments(parser) -> None:
    parser.add_argument("--size", type=int, default=8, help="cube side in voxels (default 8)")
    parser.add_argument("--types", default=",".join(TYPES), help=f"block types (default {','.join(TYPES)})")
    parser.add_argument("--out", default="carrying.png", help="PNG to write (default carrying.png)")


def table(size: int, types) -> list[dict]:
    from ..planner import make_plan
    from ..planner.boxes import box_structure
    from ..planner.robot_model import load_robot_model
    from ..planner.simulate import simulate

    model = load_robot_model()
    rows = []
    for t in types:
        structure = box_structure(size, size, size, only=t)
        for carry in (1, 2, 3):
            res = make_plan(structure, robots=1, carry=carry, model=model)
            rep = simulate(res.plan, model)
            m = res.metrics
            rows.append(
                {
                    "type": t,
                    "carry": carry,
                    "makespan_s": m["makespan_s"],
                    "placements": m["placements"],
                    "trips": m["trips"],
                    "throughput_mm3_per_min": m["throughput_mm3_per_min"],
                    "violations": len(rep.violations),
                    "infeasible": len(m["infeasible"]),
                    "plan_seconds": m["seconds"],
                }
            )
    return rows


def run(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..errors import MilabotError

    if args.size <= 0:
        raise MilabotError(f"--size must be positive, not {args.size}")
    types = [t for t in args.types.split(",") if t]
    rows = table(args.size, types)
    print(
        f"{'type':>6} {'carry':>5} {'makespan h':>10} {'placed':>6} {'trips':>5} {'mm3/min':>12} "
        f"{'viol':>4} {'infeas':>6}"
    )
    for r in rows:
        print(
            f"{r['type']:>6} {r['carry']:>5} {r['makespan_s'] / 3600:>10.2f} {r['placements']:>6} "
            f"{r['trips']:>5} {r['throughput_mm3_per_min']:>12,.0f} {r['violations']:>4} {r['infeasible']:>6}"
        )
    fig, ax = plt.subplots(figsize=(6, 4))
    width = 0.8 / max(len(types), 1)
    for i, t in enumerate(types):
        pts = [r for r in rows if r["type"] == t]
        ax.bar(
            [p["carry"] + (i - (len(types) - 1) / 2) * width for p in pts],
            [p["makespan_s"] / 3600 for p in pts],
            width,
            label=t,
        )
    ax.set_xticks([1, 2, 3])
    ax.set_xlabel("blocks carried a trip")
    ax.set_ylabel("build time (h)")
    ax.set_title(f"{args.size}-voxel cube, one robot")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")
    return 1 if any(r["violations"] for r in rows) else 0
