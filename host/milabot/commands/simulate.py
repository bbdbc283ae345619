"""`milabot simulate PLAN`: replay a plan event by event and check every invariant."""

from __future__ import annotations

import json


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate",
        help="replay a plan and check support, reach, collisions, feet, carriers and syncs",
        description="Replay PLAN (from `milabot plan -o`) event by event with its step durations and "
        "wait-for-sync rendezvous; report every violation with robot, step and cell; exit 1 if any.",
    )
    p.add_argument("plan", metavar="PLAN", help="plan file (.json or .bin)")
    p.add_argument("--robot-model", metavar="JSON", help="robot model file (default: the shipped one)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..planner.robot_model import load_robot_model
    from ..planner.simulate import simulate
    from ..programs import load_plan

    plan = load_plan(args.plan)
    report = simulate(plan, load_robot_model(args.robot_model))
    if args.json:
        print(json.dumps(report.to_dict()))
    else:
        for v in report.violations[:50]:
            print(v.line())
        if len(report.violations) > 50:
            print(f"... and {len(report.violations) - 50} more")
        print(
            f"{len(report.violations)} violations; {report.placed} blocks placed, {report.steps} steps, "
            f"makespan {report.makespan_s:.1f} s"
        )
    return 1 if report.violations else 0
