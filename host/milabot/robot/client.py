"""Host side of the robot connection: authenticate, push a job in chunks, follow it, resume.

`RobotLink` is one WebSocket connection to a robot's master: it reads Hello, answers the
challenge (HMAC-SHA256 with the pre-shared key, which never leaves the host), checks the robot's
own proof, numbers every message it sends and checks the numbers of what it receives.

`JobRunner` runs one step program on one robot (docs/host-protocol.md, "Jobs"): it sends chunks
of at most 32 steps while the robot holds at most 64 unfinished ones, follows step events and
telemetry, and when the connection drops it reconnects, reads the robot's Status and sends only
the steps after `last_queued_step_id`, then RESUME: no step is repeated or skipped.
"""

from __future__ import annotations

import asyncio
import contextlib
import secrets
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import websockets
from websockets.exceptions import ConnectionClosed, InvalidHandshake, InvalidURI

from ..errors import MilabotError
from ..proto import milabot_pb2 as pb
from . import protocol

LINK_ERRORS = (ConnectionClosed, OSError, asyncio.TimeoutError, InvalidHandshake)


class RobotRefused(MilabotError):
    """The robot answered a request with an Error."""

    def __init__(self, robot: str, code: int, detail: str):
        self.code = code
        self.detail = detail
        super().__init__(f"robot {robot} refused: {pb.ErrorCode.Name(code)} ({detail})")


class RobotLink:
    def __init__(self, url: str, key: bytes, *, name: str | None = None, timeout_s: float = 5.0):
        if not url.startswith(("ws://", "wss://")):
            raise MilabotError(f"robot URL {url!r} must start with ws:// (e.g. ws://milabot-1.local:81/)")
        self.url = url
        self.key = key
        self.name = name or url
        self.timeout_s = timeout_s
        self.ws = None
        self.hello = None
        self.status = None
        self._tx_seq = 1
        self._rx_seq = 0
        self._send_lock = asyncio.Lock()

    async def connect(self) -> None:
        try:
            self.ws = await websockets.connect(self.url, open_timeout=self.timeout_s, max_size=1 << 16)
        except InvalidURI:
            raise MilabotError(f"robot URL {self.url!r} is not a WebSocket URL") from None
        self._tx_seq, self._rx_seq = 1, 0
        hello = await self._recv_kind("hello")
        self.hello = hello.hello
        client_nonce = secrets.token_bytes(protocol.NONCE_SIZE)
        mac = protocol.client_mac(self.key, bytes(self.hello.nonce), client_nonce)
        await self.send(auth_response=pb.AuthResponse(client_nonce=client_nonce, mac=mac))
        result = (await self._recv_kind("auth_result")).auth_result
        if not result.ok:
            await self.close()
            raise MilabotError(f"robot {self.name} refused our key (wrong key file for this robot?)")
        if bytes(result.mac) != protocol.robot_mac(self.key, client_nonce, bytes(self.hello.nonce)):
            await self.close()
            raise MilabotError(f"robot {self.name} could not prove it holds the key: not our robot")
        self.status = (await self._recv_kind("status")).status

    async def close(self) -> None:
        if self.ws is not None:
            with contextlib.suppress(Exception):
                await self.ws.close()
        self.ws = None

    async def send(self, **body) -> int:
        """Sends one Envelope with one body field (e.g. job=Job(...)); returns its seq."""
        ((name, message),) = body.items()
        async with self._send_lock:
            seq = self._tx_seq
            env = pb.Envelope(seq=seq)
            getattr(env, name).CopyFrom(message)
            data = protocol.encode(env)
            if len(data) > protocol.MAX_ENVELOPE:
                raise MilabotError(f"{name} message of {len(data)} bytes is over the robot's limit")
            if self.ws is None:
                raise ConnectionClosed(None, None)
            await self.ws.send(data)
            self._tx_seq += 1
        return seq

    async def recv(self, timeout_s: float | None = None):
        if self.ws is None:
            raise ConnectionClosed(None, None)
        data = await asyncio.wait_for(self.ws.recv(), timeout_s or self.timeout_s)
        if isinstance(data, str):
            raise MilabotError(f"robot {self.name} sent text, not a binary Envelope")
        env = protocol.decode(data)
        if env.seq != self._rx_seq + 1:
            raise MilabotError(f"robot {self.name} sent seq {env.seq} after {self._rx_seq}: messages lost")
        self._rx_seq = env.seq
        return env

    async def _recv_kind(self, kind: str):
        env = await self.recv()
        if env.WhichOneof("body") == "error":
            raise RobotRefused(self.name, env.error.code, env.error.detail)
        if env.WhichOneof("body") != kind:
            raise MilabotError(f"robot {self.name} sent {env.WhichOneof('body')} where {kind} was due")
        return env

    async def request(self, handle: Callable | None = None, **body):
        """Sends a Job or Command and waits for the Status (or Error) that names its seq;
        other messages on the way go to `handle`. Returns the Status."""
        seq = await self.send(**body)
        deadline = time.monotonic() + self.timeout_s
        while True:
            env = await self.recv(max(0.05, deadline - time.monotonic()))
            kind = env.WhichOneof("body")
            if kind == "status" and env.status.ref_seq == seq:
                self.status = env.status
                return env.status
            if kind == "error" and env.error.ref_seq == seq:
                raise RobotRefused(self.name, env.error.code, env.error.detail)
            if handle is not None:
                await handle(env)


