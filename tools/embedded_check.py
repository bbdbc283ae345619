#!/usr/bin/env python3
"""Embedded compile check: build each firmware core with its real CPU's compiler and report size.

Each core (firmware/<module>/core/*.cpp plus the shared protocol in protocol/src) is compiled the
way the chip would run it (-Os, no exceptions, no RTTI, warnings as errors, -Wconversion), then
measured twice:

  objects  the section sizes of the object files summed before linking: an upper bound that
           counts code nobody calls. The heap/exception check runs on these objects.
  image    the objects linked with -Wl,--gc-sections into a link-check image,
           tools/embedded/<module>_image.cpp: a plain C++ program that wires the core exactly as
           its board layer does (static instances, stub HAL classes on volatile registers, a
           main() calling the board's setup()/loop() and I2C callbacks). Flash = .text + .rodata
           + .data (+ constructor tables, exception index), RAM = .data + .bss: static RAM only,
           the stack is not included. No start files, vector table, Arduino core or libraries:
           only the core, what it pulls from libc/libgcc and the small stubs.

The check fails when a core does not compile, references the heap or exceptions, when its image
does not link, or when the image is over the core's flash or RAM budget. See docs/embedded-check.md.

    python tools/embedded_check.py            # all cores, table on stdout
    python tools/embedded_check.py --json     # the same as JSON
    python tools/embedded_check.py --only gripper
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMON_FLAGS = ["-Os", "-ffunction-sections", "-fdata-sections", "-fno-exceptions", "-fno-rtti",
                "-Wall", "-Wextra", "-Werror", "-DMILABOT_EMBEDDED_CHECK"]
# The native build has -Wconversion too. A core that breaks under it would get
# wconversion=False in its Target, with a comment naming the lines; none does today.
WCONVERSION = "-Wconversion"
# The images only: function-local statics (the board layers' `static Session wifi(...)`) without
# the __cxa_guard_* calls, as Arduino cores build them (their platform files pass this flag).
IMAGE_FLAGS = ["-fno-threadsafe-statics"]
LINK_FLAGS = ["-nostartfiles", "-Wl,-e,main", "-Wl,--gc-sections"]
# Symbols that mean the heap or exceptions are used (new/delete, malloc family, throw).
FORBIDDEN = ("malloc", "calloc", "realloc", "free", "_Znwj", "_Znaj", "_Znwm", "_Znam",
             "_ZdlPv", "_ZdaPv", "__cxa_allocate_exception", "__cxa_throw", "_Znwjm", "strdup")

# Sections of a linked image by where they live (matched on the name up to a second dot).
FLASH_SECTIONS = (".text", ".rodata", ".srodata", ".init_array", ".fini_array", ".preinit_array",
                  ".ctors", ".dtors", ".ARM.exidx", ".ARM.extab", ".eh_frame", ".progmem")
DATA_SECTIONS = (".data", ".sdata", ".tdata")          # flash (initial values) and RAM
BSS_SECTIONS = (".bss", ".sbss", ".tbss", ".noinit", ".persistent")   # RAM
# Not part of the firmware's memory (debug info, notes, reserved stack/heap regions).
IGNORED_SECTIONS = (".comment", ".debug", ".stab", ".note", ".ARM.attributes",
                    ".riscv.attributes", ".stack", ".heap", ".line", ".gnu", ".mmcu")


@dataclass
class Target:
    name: str           # core name in the table
    module: str         # firmware/<module>
    cpu: str
    cxx: str
    size_tool: str
    nm_tool: str
    flags: list[str]
    flash_budget: int   # bytes, checked against the linked image
    ram_budget: int     # bytes, static RAM of the linked image
    with_nanopb: bool = False
    # protocol/src/milabot/<dir> folders this core never links (serial: the master's USB framing)
    skip_protocol: tuple[str, ...] = ()
    wconversion: bool = True
    # Linking: the driver (None: cxx) and its flags besides `flags` and LINK_FLAGS.
    linker: str | None = None
    link_flags: list[str] = field(default_factory=list)
    # tools/embedded/<file> translation units linked into the image besides <module>_image.cpp.
    image_extra: tuple[str, ...] = ()
    # What the image leaves out, printed under the table.
    image_note: str = ""


TARGETS = [
    Target("joint_module", "joint_module", "Cortex-M4F (SAMD51J19, 512 KB / 192 KB)",
           "arm-none-eabi-g++", "arm-none-eabi-size", "arm-none-eabi-nm",
           ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-std=gnu++17"],
           flash_budget=96 * 1024, ram_budget=24 * 1024, skip_protocol=("serial",),
           link_flags=["--specs=nano.specs", "--specs=nosys.specs"]),
    # avr-gcc 5.4 from Debian knows no ATtiny1624; avrxmega3 is its core family. The core must
    # stay within C++14 and the C headers of avr-libc (no C++ standard library on AVR).
    Target("gripper", "gripper", "AVRxt (ATtiny1624, 16 KB / 2 KB)",
           "avr-g++", "avr-size", "avr-nm",
           # LTO as PlatformIO's atmelmegaavr builder compiles and links megaTinyCore sketches
           # (-flto, -fuse-linker-plugin); fat objects keep the heap-symbol check on the objects
           # working. LTO merges the image into one unit, so the stand-in board's flash cannot be
           # told apart and is charged to the core (stubs = 0): the budget is conservative.
           ["-mmcu=avrxmega3", "-std=gnu++14", "-DF_CPU=20000000UL", "-flto", "-ffat-lto-objects"],
           flash_budget=8 * 1024, ram_budget=512, skip_protocol=("serial",),
           link_flags=["-flto", "-Os", "-fuse-linker-plugin"]),
    # No libstdc++ for riscv64-unknown-elf here: link with the C driver and picolibc.
    Target("master_wifi", "master_wifi", "RV32IMC (ESP32-C3, 4 MB / 400 KB)",
           "riscv64-unknown-elf-g++", "riscv64-unknown-elf-size", "riscv64-unknown-elf-nm",
           ["-march=rv32imc", "-mabi=ilp32", "-std=gnu++17", "--specs=picolibc.specs"],
           flash_budget=256 * 1024, ram_budget=96 * 1024, with_nanopb=True,
           linker="riscv64-unknown-elf-gcc", image_extra=("nanopb_stub.c",),
           # picolibc.ld's default regions are 64 KB flash / 32 KB RAM: the ESP32-C3's instead.
           link_flags=["-Wl,--defsym=__flash_size=0x400000", "-Wl,--defsym=__ram_size=0x64000"],
           image_note="image excludes the nanopb runtime (pb_encode/pb_decode/pb_common: no "
                      "source here, Debian ships headers and an x86-64 .a; stubbed by "
                      "tools/embedded/nanopb_stub.c) and mbedTLS (HMAC stubbed); the generated "
                      "message descriptors are included"),
]


@dataclass
class Result:
    target: Target
    ok: bool = True
    objects: int = 0
    objects_flash: int = 0      # upper bound: every object section, before linking
    objects_ram: int = 0
    linked: bool = False
    flash: int = 0              # linked image, everything in it
    ram: int = 0                # linked image static RAM (the core's instances live in the image)
    stub_flash: int = 0         # flash of the image's own translation units (board stand-in)
    sections: dict[str, int] = field(default_factory=dict)  # linked image, counted ones
    problems: list[str] = field(default_factory=list)

    @property
    def core_flash(self) -> int:
        """The image's flash without its stand-in board layer: the core, the protocol and what
        they pull from libc/libgcc. The flash budget applies to this."""
        return self.flash - self.stub_flash


def _rel(path: Path, root: Path) -> str:
    return str(path.relative_to(root)) if path.is_relative_to(root) else path.name


def _first_lines(text: str, n: int = 8) -> str:
    lines = text.strip().splitlines() or ["(no output)"]
    return "\n      ".join(lines[:n])


def core_sources(target: Target, root: Path = ROOT) -> list[Path]:
    core = sorted((root / "firmware" / target.module / "core").glob("*.cpp"))
    protocol = sorted(p for p in (root / "protocol" / "src").rglob("*.cpp")
                      if p.parent.name not in target.skip_protocol)
    return core + protocol


def image_sources(target: Target, root: Path = ROOT) -> list[Path]:
    embedded = root / "tools" / "embedded"
    return [embedded / f"{target.module}_image.cpp", *(embedded / n for n in target.image_extra)]


def nanopb_sources(workdir: Path, root: Path = ROOT) -> tuple[list[Path], list[str]]:
    """Generate the nanopb code of the schema; nanopb's own headers come from Debian."""
    out = workdir / "nanopb"
    out.mkdir()
    proto_dir = root / "protocol" / "proto"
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


