"""A fake robot for the twin's live-mode tests: speaks the host protocol and streams Telemetry.

It is not the software robot (that runs the real firmware cores); it only plays a received job
with the twin's own kinematic convention (docs/twin.md, "Kinematics"): Hello + HMAC handshake,
Job chunks, STEP_STARTED / STEP_DONE events, Telemetry at --rate Hz with the five joint angles,
feet, carriers and pose, WaitSync held until COMMAND_SYNC_RELEASE, pause / resume / abort.
`--deviate STEP` makes that step land off target once, so the robot reports STEP_REALIGNING and
a pose error before it re-approaches; `--fault STEP` fails that step with a joint fault.

Usage: fake_robot.py --key-file K [--robot ID[:PORT]]... [--speed X] [--deviate ID:STEP]
Prints "ROBOT ID ws://127.0.0.1:PORT/" per robot, then serves until killed.
"""

from __future__ import annotations

import argparse
import asyncio
import hashlib
import hmac
import math
import os
import sys

from milabot.proto import milabot_pb2 as m

PITCH = 65.0
ANKLE = 50.0
LINKS = (140.0, 140.0)


def heading_angle(h: int) -> float:
    return h * math.pi / 2


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def foot_mm(v) -> tuple[float, float, float]:
    return (v.x * PITCH, v.y * PITCH, v.z * PITCH)


def ik(anchor, other, yaw_anchor, yaw_other):
    """Joint angles (anchored-first pitches) for ankle tops over `anchor` and `other` (mm)."""
    du = math.hypot(other[0] - anchor[0], other[1] - anchor[1])
    dz = other[2] - anchor[2]
    d = max(1e-6, math.hypot(du, dz))
    l1, l2 = LINKS
    d = min(d, l1 + l2 - 1e-6)
    beta = math.acos(max(-1.0, min(1.0, (l1 * l1 + d * d - l2 * l2) / (2 * l1 * d))))
    gamma = math.acos(max(-1.0, min(1.0, (l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2))))
    elev = math.atan2(dz, du)
    p0 = math.pi / 2 - (elev + beta)
    pm = math.pi - gamma
    p1 = math.pi - p0 - pm
    return p0, pm, p1, yaw_anchor, yaw_other


