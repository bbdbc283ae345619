"""The twin server without a browser: token, localhost bind, routes, relay to fake robots."""

from __future__ import annotations

import asyncio
import contextlib
import importlib.util
import json
import sys
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from milabot.cli import main
from milabot.errors import MilabotError
from milabot.robot.protocol import load_key
from milabot.twin import TwinServer

TWIN_TESTS = Path(__file__).resolve().parents[1] / "twin" / "tests"
KEY = bytes(range(32))


def _load(name):
    spec = importlib.util.spec_from_file_location(f"twin_{name}", TWIN_TESTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_plan = _load("make_plan")
fake_robot = _load("fake_robot")


@pytest.fixture
def plan_file(tmp_path):
    path = tmp_path / "plan.json"
    assert make_plan.main(["make_plan.py", str(path)]) == 0
    return path


def get(url):
    """(status, content type, body) of a GET, in a thread so the server's loop keeps running."""

    def fetch():
        try:
            with urllib.request.urlopen(url, timeout=5) as r:
                return r.status, r.headers.get("Content-Type"), r.read()
        except urllib.error.HTTPError as error:
            return error.code, error.headers.get("Content-Type"), error.read()

    return asyncio.to_thread(fetch)


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 30))


def test_binds_localhost_and_guards_api_with_token(plan_file):
    async def go():
        server = TwinServer(plan_path=plan_file)
        await server.start()
        try:
            assert server._server.sockets[0].getsockname()[0] == "127.0.0.1"
            base = f"http://127.0.0.1:{server.port}"
            assert server.url == f"{base}/?token={server.token}"
            assert len(server.token) >= 24
            for route in ("/api/plan", "/api/model", "/api/status"):
                status, _, body = await get(base + route)
                assert status == 403 and b"token" in body
                status, _, _ = await get(base + route + "?token=wrong" + server.token)
                assert status == 403
            status, kind, body = await get(f"{base}/api/plan?token={server.token}")
            assert status == 200 and kind == "application/json"
            assert json.loads(body) == json.loads(plan_file.read_text())
            status, _, body = await get(f"{base}/api/model?token={server.token}")
            model = json.loads(body)
            assert model["joints"] == ["yaw_a", "pitch_a", "pitch_mid", "pitch_b", "yaw_b"]
            assert len(model["links_mm"]) == 2 and len(model["carriers"]) == 3
            status, _, body = await get(f"{base}/api/nothing?token={server.token}")
            assert status == 404
        finally:
            await server.close()

    run(go())


def test_serves_page_modules_and_three_but_nothing_outside(plan_file):
    async def go():
        server = TwinServer(plan_path=plan_file)
        await server.start()
        base = f"http://127.0.0.1:{server.port}"
        try:
            status, kind, body = await get(base + "/")
            assert status == 200 and kind.startswith("text/html") and b"<canvas" not in body[:0]
            assert b'type="importmap"' in body
            status, kind, _ = await get(base + "/src/main.js")
            assert status == 200 and kind.startswith("text/javascript")
            status, kind, body = await get(base + "/vendor/three/three.module.js")
            assert status == 200 and kind.startswith("text/javascript") and b"REVISION" in body
            status, _, _ = await get(base + "/vendor/three/addons/controls/OrbitControls.js")
            assert status == 200
            for bad in (
                "/src/../package.json",
                "/src/%2e%2e/package.json",
                "/vendor/three/../../../package.json",
                "/etc/passwd",
            ):
                status, _, body = await get(base + bad)
                assert status == 404, bad
                assert b"milabot-twin" not in body
            status, _, body = await get(f"{base}/ws")
            assert status == 403
            status, _, body = await get(f"{base}/ws?token={server.token}")
            assert status == 400 and b"WebSocket" in body
        finally:
            await server.close()

    run(go())


def test_no_plan_is_404_and_bad_plan_is_one_line_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"structure": {"voxels": "x"}}')
    with pytest.raises(MilabotError, match="not a valid Plan file"):
        TwinServer(plan_path=bad)

    async def go():
        server = TwinServer()
        await server.start()
        try:
            status, _, body = await get(f"http://127.0.0.1:{server.port}/api/plan?token={server.token}")
            assert status == 404 and b"no plan" in body
        finally:
            await server.close()

    run(go())


