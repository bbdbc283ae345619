"""One robot connection of the twin relay: binary Envelope messages over a WebSocket.

The robot speaks first (Hello with a 16-byte nonce); the client answers with AuthResponse =
HMAC-SHA256(key, "milabot-auth-v1" | nonce | client_nonce) and checks that AuthResult.mac =
HMAC-SHA256(key, "milabot-robot-v1" | client_nonce | nonce), so both ends prove they hold the
pre-shared key (milabot.proto). Every Envelope carries `seq`: 1, 2, 3... per sender.

The key lives only in this object; what the relay forwards to the browser is JSON of Telemetry,
StepEvent, Status and Error bodies (see `envelope_to_json`), never the key or the MACs.
"""

from __future__ import annotations

import asyncio
import hashlib
import hmac
import os
from collections.abc import Awaitable, Callable
from pathlib import Path

from ..errors import MilabotError

AUTH_CLIENT_LABEL = b"milabot-auth-v1"
AUTH_ROBOT_LABEL = b"milabot-robot-v1"
NONCE_BYTES = 16
MIN_KEY_BYTES = 16
JOB_CHUNK_STEPS = 32  # steps per Job chunk: the robot holds a bounded window


def load_key(path: str | os.PathLike) -> bytes:
    """A robot key file: 32..128 hex digits (whitespace ignored), or at least 16 raw bytes."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MilabotError(f"cannot read key file {path}: {error.strerror}") from None
    text = data.strip()
    try:
        key = bytes.fromhex(text.decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        key = data
    if len(key) < MIN_KEY_BYTES:
        raise MilabotError(f"key file {path} holds {len(key)} bytes; a robot key is at least 16")
    return key


def client_mac(key: bytes, nonce: bytes, client_nonce: bytes) -> bytes:
    return hmac.new(key, AUTH_CLIENT_LABEL + nonce + client_nonce, hashlib.sha256).digest()


def robot_mac(key: bytes, nonce: bytes, client_nonce: bytes) -> bytes:
    return hmac.new(key, AUTH_ROBOT_LABEL + client_nonce + nonce, hashlib.sha256).digest()


def envelope_to_json(env) -> dict | None:
    """The browser-safe JSON of an Envelope from a robot, or None for handshake messages."""
    from google.protobuf import json_format

    kind = env.WhichOneof("body")
    if kind not in ("telemetry", "step_event", "status", "error"):
        return None
    body = json_format.MessageToDict(getattr(env, kind), always_print_fields_with_no_presence=True)
    return {"type": kind, "seq": env.seq, kind: body}


class RobotLink:
    """A client connection to one robot. `on_message(link, json_dict)` gets each forwarded body."""

    def __init__(self, url: str, key: bytes, on_message: Callable[[RobotLink, dict], Awaitable[None]]):
        self.url = url
        self._key = key
        self._on_message = on_message
        self.robot_id = ""
        self.connected = False
        self.error = ""
        self._ws = None
        self._seq = 0
        self._rx_seq = 0
        self._job_id = 0

    def describe(self) -> dict:
        """What the browser may know about this robot."""
        return {"id": self.robot_id, "url": self.url, "connected": self.connected, "error": self.error}

    async def _send(self, **body) -> None:
        from ..proto import milabot_pb2

        if self._ws is None:
            raise MilabotError(f"robot {self.robot_id or self.url} is not connected")
        self._seq += 1
        env = milabot_pb2.Envelope(seq=self._seq, **body)
        await self._ws.send(env.SerializeToString())

    async def _recv(self):
        from ..proto import milabot_pb2

        data = await self._ws.recv()
        if isinstance(data, str):
            raise MilabotError(f"robot at {self.url} sent a text frame; the host protocol is binary")
        env = milabot_pb2.Envelope()
        try:
            env.ParseFromString(data)
        except Exception:  # protobuf raises DecodeError, a plain Exception subclass
            raise MilabotError(f"robot at {self.url} sent a malformed Envelope") from None
        if env.seq != self._rx_seq + 1:
            raise MilabotError(f"robot at {self.url} sent seq {env.seq} after {self._rx_seq}")
        self._rx_seq = env.seq
        return env

    async def connect(self, timeout: float = 5.0) -> None:
        """Open the connection and authenticate; raises MilabotError with the reason on failure."""
        from websockets.asyncio.client import connect
        from websockets.exceptions import WebSocketException

        from ..proto import milabot_pb2

        try:
            self._ws = await asyncio.wait_for(connect(self.url, max_size=1 << 20), timeout)
            hello = await asyncio.wait_for(self._recv(), timeout)
            if hello.WhichOneof("body") != "hello":
                raise MilabotError(f"robot at {self.url} did not start with Hello")
            if hello.hello.protocol_version != milabot_pb2.PROTOCOL_VERSION:
                raise MilabotError(
                    f"robot at {self.url} speaks protocol {hello.hello.protocol_version}, "
                    f"this host speaks {milabot_pb2.PROTOCOL_VERSION}"
                )
            nonce = hello.hello.nonce
            if len(nonce) != NONCE_BYTES:
                raise MilabotError(f"robot at {self.url} sent a {len(nonce)}-byte nonce, not 16")
            client_nonce = os.urandom(NONCE_BYTES)
            await self._send(
                auth_response=milabot_pb2.AuthResponse(
                    client_nonce=client_nonce, mac=client_mac(self._key, nonce, client_nonce)
                )
            )
            result = await asyncio.wait_for(self._recv(), timeout)
            if result.WhichOneof("body") != "auth_result" or not result.auth_result.ok:
                raise MilabotError(f"robot at {self.url} refused the key")
            if not hmac.compare_digest(result.auth_result.mac, robot_mac(self._key, nonce, client_nonce)):
                raise MilabotError(f"robot at {self.url} could not prove it holds the key")
        except (OSError, TimeoutError, WebSocketException) as error:
            await self.close()
            raise MilabotError(
                f"cannot connect to robot at {self.url}: {error or type(error).__name__}"
            ) from None
        except MilabotError:
            await self.close()
            raise
        self.robot_id = hello.hello.robot_id
        self.connected = True
        self.error = ""

    async def run(self) -> None:
        """Forward every message until the connection ends (then `connected` is False)."""
        from websockets.exceptions import ConnectionClosed

        try:
            while True:
                env = await self._recv()
                msg = envelope_to_json(env)
                if msg is not None:
                    await self._on_message(self, msg)
        except ConnectionClosed:
            self.error = "connection closed"
        except MilabotError as error:
            self.error = str(error)
        finally:
            self.connected = False
            await self.close()

    async def send_job(self, program) -> int:
        """Send a StepProgram as one job, in chunks of JOB_CHUNK_STEPS; returns the job id."""
        from ..proto import milabot_pb2

        self._job_id += 1
        steps = list(program.steps)
        chunks = [steps[i : i + JOB_CHUNK_STEPS] for i in range(0, len(steps), JOB_CHUNK_STEPS)] or [[]]
        for n, chunk in enumerate(chunks):
            job = milabot_pb2.Job(job_id=self._job_id, steps=chunk, last_chunk=n == len(chunks) - 1)
            if n == 0:
                job.start.CopyFrom(program.start)
            await self._send(job=job)
        return self._job_id

    async def send_command(self, kind: str, argument: int = 0) -> None:
        from ..proto import milabot_pb2

        name = f"COMMAND_{kind.upper()}"
        if name not in milabot_pb2.CommandKind.keys():
            raise MilabotError(f"unknown robot command {kind!r}")
        await self._send(
            command=milabot_pb2.Command(kind=milabot_pb2.CommandKind.Value(name), argument=argument)
        )

    async def close(self) -> None:
        if self._ws is not None:
            ws, self._ws = self._ws, None
            await ws.close()