def compile_flags(target: Target, is_c: bool, image: bool = False) -> list[str]:
    """The flags of one translation unit: the CPU's, then the common (C++) or C ones."""
    flags = [f for f in target.flags if not (is_c and f.startswith("-std=gnu++"))]
    if is_c:
        return flags + ["-std=gnu11", "-Os", "-ffunction-sections", "-fdata-sections"]
    flags = flags + COMMON_FLAGS + ([WCONVERSION] if target.wconversion else [])
    return flags + (IMAGE_FLAGS if image else [])


def compile_sources(target: Target, sources: list[Path], include: list[str], workdir: Path,
                    root: Path = ROOT, image: bool = False, tag: str = "") -> tuple[list[Path], list[str]]:
    """Compiles each source to an object in workdir; returns the objects and the problems."""
    objects, problems = [], []
    for index, source in enumerate(sources):
        obj = workdir / f"{tag}{index:03d}_{source.stem}.o"
        is_c = source.suffix == ".c"
        compiler = target.cxx[:-3] + "gcc" if is_c else target.cxx
        proc = subprocess.run([compiler, *compile_flags(target, is_c, image), *include, "-c",
                               str(source), "-o", str(obj)], capture_output=True, text=True)
        if proc.returncode != 0:
            problems.append(f"{_rel(source, root)} does not compile:\n      "
                            f"{_first_lines(proc.stderr, 6)}")
            continue
        objects.append(obj)
    return objects, problems


