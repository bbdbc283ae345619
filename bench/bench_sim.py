"""milabot-sim figures: simulated steps (1 ms of every robot) per wall second, and each robot's
bus load (bytes and frames per simulated second, share of the 400 kHz bus), on the 4x4x4 cube
plan run by the real robot client (docs/sim.md). Needs the built milabot-sim (MILABOT_BUILD_DIR,
default ./build)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "host"))

from milabot.commands import demo
from milabot.planner import make_plan
from milabot.planner.boxes import box_structure


def main() -> int:
    plan = make_plan(box_structure(4, 4, 4), robots=1, carry=2).plan
    with tempfile.TemporaryDirectory() as tmp:
        rec = demo.run_on_sim(plan, tmp)
    state = rec["state"]
    sim_s = state["time_s"]
    print(
        f"bench_sim: cube 4x4x4, 1 robot: {sim_s:.1f} s simulated in {rec['wall_s']:.1f} s wall"
    )
    print(f"  {rec['summary']}")
    print(
        f"  simulated steps per wall second: {state['steps'] / rec['wall_s']:.0f} "
        f"(x{sim_s / rec['wall_s']:.0f} real time, {len(state['robots'])} robot)"
    )
    for r in state["robots"]:
        b = r["bus"]
        print(
            f"  {r['id']}: bus {b['bytes'] / sim_s:.0f} B/s, {b['frames'] / sim_s:.0f} frames/s, "
            f"{b['poll_cycles'] / sim_s:.0f} polls/s, busy {100.0 * b['wire_time_us'] / (sim_s * 1e6):.1f} % "
            f"of the 400 kHz bus; master rewrites {r['master']['rewrites']}, rereads {r['master']['rereads']}, "
            f"BUSY answers {r['master']['busy']}"
        )
    print(f"  blocks placed {len(state['blocks'])}, robot: {rec['errors']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
