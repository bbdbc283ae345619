"""programs.validate: every rule of docs/steps.md is caught with a message that names it, and the
builder, chunking and file helpers keep programs intact."""

import pytest

from milabot import programs as P
from milabot.errors import MilabotError
from milabot.proto import milabot_pb2 as m
from milabot.proto import plan_pb2

A, B = P.FOOT_A, P.FOOT_B


def walk():
    b = P.ProgramBuilder("r1", P.pose((0, 0, 0), (2, 0, 0)))
    b.release(B)
    b.move(m.MOVE_STEP_FULL, (4, 0, 0))
    b.grip(B)
    return b


def one_problem(program, text):
    problems = P.validate(program)
    assert any(text in p for p in problems), problems
    return problems


def test_builder_programs_are_valid_and_carry_expected_poses():
    program = walk().build()
    assert P.validate(program) == []
    assert [s.id for s in program.steps] == [1, 2, 3]
    assert program.steps[1].move.swing_foot == B
    assert program.steps[1].move.heading == m.HEADING_PLUS_X
    assert program.steps[2].expected.foot_b.x == 4


def test_stance_limits_follow_the_robot_model():
    limits = P.default_limits()
    assert limits.allows(2, 0) and limits.allows(4, 0) and not limits.allows(5, 0)
    assert limits.allows(3, 1) and not limits.allows(4, 1) and limits.allows(3, -2)
    assert not limits.allows(1, 0) and not limits.allows(2, 3)
    model = {
        "pitch_mm": 65.0,
        "joints": [{"name": "pitch_mid", "max_rad": 2.2}],
        "geometry": {
            "link_a_mm": 200.0,
            "link_b_mm": 200.0,
            "reach_margin_mm": 10.0,
            "foot_footprint_voxels": [2, 2],
            "max_climb_voxels": 1,
        },
    }
    longer = P.StanceLimits.from_robot_model(model)
    assert longer.allows(6, 0) and longer.max_climb == 1 and not longer.allows(2, 2)
    del model["geometry"]["link_a_mm"]
    with pytest.raises(MilabotError, match="link_a_mm"):
        P.StanceLimits.from_robot_model(model)


def test_header_rules():
    program = walk().build()
    program.version = 2
    program.robot_id = "x" * 32
    problems = P.validate(program)
    assert any("version 2" in p for p in problems)
    assert any("longer than 31 bytes" in p for p in problems)
    program.robot_id = ""
    one_problem(program, "no robot_id")
    program.ClearField("start")
    one_problem(program, "no start pose")


def test_start_pose_rules():
    bad_axis = m.StepProgram(version=1, robot_id="r", start=P.pose((0, 0, 0), (2, 1, 0)))
    one_problem(bad_axis, "do not lie on one lattice axis")
    too_far = m.StepProgram(version=1, robot_id="r", start=P.pose((0, 0, 0), (6, 0, 0)))
    one_problem(too_far, "outside the robot's reach")
    heading = m.StepProgram(version=1, robot_id="r", start=P.pose((0, 0, 0), (2, 0, 0)))
    heading.start.heading = m.HEADING_MINUS_Y
    one_problem(heading, "start heading HEADING_MINUS_Y")
    no_anchor = m.StepProgram(version=1, robot_id="r", start=P.pose((0, 0, 0), (2, 0, 0)))
    no_anchor.start.anchored = m.FOOT_UNSPECIFIED
    one_problem(no_anchor, "no anchored foot")


def test_ids_must_increase_and_start_at_one():
    program = walk().build()
    program.steps[2].id = 2
    one_problem(program, "id 2 does not increase (previous id 2)")
    program.steps[0].id = 0
    one_problem(program, "id 0 is reserved")


def test_step_without_action():
    program = walk().build()
    program.steps.add(id=10)
    one_problem(program, "step has no action")


def test_foot_rule():
    b = walk()
    b.release(A)
    b.release(B)  # both feet open
    problems = one_problem(b.build(), "foot rule: releasing foot B while foot A is not gripped")
    assert any("ends with foot A released" in p for p in problems)
    b = P.ProgramBuilder("r1", P.pose((0, 0, 0), (2, 0, 0)))
    b.move(m.MOVE_STEP_FULL, (4, 0, 0))  # without a release
    one_problem(b.build(), "move swings foot B but it is gripped")
    b = walk()
    b.grip(B)
    one_problem(b.build(), "foot B is already gripped")
    b = walk()
    b.stomp(A)
    one_problem(b.build(), "stomp with foot A, which is gripped")
    b = walk()
    b.release(B)
    b.home()
    one_problem(b.build(), "home needs both feet gripped; foot B is released")


