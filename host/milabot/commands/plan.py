"""`milabot plan INPUT|--box AxBxC`: sequence, stairs, paths and step programs for N robots."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import MilabotError

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan the build of a structure (feeds, sequence, stairs, paths, step programs)",
        description="Plan how N robots build INPUT (a structure JSON from `milabot voxelize`, or a mesh, "
        "voxelized and blocked first) or a --box of unit voxels: per-robot build order, support stairs, "
        "A* paths over robot poses, a collision-free schedule and one step program per robot.",
    )
    p.add_argument("input", nargs="?", metavar="INPUT", help="structure .json or mesh (.stl .obj .ply .off)")
    p.add_argument("--box", metavar="AxBxC", help="plan a box of unit voxels instead of INPUT")
    p.add_argument("--robots", type=int, default=1, help="number of robots (default 1)")
    p.add_argument("--carry", type=int, default=2, help="blocks carried a trip, 1 to 3 (default 2)")
    p.add_argument("--feeds", metavar="X,Y;X,Y", help="feed floor cells in structure-grid coordinates")
    p.add_argument("--share-stairs", action="store_true", help="all robots use one stair")
    p.add_argument("--shared-feed", action="store_true", help="several robots draw from one feed")
    p.add_argument(
        "--robot-model", metavar="JSON", help="robot model file (default protocol/robot/milabot_robot.json)"
    )
    p.add_argument("--units", default="mm", help="mesh units (default mm)")
    p.add_argument("--up", default="z", help="mesh up axis (default z)")
    p.add_argument("--scale", type=float, default=1.0, help="mesh scale factor (default 1)")
    p.add_argument("--pitch", type=float, default=65.0, help="voxel pitch for meshes in mm (default 65)")
    p.add_argument("-o", "--output", metavar="PLAN_JSON", help="write the plan file")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.set_defaults(func=run)


def load_input(args):
    from ..planner.boxes import box_structure, parse_box
    from ..structure import Structure

    if args.box and args.input:
        raise MilabotError("give INPUT or --box, not both")
    if args.box:
        return box_structure(*parse_box(args.box))
    if not args.input:
        raise MilabotError("nothing to plan: give a structure or mesh file, or --box AxBxC")
    path = Path(args.input)
    if not path.exists():
        raise MilabotError(f"{path} does not exist")
    if path.suffix.lower() in MESH_SUFFIXES:
        from ..blocking import block_structure
        from ..meshio import load_mesh
        from ..voxel import voxelize

        mesh = load_mesh(path, units=args.units, up=args.up, scale=args.scale)
        grid, report = voxelize(mesh, pitch_mm=args.pitch)
        if report.voxels == 0:
            raise MilabotError(f"{path}: no voxel is inside the mesh at pitch {args.pitch:g} mm")
        structure = block_structure(grid, pattern="hierarchical")
        structure.source = str(path)
        return structure
    return Structure.load(path)


def run(args) -> int:
    from ..planner import make_plan
    from ..planner.feeds import parse_feeds
    from ..planner.robot_model import load_robot_model
    from ..programs import to_dict
    from ..structure import write_json_atomic

    structure = load_input(args)
    feeds = parse_feeds(args.feeds) if args.feeds else None
    model = load_robot_model(args.robot_model)
    result = make_plan(
        structure,
        robots=args.robots,
        carry=args.carry,
        feeds=feeds,
        share_stairs=args.share_stairs,
        shared_feed=args.shared_feed,
        model=model,
    )
    m = result.metrics
    if result.infeasible:
        lines = [f"block {i['block']}: {i['reason']}" for i in result.infeasible[:20]]
        more = f"\n  ... and {len(result.infeasible) - 20} more" if len(result.infeasible) > 20 else ""
        if args.json:
            print(json.dumps(m))
        print(
            f"milabot plan: error: {len(result.infeasible)} blocks cannot be built:\n  "
            + "\n  ".join(lines)
            + more,
            file=sys.stderr,
        )
        return 2
    if args.output:
        write_json_atomic(args.output, to_dict(result.plan))
    if args.json:
        print(json.dumps(m))
    else:
        print(
            f"{m['placements']} placements and {m['stairs_blocks']} stair blocks in {m['trips']} trips by "
            f"{m['robots']} robot(s); makespan {m['makespan_s']:.0f} s, "
            f"{m['throughput_mm3_per_min']:,.0f} mm3/min; {m['states_expanded']} states expanded in "
            f"{m['seconds']:.2f} s" + (f"; {m['bound_hit']}" if m["bound_hit"] else "")
        )
    return 0
