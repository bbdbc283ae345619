"""`milabot demo`: the main job end to end on software robots (docs/sim.md).

The bench the project builds itself (`milabot.shapes.bench()`), voxelized at 65 mm, blocked
hierarchically, planned for two robots with their stairs, then run on two software robots
(`milabot-sim`: the real master, joint and gripper cores on simulated hardware) through the real
host protocol (the `milabot run` client), and a report written to `out/demo/`: the built structure
against the plan, build time, blocks per type, figures (PNG) and a GLB of the result. Exits
non-zero when the built structure differs from the plan.

The helpers here (`world_for_plan`, `SoftwareRobots`, `run_on_sim`, `compare`) are what the
end-to-end tests and `bench/bench_sim.py` use too.
"""

from __future__ import annotations

import asyncio
import json
import os
import secrets
import subprocess
import time
import urllib.request
from pathlib import Path

from ..errors import MilabotError

SIM_NAME = "milabot-sim"


# --- the software robots -------------------------------------------------------------------------
def find_sim(build_dir: str | os.PathLike | None = None) -> Path:
    """The milabot-sim executable: in MILABOT_BUILD_DIR (or `build_dir`, or ./build)/sim/."""
    base = Path(build_dir or os.environ.get("MILABOT_BUILD_DIR") or "build")
    exe = base / "sim" / SIM_NAME
    if not exe.is_file():  # checked before resolve(): the message names the path as given
        raise MilabotError(
            f"{exe} not found: build it first (make build, or cmake --build {base} --target {SIM_NAME}); "
            "MILABOT_BUILD_DIR names the build directory"
        )
    return exe.resolve()  # absolute: the simulator is started from its own working directory


def world_for_plan(plan) -> dict:
    """The milabot-sim world file of a plan: its robots where they start, its feeds, and a stock of
    every block it places (structure and stair blocks, with their catalogue sizes)."""
    from ..structure import BLOCK_TYPES

    def cell(v) -> list[int]:
        return [int(v.x), int(v.y), int(v.z)]

    blocks = []
    for b in plan.structure.blocks:
        if b.type not in BLOCK_TYPES:
            raise MilabotError(f"plan block {b.id} has unknown type {b.type!r}")
        t = BLOCK_TYPES[b.type]
        blocks.append({"id": int(b.id), "type": b.type, "size": [t.size_x, t.size_y, t.layers]})
    return {
        "format": "milabot-sim-world",
        "version": 1,
        "pitch_mm": plan.structure.grid.pitch_mm or 65.0,
        "blocks": blocks,
        "feeds": [{"id": f.id, "cell": cell(f.cell)} for f in plan.feeds],
        "robots": [
            {"id": r.id, "foot_a": cell(r.start.foot_a), "foot_b": cell(r.start.foot_b)} for r in plan.robots
        ],
    }


class SoftwareRobots:
    """milabot-sim as a subprocess: `with SoftwareRobots(world, key) as sim: sim.urls ...`."""

    def __init__(
        self,
        world: dict,
        key: bytes,
        workdir: str | os.PathLike,
        *,
        faults: dict | None = None,
        telemetry_ms: int = 500,
        build_dir: str | os.PathLike | None = None,
    ):
        self.exe = find_sim(build_dir)
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        self.workdir = self.workdir.resolve()  # the simulator runs in it: its paths must not be relative
        self.world_path = self.workdir / "world.json"
        self.key_path = self.workdir / "robot.key"
        self.dump_path = self.workdir / "sim-state.json"
        self.world_path.write_text(json.dumps(world))
        self.key_path.write_text(key.hex() + "\n")
        os.chmod(self.key_path, 0o600)
        self.args = [
            str(self.exe),
            "--world",
            str(self.world_path),
            "--key-file",
            str(self.key_path),
            "--port",
            "0",
            "--telemetry-ms",
            str(telemetry_ms),
            "--dump",
            str(self.dump_path),
        ]
        for name, value in (faults or {}).items():
            self.args += [f"--{name.replace('_', '-')}", str(value)]
        self.proc: subprocess.Popen | None = None
        self.robots: list[dict] = []
        self.summary = ""

    def __enter__(self) -> SoftwareRobots:
        self.proc = subprocess.Popen(
            self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=self.workdir
        )
        line = self.proc.stdout.readline()
        try:
            ready = json.loads(line)
        except json.JSONDecodeError:
            err = self.proc.stderr.read().strip()
            self.proc.wait()
            raise MilabotError(f"{SIM_NAME} did not start: {err or line.strip() or 'no output'}") from None
        self.robots = ready["robots"]
        return self

    @property
    def urls(self) -> dict[str, str]:
        return {r["id"]: r["url"] for r in self.robots}

    def state(self) -> dict:
        """The world state now (GET /world on the first robot's port)."""
        url = self.robots[0]["url"].replace("ws://", "http://") + "world"
        with urllib.request.urlopen(url, timeout=10) as res:
            return json.loads(res.read())

    def __exit__(self, *exc) -> None:
        self.key_path.unlink(missing_ok=True)  # a fresh key per run; never left behind
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            _, err = self.proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        self.summary = (err or "").strip()
        self.proc = None


