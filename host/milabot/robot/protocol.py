"""Envelopes, authentication MACs and key files of the host protocol (docs/host-protocol.md)."""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
from pathlib import Path

from google.protobuf.message import DecodeError

from ..errors import MilabotError
from ..proto import milabot_pb2

AUTH_LABEL = b"milabot-auth-v1"
ROBOT_LABEL = b"milabot-robot-v1"
NONCE_SIZE = 16
MIN_KEY, MAX_KEY = 16, 32
MAX_ENVELOPE = 3327  # nanopb milabot_v1_Envelope_size: the robot refuses anything larger
WINDOW = 64  # steps the robot holds at once (firmware kQueueCapacity)
CHUNK = 32  # steps per Job chunk (nanopb Job.steps max_count)


def client_mac(key: bytes, nonce: bytes, client_nonce: bytes) -> bytes:
    """HMAC-SHA256(key, "milabot-auth-v1" | robot nonce | client nonce): the client's proof."""
    return hmac.new(key, AUTH_LABEL + nonce + client_nonce, hashlib.sha256).digest()


def robot_mac(key: bytes, client_nonce: bytes, nonce: bytes) -> bytes:
    """HMAC-SHA256(key, "milabot-robot-v1" | client nonce | robot nonce): the robot's proof."""
    return hmac.new(key, ROBOT_LABEL + client_nonce + nonce, hashlib.sha256).digest()


def encode(envelope) -> bytes:
    return envelope.SerializeToString()


def decode(data: bytes):
    env = milabot_pb2.Envelope()
    try:
        env.ParseFromString(bytes(data))
    except DecodeError as error:
        raise MilabotError(f"robot sent an undecodable message: {error}") from None
    return env


def load_key(path: str | os.PathLike) -> bytes:
    """A key file: the pre-shared key as hex (16..32 bytes; whitespace and a trailing newline ok)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="ascii")
    except FileNotFoundError:
        raise MilabotError(f"key file {path} not found (make one with `milabot robot keygen`)") from None
    except (OSError, UnicodeDecodeError) as error:
        raise MilabotError(f"cannot read key file {path}: {error}") from None
    digits = "".join(text.split())
    try:
        key = bytes.fromhex(digits)
    except ValueError:
        raise MilabotError(f"key file {path} is not hex") from None
    if not MIN_KEY <= len(key) <= MAX_KEY:
        raise MilabotError(f"key file {path} holds {len(key)} bytes; a key is {MIN_KEY} to {MAX_KEY} bytes")
    return key


def write_key_file(path: str | os.PathLike, size: int = MAX_KEY) -> bytes:
    """A new random key, written owner-readable only; refuses to overwrite an existing file."""
    path = Path(path)
    if path.exists():
        raise MilabotError(f"{path} exists; not overwriting a key")
    key = secrets.token_bytes(size)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="ascii") as f:
        f.write(key.hex() + "\n")
    return key