class SyncAbandoned(MilabotError):
    """A WaitSync this runner's robot waits on (or will reach) can never be released."""

    def __init__(self, robot: str, token: int, why: str):
        self.token = token
        self.why = why
        super().__init__(
            f"robot {robot}: sync {token} will never be released: {why}; its job was aborted "
            "(the robot holds with both feet closed)"
        )


class SyncBoard:
    """Wait-for-sync rendezvous across robots: a token is released once `parties` robots wait.

    Every `JobRunner` on the board joins it. When a runner stops for good (a failed step, a lost
    robot, an abort, a cancelled task) every token it has not passed is broken: the runners
    waiting on it, and any that reach it later, are released with `SyncAbandoned` naming the token
    and the robot that failed. A token more robots must reach than hold it in their programs is
    broken when the first one arrives. A robot that waits again at a released token (it re-runs a
    WaitSync after a lost connection) is released at once.
    """

    def __init__(self):
        self.waiting: dict[int, dict[str, JobRunner]] = {}
        self.members: dict[str, JobRunner] = {}
        self.broken: dict[int, str] = {}  # token -> why it can never be released
        self.released_tokens: set[int] = set()

    def join(self, runner: JobRunner) -> None:
        self.members[runner.name] = runner

    async def arrive(self, token: int, parties: int, runner: JobRunner) -> bool:
        """Runner's robot waits at `token`; True when this arrival released the token."""
        if token not in self.broken:
            holders = sorted(name for name, r in self.members.items() if token in r.sync_tokens)
            if len(holders) < parties:
                self.broken[token] = (
                    f"it needs {parties} robots but only {len(holders)} on this run reach it "
                    f"({', '.join(holders)})"
                )
        if token in self.broken:
            runner.abandon(token, self.broken[token])
            return False
        if token in self.released_tokens:  # waits again (after a lost connection it re-runs the step)
            await runner.link.send(command=pb.Command(kind=pb.COMMAND_SYNC_RELEASE, argument=token))
            return False
        group = self.waiting.setdefault(token, {})
        group[runner.name] = runner
        if len(group) < parties:
            return False
        del self.waiting[token]
        self.released_tokens.add(token)
        for r in group.values():
            if r is runner:
                continue
            # a partner whose link is down waits again after its reconnect: released above
            with contextlib.suppress(*LINK_ERRORS):
                await r.link.send(command=pb.Command(kind=pb.COMMAND_SYNC_RELEASE, argument=token))
        await runner.link.send(command=pb.Command(kind=pb.COMMAND_SYNC_RELEASE, argument=token))
        return True

    def fail(self, runner: JobRunner, why: str) -> None:
        """Runner stopped for good: the tokens it has not passed can never be released."""
        for token in runner.pending_syncs():
            if token in self.broken:
                continue
            self.broken[token] = f"robot {runner.name} stopped: {why}"
            for r in self.waiting.pop(token, {}).values():
                if r is not runner:
                    r.abandon(token, self.broken[token])


