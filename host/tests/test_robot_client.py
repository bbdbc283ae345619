"""The robot client against a fake robot on 127.0.0.1: auth, job push, window, resume, syncs."""

from __future__ import annotations

import asyncio

import pytest
from fake_robot import FakeRobot

from milabot import programs as P
from milabot.errors import MilabotError
from milabot.proto import milabot_pb2 as pb
from milabot.robot import protocol
from milabot.robot.client import JobRunner, RobotLink, SyncBoard

KEY = bytes(range(32))


def walk(robot_id: str = "r1", strides: int = 3, sync: tuple[int, int] | None = None):
    b = P.ProgramBuilder(robot_id, P.pose((0, 0, 0), (2, 0, 0)))
    x = 0
    for _ in range(strides):
        b.release(P.FOOT_B)
        b.move(pb.MOVE_STEP_FULL, (x + 4, 0, 0))
        b.grip(P.FOOT_B)
        b.release(P.FOOT_A)
        b.move(pb.MOVE_STEP_FULL, (x + 2, 0, 0))
        b.grip(P.FOOT_A)
        x += 2
    if sync:
        b.wait_sync(*sync)
    return b.build()


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 30))


def test_macs_bind_key_and_both_nonces():
    n, c = bytes(16), bytes(range(16))
    mac = protocol.client_mac(KEY, n, c)
    assert len(mac) == 32
    assert mac != protocol.client_mac(KEY, c, n)
    assert mac != protocol.robot_mac(KEY, n, c)  # different labels: no reflection
    assert mac != protocol.client_mac(bytes(32), n, c)


def test_key_files(tmp_path):
    path = tmp_path / "k.hex"
    key = protocol.write_key_file(path)
    assert protocol.load_key(path) == key
    assert (path.stat().st_mode & 0o777) == 0o600
    with pytest.raises(MilabotError, match="exists"):
        protocol.write_key_file(path)
    (tmp_path / "short").write_text("00ff\n")
    with pytest.raises(MilabotError, match="2 bytes"):
        protocol.load_key(tmp_path / "short")
    (tmp_path / "nothex").write_text("zz" * 16)
    with pytest.raises(MilabotError, match="not hex"):
        protocol.load_key(tmp_path / "nothex")
    with pytest.raises(MilabotError, match="not found"):
        protocol.load_key(tmp_path / "missing")


def test_authenticates_and_rejects_a_wrong_key():
    async def main():
        robot = await FakeRobot(KEY).start()
        try:
            link = RobotLink(robot.url, KEY)
            await link.connect()
            assert link.hello.robot_id == "r1"
            assert link.status.mode == pb.ROBOT_IDLE
            await link.close()
            with pytest.raises(MilabotError, match="refused our key"):
                await RobotLink(robot.url, bytes(32)).connect()
            assert robot.auth_failures == 1
        finally:
            await robot.stop()

    run(main())


def test_runs_a_job_in_chunks_within_the_window():
    program = walk(strides=15)  # 90 steps: three chunks, more than the 64-step window
    assert len(program.steps) == 90

    async def main():
        robot = await FakeRobot(KEY, step_s=0.002).start()
        try:
            records = []
            runner = JobRunner(RobotLink(robot.url, KEY), program, job_id=11, log=records.append)
            progress = await runner.run()
            assert progress.done == 90
            assert robot.executed == [s.id for s in program.steps]
            assert robot.max_queued <= 64
            assert sum(1 for r in records if r["event"] == "chunk") >= 3
        finally:
            await robot.stop()

    run(main())


def test_resumes_after_dropped_connections_without_repeating_or_skipping():
    program = walk(strides=6)

    async def main():
        robot = await FakeRobot(KEY, step_s=0.02).start()
        robot.drop_when_starting = {5, 17, 30}  # the link drops three times mid-job
        try:
            runner = JobRunner(RobotLink(robot.url, KEY), program, job_id=12, reconnect_delay_s=0.05)
            progress = await runner.run()
            assert progress.reconnects == 3
            assert robot.connections == 4
            ids = [s.id for s in program.steps]
            assert robot.executed == ids  # each step exactly once, in order
            assert robot.started == ids
        finally:
            await robot.stop()

    run(main())


def test_a_failed_step_stops_the_run_with_its_reason():
    async def main():
        robot = await FakeRobot(KEY).start()
        robot.fail_step = 4
        try:
            with pytest.raises(MilabotError, match="step 4 failed: FAIL_TRACKING"):
                await JobRunner(RobotLink(robot.url, KEY), walk(), job_id=13).run()
        finally:
            await robot.stop()

    run(main())


def test_sync_points_release_once_every_party_waits():
    async def main():
        r1 = await FakeRobot(KEY, "r1").start()
        r2 = await FakeRobot(KEY, "r2", step_s=0.02).start()
        try:
            board = SyncBoard()
            a = JobRunner(RobotLink(r1.url, KEY, name="r1"), walk("r1", 1, (5, 2)), 20, sync=board)
            b = JobRunner(RobotLink(r2.url, KEY, name="r2"), walk("r2", 2, (5, 2)), 20, sync=board)
            await asyncio.gather(a.run(), b.run())
            assert 5 in r1.released and 5 in r2.released
            assert r1.executed[-1] == 7 and r2.executed[-1] == 13
        finally:
            await r1.stop()
            await r2.stop()

    run(main())


def test_rejects_non_websocket_urls():
    with pytest.raises(MilabotError, match="must start with ws://"):
        RobotLink("http://robot", KEY)


def test_macs_match_the_shared_vectors():
    import json
    from pathlib import Path

    v = json.loads((Path(__file__).resolve().parents[2] / "protocol/vectors/host_auth.json").read_text())
    key, nonce, client = (bytes.fromhex(v[k]) for k in ("key", "nonce", "client_nonce"))
    assert protocol.client_mac(key, nonce, client).hex() == v["client_mac"]
    assert protocol.robot_mac(key, client, nonce).hex() == v["robot_mac"]
