"""A short job for the live test on the software robot: `sim_plan.py OUT_DIR [BOX]` writes
plan.json (`milabot plan --box BOX --robots 1 --carry 2`, BOX default 4x4x4) and world.json (the
milabot-sim world of that plan: its robot, feed and block stock)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from milabot.cli import main
from milabot.commands.demo import world_for_plan
from milabot.proto import plan_pb2
from milabot.structure import load_proto_json

if __name__ == "__main__":
    out = Path(sys.argv[1])
    plan_path = out / "plan.json"
    box = sys.argv[2] if len(sys.argv) > 2 else "4x4x4"
    if main(["plan", "--box", box, "--robots", "1", "--carry", "2", "-o", str(plan_path)]) != 0:
        sys.exit(2)
    world = world_for_plan(load_proto_json(plan_path, plan_pb2.Plan()))
    (out / "world.json").write_text(json.dumps(world))
    print(json.dumps({"plan": str(plan_path), "world": str(out / "world.json")}))
