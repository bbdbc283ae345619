#!/usr/bin/env python3
"""Embedded compile check: build each firmware core with its real CPU's compiler and report size.

Each core (firmware/<module>/core/*.cpp plus the shared protocol in protocol/src) is compiled the
way the chip would run it (-Os, no exceptions, no RTTI, warnings as errors, -Wconversion), then
measured twice:

  objects  the section sizes of the object files summed before linking: an upper bound that
           counts code nobody calls. The heap/exception check runs on these objects (and
           on the board layer's).
  image    the objects linked with -Wl,--gc-sections together with the REAL board layer,
           firmware/<module>/board/*.cpp, compiled against minimal stand-ins of its libraries
           (tools/embedded/stubs/<library>/: Arduino core, SimpleFOC, Wire, WiFi, ...; headers
           whose declarations follow the pinned upstream versions, bodies on volatile
           registers; the Arduino core stub's main() calls setup() and loop()). Flash = .text
           + .rodata + .data (+ constructor tables, exception index), RAM = .data + .bss:
           static RAM only, the stack is not included. The library stand-ins' own flash is
           left out of the budgeted figure (their code is not the libraries' real code); the
           board layer's is reported apart (or, under LTO, charged to the core).

The check fails when a core or a board file does not compile, references the heap or exceptions,
when its image does not link, or when the image is over the core's flash or RAM budget. See
docs/embedded-check.md.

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
# Board layers and library stand-ins only: function-local statics (the board layers' `static
# Session wifi(...)`) without the __cxa_guard_* calls, as Arduino cores build them (their platform
# files pass this flag).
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
    # Preprocessor definitions of the framework build (every source: core, board, stand-ins).
    defines: tuple[str, ...] = ()
    # tools/embedded/stubs/<dir> library stand-ins the board layer is compiled against and linked
    # with (their headers on the board's include path, their sources in the image).
    libraries: tuple[str, ...] = ()
    # Those of `libraries` whose headers the core itself may include (the master's mbedTLS).
    core_libraries: tuple[str, ...] = ()
    # What the image leaves out, printed under the table.
    image_note: str = ""


TARGETS = [
    Target("joint_module", "joint_module", "Cortex-M4F (SAMD51J19, 512 KB / 192 KB)",
           "arm-none-eabi-g++", "arm-none-eabi-size", "arm-none-eabi-nm",
           ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-std=gnu++17"],
           flash_budget=96 * 1024, ram_budget=24 * 1024, skip_protocol=("serial",),
           link_flags=["--specs=nano.specs", "--specs=nosys.specs"],
           # Adafruit SAMD core's board defines for adafruit_feather_m4 (platformio.ini env).
           defines=("-DARDUINO=10813", "-DARDUINO_ARCH_SAMD", "-D__SAMD51__", "-D__SAMD51J19A__",
                    "-DADAFRUIT_FEATHER_M4_EXPRESS", "-DF_CPU=120000000L",
                    "-DMILABOT_MODULE_JOINT"),
           libraries=("samd51", "arduino_api", "simplefoc", "simplefoc_drivers"),
           image_note="library stand-ins (Adafruit SAMD core, SPI, Wire, SimpleFOC 2.3.4, "
                      "SimpleFOCDrivers 1.0.8) are not in core flash"),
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
           link_flags=["-flto", "-Os", "-fuse-linker-plugin"],
           # megaTinyCore's defines for the ATtiny1624 (avr-libc 2.0 here has no io header for it:
           # the stub provides the registers the board uses).
           defines=("-DARDUINO=10813", "-DARDUINO_ARCH_MEGAAVR", "-DMEGATINYCORE",
                    "-D__AVR_ATtiny1624__", "-DMILABOT_MODULE_GRIPPER"),
           libraries=("megatinycore", "arduino_api"),
           image_note="LTO merges the board layer into the core's units: its flash is charged to "
                      "the core; the megaTinyCore stand-ins (Wire, Servo, EEPROM, timers) are "
                      "not"),
    # No libstdc++ for riscv64-unknown-elf here: link with the C driver and picolibc.
    Target("master_wifi", "master_wifi", "RV32IMC (ESP32-C3, 4 MB / 400 KB)",
           "riscv64-unknown-elf-g++", "riscv64-unknown-elf-size", "riscv64-unknown-elf-nm",
           ["-march=rv32imc", "-mabi=ilp32", "-std=gnu++17", "--specs=picolibc.specs"],
           flash_budget=256 * 1024, ram_budget=96 * 1024, with_nanopb=True,
           linker="riscv64-unknown-elf-gcc",
           # picolibc.ld's default regions are 64 KB flash / 32 KB RAM: the ESP32-C3's instead.
           link_flags=["-Wl,--defsym=__flash_size=0x400000", "-Wl,--defsym=__ram_size=0x64000"],
           # Arduino-ESP32 2.0.x (espressif32@6.9.0) for esp32-c3-devkitm-1, plus the env's own.
           # ESP_PLATFORM makes the core declare MbedTlsHmac, as on the board.
           defines=("-DARDUINO=10812", "-DESP_PLATFORM", "-DESP32", "-DARDUINO_ARCH_ESP32",
                    "-DCONFIG_IDF_TARGET_ESP32C3", "-DARDUINO_USB_MODE=1",
                    "-DARDUINO_USB_CDC_ON_BOOT=1", "-DMILABOT_MASTER"),
           libraries=("esp32", "arduino_api", "websockets", "mbedtls", "nanopb"),
           core_libraries=("mbedtls",),
           image_note="image excludes the nanopb runtime (pb_encode/pb_decode/pb_common: no "
                      "source here, Debian ships headers and an x86-64 .a) and mbedTLS's "
                      "HMAC-SHA256 (ESP-IDF's): stand-ins in tools/embedded/stubs/nanopb and "
                      "stubs/mbedtls, not in core flash, like the other library stand-ins "
                      "(Arduino-ESP32 core, WiFi, ESPmDNS, Preferences, Wire, WebSockets "
                      "2.6.1); the generated message descriptors and MbedTlsHmac are included"),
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
    stub_flash: int = 0         # flash the budget leaves out: board layer + library stand-ins
    board_flash: int = 0        # flash of the board layer's own objects (0 under LTO: merged)
    lib_flash: int = 0          # flash of the library stand-ins (tools/embedded/stubs)
    board_objects: int = 0      # board files compiled
    sections: dict[str, int] = field(default_factory=dict)  # linked image, counted ones
    problems: list[str] = field(default_factory=list)

    @property
    def core_flash(self) -> int:
        """The image's flash without the board layer and the library stand-ins: the core, the
        protocol and what they pull from libc/libgcc (under LTO, with the board layer). The
        flash budget applies to this."""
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


def stubs_dir(root: Path = ROOT) -> Path:
    return root / "tools" / "embedded" / "stubs"


# Stand-in headers kept under names of their own: a file named SimpleFOC.h in the tree would pass
# for a vendored copy of the library. The check writes a one-line header of the upstream name
# (what the board files include) that includes the stand-in.
FORWARDED_HEADERS = {"simplefoc": {"SimpleFOC.h": "simplefoc_api.h"}}


def forwarded_includes(libraries: tuple[str, ...] | list[str], workdir: Path) -> list[str]:
    out = workdir / "forwarded"
    written = False
    for name in libraries:
        for upstream, standin in FORWARDED_HEADERS.get(name, {}).items():
            out.mkdir(parents=True, exist_ok=True)
            (out / upstream).write_text(f'#include "{standin}"  // tools/embedded/stubs/{name}\n')
            written = True
    return [f"-I{out}"] if written else []


def board_sources(target: Target, root: Path = ROOT) -> list[Path]:
    """The real board layer: firmware/<module>/board/*.cpp."""
    return sorted((root / "firmware" / target.module / "board").glob("*.cpp"))


def library_sources(target: Target, root: Path = ROOT) -> list[Path]:
    """The library stand-ins' sources (.c and .cpp under each tools/embedded/stubs/<dir>)."""
    out: list[Path] = []
    for name in target.libraries:
        out += sorted(p for p in (stubs_dir(root) / name).rglob("*")
                      if p.suffix in (".c", ".cpp"))
    return out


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


LTO_FLAGS = ("-flto", "-ffat-lto-objects")


def compile_flags(target: Target, is_c: bool, image: bool = False,
                  lto: bool = True) -> list[str]:
    """The flags of one translation unit: the CPU's, the framework's defines, then the common
    (C++) or C ones. lto=False drops LTO (library stand-ins: their share must stay visible in
    the link map)."""
    flags = [f for f in target.flags if not (is_c and f.startswith("-std=gnu++"))
             and (lto or f not in LTO_FLAGS)]
    flags += list(target.defines)
    if is_c:
        return flags + ["-std=gnu11", "-Os", "-ffunction-sections", "-fdata-sections"]
    flags = flags + COMMON_FLAGS + ([WCONVERSION] if target.wconversion else [])
    return flags + (IMAGE_FLAGS if image else [])


def compile_sources(target: Target, sources: list[Path], include: list[str], workdir: Path,
                    root: Path = ROOT, image: bool = False, tag: str = "",
                    lto: bool = True) -> tuple[list[Path], list[str]]:
    """Compiles each source to an object in workdir; returns the objects and the problems."""
    objects, problems = [], []
    for index, source in enumerate(sources):
        obj = workdir / f"{tag}{index:03d}_{source.stem}.o"
        is_c = source.suffix == ".c"
        compiler = target.cxx[:-3] + "gcc" if is_c else target.cxx
        proc = subprocess.run([compiler, *compile_flags(target, is_c, image, lto), *include, "-c",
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
_MAP_FILL = re.compile(r"^ \*fill\*\s+0x[0-9a-fA-F]+\s+0x([0-9a-fA-F]+)")
_MAP_CONTINUED = re.compile(r"^\s{10,}0x[0-9a-fA-F]+\s+0x([0-9a-fA-F]+)\s+(\S.*)$")


def map_contributions(map_text: str) -> dict[str, tuple[int, int]]:
    """(flash, RAM) bytes each input file puts in a linked image, from its GNU ld map.

    Keys are file names as the map writes them without their folder ("001_gripper.o",
    "libgcc.a(_mulsi3.o)"). Alignment fill is charged to the input section that follows it
    (the one whose alignment asked for it: the joint board's 8 KB-aligned flash block costs up
    to 8 KB of padding); fill at the end of an output section is not attributed.
    """
    start = map_text.find("Linker script and memory map")
    if start < 0:
        return {}
    out: dict[str, tuple[int, int]] = {}
    kind: str | None = None   # memory kind of the current output section
    pending = False            # an input section name alone on its line, its size on the next
    fill = 0                   # alignment fill waiting for the next input section
    for line in map_text[start:].splitlines()[1:]:
        output = _MAP_OUTPUT.match(line)
        if output:
            kind = _section_kind(output.group(1))
            pending = False
            fill = 0
            continue
        size = owner = None
        padding = _MAP_FILL.match(line)
        if padding:
            fill += int(padding.group(1), 16)
            continue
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
        length = int(size, 16) + fill
        fill = 0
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
    protocol = [f"-I{root / 'protocol' / 'src'}"]
    libs = [f"-I{stubs_dir(root) / name}" for name in target.libraries]
    libs += forwarded_includes(target.libraries, workdir)
    core_libs = [f"-I{stubs_dir(root) / name}" for name in target.core_libraries]
    include = protocol + [f"-I{root / 'firmware' / target.module / 'core'}"] + core_libs
    c_sources: list[Path] = []
    nanopb_include: list[str] = []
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

    # The real board layer, as PlatformIO builds it: the framework's and the libraries' headers
    # (here the stand-ins) on the include path, with the protocol's; the core through ../core.
    boards = board_sources(target, root)
    if not boards:
        board_dir = root / "firmware" / target.module / "board"
        result.problems.append(f"no board layer: {_rel(board_dir, root)}/*.cpp")
        result.ok = False
        return result
    board_include = protocol + nanopb_include + libs
    board_objects, problems = compile_sources(target, boards, board_include, workdir, root,
                                              image=True, tag="board_")
    result.board_objects = len(board_objects)
    result.problems += problems
    lib_objects, lib_problems = compile_sources(target, library_sources(target, root),
                                                board_include, workdir, root, image=True,
                                                tag="lib_", lto=False)
    result.problems += lib_problems
    if problems or lib_problems:
        result.ok = False
        return result
    used = forbidden_symbols(target, board_objects)
    if used:
        result.problems.append("board layer references the heap or exceptions: " + ", ".join(used))

    elf, errors = link_image(target, board_objects + lib_objects + objects, workdir)
    if elf is None:
        result.problems.append(f"image does not link:\n      {_first_lines(errors)}")
    else:
        result.linked = True
        result.flash, result.ram, result.sections, unknown = image_sizes(target, elf)
        if unknown:
            result.problems.append("image has sections of unknown memory: " + ", ".join(unknown))
        owners = map_contributions(image_map(target, workdir).read_text())
        if not owners:
            result.problems.append("image link map could not be read")
        result.board_flash = sum(flash for name, (flash, _) in owners.items()
                                 if name.startswith("board_"))
        result.lib_flash = sum(flash for name, (flash, _) in owners.items()
                               if name.startswith("lib_"))
        result.stub_flash = result.board_flash + result.lib_flash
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
             "objects": r.objects, "board_objects": r.board_objects,
             "objects_flash_bytes": r.objects_flash, "objects_ram_bytes": r.objects_ram,
             "linked": r.linked, "image_flash_bytes": r.flash,
             "image_stub_flash_bytes": r.stub_flash,
             "image_board_flash_bytes": r.board_flash, "image_lib_flash_bytes": r.lib_flash,
             "flash_bytes": r.core_flash, "ram_bytes": r.ram,
             "flash_budget": r.target.flash_budget, "ram_budget": r.target.ram_budget,
             "image_sections": r.sections, "image_note": r.target.image_note,
             "problems": r.problems} for r in results]


def print_table(results: list[Result]) -> None:
    print("embedded check: firmware cores built with the real CPUs' compilers, sizes in bytes")
    print("  objects: flash summed over the core's objects before linking (unused code")
    print("  counted, libc/libgcc not)")
    print("  image: flash of the linked image (--gc-sections) of the core with the real board")
    print("  layer (firmware/<module>/board) and library stand-ins (tools/embedded/stubs);")
    print("  board, libs: their shares (board 'lto': merged into the core's units, charged to")
    print("  it); core flash = image - board - libs (budgeted); static RAM = .data + .bss of")
    print("  the image, stack not included")
    print(f"{'core':<13}{'cpu':<41}{'objects':>8}{'image':>7}{'board':>6}{'libs':>6}"
          f"{'core flash':>15}{'static RAM':>14}  status")
    for r in results:
        budget_f, budget_r = r.target.flash_budget, r.target.ram_budget
        lto = "-flto" in r.target.flags
        if r.linked:
            image, libs = str(r.flash), str(r.lib_flash)
            board = "lto" if lto and r.board_flash == 0 else str(r.board_flash)
            flash, ram = f"{r.core_flash}/{budget_f}", f"{r.ram}/{budget_r}"
        else:
            image, board, libs, flash, ram = "-", "-", "-", f"-/{budget_f}", f"-/{budget_r}"
        print(f"{r.target.name:<13}{r.target.cpu:<41}{r.objects_flash:>8}{image:>7}{board:>6}"
              f"{libs:>6}{flash:>15}{ram:>14}  {'ok' if r.ok else 'FAIL'} ({r.objects} core + "
              f"{r.board_objects} board objects{', linked' if r.linked else ', not linked'})")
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
