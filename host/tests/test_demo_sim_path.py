"""Finding milabot-sim: a relative build directory (`milabot demo --build-dir build`) must work,
since the simulator is started from its own working directory."""

from __future__ import annotations

import os

import pytest

from milabot.commands import demo
from milabot.errors import MilabotError


def test_a_relative_build_dir_gives_an_absolute_executable(tmp_path, monkeypatch):
    exe = tmp_path / "mybuild" / "sim" / demo.SIM_NAME
    exe.parent.mkdir(parents=True)
    exe.write_text("")
    monkeypatch.chdir(tmp_path)
    found = demo.find_sim("mybuild")
    assert found.is_absolute()
    assert found == exe.resolve()
    os.chdir(tmp_path / "mybuild")  # a later change of directory does not lose it
    assert found.is_file()


def test_a_missing_simulator_is_one_clear_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(MilabotError, match="not found: build it first"):
        demo.find_sim("nowhere")


def test_a_relative_work_dir_gives_the_simulator_absolute_paths(tmp_path, monkeypatch):
    # `milabot demo` writes to out/demo by default; milabot-sim runs with that as its cwd, so a
    # relative key or world path would point at out/demo/out/demo/... ("cannot read key file").
    exe = tmp_path / "build" / "sim" / demo.SIM_NAME
    exe.parent.mkdir(parents=True)
    exe.write_text("")
    monkeypatch.chdir(tmp_path)
    robots = demo.SoftwareRobots({"robots": []}, b"\x01" * 32, "out/demo", build_dir="build")
    for flag in ("--world", "--key-file", "--dump"):
        path = robots.args[robots.args.index(flag) + 1]
        assert os.path.isabs(path), (flag, path)
        assert path.startswith(str(tmp_path / "out" / "demo"))
    assert (tmp_path / "out" / "demo" / "robot.key").is_file()
