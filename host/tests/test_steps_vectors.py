"""The host's side of the shared step/Envelope vectors (protocol/vectors/steps/): protobuf decodes
every binary vector to its JSON form and encodes it back byte for byte, every program vector passes
the validator, and tools/make_vectors.py reproduces every committed file exactly."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from milabot import programs as P
from milabot.proto import milabot_pb2

ROOT = Path(__file__).resolve().parents[2]
STEPS = ROOT / "protocol" / "vectors" / "steps"
INDEX = json.loads((STEPS / "vectors.json").read_text())
VECTORS = INDEX["vectors"]


def message_type(full_name):
    name = full_name.removeprefix("milabot.v1.")
    return getattr(milabot_pb2, name)


@pytest.mark.parametrize("vector", VECTORS, ids=[v["name"] for v in VECTORS])
def test_binary_and_json_agree(vector):
    cls = message_type(vector["type"])
    binary = (STEPS / vector["bin"]).read_bytes()
    text = (STEPS / vector["json"]).read_text()
    from_bin = P.from_binary(binary, cls)
    from_json = P.from_json(text, cls)
    assert from_bin == from_json
    assert P.to_binary(from_json) == binary
    assert P.to_json(from_bin) == text
    assert json.loads(text) == P.to_dict(from_bin)


def test_index_covers_every_envelope_body():
    bodies = set()
    for v in VECTORS:
        if v["type"] == "milabot.v1.Envelope" and v["nanopb"] == "accept":
            env = P.from_binary((STEPS / v["bin"]).read_bytes(), milabot_pb2.Envelope)
            if env.WhichOneof("body"):
                bodies.add(env.WhichOneof("body"))
    assert bodies == {f.name for f in milabot_pb2.Envelope.DESCRIPTOR.oneofs_by_name["body"].fields}
    assert sum(v["type"] == "milabot.v1.StepProgram" and v["nanopb"] == "accept" for v in VECTORS) >= 4


@pytest.mark.parametrize(
    "vector", [v for v in VECTORS if v["type"] == "milabot.v1.StepProgram"], ids=lambda v: v["name"]
)
def test_program_vectors_are_valid(vector):
    program = P.load_program(STEPS / vector["bin"])
    assert P.validate(program) == []


def test_job_vectors_carry_valid_programs():
    env = P.load_message(STEPS / "envelope_job_first.bin", milabot_pb2.Envelope)
    assert env.job.HasField("start") and not env.job.last_chunk
    full = P.load_message(STEPS / "envelope_job_full.bin", milabot_pb2.Envelope)
    assert len(full.job.steps) == P.JOB_MAX_STEPS and full.job.last_chunk
    program = P.load_program(STEPS / "program_64_steps.bin")
    assert list(full.job.steps) == list(program.steps[32:])


def test_reject_vectors_break_a_static_limit_the_validator_knows():
    too_long = P.load_program(STEPS / "reject_program_65_steps.bin")
    assert len(too_long.steps) == 65  # protobuf itself has no limit; the robot's nanopb has
    hello = P.load_message(STEPS / "reject_robot_id_32.bin", milabot_pb2.Envelope).hello
    assert len(hello.robot_id.encode()) > P.ROBOT_ID_MAX_BYTES
    job = P.load_message(STEPS / "reject_job_33_steps.bin", milabot_pb2.Envelope).job
    with pytest.raises(P.MilabotError, match="33 steps"):
        P.join([job])


def test_make_vectors_reproduces_the_committed_files(tmp_path):
    out = tmp_path / "vectors"
    result = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "make_vectors.py"), "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    generated = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    committed = sorted(p.relative_to(ROOT / "protocol" / "vectors") for p in STEPS.rglob("*") if p.is_file())
    committed.append(Path("serial_frames.json"))
    assert sorted(generated) == sorted(committed)
    for rel in generated:
        assert (out / rel).read_bytes() == (ROOT / "protocol" / "vectors" / rel).read_bytes(), rel
    check = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "make_vectors.py"), "--check"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert check.returncode == 0, check.stdout