class FakeRobot:
    def __init__(self, robot_id: str, key: bytes, speed: float, rate: float, deviate: set, fault: set):
        self.robot_id, self.key, self.speed, self.rate = robot_id, key, speed, rate
        self.deviate, self.fault = deviate, fault
        self.ws = None
        self.seq = 0
        self.mode = m.ROBOT_IDLE
        self.job = None
        self.steps: list = []
        self.pose = m.Pose()
        self.theta = {m.FOOT_A: 0.0, m.FOOT_B: math.pi}
        self.joints = [0.0, math.pi / 2, 0.0, math.pi / 2, 0.0]
        self.carriers = [m.GRIPPER_OPEN] * 3
        self.step_id = 0
        self.last_done = 0
        self.paused = asyncio.Event()
        self.paused.set()
        self.sync_released: set[int] = set()
        self.sync_event = asyncio.Event()
        self.aborted = False
        self.runner = None
        self.t0 = asyncio.get_event_loop().time()

    async def send(self, **body):
        self.seq += 1
        await self.ws.send(m.Envelope(seq=self.seq, **body).SerializeToString())

    async def telemetry(self):
        t = m.Telemetry(
            time_ms=int((asyncio.get_event_loop().time() - self.t0) * 1000),
            mode=self.mode,
            job_id=self.job or 0,
            step_id=self.step_id,
            last_done_step_id=self.last_done,
            feet=[m.GRIPPER_CLOSED, m.GRIPPER_CLOSED],
            carriers=self.carriers,
        )
        if self.pose.anchored == m.FOOT_A:
            t.feet[1] = m.GRIPPER_OPEN if self.step_id and self.swinging else m.GRIPPER_CLOSED
        elif self.pose.anchored == m.FOOT_B:
            t.feet[0] = m.GRIPPER_OPEN if self.step_id and self.swinging else m.GRIPPER_CLOSED
        for q in self.joints:
            t.joints.add(target_rad=q, position_rad=q)
        t.pose.CopyFrom(self.pose)
        await self.send(telemetry=t)

    swinging = False

    async def status(self, ref_seq=0):
        queued = self.steps[-1].id if self.steps else 0
        active = self.runner is not None and not self.runner.done()
        await self.send(
            status=m.Status(
                mode=self.mode,
                job_id=self.job or 0,
                last_done_step_id=self.last_done,
                last_queued_step_id=queued if self.job else 0,
                step_id=self.step_id,
                authenticated=True,
                job_active=active,
                ref_seq=ref_seq,
            )
        )

    async def event(self, step_id, kind, reason=m.FAIL_NONE, attempt=0):
        await self.send(
            step_event=m.StepEvent(
                job_id=self.job or 0, step_id=step_id, kind=kind, reason=reason, attempt=attempt
            )
        )

    def set_joints(self, anchor_foot, anchor_mm, other_mm, yaw_anchor, yaw_other):
        a = (anchor_mm[0], anchor_mm[1], anchor_mm[2] + ANKLE)
        b = (other_mm[0], other_mm[1], other_mm[2] + ANKLE)
        p0, pm, p1, ya, yo = ik(a, b, yaw_anchor, yaw_other)
        if anchor_foot == m.FOOT_A:
            self.joints = [ya, p0, pm, p1, -yo]  # yaw_b counts the other way (master)
        else:
            self.joints = [yo, p1, pm, p0, -ya]

    def settle_joints(self):
        anchor = self.pose.anchored or m.FOOT_A
        other = m.FOOT_B if anchor == m.FOOT_A else m.FOOT_A
        pa, pb = foot_mm(self.pose.foot_a), foot_mm(self.pose.foot_b)
        pos = {m.FOOT_A: pa, m.FOOT_B: pb}
        psi = math.atan2(pos[other][1] - pos[anchor][1], pos[other][0] - pos[anchor][0])
        self.set_joints(
            anchor,
            pos[anchor],
            pos[other],
            wrap(psi - self.theta[anchor]),
            wrap(psi + math.pi - self.theta[other]),
        )

    async def play_move(self, step, deviate: bool):
        mv = step.move
        anchor = m.FOOT_B if mv.swing_foot == m.FOOT_A else m.FOOT_A
        pos = {m.FOOT_A: foot_mm(self.pose.foot_a), m.FOOT_B: foot_mm(self.pose.foot_b)}
        p0, s0, s1 = pos[anchor], pos[mv.swing_foot], foot_mm(mv.target)
        if deviate:
            s1 = (s1[0] + 0.4 * PITCH, s1[1] - 0.3 * PITCH, s1[2])
        a0 = math.atan2(s0[1] - p0[1], s0[0] - p0[0])
        a1 = math.atan2(s1[1] - p0[1], s1[0] - p0[0])
        r0 = math.hypot(s0[0] - p0[0], s0[1] - p0[1])
        r1 = math.hypot(s1[0] - p0[0], s1[1] - p0[1])
        da = wrap(a1 - a0)
        yaw_s0 = wrap(a0 + math.pi - self.theta[mv.swing_foot])
        duration = max(0.05, step.duration_ms / 1000.0 / self.speed)
        frames = max(2, int(duration * self.rate))
        self.swinging = True
        for n in range(1, frames + 1):
            await self.paused.wait()
            if self.aborted:
                return
            t = n / frames
            ang, r = a0 + da * t, r0 + (r1 - r0) * t
            z = s0[2] + (s1[2] - s0[2]) * t + math.sin(math.pi * t) * (40.0 + 0.5 * abs(s1[2] - s0[2]))
            swing = (p0[0] + r * math.cos(ang), p0[1] + r * math.sin(ang), z)
            self.set_joints(anchor, p0, swing, wrap(ang - self.theta[anchor]), yaw_s0 * (1 - t))
            await self.telemetry()
            await asyncio.sleep(duration / frames)
        self.swinging = False

    async def run_job(self):
        try:
            self.mode = m.ROBOT_RUNNING
            for step in self.steps:
                if self.aborted:
                    break
                await self.paused.wait()
                self.step_id = step.id
                await self.event(step.id, m.STEP_STARTED)
                kind = step.WhichOneof("action")
                if step.id in self.fault:
                    self.mode = m.ROBOT_FAULT
                    await self.event(step.id, m.STEP_FAILED, m.FAIL_JOINT_FAULT)
                    await self.telemetry()
                    return
                if kind == "move":
                    if step.id in self.deviate:
                        await self.play_move(step, deviate=True)
                        await self.telemetry()
                        await self.event(step.id, m.STEP_REALIGNING, attempt=1)
                        await asyncio.sleep(0.2)
                    await self.play_move(step, deviate=False)
                    swing = step.move.swing_foot
                    anchor = m.FOOT_B if swing == m.FOOT_A else m.FOOT_A
                    (self.pose.foot_a if swing == m.FOOT_A else self.pose.foot_b).CopyFrom(step.move.target)
                    pa, pb = foot_mm(self.pose.foot_a), foot_mm(self.pose.foot_b)
                    pos = {m.FOOT_A: pa, m.FOOT_B: pb}
                    self.theta[swing] = math.atan2(
                        pos[anchor][1] - pos[swing][1], pos[anchor][0] - pos[swing][0]
                    )
                elif kind == "wait_sync":
                    await self.event(step.id, m.STEP_WAITING_SYNC)
                    while step.wait_sync.token not in self.sync_released and not self.aborted:
                        self.sync_event.clear()
                        try:
                            await asyncio.wait_for(self.sync_event.wait(), 1.0 / self.rate)
                        except TimeoutError:
                            pass
                else:
                    end = asyncio.get_event_loop().time() + step.duration_ms / 1000.0 / self.speed
                    while asyncio.get_event_loop().time() < end and not self.aborted:
                        await self.paused.wait()
                        await asyncio.sleep(1.0 / self.rate)
                    if kind == "pick":
                        self.carriers[step.pick.carrier - 1] = m.GRIPPER_CLOSED
                    elif kind == "place":
                        self.carriers[step.place.carrier - 1] = m.GRIPPER_OPEN
                    elif kind == "release":
                        self.pose.anchored = m.FOOT_B if step.release.foot == m.FOOT_A else m.FOOT_A
                if self.aborted:
                    break
                self.pose.heading = step.expected.heading
                self.settle_joints()
                self.last_done = step.id
                self.step_id = 0
                await self.event(step.id, m.STEP_DONE)
                await self.telemetry()
            if self.aborted:
                await self.event(self.step_id, m.STEP_FAILED, m.FAIL_ABORTED)
            self.mode = m.ROBOT_IDLE
            self.step_id = 0
            await self.telemetry()
        except Exception as error:  # the twin went away mid-job
            print(f"fake robot {self.robot_id}: job stopped: {error!r}", file=sys.stderr, flush=True)

    async def stream(self):
        while True:
            await asyncio.sleep(1.0 / self.rate)
            if not self.swinging or not self.paused.is_set():  # a running swing streams its own frames
                await self.telemetry()

    async def session(self, ws):
        self.ws, self.seq = ws, 0
        nonce = os.urandom(16)
        await self.send(
            hello=m.Hello(
                robot_id=self.robot_id, firmware_version=1, protocol_version=m.PROTOCOL_VERSION, nonce=nonce
            )
        )
        env = m.Envelope()
        env.ParseFromString(await ws.recv())
        ar = env.auth_response
        want = hmac.new(self.key, b"milabot-auth-v1" + nonce + ar.client_nonce, hashlib.sha256).digest()
        if env.WhichOneof("body") != "auth_response" or not hmac.compare_digest(ar.mac, want):
            await self.send(auth_result=m.AuthResult(ok=False))
            await ws.close()
            return
        mac = hmac.new(self.key, b"milabot-robot-v1" + ar.client_nonce + nonce, hashlib.sha256).digest()
        await self.send(auth_result=m.AuthResult(ok=True, mac=mac))
        await self.status()
        streamer = asyncio.create_task(self.stream())
        try:
            async for data in ws:
                env = m.Envelope()
                env.ParseFromString(data)
                kind = env.WhichOneof("body")
                if kind == "job":
                    job = env.job
                    if job.start.ByteSize() or not self.steps:
                        self.steps = []
                        self.pose.CopyFrom(job.start)
                        pa, pb = foot_mm(self.pose.foot_a), foot_mm(self.pose.foot_b)
                        self.theta[m.FOOT_A] = math.atan2(pb[1] - pa[1], pb[0] - pa[0])
                        self.theta[m.FOOT_B] = wrap(self.theta[m.FOOT_A] + math.pi)
                        self.settle_joints()
                    if job.job_id != self.job:
                        self.last_done = 0
                        self.sync_released.clear()
                    self.job = job.job_id
                    self.steps.extend(job.steps)
                    if job.last_chunk:
                        self.aborted = False
                        self.runner = asyncio.create_task(self.run_job())
                elif kind == "command":
                    c = env.command
                    running = self.runner is not None and not self.runner.done()
                    refusal = None
                    if c.kind in (m.COMMAND_PAUSE, m.COMMAND_ABORT) and not running:
                        refusal = "nothing running"  # the master refuses these without a job
                    elif c.kind == m.COMMAND_RESUME and (not running or self.paused.is_set()):
                        refusal = "not paused or holding"
                    if refusal:
                        await self.send(
                            error=m.Error(code=m.ERROR_BAD_STATE, ref_seq=env.seq, detail=refusal)
                        )
                        continue
                    if c.kind == m.COMMAND_PAUSE:
                        self.paused.clear()
                        self.mode = m.ROBOT_PAUSED
                    elif c.kind == m.COMMAND_RESUME:
                        self.paused.set()
                        self.mode = m.ROBOT_RUNNING
                    elif c.kind == m.COMMAND_ABORT:
                        self.aborted = True
                        self.paused.set()
                    elif c.kind == m.COMMAND_SYNC_RELEASE:
                        self.sync_released.add(c.argument)
                        self.sync_event.set()
                    elif c.kind == m.COMMAND_CLEAR_FAULT:
                        self.mode = m.ROBOT_IDLE
                if kind in ("job", "command"):
                    await self.status(env.seq)
        finally:
            streamer.cancel()


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--key-file", required=True)
    ap.add_argument("--robot", action="append", default=[], help="ID[:PORT] (default r1)")
    ap.add_argument("--speed", type=float, default=1.0, help="time scale: 10 plays ten times faster")
    ap.add_argument("--rate", type=float, default=25.0, help="telemetry rate, Hz")
    ap.add_argument("--deviate", action="append", default=[], help="ID:STEP lands that step off target once")
    ap.add_argument("--fault", action="append", default=[], help="ID:STEP fails that step")
    return ap.parse_args(argv)


def steps_for(specs, robot_id):
    out = set()
    for spec in specs:
        rid, _, step = spec.partition(":")
        if rid == robot_id:
            out.add(int(step))
    return out


async def main(argv) -> None:
    from websockets.asyncio.server import serve

    args = parse_args(argv)
    text = open(args.key_file, "rb").read().strip()
    key = bytes.fromhex(text.decode())
    servers = []
    for spec in args.robot or ["r1"]:
        rid, _, port = spec.partition(":")
        robot = FakeRobot(
            rid, key, args.speed, args.rate, steps_for(args.deviate, rid), steps_for(args.fault, rid)
        )
        server = await serve(robot.session, "127.0.0.1", int(port or 0))
        servers.append(server)
        print(f"ROBOT {rid} ws://127.0.0.1:{server.sockets[0].getsockname()[1]}/", flush=True)
    await asyncio.Event().wait()


if __name__ == "__main__":
    try:
        asyncio.run(main(sys.argv[1:]))
    except KeyboardInterrupt:
        pass
