"""platformio.ini is for users online; here we check it parses (offline) and says what it must."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def pio_config() -> dict:
    pio = shutil.which("pio") or str(Path(sys.executable).with_name("pio"))
    if not Path(pio).exists():
        pytest.fail("pio is not installed (make setup installs it from host[dev])")
    proc = subprocess.run(
        [pio, "project", "config", "--json-output"], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    return {section: dict(items) for section, items in json.loads(proc.stdout)}


def test_four_envs_with_their_boards_and_libraries():
    config = pio_config()
    envs = {name.removeprefix("env:") for name in config if name.startswith("env:")}
    assert envs == {"joint_module", "gripper", "master_wifi", "native"}
    joint = config["env:joint_module"]
    assert joint["platform"].startswith("atmelsam")
    assert joint["board"] == "adafruit_feather_m4"
    assert joint["lib_archive"] is False
    deps = " ".join(joint["lib_deps"])
    assert "askuric/Simple FOC@2." in deps and "simplefoc/SimpleFOCDrivers@1." in deps
    gripper = config["env:gripper"]
    assert gripper["platform"].startswith("atmelmegaavr") and gripper["board"] == "ATtiny1624"
    master = config["env:master_wifi"]
    assert master["platform"].startswith("espressif32") and "c3" in master["board"]
    assert any("WebSockets@" in d for d in master["lib_deps"])
    assert any("Nanopb@" in d for d in master["lib_deps"])
    native = config["env:native"]
    assert native["platform"] == "native" and native["test_framework"] == "googletest"


def test_each_firmware_env_selects_its_own_sources():
    config = pio_config()
    for env in ("joint_module", "gripper", "master_wifi"):
        src_filter = " ".join(config[f"env:{env}"]["build_src_filter"])
        assert f"+<{env}/>" in src_filter
        assert (ROOT / "firmware" / env / "core").is_dir()
