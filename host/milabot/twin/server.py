"""The twin server: static page + token-protected API + a WebSocket relay, on one port.

HTTP (GET only; `websockets` answers plain requests through `process_request`):
  /, /index.html, /src/*.js, /style.css    the page (public: it is code, it holds no data)
  /vendor/three/*                           three.js ES modules from host/twin/node_modules
  /api/plan?token=T                         the loaded plan, protobuf JSON of milabot.v1.Plan
  /api/model?token=T                        the robot model the page draws (model.py)
  /api/status?token=T                       robots (id, url, connected) and whether a plan is loaded
  /ws?token=T                               the relay (JSON text messages, docs/twin.md)
A request without the right token gets 403 and nothing else. Robot keys stay in the robot client
(`milabot.robot`, wrapped by relay.RelayLink).
"""

from __future__ import annotations

import asyncio
import contextlib
import email.utils
import hmac
import http
import json
import mimetypes
import re
import secrets
import sys
import tempfile
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

from ..errors import MilabotError
from ..robot import client
from ..structure import load_proto_json, proto_to_dict, write_json_atomic
from .model import load_model
from .relay import JobEnded, RelayLink, RelaySyncBoard, envelope_to_json

WEB_ROOT = Path(__file__).resolve().parents[2] / "twin"
PAGE_MAX_MESSAGE = 64 << 20  # a page may send a mesh or a large setup
COMMANDS = ("pause", "resume", "abort", "clear_fault", "status", "sync_release")
SETUP_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,100}\.json$")
RECONNECT_S = 1.0


def default_planner_cmd(setup: Path, out: Path) -> list[str]:
    """`milabot plan SETUP -o OUT`: the planner reads twin setup files (docs/planner.md)."""
    return [sys.executable, "-m", "milabot.cli", "plan", str(setup), "-o", str(out)]


def load_plan(path: str | Path):
    """A plan file as (milabot.v1.Plan message, its JSON dict)."""
    from ..proto import plan_pb2

    msg = load_proto_json(path, plan_pb2.Plan())
    if msg.version not in (0, 1):
        raise MilabotError(f"plan file {path} is version {msg.version}; this twin reads version 1")
    return msg, proto_to_dict(msg)