async def _run_programs(plan, urls: dict[str, str], key: bytes, job_id: int, log) -> list:
    """Runs every robot's program; when one robot fails the others are stopped too (a robot that
    waits on a sync with a failed party would wait forever): they hold where they are."""
    from ..robot.client import JobRunner, RobotLink, SyncBoard

    sync = SyncBoard()
    runners = [
        JobRunner(
            RobotLink(urls[r.id], key, name=r.id), program, job_id, sync=sync, log=log, reconnect_delay_s=0.2
        )
        for r, program in zip(plan.robots, plan.programs, strict=True)
    ]
    tasks = [asyncio.ensure_future(r.run()) for r in runners]
    _, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_EXCEPTION)
    for t in pending:
        t.cancel()
    for r in runners:  # a stopped robot must see its host go: it then holds
        await r.link.close()
    results = []
    for t in tasks:
        try:
            results.append(await t)
        except asyncio.CancelledError:
            results.append(MilabotError("stopped: another robot failed"))
        except BaseException as error:  # noqa: BLE001 (reported per robot)
            results.append(error)
    return results


def run_on_sim(plan, workdir, *, faults: dict | None = None, build_dir=None, log_path=None) -> dict:
    """Runs every program of `plan` on software robots; returns the run record:
    `state` (the world state at the end), `errors` (per robot, '' when it finished), `wall_s`."""
    key = secrets.token_bytes(32)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    log_file = open(log_path or workdir / "run.log", "w", encoding="utf-8")  # noqa: SIM115 (closed below)
    t0 = time.monotonic()

    def log(record: dict) -> None:
        log_file.write(json.dumps({"t": round(time.monotonic() - t0, 3), **record}) + "\n")

    try:
        with SoftwareRobots(world_for_plan(plan), key, workdir, faults=faults, build_dir=build_dir) as sim:
            results = asyncio.run(_run_programs(plan, sim.urls, key, 1, log))
            state = sim.state()
            deadline = time.monotonic() + 30.0  # robots left mid-step finish it, then hold
            while any(r["mode"] == "RUNNING" for r in state["robots"]) and time.monotonic() < deadline:
                time.sleep(0.2)
                state = sim.state()
        errors = {
            r.id: (str(res) if isinstance(res, BaseException) else "")
            for r, res in zip(plan.robots, results, strict=True)
        }
    finally:
        log_file.close()
    return {"state": state, "errors": errors, "wall_s": time.monotonic() - t0, "summary": sim.summary}