def test_move_geometry_per_kind():
    def moved(kind, target, start=((0, 0, 0), (2, 0, 0))):
        b = P.ProgramBuilder("r1", P.pose(*start))
        b.release(B)
        b.move(kind, target)
        b.grip(B)
        return P.validate(b.build())

    assert moved(m.MOVE_STEP_FULL, (4, 0, 0)) == []
    assert moved(m.MOVE_STEP_HALF, (3, 0, 0)) == []
    assert moved(m.MOVE_STEP_FULL, (2, 0, 0), start=((0, 0, 0), (4, 0, 0))) == []  # contract
    assert any("must move 2" in p for p in moved(m.MOVE_STEP_FULL, (3, 0, 0)))
    assert any("must move 1" in p for p in moved(m.MOVE_STEP_HALF, (4, 0, 0)))
    assert any("use a climb" in p for p in moved(m.MOVE_STEP_FULL, (4, 0, 1)))
    assert any("not on a lattice axis" in p for p in moved(m.MOVE_STEP_FULL, (3, 1, 0)))
    assert any(
        "outside the robot's reach" in p for p in moved(m.MOVE_STEP_FULL, (6, 0, 0), ((0, 0, 0), (4, 0, 0)))
    )
    assert moved(m.MOVE_TURN_LEFT, (0, 2, 0)) == []
    assert moved(m.MOVE_TURN_RIGHT, (0, -2, 0)) == []
    assert any("pivot" in p for p in moved(m.MOVE_TURN_LEFT, (0, -2, 0)))
    assert any("pivot" in p for p in moved(m.MOVE_TURN_LEFT, (0, 3, 0)))
    assert any("use a turn" in p for p in moved(m.MOVE_STEP_FULL, (0, 2, 0)))
    assert moved(m.MOVE_CLIMB_UP, (3, 0, 1)) == []
    assert moved(m.MOVE_CLIMB_UP, (2, 0, 2)) == []
    assert any("must go up" in p for p in moved(m.MOVE_CLIMB_UP, (3, 0, -1)))
    assert any("must go down" in p for p in moved(m.MOVE_CLIMB_DOWN, (3, 0, 1)))
    assert any("outside the robot's reach" in p for p in moved(m.MOVE_CLIMB_UP, (2, 0, 3)))
    assert moved(m.MOVE_TURN_CLIMB_UP, (0, 3, 1)) == []
    assert moved(m.MOVE_TURN_CLIMB_DOWN, (0, -2, -1)) == []
    assert any("quarter turn" in p for p in moved(m.MOVE_TURN_CLIMB_UP, (3, 0, 1)))


def test_move_fields():
    program = walk().build()
    program.steps[1].move.heading = m.HEADING_PLUS_Y
    one_problem(program, "move heading HEADING_PLUS_Y does not match the target")
    program = walk().build()
    program.steps[1].move.kind = m.MOVE_UNSPECIFIED
    one_problem(program, "is not a known MoveKind")
    program = walk().build()
    program.steps[1].move.swing_foot = m.FOOT_UNSPECIFIED
    one_problem(program, "swing_foot 0 is not FOOT_A or FOOT_B")
    program = walk().build()
    program.steps[1].move.ClearField("target")
    one_problem(program, "move has no target")


def test_expected_pose_is_checked():
    program = walk().build()
    program.steps[1].expected.foot_b.x = 5
    one_problem(program, "expected pose differs: foot_b [5, 0, 0] (replay: [4, 0, 0])")
    program = walk().build()
    program.steps[0].expected.anchored = B
    one_problem(program, "anchored foot B (replay: foot A)")


def trip():
    b = P.ProgramBuilder("r1", P.pose((0, 0, 0), (2, 0, 0), anchored=B))
    b.release(A)
    b.pick(1, 7, (0, -2, 0))
    b.pick(3, 8, (0, -2, 0))
    b.place(1, 7, (3, 3, 0))
    b.stomp(A)
    b.place(3, 8, (5, 3, 0), rotation=1)
    b.grip(A)
    return b


def test_carrier_rules():
    assert P.validate(trip().build()) == []
    b = trip()
    b.release(A)
    b.pick(4, 9, (0, -2, 0))
    b.grip(A)
    one_problem(b.build(), "carrier 4 does not exist")
    b = trip()
    b.release(A)
    b.place(2, 9, (0, 0, 0))
    b.grip(A)
    one_problem(b.build(), "carrier 2 holds no block to place")
    b = P.ProgramBuilder("r1", P.pose((0, 0, 0), (2, 0, 0), anchored=B))
    b.release(A)
    b.pick(1, 7, (0, -2, 0))
    b.pick(1, 8, (0, -2, 0))
    b.place(1, 9, (0, 0, 0), rotation=4)
    b.grip(A)
    problems = one_problem(b.build(), "carrier 1 already holds block 7")
    assert any("holds block 7, not block 9" in p for p in problems)
    assert any("rotation 4" in p for p in problems)
    b = trip()
    b.release(A)
    b.pick(2, 7, (0, -2, 0))
    b.grip(A)
    problems = one_problem(b.build(), "block 7 is picked a second time")
    assert any("ends with carrier 2 still holding block 7" in p for p in problems)
    b = P.ProgramBuilder("r1", P.pose((0, 0, 0), (2, 0, 0)))
    b.pick(1, 7, (0, 0, 0))
    problems = one_problem(b.build(), "pick needs foot A released (the carriers ride on leg A)")
    program = trip().build()
    program.steps[1].pick.ClearField("feed")
    program.steps[1].pick.block_id = 0
    problems = one_problem(program, "pick has no feed cell")
    assert any("pick has no block_id" in p for p in problems)