def forbidden_symbols(target: Target, objects: list[Path]) -> list[str]:
    """Heap and exception symbols the objects reference (undefined symbols)."""
    undefined = subprocess.run([target.nm_tool, "-u", *map(str, objects)], capture_output=True,
                               text=True, check=True).stdout
    return sorted({line.split()[-1] for line in undefined.splitlines()
                   if line.strip() and line.split()[-1] in FORBIDDEN})


def sum_sections(size_output: str) -> tuple[int, int]:
    """Objects: flash = code + read-only data + initialised data; RAM = initialised + zeroed."""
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


def object_sizes(target: Target, objects: list[Path]) -> tuple[int, int]:
    size = subprocess.run([target.size_tool, "-A", *map(str, objects)], capture_output=True,
                          text=True, check=True).stdout
    return sum_sections(size)


def _section_kind(name: str) -> str | None:
    """'flash', 'data', 'bss' or None (not firmware memory) for a linked image's section."""
    def matches(prefixes: tuple[str, ...]) -> bool:
        return any(name == p or name.startswith(p + ".") for p in prefixes)
    if name.startswith(IGNORED_SECTIONS):
        return None
    if matches(FLASH_SECTIONS):
        return "flash"
    if matches(DATA_SECTIONS):
        return "data"
    if matches(BSS_SECTIONS):
        return "bss"
    return "unknown"


