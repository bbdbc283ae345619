"""`milabot run` and `milabot robot ...` end to end against fake robots on 127.0.0.1."""

from __future__ import annotations

import asyncio
import json
import threading

import pytest
from fake_robot import FakeRobot
from test_robot_client import KEY, walk

from milabot import programs as P
from milabot.cli import main
from milabot.errors import MilabotError
from milabot.proto import milabot_pb2 as pb
from milabot.proto import plan_pb2
from milabot.robot.provision import build_request, provision
from milabot.serial_frame import FRAME, FrameDecoder, encode_frame


class RobotThread:
    """Fake robots served from their own event loop, so the CLI can run its own."""

    def __init__(self, *ids: str):
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.robots = [self._call(FakeRobot(KEY, rid, step_s=0.002).start()) for rid in ids]

    def _call(self, coro):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(10)

    def close(self):
        for r in self.robots:
            self._call(r.stop())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(5)


@pytest.fixture
def key_file(tmp_path):
    path = tmp_path / "robot.key"
    path.write_text(KEY.hex() + "\n")
    return path


def write_plan(path, *ids):
    plan = plan_pb2.Plan(version=P.FILE_VERSION)
    for rid in ids:
        program = walk(rid, 2)
        plan.robots.add(id=rid).start.CopyFrom(program.start)
        plan.programs.add().CopyFrom(program)
    P.save_plan(plan, path)
    return plan


def test_run_pushes_every_program_and_logs(tmp_path, key_file, capsys):
    plan = write_plan(tmp_path / "plan.json", "r1", "r2")
    robots = RobotThread("r1", "r2")
    try:
        log = tmp_path / "run.log"
        code = main(
            [
                "run",
                str(tmp_path / "plan.json"),
                "--robot",
                f"r2={robots.robots[1].url}",
                "--robot",
                f"r1={robots.robots[0].url}",
                "--key-file",
                str(key_file),
                "--log",
                str(log),
                "--quiet",
                "--job-id",
                "77",
            ]
        )
        assert code == 0
        for robot, program in zip(robots.robots, plan.programs, strict=True):
            assert robot.executed == [s.id for s in program.steps]
            assert robot.job_id == 77
        records = [json.loads(line) for line in log.read_text().splitlines()]
        assert records[0]["event"] == "run"
        assert records[-1] == {"t": records[-1]["t"], "event": "end", "ok": True}
        done = [r for r in records if r["event"] == "STEP_DONE"]
        assert len(done) == sum(len(p.steps) for p in plan.programs)
        assert "2 robot(s) ran 24 steps" in capsys.readouterr().out
    finally:
        robots.close()


def test_run_reports_a_sync_abandoned_by_a_failed_robot(tmp_path, key_file, capsys):
    plan = plan_pb2.Plan(version=P.FILE_VERSION)
    for rid, strides in (("r1", 1), ("r2", 2)):
        program = walk(rid, strides, sync=(5, 2))
        plan.robots.add(id=rid).start.CopyFrom(program.start)
        plan.programs.add().CopyFrom(program)
    P.save_plan(plan, tmp_path / "plan.json")
    robots = RobotThread("r1", "r2")
    robots.robots[1].fail_step = 9  # r2 fails before it reaches sync 5; r1 waits there
    try:
        log = tmp_path / "run.log"
        args = ["run", str(tmp_path / "plan.json"), "--key-file", str(key_file), "--log", str(log), "--quiet"]
        for r in robots.robots:
            args += ["--robot", r.url]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "robot r2: step 9 failed: FAIL_TRACKING" in err
        assert "robot r1: sync 5 will never be released: robot r2 stopped: step 9 failed" in err
        assert robots.robots[0].commands == [pb.COMMAND_ABORT]
        assert robots.robots[0].mode == pb.ROBOT_FAULT  # its aborted WaitSync: it holds
        records = [json.loads(line) for line in log.read_text().splitlines()]
        assert {"event": "sync_abandoned", "robot": "r1", "token": 5}.items() <= next(
            r for r in records if r["event"] == "sync_abandoned"
        ).items()
        assert records[-1]["event"] == "end" and records[-1]["ok"] is False
    finally:
        robots.close()