class TwinServer:
    def __init__(
        self,
        plan_path: str | Path | None = None,
        host: str = "127.0.0.1",
        port: int = 0,
        robots: list[tuple[str, bytes]] | None = None,
        model_path: str | Path | None = None,
        workdir: str | Path = ".",
        planner_cmd=default_planner_cmd,
        web_root: Path = WEB_ROOT,
        token: str | None = None,
    ):
        self.host = host
        self.port = port
        self.token = token or secrets.token_urlsafe(24)
        self.workdir = Path(workdir)
        self.planner_cmd = planner_cmd
        self.web_root = Path(web_root)
        self.model = load_model(model_path)
        self.plan_msg = None
        self.plan_json: dict | None = None
        if plan_path is not None:
            self.plan_msg, self.plan_json = load_plan(plan_path)
        self.links = [RelayLink(url, key, self._from_robot) for url, key in robots or []]
        self.pages: set = set()
        self._server = None
        self._tasks: list[asyncio.Task] = []
        self._outbox: asyncio.Queue | None = None
        self._replan_lock = asyncio.Lock()

    # --- lifecycle --------------------------------------------------------------------------
    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/?token={self.token}"

    async def start(self) -> None:
        from websockets.asyncio.server import serve

        if not (self.web_root / "index.html").is_file():
            raise MilabotError(f"the twin page is missing: {self.web_root / 'index.html'}")
        try:
            self._server = await serve(
                self._page_session,
                self.host,
                self.port,
                process_request=self._http,
                max_size=PAGE_MAX_MESSAGE,
                server_header="milabot-twin",
            )
        except OSError as error:
            raise MilabotError(f"cannot listen on {self.host}:{self.port}: {error.strerror}") from None
        self.port = self._server.sockets[0].getsockname()[1]
        self._outbox = asyncio.Queue()
        self._tasks.append(asyncio.create_task(self._relay_robots()))
        for link in self.links:
            self._tasks.append(asyncio.create_task(self._supervise(link)))

    async def close(self) -> None:
        for task in self._tasks:
            task.cancel()
        for link in self.links:
            await link.close()
        if self._server is not None:
            self._server.close()
            await self._server.wait_closed()

    async def serve_forever(self) -> None:
        await self.start()
        try:
            await self._server.serve_forever()
        finally:
            await self.close()

    # --- HTTP -------------------------------------------------------------------------------
    def _token_ok(self, query: dict) -> bool:
        given = query.get("token", [""])[0]
        return hmac.compare_digest(given.encode(), self.token.encode())

    def _response(self, connection, status: int, body: bytes, content_type: str):
        from websockets.datastructures import Headers
        from websockets.http11 import Response

        status = http.HTTPStatus(status)
        headers = Headers(
            [
                ("Date", email.utils.formatdate(usegmt=True)),
                ("Connection", "close"),
                ("Content-Length", str(len(body))),
                ("Content-Type", content_type),
                ("Cache-Control", "no-store"),
                ("X-Content-Type-Options", "nosniff"),
                ("Referrer-Policy", "no-referrer"),
            ]
        )
        return Response(status.value, status.phrase, headers, body)

    def _json(self, connection, data, status: int = 200):
        return self._response(connection, status, json.dumps(data).encode(), "application/json")

    def _text(self, connection, status: int, text: str):
        return self._response(connection, status, text.encode(), "text/plain; charset=utf-8")

    def _static_path(self, path: str) -> Path | None:
        if path in ("/", "/index.html"):
            return self.web_root / "index.html"
        if path == "/style.css":
            return self.web_root / "style.css"
        if path.startswith("/src/"):
            base, rest = self.web_root / "src", path[len("/src/") :]
        elif path.startswith("/vendor/three/addons/"):
            base = self.web_root / "node_modules" / "three" / "examples" / "jsm"
            rest = path[len("/vendor/three/addons/") :]
        elif path.startswith("/vendor/three/"):
            base, rest = self.web_root / "node_modules" / "three" / "build", path[len("/vendor/three/") :]
        else:
            return None
        target = (base / rest).resolve()
        if not target.is_relative_to(base.resolve()) or not target.is_file():
            return None
        return target

    def _http(self, connection, request):
        parts = urlsplit(request.path)
        query = parse_qs(parts.query)
        path = parts.path
        if path == "/ws":
            if not self._token_ok(query):
                return self._text(connection, http.HTTPStatus.FORBIDDEN, "missing or wrong session token\n")
            if "upgrade" not in request.headers.get("Connection", "").lower():
                return self._text(connection, http.HTTPStatus.BAD_REQUEST, "/ws is a WebSocket endpoint\n")
            return None
        if path.startswith("/api/"):
            if not self._token_ok(query):
                return self._text(connection, http.HTTPStatus.FORBIDDEN, "missing or wrong session token\n")
            if path == "/api/plan":
                if self.plan_json is None:
                    return self._text(connection, http.HTTPStatus.NOT_FOUND, "no plan is loaded\n")
                return self._json(connection, self.plan_json)
            if path == "/api/model":
                return self._json(connection, self.model)
            if path == "/api/status":
                return self._json(connection, self._status())
            return self._text(connection, http.HTTPStatus.NOT_FOUND, f"no API route {path}\n")
        target = self._static_path(path)
        if target is None:
            return self._text(connection, http.HTTPStatus.NOT_FOUND, f"not found: {path}\n")
        kind = mimetypes.guess_type(target.name)[0] or "application/octet-stream"
        if target.suffix in (".js", ".mjs"):
            kind = "text/javascript"
        if kind.startswith("text/") or kind == "application/json":
            kind += "; charset=utf-8"
        return self._response(connection, 200, target.read_bytes(), kind)

    def _status(self) -> dict:
        return {"plan": self.plan_json is not None, "robots": [link.describe() for link in self.links]}

    # --- the relay --------------------------------------------------------------------------
    async def _broadcast(self, msg: dict) -> None:
        text = json.dumps(msg)
        for ws in list(self.pages):
            try:
                await ws.send(text)
            except Exception:  # a page that went away mid-send is dropped by its own session
                pass

    async def _page_session(self, ws) -> None:
        from websockets.exceptions import ConnectionClosed

        self.pages.add(ws)
        try:
            await ws.send(json.dumps({"type": "hello", "model": self.model, **self._status()}))
            async for text in ws:
                reply = await self._from_page(text)
                if reply is not None:
                    await ws.send(json.dumps(reply))
        except ConnectionClosed:  # the page went away: nothing else to do
            pass
        finally:
            self.pages.discard(ws)

    async def _from_page(self, text) -> dict | None:
        """Handle one page message; returns a reply for that page (errors are replies too)."""
        try:
            if not isinstance(text, str):
                raise MilabotError("the relay takes JSON text messages")
            try:
                msg = json.loads(text)
            except json.JSONDecodeError as error:
                raise MilabotError(f"message is not JSON: {error.msg}") from None
            if not isinstance(msg, dict) or not isinstance(msg.get("type"), str):
                raise MilabotError('a message is a JSON object with a string "type"')
            handler = getattr(self, f"_page_{msg['type']}", None)
            if handler is None:
                raise MilabotError(f"unknown message type {msg['type']!r}")
            return await handler(msg)
        except MilabotError as error:
            return {"type": "error", "message": str(error)}

    def _robots(self, which) -> list[RelayLink]:
        if which in (None, "*"):
            chosen = [link for link in self.links if link.connected]
        else:
            chosen = [link for link in self.links if link.robot_id == which and link.connected]
            if not chosen:
                raise MilabotError(f"robot {which!r} is not connected")
        if not chosen:
            raise MilabotError("no robot is connected (start milabot twin with --robot URL --key-file F)")
        return chosen

    async def _page_status(self, msg) -> dict:
        return {"type": "status", **self._status()}

    async def _page_start(self, msg) -> dict:
        if self.plan_msg is None:
            raise MilabotError("no plan is loaded: open or re-plan one first")
        programs = {p.robot_id: p for p in self.plan_msg.programs}
        links = self._robots(msg.get("robot"))
        missing = [link.robot_id for link in links if link.robot_id not in programs]
        if missing:
            raise MilabotError(f"the plan has no program for robot {', '.join(missing)}")
        for link in links:  # a runner whose robot reported the job over is about to hang up
            if link.runner is not None and link.runner.finished:
                with contextlib.suppress(TimeoutError):
                    await asyncio.wait_for(link.job_over.wait(), link.timeout_s)
        busy = [link.robot_id for link in links if link.runner is not None]
        if busy:
            raise MilabotError(f"robot {', '.join(busy)} is running a job: pause, abort or wait for it")
        board = RelaySyncBoard(self._sync_released)
        jobs = {}
        for link in links:
            job_id = link.next_job_id()
            link.abort_requested = False
            link.runner = client.JobRunner(
                link, programs[link.robot_id], job_id, sync=board, reconnect_delay_s=RECONNECT_S
            )
            link.job_over.clear()
            jobs[link.robot_id] = job_id
        return {"type": "started", "jobs": jobs}

    async def _page_command(self, msg) -> dict:
        kind = msg.get("kind")
        if kind not in COMMANDS:
            raise MilabotError(f"command kind must be one of {', '.join(COMMANDS)}, not {kind!r}")
        argument = msg.get("argument", 0)
        if not isinstance(argument, int) or argument < 0:
            raise MilabotError("command argument must be a non-negative integer")
        links = self._robots(msg.get("robot"))
        for link in links:
            await link.command(kind, argument)
        return {"type": "commanded", "kind": kind, "robots": [link.robot_id for link in links]}

    async def _page_save_setup(self, msg) -> dict:
        name = msg.get("name", "")
        if not isinstance(name, str) or not SETUP_NAME.match(name):
            raise MilabotError(f"setup name {name!r} must be a plain file name ending in .json")
        setup = self._check_setup(msg.get("setup"))
        path = self.workdir / name
        write_json_atomic(path, proto_to_dict(setup))
        return {"type": "saved", "name": name}

    def _check_setup(self, data):
        """A setup from the page, parsed as a milabot.v1.Plan (docs/twin.md, "Setup files")."""
        from google.protobuf import json_format

        from ..proto import plan_pb2

        if not isinstance(data, dict):
            raise MilabotError("setup must be a JSON object (a milabot.v1.Plan without programs)")
        setup = plan_pb2.Plan()
        try:
            json_format.ParseDict(data, setup)
        except json_format.ParseError as error:
            raise MilabotError(f"setup is not a valid milabot.v1.Plan: {error}") from None
        if not setup.structure.voxels and not setup.structure.blocks:
            raise MilabotError("setup has no voxels and no blocks to build")
        if not setup.robots:
            raise MilabotError("setup places no robot")
        if not setup.feeds:
            raise MilabotError("setup places no feed")
        return setup

    async def _page_replan(self, msg) -> dict:
        setup = self._check_setup(msg.get("setup"))
        async with self._replan_lock:
            with tempfile.TemporaryDirectory(prefix="milabot-twin-") as tmp:
                setup_path, out_path = Path(tmp) / "setup.json", Path(tmp) / "plan.json"
                write_json_atomic(setup_path, proto_to_dict(setup))
                cmd = self.planner_cmd(setup_path, out_path)
                proc = await asyncio.create_subprocess_exec(
                    *cmd, stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.PIPE
                )
                out, err = await proc.communicate()
                if proc.returncode != 0 or not out_path.is_file():
                    lines = (err or out).decode(errors="replace").strip().splitlines()
                    why = lines[-1] if lines else f"exit code {proc.returncode}"
                    raise MilabotError(f"re-plan failed: {why}")
                self.plan_msg, self.plan_json = load_plan(out_path)
        await self._broadcast({"type": "plan", "plan": self.plan_json})
        return {"type": "replanned", "placements": self.plan_msg.metrics.placements}

    # --- robots -----------------------------------------------------------------------------
    async def _supervise(self, link: RelayLink) -> None:
        """Keep a robot connected and its messages relayed; run the job a page started on it."""
        while True:
            try:
                if link.runner is not None:
                    await self._run_job(link)  # it ends on its own: done, failed or given up
                    continue
                else:
                    await link.connect()
                    link.connected, link.error = True, ""
                    self._publish({"type": "robot", **link.describe()})
                    while link.runner is None:  # watch until a page starts a job
                        try:
                            await link.recv(RECONNECT_S)
                        except TimeoutError:
                            continue
                    await link.close()  # the job runner opens its own connection
                    continue
            except (*client.LINK_ERRORS, MilabotError) as error:
                link.error = str(error) or type(error).__name__
            await link.close()
            link.connected = False
            self._publish({"type": "robot", **link.describe()})
            await asyncio.sleep(RECONNECT_S)

    async def _run_job(self, link: RelayLink) -> None:
        runner = link.runner
        try:
            progress = await runner.run()
            link.error = ""
            message = {"type": "job_done", "robot": link.robot_id, "job": runner.job_id}
            message["steps"] = progress.done
        except MilabotError as error:  # a failed step, an abort, a robot that lost the job
            link.error = "" if isinstance(error, JobEnded) else str(error)
            message = {"type": "job_ended", "robot": link.robot_id, "job": runner.job_id}
            message["message"] = str(error)
        finally:
            link.runner = None
            link.abort_requested = False
            link.job_over.set()
        self._publish(message)

    def _publish(self, msg: dict) -> None:
        """Queue a message about robots for the pages: they get them in the order they happened."""
        if self._outbox is not None:
            self._outbox.put_nowait(msg)

    def _from_robot(self, link: RelayLink, env) -> None:
        msg = envelope_to_json(env)
        if msg is not None:
            msg["robot"] = link.robot_id
            self._publish(msg)

    def _sync_released(self, token: int, robots: list[str]) -> None:
        self._publish({"type": "sync_released", "token": token, "robots": robots})

    async def _relay_robots(self) -> None:
        """Robot messages to the pages, in the order they arrived."""
        while True:
            await self._broadcast(await self._outbox.get())
