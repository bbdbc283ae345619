#!/usr/bin/env python3
"""Joint module figures: control-tick cost, Cortex-M4 flash/RAM, settling times of the tests.

1. Instructions per control tick: bench/joint_tick.cpp (the real core on the hil_mocks plant,
   closed loop, moving) is built without sanitizers and run under valgrind --tool=callgrind;
   the inclusive cost of JointController::tick() minus the simulated hardware it calls (AS5047
   models, plant) is divided by the number of ticks; JointSlave::poll() the same way. The counts
   are x86-64 instructions: a proxy for the Cortex-M4F (both have a hardware float unit).
2. Flash and RAM of the core for the Cortex-M4F: tools/embedded_check.py --only joint_module.
3. Settling times and other [figure] lines printed by the native tests (tests/test_joint).

    .venv/bin/python bench/bench_joint.py [--ticks 5000] [--test-binary PATH] [--json]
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
MOCKS = ["as5047_model.cpp", "motor_plant.cpp", "sim_clock.cpp", "ram_storage.cpp"]
SIMULATED = ("milabot::hil::",)  # callees that are simulated hardware, not the core


def build_tick_bench(workdir: Path) -> Path:
    sources = [ROOT / "bench" / "joint_tick.cpp"]
    sources += sorted((ROOT / "firmware" / "joint_module" / "core").glob("*.cpp"))
    sources += sorted((ROOT / "protocol" / "src").rglob("*.cpp"))
    sources += [ROOT / "hil_mocks" / "src" / name for name in MOCKS]
    exe = workdir / "joint_tick"
    cmd = [
        "g++",
        "-std=c++17",
        "-O2",
        "-g",
        "-fno-inline-functions-called-once",
        f"-I{ROOT / 'protocol' / 'src'}",
        f"-I{ROOT / 'firmware' / 'joint_module' / 'core'}",
        f"-I{ROOT / 'hil_mocks' / 'src'}",
        *map(str, sources),
        "-o",
        str(exe),
    ]
    subprocess.run(cmd, check=True)
    return exe


def inclusive_costs(out_file: Path) -> dict[str, int]:
    text = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    costs: dict[str, int] = {}
    # Lines look like "3,247,222 (100.0%)  path/file.cpp:ns::Class::fn(args) [binary]".
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(.+?)\s+\[[^\]]*\]\s*$", line)
        if not m:
            continue
        function = m.group(2).partition(":")[2]
        costs[function] = costs.get(function, 0) + int(m.group(1).replace(",", ""))
    return costs


def cost_of(costs: dict[str, int], name: str) -> int:
    return max(
        (v for k, v in costs.items() if k.split("(")[0].endswith(name)), default=0
    )


def tick_cost(ticks: int) -> dict:
    if shutil.which("valgrind") is None:
        return {"error": "valgrind not installed"}
    with tempfile.TemporaryDirectory(prefix="milabot-bench-joint-") as tmp:
        work = Path(tmp)
        exe = build_tick_bench(work)
        results = {}
        for fn in (
            "milabot::joint::JointController::tick()",
            "milabot::joint::JointSlave::poll(unsigned int)",
        ):
            out = work / f"callgrind.{len(results)}"
            subprocess.run(
                [
                    "valgrind",
                    "--tool=callgrind",
                    f"--callgrind-out-file={out}",
                    f"--toggle-collect={fn}",
                    str(exe),
                    str(ticks),
                ],
                check=True,
                capture_output=True,
            )
            costs = inclusive_costs(out)
            short = fn.split("::")[-1].split("(")[0]
            total = cost_of(costs, f"::{short}")
            # Simulated hardware the core calls (encoder reads, the plant's driver methods):
            # only the outermost model entry points, so nothing is subtracted twice.
            simulated = sum(
                v
                for k, v in costs.items()
                if k.startswith(SIMULATED)
                and k.split("(")[0].endswith(
                    (
                        "read_angle",
                        "read_diagnostics",
                        "set_velocity",
                        "current_a",
                        "status",
                        "raw_status",
                        "supply_voltage",
                    )
                )
            )
            results[short] = {
                "instructions_total": total,
                "simulated_hw": simulated,
                "per_call": round((total - simulated) / ticks, 1),
            }
        return {"ticks": ticks, **results}


def embedded_size() -> dict:
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "tools" / "embedded_check.py"),
            "--only",
            "joint_module",
            "--json",
        ],
        check=False,
        capture_output=True,
        text=True,
    )
    try:
        return json.loads(proc.stdout)[0]
    except (json.JSONDecodeError, IndexError):
        return {"error": proc.stderr.strip()[-400:] or "embedded check failed"}


def test_figures(binary: Path | None) -> list[str]:
    candidates = (
        [binary]
        if binary
        else [
            ROOT / "build" / "tests" / "test_joint" / "test_joint",
            ROOT / "build-joint" / "tests" / "test_joint" / "test_joint",
        ]
    )
    for path in candidates:
        if path and path.exists():
            out = subprocess.run(
                [str(path)], check=False, capture_output=True, text=True
            ).stdout
            return [
                line.split("] ", 1)[1]
                for line in out.splitlines()
                if line.startswith("[figure]")
            ]
    return ["test binary not built (cmake --build <dir> --target test_joint)"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=5000)
    parser.add_argument("--test-binary", type=Path)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    report = {
        "control_tick": tick_cost(args.ticks),
        "cortex_m4": embedded_size(),
        "tests": test_figures(args.test_binary),
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    tick = report["control_tick"]
    print("joint module figures")
    if "error" in tick:
        print(f"  control tick: {tick['error']}")
    else:
        print(
            f"  control tick (x86-64 instructions, callgrind, {tick['ticks']} ticks):"
        )
        print(
            f"    JointController::tick  {tick['tick']['per_call']:>9} per tick "
            f"(simulated hardware excluded)"
        )
        print(f"    JointSlave::poll       {tick['poll']['per_call']:>9} per tick")
    m4 = report["cortex_m4"]
    if "error" in m4:
        print(f"  Cortex-M4F: {m4['error']}")
    else:
        print(
            f"  Cortex-M4F core: flash {m4['flash_bytes']} B / {m4['flash_budget']} B, "
            f"RAM {m4['ram_bytes']} B / {m4['ram_budget']} B (static; objects live in the "
            f"board's globals)"
        )
    print("  tests:")
    for line in report["tests"]:
        print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