def test_run_explains_user_errors(tmp_path, key_file, capsys):
    write_plan(tmp_path / "plan.json", "r1", "r2")
    assert (
        main(
            [
                "run",
                str(tmp_path / "plan.json"),
                "--robot",
                "ws://127.0.0.1:9/",
                "--key-file",
                str(key_file),
                "--quiet",
            ]
        )
        == 2
    )
    assert "the plan has 2 robots (r1, r2) but 1 --robot" in capsys.readouterr().err
    assert (
        main(
            [
                "run",
                str(tmp_path / "plan.json"),
                "--robot",
                "ws://127.0.0.1:9/",
                "--robot",
                "ws://127.0.0.1:9/",
                "--key-file",
                str(tmp_path / "nokey"),
                "--quiet",
            ]
        )
        == 2
    )
    assert "not found" in capsys.readouterr().err


def test_robot_status_prints_hello_and_status(key_file, capsys):
    robots = RobotThread("bot-4")
    try:
        assert main(["robot", "status", robots.robots[0].url, "--key-file", str(key_file), "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["robot_id"] == "bot-4"
        assert out["mode"] == "ROBOT_IDLE"
        assert out["protocol_version"] == 1
    finally:
        robots.close()


def test_robot_keygen_writes_a_key(tmp_path, capsys):
    assert main(["robot", "keygen", str(tmp_path / "new.key")]) == 0
    assert len(bytes.fromhex((tmp_path / "new.key").read_text().strip())) == 32
    assert main(["robot", "keygen", str(tmp_path / "new.key")]) == 2


class FakeSerial:
    """The master's USB-serial side for provisioning: answers one Provision frame."""

    def __init__(self, accept: bool = True):
        self.accept = accept
        self.decoder = FrameDecoder()
        self.out = b""
        self.requests = []

    def write(self, data: bytes) -> int:
        for kind, payload in self.decoder.feed(data):
            if kind != FRAME:
                continue
            env = pb.Envelope()
            env.ParseFromString(payload)
            self.requests.append(env)
            reply = pb.Envelope(seq=1)
            reply.hello.robot_id = "fresh"
            self.out += encode_frame(reply.SerializeToString())
            reply = pb.Envelope(seq=2)
            reply.provision_result.ok = self.accept
            reply.provision_result.detail = "stored" if self.accept else "key must be 16..32 bytes"
            self.out += encode_frame(reply.SerializeToString())
        return len(data)

    def read(self, n: int) -> bytes:
        data, self.out = self.out[:n], self.out[n:]
        return data


def test_provision_sends_one_frame_and_reads_the_answer():
    port = FakeSerial()
    request = build_request("bot-1", "lab", "pw", KEY, [0.0, 0.1, 0.0, -0.1, 0.0])
    assert provision(port, request, timeout_s=1) == "stored"
    sent = port.requests[0]
    assert sent.seq == 1 and sent.provision.robot_id == "bot-1" and bytes(sent.provision.key) == KEY
    with pytest.raises(MilabotError, match="refused provisioning: key must be"):
        provision(FakeSerial(accept=False), request, timeout_s=1)
    with pytest.raises(MilabotError, match="5 values"):
        build_request("bot-1", "lab", "pw", KEY, [0.1])
    with pytest.raises(MilabotError, match="SSID"):
        build_request("bot-1", "", "pw", KEY)


def test_provision_cli_reports_a_silent_port(key_file, capsys):
    # loop:// echoes our own frame back: no ProvisionResult ever comes.
    assert (
        main(
            [
                "robot",
                "provision",
                "--port",
                "loop://",
                "--robot-id",
                "bot-1",
                "--ssid",
                "lab",
                "--key-file",
                str(key_file),
                "--timeout",
                "0.3",
            ]
        )
        == 2
    )
    assert "no answer from the robot" in capsys.readouterr().err
