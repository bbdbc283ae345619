"""The paper's build-time figure: build time against cube size (4, 8, 16 voxels a side) for 1 to
4 robots, each building its own stairs, and with one shared stair (the paper's future work).

Every point is a full plan (milabot.planner.make_plan, carrying 3 4x2x2 blocks a trip by
default) checked by the simulator; the table prints makespan, placements, stair blocks, trips
and the planning time. With shared stairs the one stair is the one that minimises the robots'
walk (docs/planner.md); the table prints that walk (voxels: feed round to the stair's foot, stair
top across to the robot's blocks, summed over robots) for the robots' own stairs and for the
shared one, and the side the shared one stands on.
"""

from __future__ import annotations

NAME = "build-time"
HELP = "build time against cube size and robot count, with and without shared stairs (paper's figure)"


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", default="4,8,16", help="cube sides in voxels (default 4,8,16)")
    parser.add_argument("--robots", default="1,2,3,4", help="robot counts (default 1,2,3,4)")
    parser.add_argument("--carry", type=int, default=3, help="blocks a trip (default 3)")
    parser.add_argument("--out", default="build_time.png", help="PNG to write (default build_time.png)")


def _ints(text: str, what: str) -> list[int]:
    from ..errors import MilabotError

    try:
        vals = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        vals = []
    if not vals or min(vals) <= 0:
        raise MilabotError(f"--{what} {text!r} is not a list of positive integers like 1,2,4")
    return vals


def table(sizes, robot_counts, carry: int) -> list[dict]:
    from ..planner import make_plan
    from ..planner.boxes import box_structure
    from ..planner.robot_model import load_robot_model
    from ..planner.simulate import simulate

    model = load_robot_model()
    rows = []
    for n in sizes:
        for robots in robot_counts:
            for shared in (False, True):
                if shared and robots == 1:
                    continue
                res = make_plan(
                    box_structure(n, n, n), robots=robots, carry=carry, share_stairs=shared, model=model
                )
                rep = simulate(res.plan, model)
                m = res.metrics
                rows.append(
                    {
                        "size": n,
                        "robots": robots,
                        "shared_stairs": shared,
                        "makespan_s": m["makespan_s"],
                        "placements": m["placements"],
                        "stairs_blocks": m["stairs_blocks"],
                        "trips": m["trips"],
                        "violations": len(rep.violations),
                        "infeasible": len(m["infeasible"]),
                        "plan_seconds": m["seconds"],
                        "stair": m["shared_stair"]["side"] if m["shared_stair"] else "own",
                        "walk_own": m["stair_walk_voxels"]["own"],
                        "walk_shared": m["stair_walk_voxels"].get("shared"),
                    }
                )
    return rows


def run(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = _ints(args.sizes, "sizes")
    counts = _ints(args.robots, "robots")
    rows = table(sizes, counts, args.carry)
    print(
        f"{'size':>4} {'robots':>6} {'stairs':>7} {'makespan h':>10} {'placed':>6} {'stair blk':>9} "
        f"{'trips':>5} {'viol':>4} {'plan s':>7} {'walk own':>8} {'walk shared':>11}"
    )
    for r in rows:
        print(
            f"{r['size']:>4} {r['robots']:>6} {'shared' if r['shared_stairs'] else 'own':>7} "
            f"{r['makespan_s'] / 3600:>10.2f} {r['placements']:>6} {r['stairs_blocks']:>9} {r['trips']:>5} "
            f"{r['violations']:>4} {r['plan_seconds']:>7.1f} {r['walk_own']:>8.0f} "
            + (f"{r['walk_shared']:>8.0f} {r['stair']:>2}" if r["walk_shared"] is not None else f"{'-':>11}")
        )
    fig, ax = plt.subplots(figsize=(6, 4))
    for robots in counts:
        for shared in (False, True):
            pts = [r for r in rows if r["robots"] == robots and r["shared_stairs"] == shared]
            if not pts:
                continue
            ax.plot(
                [p["size"] for p in pts],
                [p["makespan_s"] / 3600 for p in pts],
                marker="o",
                linestyle="--" if shared else "-",
                label=f"{robots} robot{'s' if robots > 1 else ''}" + (" (shared stairs)" if shared else ""),
            )
    ax.set_xlabel("cube side (voxels)")
    ax.set_ylabel("build time (h)")
    ax.set_yscale("log")
    ax.set_xticks(sizes)
    ax.legend(fontsize=7)
    ax.set_title(f"Build time, carrying {args.carry} blocks a trip")
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")
    return 1 if any(r["violations"] for r in rows) else 0
