#!/usr/bin/env python3
"""Bus master figures: full-robot refresh rate over the simulated 400 kHz bus, host CPU per cycle,
HMAC cost (bench/master_cycle.cpp, built here with g++ -O2, no sanitizers), and the core's
RISC-V flash/RAM (tools/embedded_check.py --only master_wifi).

    .venv/bin/python bench/bench_master.py [--json]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def build(workdir: Path) -> Path:
    proto = ROOT / "protocol" / "proto"
    gen = workdir / "nanopb"
    gen.mkdir()
    subprocess.run(
        [
            "protoc",
            f"--plugin=protoc-gen-nanopb={shutil.which('protoc-gen-nanopb')}",
            f"-I{proto}",
            f"--nanopb_out=--options-file={proto / 'milabot.options'}:{gen}",
            str(proto / "milabot.proto"),
        ],
        check=True,
        capture_output=True,
    )
    sources = [
        ROOT / "bench" / "master_cycle.cpp",
        ROOT / "tests" / "test_master" / "fake_modules.cpp",
    ]
    sources += sorted((ROOT / "firmware" / "master_wifi" / "core").glob("*.cpp"))
    sources += sorted((ROOT / "protocol" / "src").rglob("*.cpp"))
    sources += [
        ROOT / "hil_mocks" / "src" / n for n in ("i2c_bus.cpp", "sim_clock.cpp")
    ]
    subprocess.run(
        ["gcc", "-O2", "-c", str(gen / "milabot.pb.c"), "-o", str(workdir / "pb.o")],
        check=True,
    )
    exe = workdir / "master_cycle"
    cmd = [
        "g++",
        "-std=c++17",
        "-O2",
        "-DMILABOT_HAVE_MBEDTLS=1",
        f"-I{gen}",
        f"-I{ROOT / 'protocol' / 'src'}",
        f"-I{ROOT / 'firmware' / 'master_wifi' / 'core'}",
        f"-I{ROOT / 'hil_mocks' / 'src'}",
        *map(str, sources),
        str(workdir / "pb.o"),
        "-lprotobuf-nanopb",
        "-lmbedcrypto",
        "-o",
        str(exe),
    ]
    subprocess.run(cmd, check=True)
    return exe


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    figures = {}
    with tempfile.TemporaryDirectory(prefix="milabot-master-bench-") as tmp:
        out = subprocess.run(
            [str(build(Path(tmp)))], check=True, capture_output=True, text=True
        ).stdout
    for line in out.splitlines():
        m = re.match(r"\[figure\] (\S+) ([\d.]+) (.*)", line)
        if m:
            figures[m.group(1)] = {"value": float(m.group(2)), "unit": m.group(3)}
    check = subprocess.run(
        [
            sys.executable,
            str(ROOT / "tools" / "embedded_check.py"),
            "--only",
            "master_wifi",
            "--json",
        ],
        check=False,
        capture_output=True,
        text=True,
    )
    if check.returncode == 0:
        core = json.loads(check.stdout)[0]
        figures["riscv_flash"] = {
            "value": core["flash_bytes"],
            "unit": f"bytes of {core['flash_budget']}",
        }
        figures["riscv_static_ram"] = {
            "value": core["ram_bytes"],
            "unit": "bytes (objects live in the board)",
        }
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for name, f in figures.items():
            print(f"{name:<34}{f['value']:>12g}  {f['unit']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