def test_cli_checks_robot_arguments(tmp_path, capsys):
    key = tmp_path / "k.key"
    key.write_text(KEY.hex() + "\n")
    assert load_key(key) == KEY
    assert main(["twin", "--robot", "ws://127.0.0.1:1/"]) == 2
    assert "--key-file" in capsys.readouterr().err
    assert main(["twin", "--robot", "http://x/", "--key-file", str(key)]) == 2
    assert "ws://" in capsys.readouterr().err
    short = tmp_path / "short.key"
    short.write_text("abcd")
    assert main(["twin", "--robot", "ws://127.0.0.1:1/", "--key-file", str(short)]) == 2
    assert "16 to 32 bytes" in capsys.readouterr().err
    assert main(["twin", "--port", "70000"]) == 2
    assert main(["twin", str(tmp_path / "missing.json")]) == 2
    assert "cannot read" in capsys.readouterr().err


async def _page(server):
    from websockets.asyncio.client import connect

    return await connect(f"ws://127.0.0.1:{server.port}/ws?token={server.token}", max_size=1 << 24)


async def _until(ws, pred, log):
    while True:
        msg = json.loads(await ws.recv())
        log.append(msg)
        if pred(msg):
            return msg


async def _fake_robots(ids, key=KEY, **kw):
    from websockets.asyncio.server import serve

    robots, servers, urls = {}, [], []
    for rid in ids:
        robot = fake_robot.FakeRobot(
            rid,
            key,
            speed=kw.get("speed", 40.0),
            rate=50.0,
            deviate=kw.get("deviate", set()) if rid == "r1" else set(),
            fault=kw.get("fault", {}).get(rid, set()),
        )
        server = await serve(robot.session, "127.0.0.1", 0)
        robots[rid] = robot
        servers.append(server)
        urls.append(f"ws://127.0.0.1:{server.sockets[0].getsockname()[1]}/")
    return robots, servers, urls


@contextlib.asynccontextmanager
async def _twin_on_fakes(plan_file, ids, **kw):
    """A twin server on `plan_file` relaying to fake robots `ids` with our KEY (a fake's own key is
    `key=`); the server and the fakes are closed afterwards, whatever the test did."""
    robots, servers, urls = await _fake_robots(ids, **kw)
    server = TwinServer(plan_path=plan_file, robots=[(u, KEY) for u in urls])
    await server.start()
    try:
        yield robots, server
    finally:
        await server.close()
        for s in servers:
            s.close()


def test_relay_runs_a_job_on_two_fake_robots_and_releases_sync(plan_file):
    async def go():
        async with _twin_on_fakes(plan_file, ["r1", "r2"], deviate={6}) as (robots, server):
            log = []
            ws = await _page(server)
            hello = json.loads(await ws.recv())
            assert hello["type"] == "hello" and hello["plan"] is True
            await _until(ws, lambda m: m["type"] == "robot" and m["connected"] and m["id"] == "r1", log)
            await _until(ws, lambda m: m["type"] == "robot" and m["connected"] and m["id"] == "r2", log)
            await ws.send(json.dumps({"type": "start"}))
            started = await _until(ws, lambda m: m["type"] in ("started", "error"), log)
            assert started["type"] == "started", started
            done = set()

            def finished(m):
                if m["type"] == "step_event" and m["step_event"]["kind"] == "STEP_DONE":
                    program = next(p for p in server.plan_msg.programs if p.robot_id == m["robot"])
                    if m["step_event"]["stepId"] == program.steps[-1].id:
                        done.add(m["robot"])
                return done == {"r1", "r2"}

            await _until(ws, finished, log)
            await ws.close()
        kinds = {(m["type"], m.get("robot")) for m in log}
        assert ("telemetry", "r1") in kinds and ("telemetry", "r2") in kinds
        assert any(m["type"] == "sync_released" and m["robots"] == ["r1", "r2"] for m in log)
        realign = [
            m for m in log if m["type"] == "step_event" and m["step_event"]["kind"] == "STEP_REALIGNING"
        ]
        assert realign and realign[0]["robot"] == "r1" and realign[0]["step_event"]["stepId"] == 6
        tel = next(m["telemetry"] for m in log if m["type"] == "telemetry")
        assert len(tel["joints"]) == 5 and "pose" in tel
        text = json.dumps(log)
        assert KEY.hex() not in text and "mac" not in text.lower().replace("machine", "")

    run(go())


