"""`milabot run PLAN --robot URL ...`: run a plan's step programs on real (or software) robots."""

from __future__ import annotations

import asyncio
import json
import sys
import time


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="push a plan's step programs to robots and follow them to the end",
        description="Send each robot its step program as a job (chunks within the robot's window), "
        "follow step events and telemetry with a progress display, release wait-for-sync points "
        "across robots, and resume after a lost connection without repeating or skipping a step.",
    )
    p.add_argument("plan", metavar="PLAN", help="plan file from `milabot plan` (.json or .bin)")
    p.add_argument(
        "--robot",
        action="append",
        required=True,
        metavar="[ID=]URL",
        help="robot WebSocket URL, in the plan's robot order, or ID=URL; repeat per robot",
    )
    p.add_argument(
        "--key-file",
        required=True,
        action="append",
        metavar="[ID=]FILE",
        help="pre-shared key file (one for all robots, or ID=FILE per robot)",
    )
    p.add_argument("--log", metavar="FILE", help="JSON-lines log (default: milabot-run-<time>.log)")
    p.add_argument(
        "--job-id",
        type=int,
        default=0,
        help="job id (default: from the clock; reuse one to resume an interrupted run)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress display")
    p.set_defaults(func=run)


def _pairs(values: list[str], ids: list[str], what: str) -> dict[str, str]:
    from ..errors import MilabotError

    named = {}
    plain = []
    for v in values:
        head, sep, tail = v.partition("=")
        if sep and head in ids:
            named[head] = tail
        else:
            plain.append(v)
    if what == "key-file" and len(plain) == 1 and not named:
        return {rid: plain[0] for rid in ids}
    if plain and named:
        raise MilabotError(f"give every --{what} as ID=VALUE or none of them")
    if plain:
        if len(plain) != len(ids):
            raise MilabotError(f"the plan has {len(ids)} robots ({', '.join(ids)}) but {len(plain)} --{what}")
        return dict(zip(ids, plain, strict=True))
    missing = [rid for rid in ids if rid not in named]
    if missing:
        raise MilabotError(f"no --{what} for robot(s) {', '.join(missing)}")
    return named


def run(args) -> int:
    from ..errors import MilabotError
    from ..programs import load_plan
    from ..robot.client import JobRunner, RobotLink, SyncBoard
    from ..robot.protocol import load_key

    plan = load_plan(args.plan)
    ids = [r.id for r in plan.robots]
    if not ids:
        raise MilabotError(f"{args.plan} has no robots")
    urls = _pairs(args.robot, ids, "robot")
    keys = {rid: load_key(path) for rid, path in _pairs(args.key_file, ids, "key-file").items()}
    job_id = args.job_id or int(time.time()) & 0x7FFFFFFF
    log_path = args.log or f"milabot-run-{time.strftime('%Y%m%d-%H%M%S')}.log"
    try:
        log_file = open(log_path, "a", encoding="utf-8")  # noqa: SIM115 (closed below)
    except OSError as error:
        raise MilabotError(f"cannot write log {log_path}: {error.strerror}") from None
    t0 = time.monotonic()

    def log(record: dict) -> None:
        record = {"t": round(time.monotonic() - t0, 3), **record}
        log_file.write(json.dumps(record) + "\n")
        log_file.flush()

    bars = {}
    if not args.quiet:
        from tqdm import tqdm

        for i, (rid, program) in enumerate(zip(ids, plan.programs, strict=True)):
            bars[rid] = tqdm(
                total=len(program.steps),
                desc=rid,
                unit="step",
                position=i,
                file=sys.stderr,
                leave=True,
                dynamic_ncols=True,
            )

    def progress(p) -> None:
        bar = bars.get(p.robot)
        if bar is not None:
            bar.n = p.done
            bar.set_postfix_str(f"{p.mode or '...'} realign {p.realignments} reconnect {p.reconnects}")

    sync = SyncBoard()
    runners = [
        JobRunner(
            RobotLink(urls[rid], keys[rid], name=rid),
            program,
            job_id,
            sync=sync,
            on_progress=progress,
            log=log,
        )
        for rid, program in zip(ids, plan.programs, strict=True)
    ]
    log({"event": "run", "plan": str(args.plan), "job": job_id, "robots": urls})

    async def main():
        results = await asyncio.gather(*(r.run() for r in runners), return_exceptions=True)
        return results

    try:
        results = asyncio.run(main())
    finally:
        for bar in bars.values():
            bar.close()
    failures = [
        (r.name, res) for r, res in zip(runners, results, strict=True) if isinstance(res, BaseException)
    ]
    for name, res in failures:
        log({"event": "robot_failed", "robot": name, "error": str(res)})
    log({"event": "end", "ok": not failures})
    log_file.close()
    if failures:
        unexpected = [res for _, res in failures if not isinstance(res, MilabotError)]
        if unexpected:
            raise unexpected[0]
        raise MilabotError("; ".join(str(res) for _, res in failures) + f" (log: {log_path})")
    total = sum(len(p.steps) for p in plan.programs)
    print(f"job {job_id}: {len(runners)} robot(s) ran {total} steps; log {log_path}")
    return 0