@dataclass
class Progress:
    robot: str
    total: int
    done: int = 0
    step_id: int = 0
    mode: str = ""
    realignments: int = 0
    reconnects: int = 0
    events: list = field(default_factory=list)


class JobRunner:
    def __init__(
        self,
        link: RobotLink,
        program,
        job_id: int,
        *,
        sync: SyncBoard | None = None,
        on_progress: Callable[[Progress], None] | None = None,
        log: Callable[[dict], None] | None = None,
        max_reconnects: int = 20,
        reconnect_delay_s: float = 0.5,
        step_timeout_s: float = 120.0,
    ):
        self.link = link
        self.name = link.name
        self.steps = list(program.steps)
        self.start = program.start
        self.job_id = job_id
        self.sync = sync or SyncBoard()
        self.on_progress = on_progress
        self.log = log or (lambda record: None)
        self.max_reconnects = max_reconnects
        self.reconnect_delay_s = reconnect_delay_s
        self.step_timeout_s = step_timeout_s
        self.by_id = {s.id: s for s in self.steps}
        self.index = {s.id: i for i, s in enumerate(self.steps)}
        self.sent = 0  # steps[:sent] are on the robot (queued, running or done)
        self._filling = False
        self.last_done = 0
        self.started_job = False
        self.progress = Progress(robot=self.name, total=len(self.steps))
        self.last_telemetry_log = 0.0
        self.sync_tokens = {s.wait_sync.token for s in self.steps if s.WhichOneof("action") == "wait_sync"}
        self._abandoned: SyncAbandoned | None = None
        self._abandon_event = asyncio.Event()
        self.sync.join(self)

    @property
    def finished(self) -> bool:
        return not self.steps or self.last_done == self.steps[-1].id

    def _done_count(self) -> int:
        return self.index[self.last_done] + 1 if self.last_done in self.index else 0

    def pending_syncs(self) -> list[int]:
        """The WaitSync tokens of the steps this robot has not finished."""
        rest = self.steps[self._done_count() :]
        return [s.wait_sync.token for s in rest if s.WhichOneof("action") == "wait_sync"]

    def abandon(self, token: int, why: str) -> None:
        """The sync board gave up on `token`: stop waiting, abort the job, fail with `why`."""
        if self._abandoned is None:
            self._abandoned = SyncAbandoned(self.name, token, why)
            self._abandon_event.set()

    async def run(self) -> Progress:
        """Runs the job to its end; raises MilabotError when it cannot. However the run ends
        (done, failed, cancelled) the connection is closed, and a run that did not finish breaks
        the syncs it has not passed, so no partner waits on it forever."""
        try:
            return await self._run()
        except BaseException as error:
            why = "its run was cancelled" if isinstance(error, asyncio.CancelledError) else str(error)
            why = why.removeprefix(f"robot {self.name}: ")
            self.sync.fail(self, why)
            raise
        finally:
            await self.link.close()

    async def _run(self) -> Progress:
        failures = 0
        while True:
            try:
                if self._abandoned is not None:
                    raise self._abandoned
                await self.link.connect()
                self.log({"event": "connected", "robot": self.name, "status": _brief(self.link.status)})
                await self._begin()
                while not self.finished:
                    await self._handle(await self._recv())
                await self._job_over()
                await self.link.close()
                return self.progress
            except SyncAbandoned as abandoned:
                self.log({"event": "sync_abandoned", "robot": self.name, "token": abandoned.token})
                await self._abort_job()
                raise
            except LINK_ERRORS as error:
                await self.link.close()
                failures += 1
                self.progress.reconnects += 1
                self.log({"event": "link_lost", "robot": self.name, "error": repr(error)})
                if failures > self.max_reconnects:
                    raise MilabotError(
                        f"robot {self.name}: connection lost {failures} times, giving up at step "
                        f"{self.last_done} (the robot holds; rerun to resume)"
                    ) from None
                with contextlib.suppress(TimeoutError):
                    await asyncio.wait_for(self._abandon_event.wait(), self.reconnect_delay_s)

    async def _recv(self):
        """The robot's next message, unless the sync board gives up on this runner first."""
        if self._abandoned is not None:
            raise self._abandoned
        recv = asyncio.ensure_future(self.link.recv(self.step_timeout_s))
        wake = asyncio.ensure_future(self._abandon_event.wait())
        try:
            await asyncio.wait((recv, wake), return_when=asyncio.FIRST_COMPLETED)
        finally:
            for task in (recv, wake):
                if not task.done():
                    task.cancel()
            await asyncio.wait((recv, wake))  # a cancelled recv unwinds before the link is reused
        if not recv.cancelled():
            return recv.result()
        raise self._abandoned

    async def _abort_job(self) -> None:
        """ABORT to a robot whose sync can never be released (best effort: it holds anyway)."""
        try:
            if self.link.ws is None:
                await self.link.connect()
            status = await self.link.request(self._handle_quietly, command=pb.Command(kind=pb.COMMAND_ABORT))
            self.log({"event": "abort_sent", "robot": self.name, "status": _brief(status)})
            # stay until the robot shows the job stopped (an aborted WaitSync fails FAIL_ABORTED)
            deadline = time.monotonic() + self.link.timeout_s
            while time.monotonic() < deadline:
                env = await self.link.recv(max(0.05, deadline - time.monotonic()))
                await self._handle_quietly(env)
                if _job_stopped(env, self.job_id):
                    self.log({"event": "aborted", "robot": self.name, "mode": self.progress.mode})
                    return
        except (*LINK_ERRORS, MilabotError) as error:
            self.log({"event": "abort_failed", "robot": self.name, "error": str(error) or repr(error)})

    async def _handle_quietly(self, env) -> None:
        with contextlib.suppress(MilabotError):
            await self._handle(env)

    async def _job_over(self) -> None:
        """After the last STEP_DONE, stay until the robot reports the job over (IDLE, or a Status
        with no job active), at most `link.timeout_s`. The robot drops a finished job on its next
        interpreter tick; a host that hangs up before that tick makes it hold the finished job
        (HOLDING, job active, nothing queued) until someone resumes it."""
        if not self.steps:
            return
        deadline = time.monotonic() + self.link.timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                self.log({"event": "job_not_over", "robot": self.name, "mode": self.progress.mode})
                return
            try:
                env = await self.link.recv(left)
            except TimeoutError:
                continue
            await self._handle(env)
            if _job_stopped(env, self.job_id):
                return

    async def _begin(self) -> None:
        st = self.link.status
        if st.mode == pb.ROBOT_FAULT:
            raise MilabotError(
                f"robot {self.name} is in fault (bits 0x{st.fault_bits:x}, last done step "
                f"{st.last_done_step_id}): it holds; clear the fault and re-plan from its pose"
            )
        if st.job_active and st.job_id == self.job_id:
            # Resume: the robot has steps up to last_queued; it may have finished more meanwhile.
            self.last_done = max(self.last_done, st.last_done_step_id)
            self.sent = sum(1 for s in self.steps if s.id <= st.last_queued_step_id)
            self.started_job = True
            await self._fill_window()
            if st.mode in (pb.ROBOT_HOLDING, pb.ROBOT_PAUSED):
                await self.link.request(self._handle, command=pb.Command(kind=pb.COMMAND_RESUME))
            self._report()
            return
        if st.job_id == self.job_id and self.steps and st.last_done_step_id == self.steps[-1].id:
            self.last_done = st.last_done_step_id  # it finished while we were away
            return
        if st.job_active:
            raise MilabotError(f"robot {self.name} is running job {st.job_id}; abort it first")
        if self.started_job:
            raise MilabotError(
                f"robot {self.name} no longer has job {self.job_id} (mode {pb.RobotMode.Name(st.mode)}, "
                f"last done step {st.last_done_step_id}): it faulted or rebooted; re-plan from its pose"
            )
        self.sent = 0
        await self._fill_window()
        self.started_job = True
        self._report()

    async def _fill_window(self) -> None:
        # Not re-entrant: a STEP_DONE handled while a chunk's Status is awaited must not send the
        # same chunk again (the robot refuses it as out of order; seen on milabot-sim).
        if self._filling:
            return
        self._filling = True
        try:
            await self._fill_window_now()
        finally:
            self._filling = False

    async def _fill_window_now(self) -> None:
        while self.sent < len(self.steps) or (not self.steps and not self.started_job):
            room = protocol.WINDOW - (self.sent - self._done_count())
            if room <= 0:
                return
            n = min(protocol.CHUNK, room, len(self.steps) - self.sent)
            job = pb.Job(job_id=self.job_id)
            if self.sent == 0 and not self.started_job:
                job.start.CopyFrom(self.start)
            job.steps.extend(self.steps[self.sent : self.sent + n])
            job.last_chunk = self.sent + n == len(self.steps)
            try:
                await self.link.request(self._handle, job=job)
            except RobotRefused as refused:
                if refused.code == pb.ERROR_QUEUE_FULL:
                    return  # the robot is fuller than we think: wait for DONE events
                raise
            self.started_job = True
            self.sent += n
            self.log({"event": "chunk", "robot": self.name, "first": job.steps[0].id if n else 0, "steps": n})
            if not self.steps:
                return

    async def _handle(self, env) -> None:
        kind = env.WhichOneof("body")
        if kind == "step_event":
            await self._on_event(env.step_event)
        elif kind == "telemetry":
            t = env.telemetry
            self.progress.mode = pb.RobotMode.Name(t.mode)
            self.progress.step_id = t.step_id
            now = time.monotonic()
            if now - self.last_telemetry_log >= 1.0:
                self.last_telemetry_log = now
                self.log(
                    {
                        "event": "telemetry",
                        "robot": self.name,
                        "mode": self.progress.mode,
                        "step": t.step_id,
                        "last_done": t.last_done_step_id,
                        "joints": [round(j.position_rad, 4) for j in t.joints],
                        "fault_bits": t.fault_bits,
                    }
                )
        elif kind == "error":
            self.log(
                {
                    "event": "error",
                    "robot": self.name,
                    "code": pb.ErrorCode.Name(env.error.code),
                    "detail": env.error.detail,
                    "ref_seq": env.error.ref_seq,
                }
            )
        elif kind == "status":
            self.link.status = env.status

    async def _on_event(self, e) -> None:
        record = {
            "event": pb.StepEventKind.Name(e.kind),
            "robot": self.name,
            "job": e.job_id,
            "step": e.step_id,
        }
        if e.kind == pb.STEP_FAILED:
            record["reason"] = pb.FailReason.Name(e.reason)
        if e.kind == pb.STEP_REALIGNING:
            record["attempt"] = e.attempt
            self.progress.realignments += 1
        self.log(record)
        if e.job_id != self.job_id:
            return
        if e.kind == pb.STEP_DONE:
            if e.step_id in self.index and (
                self.last_done not in self.index or self.index[e.step_id] > self.index[self.last_done]
            ):
                self.last_done = e.step_id
            self._report()
            await self._fill_window()
        elif e.kind == pb.STEP_FAILED:
            raise MilabotError(
                f"robot {self.name}: step {e.step_id} failed: {pb.FailReason.Name(e.reason)} "
                "(the robot holds on its gripped foot; clear the fault, which also brings a foot "
                "left in the air back onto its seat, and re-plan)"
            )
        elif e.kind == pb.STEP_WAITING_SYNC:
            step = self.by_id.get(e.step_id)
            if step is not None and step.WhichOneof("action") == "wait_sync":
                await self.sync.arrive(step.wait_sync.token, step.wait_sync.parties, self)

    def _report(self) -> None:
        self.progress.done = self._done_count()
        if self.on_progress is not None:
            self.on_progress(self.progress)


def _job_stopped(env, job_id: int) -> bool:
    """Whether a message from the robot shows job `job_id` no longer running."""
    kind = env.WhichOneof("body")
    if kind == "step_event":
        return env.step_event.job_id == job_id and env.step_event.kind == pb.STEP_FAILED
    if kind == "telemetry":
        return env.telemetry.job_id == job_id and env.telemetry.mode in (pb.ROBOT_IDLE, pb.ROBOT_FAULT)
    if kind == "status":
        return not env.status.job_active or env.status.job_id != job_id
    return False


def _brief(status) -> dict:
    if status is None:
        return {}
    return {
        "mode": pb.RobotMode.Name(status.mode),
        "job": status.job_id,
        "last_done": status.last_done_step_id,
        "last_queued": status.last_queued_step_id,
        "job_active": status.job_active,
    }