def compare(plan, state: dict) -> dict:
    """The built structure (world state) against the plan: every block the plan places (its
    programs' Place steps) placed once, where and how the plan says, nothing else dropped, no fall.
    `in_order` also holds for a build that stopped early: what each robot placed is the start of
    its program's placements (nothing skipped, nothing twice, nothing misplaced)."""
    from ..proto import plan_pb2

    want = {int(b.id): b for b in plan.structure.blocks}
    order = {
        r.id: [int(s.place.block_id) for s in prog.steps if s.WhichOneof("action") == "place"]
        for r, prog in zip(plan.robots, plan.programs, strict=True)
    }
    planned = [i for ids in order.values() for i in ids]
    placed: dict[int, list[dict]] = {}
    for b in state["blocks"]:
        placed.setdefault(int(b["id"]), []).append(b)
    twice = sorted(i for i, bs in placed.items() if len(bs) > 1)
    unknown = sorted(i for i in placed if i not in planned)
    missing = sorted(i for i in planned if i not in placed)
    misplaced = []
    for i, bs in placed.items():
        b = want.get(i)
        if b is None:
            continue
        got = bs[0]
        origin = [int(b.origin.x), int(b.origin.y), int(b.origin.z)]
        if got["origin"] != origin or int(got["rotation"]) != int(b.rotation) or not got["as_commanded"]:
            misplaced.append({"id": i, "plan": origin, "rotation": int(b.rotation), "built": got["origin"]})
    in_order = True
    for rid, ids in order.items():
        mine = [int(b["id"]) for b in state["blocks"] if b["robot"] == rid]
        in_order &= mine == ids[: len(mine)]
    n_stair = sum(1 for b in plan.structure.blocks if b.role == plan_pb2.BLOCK_STAIR)
    safe = not (twice or unknown or misplaced) and in_order and state["falls"] == 0
    return {
        "planned": len(planned),
        "infeasible": [int(i.block_id) for i in plan.infeasible],
        "planned_stair_blocks": n_stair,
        "placed": len(state["blocks"]),
        "placed_twice": twice,
        "not_placed": missing,
        "not_in_plan": unknown,
        "misplaced": sorted(misplaced, key=lambda m: m["id"]),
        "falls": state["falls"],
        "grip_misses": state["grip_misses"],
        "in_order": safe,
        "matches": safe and not missing,
    }


# --- the command ----------------------------------------------------------------------------------
def register(subparsers) -> None:
    p = subparsers.add_parser(
        "demo",
        help="build the bench with two software robots end to end and write a report",
        description="The main job on the built-in default: the bench (milabot.shapes.bench()), voxelized, "
        "blocked, planned for two robots with their stairs, run on two software robots (milabot-sim) "
        "through the real host protocol, and a report in OUT (built against planned, build time, blocks "
        "per type, figures, a GLB). Exits 1 if the built structure differs from the plan.",
    )
    p.add_argument(
        "-o", "--out", default="out/demo", metavar="DIR", help="report directory (default out/demo)"
    )
    p.add_argument("--robots", type=int, default=2, help="software robots (default 2)")
    p.add_argument("--carry", type=int, default=2, help="blocks carried a trip, 1 to 3 (default 2)")
    p.add_argument(
        "--build-dir", metavar="DIR", help="CMake build directory (default $MILABOT_BUILD_DIR or ./build)"
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import shapes
    from ..blocking import block_structure
    from ..planner import make_plan
    from ..programs import save_plan
    from ..voxel import voxelize

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    mesh = shapes.bench()
    grid, vreport = voxelize(mesh, pitch_mm=65.0)
    structure = block_structure(grid, pattern="hierarchical")
    structure.source = "milabot.shapes.bench()"
    result = make_plan(structure, robots=args.robots, carry=args.carry)
    plan = result.plan
    if list(plan.infeasible):
        print(
            f"demo: the planner reports {len(plan.infeasible)} of {len(plan.structure.blocks)} blocks "
            f"infeasible ({plan.infeasible[0].reason}); running the rest"
        )
    save_plan(plan, out / "plan.json")
    t_plan = time.perf_counter() - t0
    print(
        f"demo: bench {vreport.voxels} voxels, {len(plan.structure.blocks)} blocks planned for "
        f"{len(plan.robots)} robots ({t_plan:.1f} s); running on software robots ...",
        flush=True,
    )

    run_rec = run_on_sim(plan, out, build_dir=args.build_dir, log_path=out / "run.log")
    state = run_rec["state"]
    (out / "sim-state.json").write_text(json.dumps(state))
    cmp = compare(plan, state)

    by_type: dict[str, int] = {}
    for b in state["blocks"]:
        by_type[b["type"]] = by_type.get(b["type"], 0) + 1
    per_robot = {}
    for r in state["robots"]:
        t = [b["time_s"] for b in state["blocks"] if b["robot"] == r["id"]]
        per_robot[r["id"]] = {
            "blocks": len(t),
            "last_block_s": max(t) if t else 0.0,
            "mode": r["mode"],
            "bus_frames": r["bus"]["frames"],
            "bus_bytes": r["bus"]["bytes"],
        }
    build_s = max((b["time_s"] for b in state["blocks"]), default=0.0)
    report = {
        "shape": "milabot.shapes.bench()",
        "voxels": vreport.voxels,
        "robots": len(plan.robots),
        "plan": {
            "blocks": len(plan.structure.blocks),
            "stair_blocks": cmp["planned_stair_blocks"],
            "makespan_s": plan.metrics.makespan_s,
            "planning_s": round(t_plan, 2),
        },
        "built": cmp,
        "build_time_s": build_s,
        "simulated_s": state["time_s"],
        "wall_s": round(run_rec["wall_s"], 1),
        "blocks_per_type": by_type,
        "per_robot": per_robot,
        "robot_errors": run_rec["errors"],
        "sim": run_rec["summary"],
    }
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    _figures(plan, state, out)
    _glb(state, out / "built.glb", pitch_mm=plan.structure.grid.pitch_mm or 65.0)
    lines = [
        "# milabot demo: the bench by two software robots",
        "",
        f"- plan: {report['plan']['blocks']} blocks ({cmp['planned_stair_blocks']} stair blocks), "
        f"makespan {plan.metrics.makespan_s:.0f} s planned",
        f"- built: {cmp['placed']} blocks in {build_s:.0f} s simulated ({run_rec['wall_s']:.0f} s wall)",
        f"- matches the plan: {'yes' if cmp['matches'] else 'NO'}"
        + (
            ""
            if cmp["matches"]
            else f" (twice {cmp['placed_twice']}, missing {cmp['not_placed']}, "
            f"misplaced {[m['id'] for m in cmp['misplaced']]}, falls {cmp['falls']})"
        ),
        "- blocks per type: " + ", ".join(f"{k} x{v}" for k, v in sorted(by_type.items())),
        "- files: plan.json, report.json, sim-state.json, run.log, build.png, timeline.png, built.glb",
    ]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[2:]))
    if any(run_rec["errors"].values()):
        for rid, err in run_rec["errors"].items():
            if err:
                print(f"demo: robot {rid}: {err}")
    if cmp["infeasible"]:
        print(
            f"demo: the plan leaves blocks {cmp['infeasible']} unbuilt (infeasible): "
            "the bench is not complete"
        )
    return 0 if cmp["matches"] and not cmp["infeasible"] else 1


