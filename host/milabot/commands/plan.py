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
    p.add_argument(
        "input",
        nargs="?",
        metavar="INPUT",
        help="structure .json, setup .json (a milabot.v1.Plan with feeds, robots) or mesh (.stl .obj .ply)",
    )
    p.add_argument("--box", metavar="AxBxC", help="plan a box of unit voxels instead of INPUT")
    p.add_argument("--robots", type=int, help="number of robots (default 1, or the setup's)")
    p.add_argument("--carry", type=int, help="blocks carried a trip, 1 to 3 (default 2, or the setup's)")
    p.add_argument("--feeds", metavar="X,Y;X,Y", help="feed floor cells in structure-grid coordinates")
    p.add_argument("--share-stairs", action="store_true", help="all robots use one stair")
    p.add_argument(
        "--heuristic",
        choices=("field", "manhattan"),
        default="field",
        help="A* heuristic: Manhattan, switching to a hop distance field when a search gets costly "
        "(field, default), or Manhattan alone",
    )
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
        return box_structure(*parse_box(args.box)), None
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
        return structure, None
    if path.suffix.lower() == ".json":
        data = _read_json(path)
        if "structure" in data:  # a setup (or plan) file: milabot.v1.Plan
            return load_setup(path)
    return _blocked(Structure.load(path)), None


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise MilabotError(f"{path}: not a JSON file ({error})") from None
    if not isinstance(data, dict):
        raise MilabotError(f"{path}: a structure or setup file holds one JSON object")
    return data


def _blocked(structure):
    """Structure blocks only (stairs are re-planned); voxel-only structures are blocked
    hierarchically in their tight grid (so the blocks do not depend on the grid's padding)."""
    from ..planner.plan import crop_structure
    from ..structure import ROLE_STRUCTURE

    structure.blocks = [b for b in structure.blocks if b.role == ROLE_STRUCTURE]
    if structure.blocks:
        return structure
    from ..blocking import block_structure

    if structure.grid.count == 0:
        raise MilabotError("the structure has no voxels and no blocks to build")
    tight, shift = crop_structure(structure)
    blocked = block_structure(tight.grid, pattern="hierarchical")
    for b in blocked.blocks:  # back in the input's grid: a setup's feeds and start poses are in it
        b.origin = tuple(int(o + s) for o, s in zip(b.origin, shift, strict=True))
    blocked.grid = structure.grid
    blocked.source = structure.source
    return blocked


class Setup:
    """What a setup file (docs/twin.md) gives the planner besides the structure."""

    def __init__(self, feeds, robot_feed, starts, carry, robots):
        self.feeds, self.robot_feed, self.starts, self.carry = feeds, robot_feed, starts, carry
        self.robots = robots


def load_setup(path: Path):
    """A `milabot.v1.Plan` setup -> (structure, Setup: feeds, robots' feeds and start poses in
    structure-grid coordinates, carry). Programs and metrics, if any, are ignored."""
    from ..planner.feeds import Feed
    from ..proto import plan_pb2
    from ..structure import Structure, load_proto_json

    msg = load_proto_json(path, plan_pb2.Plan())
    if msg.structure.version == 0:
        msg.structure.version = 1
    if not msg.structure.grid.shape:
        raise MilabotError(f"{path}: the setup's structure has no grid")
    structure = _blocked(Structure.from_proto(msg.structure))
    feeds = [Feed(f.id or f"feed{i + 1}", (f.cell.x, f.cell.y)) for i, f in enumerate(msg.feeds)]
    index = {f.id: i for i, f in enumerate(feeds)}
    robot_feed, starts = [], []
    for n, r in enumerate(msg.robots):
        rid = r.id or f"r{n + 1}"
        if r.feed:
            if r.feed not in index:
                raise MilabotError(
                    f"{path}: robot {rid} draws from feed {r.feed!r}, which the setup does not have"
                )
            robot_feed.append(index[r.feed])
        elif feeds:
            robot_feed.append(n % len(feeds))
        if r.HasField("start"):
            a, b = r.start.foot_a, r.start.foot_b
            starts.append(((a.x, a.y, a.z), (b.x, b.y, b.z)))
    if starts and len(starts) != len(msg.robots):
        raise MilabotError(f"{path}: some robots have a start pose and some do not")
    setup = Setup(
        feeds or None,
        robot_feed if feeds and msg.robots else None,
        starts or None,
        msg.carry or None,
        len(msg.robots),
    )
    return structure, setup


def run(args) -> int:
    from ..planner import make_plan
    from ..planner.feeds import parse_feeds
    from ..planner.robot_model import load_robot_model
    from ..programs import to_dict
    from ..structure import write_json_atomic

    structure, setup = load_input(args)
    feeds = parse_feeds(args.feeds) if args.feeds else None
    robots, carry, starts, robot_feed = args.robots, args.carry, None, None
    if setup is not None:
        n = setup.robots
        if robots is not None and n and robots != n:
            raise MilabotError(f"--robots {robots}, but the setup places {n} robots")
        robots = robots if robots is not None else (n or None)
        carry = carry if carry is not None else setup.carry
        if feeds is None:
            feeds, robot_feed = setup.feeds, setup.robot_feed
        starts = setup.starts
    model = load_robot_model(args.robot_model)
    result = make_plan(
        structure,
        robots=1 if robots is None else robots,
        carry=2 if carry is None else carry,
        feeds=feeds,
        share_stairs=args.share_stairs,
        heuristic=args.heuristic,
        shared_feed=args.shared_feed,
        model=model,
        starts=starts,
        robot_feed=robot_feed,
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
