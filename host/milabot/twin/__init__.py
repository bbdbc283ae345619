"""The digital twin: an HTTP + WebSocket server for the Three.js page in host/twin.

`milabot twin` (milabot.commands.twin) starts a `TwinServer`: it serves the page and its ES modules,
the plan and robot model behind a session token, and one WebSocket relay that carries JSON
between the page, the planner (a `milabot plan` subprocess) and robots (through the host's robot
client `milabot.robot`: binary Envelopes, HMAC authentication; keys stay in this process).
docs/twin.md.
"""

from .server import TwinServer

__all__ = ["TwinServer"]
