"""The twin's robots, through the host's robot client (`milabot.robot`, docs/host-protocol.md).

`RelayLink` is `milabot.robot.client.RobotLink` (WebSocket, HMAC handshake, seq checks; the key
never leaves it) that also hands every Envelope it receives to the relay, which forwards the
browser-safe bodies (`envelope_to_json`: Telemetry, StepEvent, Status, Error) to the pages.

A robot is either watched (connected, every message forwarded) or running a job the page started:
then `milabot.robot.client.JobRunner` owns the connection (chunks within the robot's window,
resume after a dropped connection, WaitSync releases through a shared `SyncBoard`), and the relay
still sees every message through the same link.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from google.protobuf import json_format

from ..errors import MilabotError
from ..proto import milabot_pb2 as pb
from ..robot import client

FORWARDED = ("telemetry", "step_event", "status", "error")


def envelope_to_json(env) -> dict | None:
    """The browser-safe JSON of an Envelope from a robot, or None for handshake messages."""
    kind = env.WhichOneof("body")
    if kind not in FORWARDED:
        return None
    body = json_format.MessageToDict(getattr(env, kind), always_print_fields_with_no_presence=True)
    return {"type": kind, "seq": env.seq, kind: body}


class JobEnded(MilabotError):
    """The robot dropped the job the page started (after an abort from the page)."""


class RelayLink(client.RobotLink):
    """A robot client link whose received Envelopes also go to `forward(link, env)`."""

    def __init__(self, url: str, key: bytes, forward: Callable[[RelayLink, object], None]):
        super().__init__(url, key)
        self.forward = forward
        self.robot_id = ""
        self.connected = False
        self.error = ""
        self.last_job_id = 0
        self.runner: client.JobRunner | None = None
        self.job_over = asyncio.Event()  # set while no runner holds this link
        self.job_over.set()
        self.abort_requested = False

    def describe(self) -> dict:
        """What the browser may know about this robot."""
        return {"id": self.robot_id, "url": self.url, "connected": self.connected, "error": self.error}

    async def recv(self, timeout_s: float | None = None):
        env = await super().recv(timeout_s)
        kind = env.WhichOneof("body")
        if kind == "hello":
            self.robot_id = env.hello.robot_id
            self.name = self.robot_id or self.url
        elif kind in ("telemetry", "status"):
            body = getattr(env, kind)
            self.last_job_id = max(self.last_job_id, body.job_id)
        self.forward(self, env)
        if (
            self.abort_requested
            and kind in ("telemetry", "status")
            and getattr(env, kind).mode in (pb.ROBOT_IDLE, pb.ROBOT_FAULT)
        ):
            self.abort_requested = False
            raise JobEnded(f"robot {self.name}: job aborted")
        return env

    def next_job_id(self) -> int:
        """A job id the robot has not run (a robot takes a finished job's id as done)."""
        status_id = self.status.job_id if self.status is not None else 0
        return max(self.last_job_id, status_id) + 1

    async def command(self, kind: str, argument: int = 0) -> None:
        name = f"COMMAND_{kind.upper()}"
        if name not in pb.CommandKind.keys():
            raise MilabotError(f"unknown robot command {kind!r}")
        if kind == "abort" and self.runner is not None:
            self.abort_requested = True
        try:
            await self.send(command=pb.Command(kind=pb.CommandKind.Value(name), argument=argument))
        except client.LINK_ERRORS:
            raise MilabotError(f"robot {self.name} is not connected") from None


class RelaySyncBoard(client.SyncBoard):
    """The robot client's WaitSync rendezvous, telling the pages when a token is released."""

    def __init__(self, released: Callable[[int, list[str]], None]):
        super().__init__()
        self.released = released

    async def arrive(self, token: int, parties: int, runner) -> bool:
        names = sorted({*self.waiting.get(token, {}), runner.name})
        released = await super().arrive(token, parties, runner)
        if released:
            self.released(token, names)
        return released
