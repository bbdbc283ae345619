#!/usr/bin/env python3
"""Embedded compile check: build each firmware core with its real CPU's compiler and report size.

Each core (firmware/<module>/core/*.cpp plus the shared protocol in protocol/src) is compiled the
way the chip would run it (-Os, no exceptions, no RTTI, warnings as errors). The check fails when
a core does not compile, when it references the heap or exceptions, or when its flash or RAM is
over its budget. Sizes are summed over the object files before linking (no section garbage
collection), so they are an upper bound of what the core adds to a firmware image.

    python tools/embedded_check.py            # all cores, table on stdout
    python tools/embedded_check.py --json     # the same as JSON
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMON_FLAGS = ["-Os", "-ffunction-sections", "-fdata-sections", "-fno-exceptions", "-fno-rtti",
                "-Wall", "-Wextra", "-Werror", "-DMILABOT_EMBEDDED_CHECK"]
# Symbols that mean the heap or exceptions are used (new/delete, malloc family, throw).
FORBIDDEN = ("malloc", "calloc", "realloc", "free", "_Znwj", "_Znaj", "_Znwm", "_Znam",
             "_ZdlPv", "_ZdaPv", "__cxa_allocate_exception", "__cxa_throw", "_Znwjm", "strdup")


@dataclass
class Target:
    name: str           # core name in the table
    module: str         # firmware/<module>
    cpu: str
    cxx: str
    size_tool: str
    nm_tool: str
    flags: list[str]
    flash_budget: int   # bytes
    ram_budget: int     # bytes
    with_nanopb: bool = False
    extra_c_flags: list[str] = field(default_factory=list)
    # protocol/src/milabot/<dir> folders this core never links (serial: the master's USB framing)
    skip_protocol: tuple[str, ...] = ()


TARGETS = [
    Target("joint_module", "joint_module", "Cortex-M4F (SAMD51J19, 512 KB / 192 KB)",
           "arm-none-eabi-g++", "arm-none-eabi-size", "arm-none-eabi-nm",
           ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-std=gnu++17"],
           flash_budget=96 * 1024, ram_budget=24 * 1024, skip_protocol=("serial",)),
    # avr-gcc 5.4 from Debian knows no ATtiny1624; avrxmega3 is its core family. The core must
    # stay within C++14 and the C headers of avr-libc (no C++ standard library on AVR).
    Target("gripper", "gripper", "AVRxt (ATtiny1624, 16 KB / 2 KB)",
           "avr-g++", "avr-size", "avr-nm",
           ["-mmcu=avrxmega3", "-std=gnu++14", "-DF_CPU=20000000UL"],
           flash_budget=8 * 1024, ram_budget=512, skip_protocol=("serial",)),
    Target("master_wifi", "master_wifi", "RV32IMC (ESP32-C3, 4 MB / 400 KB)",
           "riscv64-unknown-elf-g++", "riscv64-unknown-elf-size", "riscv64-unknown-elf-nm",
           ["-march=rv32imc", "-mabi=ilp32", "-std=gnu++17", "--specs=picolibc.specs"],
           flash_budget=256 * 1024, ram_budget=96 * 1024, with_nanopb=True),
]


@dataclass
class Result:
    target: Target
    ok: bool = True
    flash: int = 0
    ram: int = 0
    objects: int = 0
    problems: list[str] = field(default_factory=list)


def core_sources(target: Target) -> list[Path]:
    core = sorted((ROOT / "firmware" / target.module / "core").glob("*.cpp"))
    protocol = sorted(p for p in (ROOT / "protocol" / "src").rglob("*.cpp")
                      if p.parent.name not in target.skip_protocol)
    return core + protocol


def nanopb_sources(workdir: Path) -> tuple[list[Path], list[str]]:
    """Generate the nanopb code of the schema; nanopb's own headers come from Debian."""
    out = workdir / "nanopb"
    out.mkdir()
    proto_dir = ROOT / "protocol" / "proto"
    subprocess.run(["protoc", f"--plugin=protoc-gen-nanopb={shutil.which('protoc-gen-nanopb')}",
                    f"-I{proto_dir}",
                    f"--nanopb_out=--options-file={proto_dir / 'milabot.options'}:{out}",
                    str(proto_dir / "milabot.proto")], check=True, capture_output=True)
    # Copy only nanopb's headers: the host's /usr/include must not leak into a cross build.
    headers = out / "include"
    headers.mkdir()
    for name in ("pb.h", "pb_common.h", "pb_decode.h", "pb_encode.h"):
        shutil.copy(Path("/usr/include") / name, headers / name)
    return [out / "milabot.pb.c"], [f"-I{out}", f"-I{headers}"]