def test_sync_rules():
    b = walk()
    b.wait_sync(3, 2)
    b.wait_sync(3, 2)
    b.wait_sync(0, 1)
    problems = one_problem(b.build(), "token 3 is waited for twice")
    assert any("token 0 is reserved" in p for p in problems)
    assert any("1 parties" in p for p in problems)


def test_check_raises_the_first_problem():
    program = walk().build()
    program.steps[2].id = 1
    with pytest.raises(MilabotError, match="step program r1: step 1 .* does not increase"):
        P.check(program)
    P.check(walk().build())


def test_chunk_and_join():
    b = walk()
    for i in range(40):
        b.wait_sync(i + 1, 2)
    program = b.build()
    jobs = P.chunk(program, job_id=5)
    assert [len(j.steps) for j in jobs] == [32, 11]
    assert jobs[0].HasField("start") and not jobs[1].HasField("start")
    assert [j.last_chunk for j in jobs] == [False, True]
    joined = P.join(jobs, robot_id="r1")
    assert list(joined.steps) == list(program.steps) and joined.start == program.start
    assert [len(j.steps) for j in P.chunk(program, 5, max_steps=10)] == [10, 10, 10, 10, 3]
    empty = P.chunk(m.StepProgram(version=1), job_id=1)
    assert len(empty) == 1 and empty[0].last_chunk and not empty[0].steps
    with pytest.raises(MilabotError, match="job id 0"):
        P.chunk(program, 0)
    with pytest.raises(MilabotError, match="chunk size 33"):
        P.chunk(program, 1, max_steps=33)
    jobs[1].job_id = 6
    with pytest.raises(MilabotError, match="belongs to job 6"):
        P.join(jobs)
    jobs[1].job_id = 5
    jobs[0].last_chunk = True
    with pytest.raises(MilabotError, match="last_chunk=True"):
        P.join(jobs)
    with pytest.raises(MilabotError, match="no job chunks"):
        P.join([])


def test_files_binary_and_json(tmp_path):
    program = trip().build()
    P.save_message(program, tmp_path / "p.bin")
    P.save_message(program, tmp_path / "p.json")
    assert P.load_program(tmp_path / "p.bin") == program
    assert P.load_program(tmp_path / "p.json") == program
    P.convert(tmp_path / "p.json", tmp_path / "q.pb", m.StepProgram)
    assert (tmp_path / "q.pb").read_bytes() == P.to_binary(program)
    (tmp_path / "bad.bin").write_bytes(b"\x22\xff\x01")
    with pytest.raises(MilabotError, match="not a valid binary StepProgram"):
        P.load_program(tmp_path / "bad.bin")
    with pytest.raises(MilabotError, match="cannot read"):
        P.load_program(tmp_path / "missing.bin")
    (tmp_path / "bad.json").write_text('{"steps": [{"id": "x"}]}')
    with pytest.raises(MilabotError, match="not a valid StepProgram file"):
        P.load_program(tmp_path / "bad.json")
    with pytest.raises(MilabotError, match="not a valid Envelope in JSON"):
        P.from_json("{", m.Envelope)
    old = m.StepProgram(version=9)
    P.save_message(old, tmp_path / "old.json")
    with pytest.raises(MilabotError, match="version 9 is not supported"):
        P.load_program(tmp_path / "old.json")


def test_plan_files(tmp_path):
    plan = plan_pb2.Plan(carry=2)
    plan.robots.add(id="r1", feed="f1").start.CopyFrom(P.pose((0, 0, 0), (2, 0, 0)))
    plan.programs.add().CopyFrom(trip().build())
    plan.feeds.add(id="f1", robots=["r1"]).cell.x = -2
    plan.metrics.states_expanded = 2**40
    P.save_plan(plan, tmp_path / "plan.json")
    assert '"statesExpanded":"1099511627776"' in (tmp_path / "plan.json").read_text()
    loaded = P.load_plan(tmp_path / "plan.json")
    assert loaded.version == P.FILE_VERSION and loaded == plan
    plan.programs[0].robot_id = "r2"
    P.save_plan(plan, tmp_path / "swapped.json")
    with pytest.raises(MilabotError, match="in the place of robot 'r1'"):
        P.load_plan(tmp_path / "swapped.json")
    plan.programs.add()
    P.save_plan(plan, tmp_path / "count.json")
    with pytest.raises(MilabotError, match="1 robots but 2 step programs"):
        P.load_plan(tmp_path / "count.json")
    plan.version = 3
    P.save_plan(plan, tmp_path / "v3.json")
    with pytest.raises(MilabotError, match="plan file version 3"):
        P.load_plan(tmp_path / "v3.json")
