"""The robot client against a fake robot on 127.0.0.1: auth, job push, window, resume, syncs."""

from __future__ import annotations

import asyncio

import pytest
from fake_robot import FakeRobot

from milabot import programs as P
from milabot.errors import MilabotError
from milabot.proto import milabot_pb2 as pb
from milabot.robot import protocol
from milabot.robot.client import JobRunner, RobotLink, SyncAbandoned, SyncBoard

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


def test_stays_until_the_robot_drops_the_finished_job():
    # The robot drops a finished job one tick after the last STEP_DONE; a host that hung up
    # inside that gap left it HOLDING the finished job (the twin's live test saw it).
    async def main():
        robot = await FakeRobot(KEY, finish_delay_s=0.3).start()
        try:
            link = RobotLink(robot.url, KEY)
            await JobRunner(link, walk(strides=1), job_id=14).run()
            assert link.ws is None
            for _ in range(100):
                if robot.ws is None:
                    break
                await asyncio.sleep(0.01)
            assert robot.ws is None
            assert (robot.mode, robot.job_active) == (pb.ROBOT_IDLE, False)
        finally:
            await robot.stop()

    run(main())


def test_resumes_a_robot_that_holds_a_finished_job():
    async def main():
        robot = await FakeRobot(KEY, finish_delay_s=0.3).start()
        try:
            program = walk(strides=1)
            robot.drop_when_starting = {program.steps[-1].id}  # lost while the last step runs
            progress = await JobRunner(RobotLink(robot.url, KEY), program, 15, reconnect_delay_s=0.05).run()
            assert progress.reconnects == 1
            assert robot.executed == [s.id for s in program.steps]
            assert pb.COMMAND_RESUME in robot.commands
            assert (robot.mode, robot.job_active) == (pb.ROBOT_IDLE, False)
        finally:
            await robot.stop()

    run(main())


@pytest.mark.parametrize("partner_fails_first", [False, True])
def test_a_sync_whose_partner_failed_is_abandoned_and_the_job_aborted(partner_fails_first):
    async def main():
        # r1 reaches sync 5 after 7 steps; r2 fails at its step 4, before or after r1 waits
        r1 = await FakeRobot(KEY, "r1", step_s=0.03 if partner_fails_first else 0.002).start()
        r2 = await FakeRobot(KEY, "r2", step_s=0.002 if partner_fails_first else 0.03).start()
        r2.fail_step = 4
        try:
            board = SyncBoard()
            a = JobRunner(RobotLink(r1.url, KEY, name="r1"), walk("r1", 1, (5, 2)), 21, sync=board)
            b = JobRunner(RobotLink(r2.url, KEY, name="r2"), walk("r2", 2, (5, 2)), 21, sync=board)
            res_a, res_b = await asyncio.gather(a.run(), b.run(), return_exceptions=True)
            assert isinstance(res_b, MilabotError) and "step 4 failed: FAIL_TRACKING" in str(res_b)
            assert isinstance(res_a, SyncAbandoned), res_a
            assert res_a.token == 5
            assert str(res_a).startswith(
                "robot r1: sync 5 will never be released: robot r2 stopped: step 4 failed"
            )
            assert r1.commands == [pb.COMMAND_ABORT]  # never released, aborted
            assert r1.executed == [s.id for s in walk("r1", 1).steps]
            assert r1.mode == pb.ROBOT_FAULT  # an aborted WaitSync fails (FAIL_ABORTED): it holds
            assert a.link.ws is None and b.link.ws is None
        finally:
            await r1.stop()
            await r2.stop()

    run(main())


def test_a_sync_more_robots_must_reach_than_run_is_abandoned_at_once():
    async def main():
        robot = await FakeRobot(KEY, "r1").start()
        try:
            runner = JobRunner(RobotLink(robot.url, KEY, name="r1"), walk("r1", 1, (9, 2)), 22)
            with pytest.raises(
                SyncAbandoned, match=r"sync 9 .* needs 2 robots but only 1 on this run reach it \(r1\)"
            ):
                await runner.run()
            assert robot.commands == [pb.COMMAND_ABORT]
        finally:
            await robot.stop()

    run(main())


def test_a_cancelled_runner_closes_its_link_and_breaks_its_syncs():
    async def main():
        r1 = await FakeRobot(KEY, "r1", step_s=0.002).start()
        r2 = await FakeRobot(KEY, "r2", step_s=0.05).start()
        try:
            board = SyncBoard()
            a = JobRunner(RobotLink(r1.url, KEY, name="r1"), walk("r1", 1, (5, 2)), 23, sync=board)
            b = JobRunner(RobotLink(r2.url, KEY, name="r2"), walk("r2", 4, (5, 2)), 23, sync=board)
            task_a, task_b = asyncio.ensure_future(a.run()), asyncio.ensure_future(b.run())
            while 5 not in board.waiting or len(r2.executed) < 2:  # r1 waits, r2 is mid-job
                await asyncio.sleep(0.01)
            task_b.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task_b
            assert b.link.ws is None
            with pytest.raises(SyncAbandoned, match="robot r2 stopped: its run was cancelled"):
                await task_a
            for _ in range(100):  # the robot saw its host go: it finishes the step and holds
                if r2.ws is None and r2.mode == pb.ROBOT_HOLDING:
                    break
                await asyncio.sleep(0.01)
            assert r2.ws is None and r2.mode == pb.ROBOT_HOLDING
            assert r2.connections == 1
        finally:
            await r1.stop()
            await r2.stop()

    run(main())


class _StubLink:
    def __init__(self):
        self.sent = []
        self.down = False

    async def send(self, **body):
        if self.down:
            raise OSError("link down")
        self.sent.append(body["command"].argument)


class _StubRunner:
    def __init__(self, name, tokens):
        self.name, self.link, self.sync_tokens = name, _StubLink(), set(tokens)
        self.abandoned = None

    def pending_syncs(self):
        return sorted(self.sync_tokens)

    def abandon(self, token, why):
        self.abandoned = (token, why)


def test_sync_board_releases_a_robot_that_waits_again_after_a_lost_link():
    async def main():
        board = SyncBoard()
        a, b = _StubRunner("a", [3]), _StubRunner("b", [3])
        board.join(a)
        board.join(b)
        a.link.down = True  # a's link drops while it waits: the release cannot reach it
        assert not await board.arrive(3, 2, a)
        assert await board.arrive(3, 2, b)
        assert (a.link.sent, b.link.sent) == ([], [3])
        a.link.down = False  # reconnected, the robot re-runs its WaitSync
        assert not await board.arrive(3, 2, a)
        assert a.link.sent == [3] and a.abandoned is None

    run(main())