def compile_target(target: Target, workdir: Path) -> Result:
    result = Result(target)
    if shutil.which(target.cxx) is None:
        result.ok = False
        result.problems.append(f"compiler {target.cxx} not found (run make setup)")
        return result
    sources = core_sources(target)
    include = [f"-I{ROOT / 'protocol' / 'src'}", f"-I{ROOT / 'firmware' / target.module / 'core'}"]
    c_sources: list[Path] = []
    if target.with_nanopb and (ROOT / "protocol" / "proto" / "milabot.proto").exists():
        c_sources, nanopb_include = nanopb_sources(workdir)
        include += nanopb_include
    objects = []
    for index, source in enumerate(sources + c_sources):
        obj = workdir / f"{index:03d}_{source.stem}.o"
        is_c = source.suffix == ".c"
        compiler = target.cxx[:-3] + "gcc" if is_c else target.cxx
        flags = [f for f in target.flags if not (is_c and f.startswith("-std=gnu++"))]
        if is_c:
            flags = flags + ["-std=gnu11", "-Os", "-ffunction-sections", "-fdata-sections"]
        else:
            flags = flags + COMMON_FLAGS
        proc = subprocess.run([compiler, *flags, *include, "-c", str(source), "-o", str(obj)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            result.ok = False
            first = (proc.stderr.strip().splitlines() or ["(no output)"])[:6]
            result.problems.append(f"{source.relative_to(ROOT) if source.is_relative_to(ROOT) else source.name}"
                                   f" does not compile:\n      " + "\n      ".join(first))
            continue
        objects.append(obj)
    result.objects = len(objects)
    if not objects:
        return result
    size = subprocess.run([target.size_tool, "-A", *map(str, objects)], capture_output=True,
                          text=True, check=True).stdout
    result.flash, result.ram = sum_sections(size)
    undefined = subprocess.run([target.nm_tool, "-u", *map(str, objects)], capture_output=True,
                               text=True, check=True).stdout
    used = sorted({line.split()[-1] for line in undefined.splitlines()
                   if line.strip() and line.split()[-1] in FORBIDDEN})
    if used:
        result.ok = False
        result.problems.append("references the heap or exceptions: " + ", ".join(used))
    if result.flash > target.flash_budget:
        result.ok = False
        result.problems.append(f"flash {result.flash} B over budget {target.flash_budget} B")
    if result.ram > target.ram_budget:
        result.ok = False
        result.problems.append(f"RAM {result.ram} B over budget {target.ram_budget} B")
    return result


def sum_sections(size_output: str) -> tuple[int, int]:
    """Flash = code + read-only data + initialised data; RAM = initialised data + zeroed data."""
    flash = ram = 0
    for line in size_output.splitlines():
        parts = line.split()
        if len(parts) < 2 or not parts[1].isdigit():
            continue
        name, length = parts[0], int(parts[1])
        if name.startswith((".text", ".rodata", ".srodata")):
            flash += length
        elif name.startswith((".data", ".sdata")):
            flash += length
            ram += length
        elif name.startswith((".bss", ".sbss")) or name == "COMMON":
            ram += length
    return flash, ram


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--only", choices=[t.name for t in TARGETS], help="check one core")
    args = parser.parse_args()
    results = []
    for target in TARGETS:
        if args.only and target.name != args.only:
            continue
        with tempfile.TemporaryDirectory(prefix=f"milabot-{target.name}-") as tmp:
            results.append(compile_target(target, Path(tmp)))
    if args.json:
        print(json.dumps([{"core": r.target.name, "cpu": r.target.cpu, "ok": r.ok,
                           "flash_bytes": r.flash, "ram_bytes": r.ram,
                           "flash_budget": r.target.flash_budget, "ram_budget": r.target.ram_budget,
                           "objects": r.objects, "problems": r.problems} for r in results], indent=2))
    else:
        print("embedded check: firmware cores built with the real CPUs' compilers")
        print(f"{'core':<14}{'cpu':<42}{'flash':>14}{'RAM':>14}  status")
        for r in results:
            flash = f"{r.flash}/{r.target.flash_budget}"
            ram = f"{r.ram}/{r.target.ram_budget}"
            print(f"{r.target.name:<14}{r.target.cpu:<42}{flash:>14}{ram:>14}  "
                  f"{'ok' if r.ok else 'FAIL'} ({r.objects} objects)")
            for problem in r.problems:
                print(f"    - {problem}")
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