def test_relay_commands_pause_resume_abort(plan_file):
    async def go():
        async with _twin_on_fakes(plan_file, ["r1"], speed=2.0) as (robots, server):
            log = []
            ws = await _page(server)
            await _until(ws, lambda m: m["type"] == "robot" and m["connected"], log)
            await ws.send(json.dumps({"type": "command", "kind": "jump"}))
            err = await _until(ws, lambda m: m["type"] == "error", log)
            assert "command kind must be one of" in err["message"]
            await ws.send(json.dumps({"type": "command", "robot": "r9", "kind": "pause"}))
            err = await _until(ws, lambda m: m["type"] == "error", log)
            assert "r9" in err["message"]
            await ws.send(json.dumps({"type": "start"}))
            await _until(
                ws, lambda m: m["type"] == "step_event" and m["step_event"]["kind"] == "STEP_STARTED", log
            )
            await ws.send(json.dumps({"type": "command", "robot": "r1", "kind": "pause"}))
            await _until(
                ws, lambda m: m["type"] == "telemetry" and m["telemetry"]["mode"] == "ROBOT_PAUSED", log
            )
            await ws.send(json.dumps({"type": "command", "kind": "resume"}))
            await _until(
                ws, lambda m: m["type"] == "telemetry" and m["telemetry"]["mode"] == "ROBOT_RUNNING", log
            )
            await ws.send(json.dumps({"type": "command", "kind": "abort"}))
            failed = await _until(
                ws, lambda m: m["type"] == "step_event" and m["step_event"]["kind"] == "STEP_FAILED", log
            )
            assert failed["step_event"]["reason"] == "FAIL_ABORTED"
            ended = await _until(ws, lambda m: m["type"] == "job_ended", log)
            assert ended["robot"] == "r1" and ended["job"] == 1 and "FAIL_ABORTED" in ended["message"]
            # the robot is watched again and takes the next job under a new id
            await ws.send(json.dumps({"type": "start"}))
            started = await _until(ws, lambda m: m["type"] in ("started", "error"), log)
            assert started == {"type": "started", "jobs": {"r1": 2}}, started
            await ws.send(json.dumps({"type": "start"}))
            busy = await _until(ws, lambda m: m["type"] == "error", log)
            assert "is running a job" in busy["message"]
            await _until(ws, lambda m: m["type"] == "step_event" and m["step_event"]["jobId"] == 2, log)
            await ws.close()

    run(go())


def test_a_failed_robot_releases_its_sync_partner_with_the_reason(plan_file):
    # r2 waits at sync 1 (its first step) for r1, whose step 6 faults: r2's job is aborted and
    # the page is told which sync and why, instead of r2 waiting for ever
    async def go():
        async with _twin_on_fakes(plan_file, ["r1", "r2"], fault={"r1": {6}}) as (robots, server):
            log = []
            ws = await _page(server)
            for rid in ("r1", "r2"):
                await _until(
                    ws, lambda m, rid=rid: m["type"] == "robot" and m["connected"] and m["id"] == rid, log
                )
            await ws.send(json.dumps({"type": "start"}))
            ended = {}

            def both_ended(m):
                if m["type"] == "job_ended":
                    ended[m["robot"]] = m["message"]
                return len(ended) == 2

            await _until(ws, both_ended, log)
            assert "step 6 failed: FAIL_JOINT_FAULT" in ended["r1"]
            assert ended["r2"].startswith(
                "robot r2: sync 1 will never be released: robot r1 stopped: step 6 failed"
            )
            aborted = [
                m
                for m in log
                if m["type"] == "step_event"
                and m["robot"] == "r2"
                and m["step_event"]["kind"] == "STEP_FAILED"
            ]
            assert aborted and aborted[0]["step_event"]["reason"] == "FAIL_ABORTED"
            assert not any(m["type"] == "sync_released" for m in log)
            assert robots["r2"].last_done == 0  # it never went past its WaitSync
            await ws.close()

    run(go())