def image_sizes(target: Target, elf: Path) -> tuple[int, int, dict[str, int], list[str]]:
    """Flash, static RAM, the counted sections and the unknown non-empty ones of a linked image."""
    out = subprocess.run([target.size_tool, "-A", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    flash = ram = 0
    sections: dict[str, int] = {}
    unknown = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) < 3 or not parts[0].startswith(".") or not parts[1].isdigit():
            continue
        name, length = parts[0], int(parts[1])
        kind = _section_kind(name)
        if kind is None or length == 0:
            continue
        if kind == "unknown":
            unknown.append(f"{name} ({length} B)")
            continue
        sections[name] = sections.get(name, 0) + length
        if kind in ("flash", "data"):
            flash += length
        if kind in ("data", "bss"):
            ram += length
    return flash, ram, sections, unknown


_MAP_OUTPUT = re.compile(r"^(\.\S+)(?:\s+0x[0-9a-fA-F]+\s+0x[0-9a-fA-F]+.*)?$")
_MAP_INPUT = re.compile(r"^ (\S+)(?:\s+0x[0-9a-fA-F]+\s+0x([0-9a-fA-F]+)\s+(\S.*))?$")
_MAP_CONTINUED = re.compile(r"^\s{10,}0x[0-9a-fA-F]+\s+0x([0-9a-fA-F]+)\s+(\S.*)$")


def map_contributions(map_text: str) -> dict[str, tuple[int, int]]:
    """(flash, RAM) bytes each input file puts in a linked image, from its GNU ld map.

    Keys are file names as the map writes them without their folder ("001_gripper.o",
    "libgcc.a(_mulsi3.o)"); alignment fill is not attributed.
    """
    start = map_text.find("Linker script and memory map")
    if start < 0:
        return {}
    out: dict[str, tuple[int, int]] = {}
    kind: str | None = None   # memory kind of the current output section
    pending = False            # an input section name alone on its line, its size on the next
    for line in map_text[start:].splitlines()[1:]:
        output = _MAP_OUTPUT.match(line)
        if output:
            kind = _section_kind(output.group(1))
            pending = False
            continue
        size = owner = None
        entry = _MAP_INPUT.match(line)
        if entry and not entry.group(1).startswith("*") or entry and entry.group(1) == "COMMON":
            if entry.group(2) is None:
                pending = True
                continue
            size, owner = entry.group(2), entry.group(3)
        elif pending:
            continued = _MAP_CONTINUED.match(line)
            if continued:
                size, owner = continued.groups()
            pending = False
        if size is None or kind not in ("flash", "data", "bss"):
            continue
        name = owner.strip().rsplit("/", 1)[-1]
        flash, ram = out.get(name, (0, 0))
        length = int(size, 16)
        out[name] = (flash + (length if kind in ("flash", "data") else 0),
                     ram + (length if kind in ("data", "bss") else 0))
    return out


def image_map(target: Target, workdir: Path) -> Path:
    return workdir / f"{target.module}_image.map"


def link_image(target: Target, objects: list[Path], workdir: Path) -> tuple[Path | None, str]:
    """Links the image's and the core's objects with section GC; (elf, "") or (None, errors)."""
    elf = workdir / f"{target.module}_image.elf"
    linker = target.linker or target.cxx
    cpu = [f for f in target.flags if f.startswith(("-m", "--specs"))]
    proc = subprocess.run([linker, *cpu, *target.link_flags, *LINK_FLAGS,
                           f"-Wl,-Map={image_map(target, workdir)}",
                           "-o", str(elf), *map(str, objects)], capture_output=True, text=True)
    if proc.returncode != 0:
        return None, proc.stderr
    return elf, ""


def check_target(target: Target, workdir: Path, root: Path = ROOT) -> Result:
    """Compiles a core, checks its objects, links its image and checks the image's budgets."""
    result = Result(target)
    missing = [t for t in (target.cxx, target.linker or target.cxx, target.size_tool,
                           target.nm_tool) if shutil.which(t) is None]
    if missing:
        result.ok = False
        result.problems.append(f"tool {', '.join(sorted(set(missing)))} not found "
                               "(run make setup)")
        return result
    include = [f"-I{root / 'protocol' / 'src'}", f"-I{root / 'firmware' / target.module / 'core'}"]
    c_sources: list[Path] = []
    if target.with_nanopb and (root / "protocol" / "proto" / "milabot.proto").exists():
        c_sources, nanopb_include = nanopb_sources(workdir, root)
        include += nanopb_include
    objects, problems = compile_sources(target, core_sources(target, root) + c_sources, include,
                                        workdir, root)
    result.objects = len(objects)
    result.problems += problems
    if objects:
        result.objects_flash, result.objects_ram = object_sizes(target, objects)
        used = forbidden_symbols(target, objects)
        if used:
            result.problems.append("references the heap or exceptions: " + ", ".join(used))
    if problems or not objects:
        result.ok = False
        return result

    images = image_sources(target, root)
    absent = [p for p in images if not p.exists()]
    if absent:
        result.problems.append("no link-check image: " + ", ".join(_rel(p, root) for p in absent))
    else:
        image_objects, problems = compile_sources(target, images, include, workdir, root,
                                                  image=True, tag="image_")
        result.problems += problems
        if not problems:
            elf, errors = link_image(target, image_objects + objects, workdir)
            if elf is None:
                result.problems.append(f"image does not link:\n      {_first_lines(errors)}")
            else:
                result.linked = True
                result.flash, result.ram, result.sections, unknown = image_sizes(target, elf)
                if unknown:
                    result.problems.append("image has sections of unknown memory: "
                                           + ", ".join(unknown))
                owners = map_contributions(image_map(target, workdir).read_text())
                if not owners:
                    result.problems.append("image link map could not be read")
                result.stub_flash = sum(flash for name, (flash, _) in owners.items()
                                        if name.startswith("image_"))
                if result.core_flash > target.flash_budget:
                    result.problems.append(f"core flash in the image {result.core_flash} B over "
                                           f"budget {target.flash_budget} B")
                if result.ram > target.ram_budget:
                    result.problems.append(f"image RAM {result.ram} B over budget "
                                           f"{target.ram_budget} B")
    result.ok = not result.problems
    return result


def compile_target(target: Target, workdir: Path) -> Result:
    """The check of one core (kept under its old name)."""
    return check_target(target, workdir)


def as_json(results: list[Result]) -> list[dict]:
    return [{"core": r.target.name, "cpu": r.target.cpu, "ok": r.ok,
             "objects": r.objects,
             "objects_flash_bytes": r.objects_flash, "objects_ram_bytes": r.objects_ram,
             "linked": r.linked, "image_flash_bytes": r.flash,
             "image_stub_flash_bytes": r.stub_flash, "flash_bytes": r.core_flash,
             "ram_bytes": r.ram,
             "flash_budget": r.target.flash_budget, "ram_budget": r.target.ram_budget,
             "image_sections": r.sections, "image_note": r.target.image_note,
             "problems": r.problems} for r in results]


def print_table(results: list[Result]) -> None:
    print("embedded check: firmware cores built with the real CPUs' compilers, sizes in bytes")
    print("  objects: flash summed over the core's objects before linking (unused code")
    print("  counted, libc/libgcc not)")
    print("  image: flash of the linked link-check image (--gc-sections); stubs: its stand-in")
    print("  board layer; core flash = image - stubs (budgeted); static RAM = .data + .bss of")
    print("  the image (the core's instances), stack not included")
    print(f"{'core':<13}{'cpu':<41}{'objects':>8}{'image':>7}{'stubs':>6}"
          f"{'core flash':>15}{'static RAM':>14}  status")
    for r in results:
        budget_f, budget_r = r.target.flash_budget, r.target.ram_budget
        if r.linked:
            image, stubs = str(r.flash), str(r.stub_flash)
            flash, ram = f"{r.core_flash}/{budget_f}", f"{r.ram}/{budget_r}"
        else:
            image, stubs, flash, ram = "-", "-", f"-/{budget_f}", f"-/{budget_r}"
        print(f"{r.target.name:<13}{r.target.cpu:<41}{r.objects_flash:>8}{image:>7}{stubs:>6}"
              f"{flash:>15}{ram:>14}  {'ok' if r.ok else 'FAIL'} ({r.objects} objects"
              f"{', linked' if r.linked else ', not linked'})")
        if r.target.image_note:
            print(f"    note: {r.target.image_note}")
        for problem in r.problems:
            print(f"    - {problem}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--only", choices=[t.name for t in TARGETS], help="check one core")
    parser.add_argument("--keep", type=Path, help="keep objects, images and link maps here")
    args = parser.parse_args()
    results = []
    for target in TARGETS:
        if args.only and target.name != args.only:
            continue
        if args.keep:
            workdir = args.keep / target.name
            shutil.rmtree(workdir, ignore_errors=True)
            workdir.mkdir(parents=True)
            results.append(check_target(target, workdir))
            continue
        with tempfile.TemporaryDirectory(prefix=f"milabot-{target.name}-") as tmp:
            results.append(check_target(target, Path(tmp)))
    if args.json:
        print(json.dumps(as_json(results), indent=2))
    else:
        print_table(results)
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