def _figures(plan, state: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = plt.get_cmap("tab10")
    types = sorted({b["type"] for b in state["blocks"]})
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    for b in state["blocks"]:
        sx, sy, layers = b["size"]
        ex, ey = (sy, sx) if b["rotation"] % 2 else (sx, sy)
        x, y, z = b["origin"]
        ax.bar3d(
            x,
            y,
            z,
            ex,
            ey,
            layers,
            color=colours(types.index(b["type"]) % 10),
            alpha=0.8,
            shade=True,
            edgecolor="k",
            linewidth=0.3,
        )
    ax.set_title("built by the software robots")
    ax.set_xlabel("x (voxels)")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    handles = [plt.Rectangle((0, 0), 1, 1, color=colours(i % 10)) for i in range(len(types))]
    ax.legend(handles, types, loc="upper left", fontsize=8)
    fig.savefig(out / "build.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    robots = [r["id"] for r in state["robots"]]
    for b in state["blocks"]:
        row = robots.index(b["robot"]) if b["robot"] in robots else 0
        ax.plot([b["time_s"]], [row], "o", color=colours(types.index(b["type"]) % 10))
    ax.set_yticks(range(len(robots)), robots)
    ax.set_xlabel("simulated time (s)")
    ax.set_title(f"block placements (planned makespan {plan.metrics.makespan_s:.0f} s)")
    fig.tight_layout()
    fig.savefig(out / "timeline.png", dpi=120)
    plt.close(fig)


def _glb(state: dict, path: Path, pitch_mm: float) -> None:
    import trimesh

    parts = []
    for b in state["blocks"]:
        sx, sy, layers = b["size"]
        ex, ey = (sy, sx) if b["rotation"] % 2 else (sx, sy)
        x, y, z = b["origin"]
        box = trimesh.creation.box(extents=[ex * pitch_mm, ey * pitch_mm, layers * pitch_mm])
        box.apply_translation([(x + ex / 2) * pitch_mm, (y + ey / 2) * pitch_mm, (z + layers / 2) * pitch_mm])
        parts.append(box)
    if not parts:  # nothing built: no model to write
        path.unlink(missing_ok=True)
        return
    path.write_bytes(trimesh.Scene(parts).export(file_type="glb"))
