"""A fake robot master for the host tests: the host protocol of docs/host-protocol.md on
127.0.0.1, with the firmware's job semantics (window, chunk order, hold after a lost connection,
resume, abort), steps that take `step_s` each, and hooks to drop the connection mid-job.
`finish_delay_s` is the firmware's gap between the last STEP_DONE and dropping the finished job
(its next interpreter tick): a host that hangs up inside it leaves the robot holding the job."""

from __future__ import annotations

import asyncio
import os
from collections import deque

import websockets

from milabot.proto import milabot_pb2 as pb
from milabot.robot import protocol

WINDOW = 64


class FakeRobot:
    def __init__(self, key: bytes, robot_id: str = "r1", step_s: float = 0.005, finish_delay_s: float = 0.0):
        self.key = key
        self.robot_id = robot_id
        self.step_s = step_s
        self.finish_delay_s = finish_delay_s
        self.commands: list[int] = []
        self.abort_requested = False
        self.mode = pb.ROBOT_IDLE
        self.job_id = 0
        self.job_active = False
        self.last_chunk = False
        self.queue: deque = deque()
        self.last_done = 0
        self.last_queued = 0
        self.running = None
        self.hold_requested = False
        self.executed: list[int] = []
        self.started: list[int] = []
        self.max_queued = 0
        self.released: set[int] = set()
        self.drop_when_starting: set[int] = set()  # close the link when these steps start
        self.fail_step: int | None = None
        self.connections = 0
        self.auth_failures = 0
        self.ws = None
        self.authed = False
        self.tx_seq = 1
        self.server = None
        self.url = ""
        self._wake = asyncio.Event()

    async def start(self) -> FakeRobot:
        self.server = await websockets.serve(self._handler, "127.0.0.1", 0)
        port = self.server.sockets[0].getsockname()[1]
        self.url = f"ws://127.0.0.1:{port}/"
        self._runner = asyncio.create_task(self._execute())
        return self

    async def stop(self) -> None:
        self._runner.cancel()
        self.server.close()
        await self.server.wait_closed()

    # --- link ------------------------------------------------------------------------------
    async def _send(self, **body) -> None:
        if self.ws is None:
            return
        ((name, msg),) = body.items()
        env = pb.Envelope(seq=self.tx_seq)
        getattr(env, name).CopyFrom(msg)
        self.tx_seq += 1
        try:
            await self.ws.send(env.SerializeToString())
        except websockets.ConnectionClosed:
            pass

    def _status(self, ref_seq: int = 0):
        return pb.Status(
            mode=self.mode,
            job_id=self.job_id,
            last_done_step_id=self.last_done,
            queued_steps=len(self.queue),
            authenticated=self.authed,
            last_queued_step_id=self.last_queued,
            step_id=self.running.id if self.running else 0,
            ref_seq=ref_seq,
            job_active=self.job_active,
        )

    async def _error(self, code, ref_seq, detail):
        await self._send(error=pb.Error(code=code, ref_seq=ref_seq, detail=detail))

    async def _handler(self, ws):
        if self.ws is not None:
            await ws.close()
            return
        self.ws, self.authed, self.tx_seq = ws, False, 1
        self.connections += 1
        rx_expected = 1
        nonce = os.urandom(16)
        await self._send(
            hello=pb.Hello(robot_id=self.robot_id, firmware_version=0x0100, protocol_version=1, nonce=nonce)
        )
        telemetry = asyncio.create_task(self._telemetry())
        try:
            async for data in ws:
                if len(data) > protocol.MAX_ENVELOPE:
                    await self._error(pb.ERROR_OVERSIZED, 0, "too big")
                    continue
                env = pb.Envelope()
                try:
                    env.ParseFromString(data)
                except Exception:
                    await self._error(pb.ERROR_MALFORMED, 0, "undecodable")
                    continue
                if env.seq != rx_expected:
                    await self._error(pb.ERROR_OUT_OF_ORDER, env.seq, "seq")
                    continue
                rx_expected += 1
                kind = env.WhichOneof("body")
                if not self.authed:
                    if kind != "auth_response":
                        await self._error(pb.ERROR_NOT_AUTHENTICATED, env.seq, "authenticate first")
                        continue
                    a = env.auth_response
                    if bytes(a.mac) != protocol.client_mac(self.key, nonce, bytes(a.client_nonce)):
                        self.auth_failures += 1
                        await self._send(auth_result=pb.AuthResult(ok=False))
                        nonce = os.urandom(16)
                        await self._send(
                            hello=pb.Hello(robot_id=self.robot_id, nonce=nonce, protocol_version=1)
                        )
                        continue
                    self.authed = True
                    mac = protocol.robot_mac(self.key, bytes(a.client_nonce), nonce)
                    await self._send(auth_result=pb.AuthResult(ok=True, mac=mac))
                    await self._send(status=self._status(env.seq))
                    continue
                if kind == "job":
                    problem = self._accept(env.job)
                    if problem:
                        await self._error(problem[0], env.seq, problem[1])
                    else:
                        await self._send(status=self._status(env.seq))
                elif kind == "command":
                    c = env.command
                    self.commands.append(c.kind)
                    if c.kind == pb.COMMAND_ABORT:
                        if not self.job_active or self.mode == pb.ROBOT_FAULT:
                            await self._error(pb.ERROR_BAD_STATE, env.seq, "no job to abort")
                            continue
                        self.abort_requested = True
                        self._wake.set()
                    elif c.kind == pb.COMMAND_RESUME:
                        if self.mode not in (pb.ROBOT_HOLDING, pb.ROBOT_PAUSED):
                            await self._error(pb.ERROR_BAD_STATE, env.seq, "not holding")
                            continue
                        self.mode = pb.ROBOT_RUNNING
                        self._wake.set()
                    elif c.kind == pb.COMMAND_SYNC_RELEASE:
                        self.released.add(c.argument)
                        self._wake.set()
                    await self._send(status=self._status(env.seq))
        except websockets.ConnectionClosed:
            pass
        finally:
            telemetry.cancel()
            self.ws, self.authed = None, False
            if self.job_active and self.mode == pb.ROBOT_RUNNING:
                self.hold_requested = True
            self._wake.set()

    async def _telemetry(self):
        while True:
            await asyncio.sleep(0.04)
            if self.authed:
                await self._send(
                    telemetry=pb.Telemetry(
                        mode=self.mode,
                        job_id=self.job_id,
                        last_done_step_id=self.last_done,
                        step_id=self.running.id if self.running else 0,
                    )
                )

    def _accept(self, job):
        if self.job_active and job.job_id != self.job_id:
            return pb.ERROR_BUSY, "another job"
        if not self.job_active and not job.HasField("start"):
            return pb.ERROR_BAD_STEP, "no start"
        last = self.last_queued if self.job_active else 0
        for s in job.steps:
            if s.id <= last:
                return pb.ERROR_OUT_OF_ORDER, "ids"
            last = s.id
        if (len(self.queue) if self.job_active else 0) + len(job.steps) > WINDOW:
            return pb.ERROR_QUEUE_FULL, "full"
        if not self.job_active:
            self.job_id, self.job_active, self.last_done, self.last_queued = job.job_id, True, 0, 0
            self.queue.clear()
            self.mode = pb.ROBOT_RUNNING
        for s in job.steps:
            self.queue.append(s)
            self.last_queued = s.id
        self.last_chunk = job.last_chunk
        self.max_queued = max(self.max_queued, len(self.queue))
        self._wake.set()
        return None

    async def _event(self, kind, step_id, reason=pb.FAIL_NONE):
        if self.authed:
            await self._send(
                step_event=pb.StepEvent(job_id=self.job_id, step_id=step_id, kind=kind, reason=reason)
            )

    async def _execute(self):
        while True:
            if self.job_active and self.mode == pb.ROBOT_RUNNING:
                if self.hold_requested:
                    self.hold_requested = False
                    self.mode = pb.ROBOT_HOLDING
                    continue
                if self.queue:
                    step = self.queue.popleft()
                    self.running = step
                    self.started.append(step.id)
                    await self._event(pb.STEP_STARTED, step.id)
                    if step.id in self.drop_when_starting and self.ws is not None:
                        self.drop_when_starting.discard(step.id)
                        await self.ws.close()
                    if step.id == self.fail_step:
                        await self._event(pb.STEP_FAILED, step.id, pb.FAIL_TRACKING)
                        self.mode, self.running = pb.ROBOT_FAULT, None
                        continue
                    await asyncio.sleep(self.step_s)  # the motion always finishes
                    if step.WhichOneof("action") == "wait_sync":
                        await self._event(pb.STEP_WAITING_SYNC, step.id)
                        while step.wait_sync.token not in self.released and not self.abort_requested:
                            self._wake.clear()
                            await self._wake.wait()
                        if self.abort_requested:  # the firmware fails an aborted WaitSync
                            self.abort_requested = False
                            await self._event(pb.STEP_FAILED, step.id, pb.FAIL_ABORTED)
                            self.mode, self.running = pb.ROBOT_FAULT, None
                            continue
                    self.executed.append(step.id)
                    self.last_done, self.running = step.id, None
                    await self._event(pb.STEP_DONE, step.id)
                    if self.abort_requested:  # an abort takes effect once the step is done
                        self.abort_requested = False
                        self.job_active, self.mode = False, pb.ROBOT_IDLE
                        self.queue.clear()
                    continue
                if self.last_chunk:
                    if self.finish_delay_s > 0:
                        await asyncio.sleep(self.finish_delay_s)
                        if self.hold_requested:
                            continue  # hung up before the job was dropped: hold it
                    self.job_active, self.mode = False, pb.ROBOT_IDLE
                    continue
            self._wake.clear()
            try:
                await asyncio.wait_for(self._wake.wait(), 0.05)
            except TimeoutError:
                pass