def test_a_start_as_soon_as_the_robot_shows_idle_is_not_refused(plan_file):
    # the page sees the robot idle (forwarded from the job's runner, which hangs up only after
    # that frame) and starts the next job at once: it must wait for the runner, not refuse
    async def go():
        async with _twin_on_fakes(plan_file, ["r1"], speed=80.0) as (robots, server):
            log = []
            ws = await _page(server)
            await _until(ws, lambda m: m["type"] == "robot" and m["connected"], log)
            for job in (1, 2, 3):
                await ws.send(json.dumps({"type": "start"}))
                started = await _until(ws, lambda m: m["type"] in ("started", "error"), log)
                assert started == {"type": "started", "jobs": {"r1": job}}, started
                await _until(
                    ws,
                    lambda m, job=job: (
                        m["type"] == "telemetry"
                        and m["telemetry"]["jobId"] == job
                        and m["telemetry"]["mode"] == "ROBOT_IDLE"
                    ),
                    log,
                )
            await ws.close()

    run(go())


def test_wrong_key_is_reported_and_never_connects(plan_file):
    async def go():
        async with _twin_on_fakes(plan_file, ["r1"], key=b"\x01" * 32) as (robots, server):
            ws = await _page(server)
            msg = await _until(ws, lambda m: m["type"] == "robot", [])
            assert not msg["connected"] and "refused our key" in msg["error"]
            await ws.send(json.dumps({"type": "start"}))
            err = await _until(ws, lambda m: m["type"] == "error", [])
            assert "no robot is connected" in err["message"]
            await ws.close()

    run(go())


def test_page_messages_are_checked_and_setup_saved_and_replanned(plan_file, tmp_path):
    setup = json.loads(plan_file.read_text())
    for k in ("programs", "schedule", "metrics", "stairRemovalOrder"):
        setup.pop(k)
    setup["structure"].pop("blocks")
    planner = tmp_path / "planner.py"
    planner.write_text(
        "import json, sys\n"
        f"sys.path.insert(0, {str(TWIN_TESTS)!r})\n"
        "import make_plan\n"
        "from milabot.structure import load_proto_json, proto_to_dict\n"
        "from milabot.proto import plan_pb2\n"
        "setup = load_proto_json(sys.argv[1], plan_pb2.Plan())\n"
        "if len(setup.robots) == 1: sys.exit('plan: error: one robot cannot build this bench')\n"
        "json.dump(proto_to_dict(make_plan.make_plan()), open(sys.argv[2], 'w'))\n"
    )

    async def go():
        server = TwinServer(
            plan_path=None,
            workdir=tmp_path,
            planner_cmd=lambda s, o: [sys.executable, str(planner), str(s), str(o)],
        )
        await server.start()
        log = []
        try:
            ws = await _page(server)
            await _until(ws, lambda m: m["type"] == "hello", log)
            for bad, why in (
                ("not json", "not JSON"),
                ("[1]", '"type"'),
                ('{"type": "format_disk"}', "unknown message type"),
                ('{"type": "save_setup", "name": "../x.json", "setup": {}}', "plain file name"),
                (
                    '{"type": "save_setup", "name": "x.json", "setup": {"robots": "r1"}}',
                    "not a valid milabot.v1.Plan",
                ),
                ('{"type": "replan", "setup": {"feeds": [{"id": "f"}]}}', "no voxels"),
                ('{"type": "start"}', "no plan is loaded"),
            ):
                await ws.send(bad)
                err = await _until(ws, lambda m: m["type"] == "error", log)
                assert why in err["message"], (bad, err)
            await ws.send(json.dumps({"type": "save_setup", "name": "bench-setup.json", "setup": setup}))
            saved = await _until(ws, lambda m: m["type"] in ("saved", "error"), log)
            assert saved == {"type": "saved", "name": "bench-setup.json"}
            reread = json.loads((tmp_path / "bench-setup.json").read_text())
            assert (
                reread["robots"] == setup["robots"]
                and reread["structure"]["voxels"] == setup["structure"]["voxels"]
            )
            one = dict(setup, robots=setup["robots"][:1])
            await ws.send(json.dumps({"type": "replan", "setup": one}))
            err = await _until(ws, lambda m: m["type"] == "error", log)
            assert err["message"] == "re-plan failed: plan: error: one robot cannot build this bench"
            await ws.send(json.dumps({"type": "replan", "setup": setup}))
            plan = await _until(ws, lambda m: m["type"] == "plan", log)
            assert len(plan["plan"]["programs"]) == 2
            await _until(ws, lambda m: m["type"] == "replanned", log)
            status, _, body = await get(f"http://127.0.0.1:{server.port}/api/plan?token={server.token}")
            assert status == 200 and json.loads(body)["metrics"]["placements"] == 5
            await ws.close()
        finally:
            await server.close()

    run(go())
