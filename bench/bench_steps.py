"""Times the step-program and serial-framing helpers of the host.

usage: python bench/bench_steps.py [--steps 20000] [--frames 2000]
Prints, for a long generated walk: building it with ProgramBuilder, validating it, binary and
JSON encode/decode, cutting it into 32-step jobs; and for USB-serial frames of a full 32-step Job
Envelope: encode_frame, decode_frame and the streaming FrameDecoder, in frames/s and MB/s.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "host"))

from milabot import programs as P
from milabot import serial_frame as S
from milabot.proto import milabot_pb2 as m


def best(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def walk(n_steps: int):
    b = P.ProgramBuilder("bench", P.pose((0, 0, 0), (2, 0, 0)))
    feet = {P.FOOT_A: 0, P.FOOT_B: 2}
    foot = P.FOOT_B
    while len(b.program.steps) + 3 <= n_steps:
        feet[foot] += 2
        b.release(foot)
        b.move(m.MOVE_STEP_FULL, (feet[foot], 0, 0))
        b.grip(foot)
        foot = P.FOOT_A if foot == P.FOOT_B else P.FOOT_B
    return b.build()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--frames", type=int, default=2000)
    args = parser.parse_args()

    print(f"step programs ({args.steps} steps)")
    t, program = best(lambda: walk(args.steps), repeat=1)
    n = len(program.steps)
    print(f"  build (ProgramBuilder)   {t * 1e3:8.1f} ms  {n / t:10.0f} steps/s")
    t, problems = best(lambda: P.validate(program))
    assert problems == [], problems[:3]
    print(f"  validate                 {t * 1e3:8.1f} ms  {n / t:10.0f} steps/s")
    t, data = best(lambda: P.to_binary(program))
    print(f"  to_binary                {t * 1e3:8.1f} ms  {len(data) / n:10.1f} bytes/step")
    t, _ = best(lambda: P.from_binary(data, m.StepProgram))
    print(f"  from_binary              {t * 1e3:8.1f} ms")
    t, text = best(lambda: P.to_json(program))
    print(f"  to_json                  {t * 1e3:8.1f} ms  {len(text) / n:10.1f} bytes/step")
    t, _ = best(lambda: P.from_json(text, m.StepProgram))
    print(f"  from_json                {t * 1e3:8.1f} ms")
    t, jobs = best(lambda: P.chunk(program, job_id=1))
    sizes = [len(P.to_binary(m.Envelope(seq=i + 1, job=j))) for i, j in enumerate(jobs)]
    print(f"  chunk                    {t * 1e3:8.1f} ms  {len(jobs)} jobs, largest Envelope {max(sizes)} B")

    payload = P.to_binary(m.Envelope(seq=1, job=jobs[1]))
    frame = S.encode_frame(payload)
    k = args.frames
    print(f"serial frames ({len(payload)}-byte payload, {len(frame)}-byte frame, x{k})")
    t, _ = best(lambda: [S.encode_frame(payload) for _ in range(k)])
    print(f"  encode_frame             {k / t:10.0f} frames/s  {k * len(payload) / t / 1e6:6.2f} MB/s")
    t, _ = best(lambda: [S.decode_frame(frame) for _ in range(k)])
    print(f"  decode_frame             {k / t:10.0f} frames/s  {k * len(payload) / t / 1e6:6.2f} MB/s")
    stream = frame * (k // 10)
    decoder = S.FrameDecoder()
    t, events = best(lambda: decoder.feed(stream))
    assert len(events) == k // 10 and all(e == (S.FRAME, payload) for e in events)
    print(f"  FrameDecoder.feed        {len(events) / t:10.0f} frames/s  {len(stream) / t / 1e6:6.2f} MB/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
