"""The shared schema (protocol/proto/*.proto) as Python classes.

The classes are generated with grpc_tools' protoc (a pinned dependency, so generator and runtime
always match). They are made at set-up time and again on import whenever a .proto file is newer
than the generated module, so a checkout never runs against a stale schema.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from ..errors import MilabotError

HERE = Path(__file__).resolve().parent
PROTO_DIR = HERE.parents[2] / "protocol" / "proto"
SCHEMAS = ("milabot", "plan")


def _stale(name: str) -> bool:
    generated = HERE / f"{name}_pb2.py"
    source = PROTO_DIR / f"{name}.proto"
    if not generated.exists():
        return True
    return source.exists() and source.stat().st_mtime > generated.stat().st_mtime


def generate() -> None:
    """Regenerate the *_pb2.py modules from protocol/proto."""
    if not PROTO_DIR.is_dir():
        raise MilabotError(f"schema folder {PROTO_DIR} not found; reinstall from the repository")
    from grpc_tools import protoc  # imported late: only needed when regenerating

    args = ["protoc", f"-I{PROTO_DIR}", f"--python_out={HERE}"]
    args += [str(PROTO_DIR / f"{name}.proto") for name in SCHEMAS]
    if protoc.main(args) != 0:
        raise MilabotError(f"protoc failed on {PROTO_DIR}")
    # protoc writes absolute imports between generated modules; make them package-relative.
    for name in SCHEMAS:
        path = HERE / f"{name}_pb2.py"
        text = path.read_text()
        for other in SCHEMAS:
            text = text.replace(f"\nimport {other}_pb2 as", f"\nfrom . import {other}_pb2 as")
        path.write_text(text)


if any(_stale(name) for name in SCHEMAS):
    generate()

milabot_pb2 = importlib.import_module(f"{__name__}.milabot_pb2")
plan_pb2 = importlib.import_module(f"{__name__}.plan_pb2")

__all__ = ["generate", "milabot_pb2", "plan_pb2"]
