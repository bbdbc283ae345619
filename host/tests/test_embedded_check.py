"""tools/embedded_check.py on tiny synthetic cores in a temporary tree (real cross compilers).

Each case writes firmware/<module>/core/*.cpp, a board layer firmware/<module>/board/main.cpp and a
library stand-in tools/embedded/stubs/tinycore/ (an Arduino-like header and the main() that calls
setup() and loop()) under tmp_path, then runs the check's own check_target() on it with the CPU
settings of a real core. Skips only when the cross compiler of that CPU is not installed.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _load_check():
    spec = importlib.util.spec_from_file_location("embedded_check", ROOT / "tools" / "embedded_check.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["embedded_check"] = module  # dataclasses resolve annotations through it
    spec.loader.exec_module(module)
    return module


ec = _load_check()
BY_NAME = {t.name: t for t in ec.TARGETS}

HEADER = """\
#include <stddef.h>
#include <stdint.h>
void tiny_step(uint8_t value);
uint8_t tiny_read(uint8_t index);
"""

# 300 bytes of zeroed RAM and a buffer from the heap.
CORE_WITH_HEAP = """\
#include <stdlib.h>
#include "tiny.h"
uint8_t g_buffer[300];
static uint8_t* g_heap = nullptr;
void tiny_step(uint8_t value) {
  if (g_heap == nullptr) g_heap = static_cast<uint8_t*>(malloc(16));
  g_buffer[value % sizeof g_buffer] = value;
  if (g_heap != nullptr) g_heap[value % 16] = value;
}
uint8_t tiny_read(uint8_t index) { return g_buffer[index % sizeof g_buffer]; }
"""

# No heap; a 2 KB table nobody calls (the linked image must drop it, the object sum counts it).
CORE_CLEAN = """\
#include "tiny.h"
uint8_t g_buffer[300];
extern const uint8_t kUnusedTable[2048];
const uint8_t kUnusedTable[2048] = {1, 2, 3};
uint8_t tiny_unused(uint16_t i) { return kUnusedTable[i % sizeof kUnusedTable]; }
void tiny_step(uint8_t value) { g_buffer[value % sizeof g_buffer] = value; }
uint8_t tiny_read(uint8_t index) { return g_buffer[index % sizeof g_buffer]; }
"""

# The board layer: Arduino-style setup()/loop() on the stand-in library's API.
BOARD = """\
#include <TinyCore.h>
#include "../core/tiny.h"
void setup() { tiny_core_begin(); }
void loop() {
  tiny_step(tiny_core_read());
  tiny_core_write(tiny_read(tiny_core_read()));
}
"""

# A library stand-in: its header (the API the board calls) and its source with main().
LIB_HEADER = """\
// Stub of a tiny framework for the tests.
#include <stdint.h>
void tiny_core_begin();
uint8_t tiny_core_read();
void tiny_core_write(uint8_t value);
void setup();
void loop();
"""

LIB_SOURCE = """\
#include "TinyCore.h"
namespace {
inline volatile uint8_t& reg8(uintptr_t address) {
  return *reinterpret_cast<volatile uint8_t*>(address);
}
}  // namespace
void tiny_core_begin() { reg8(0x2003) = 1; }
uint8_t tiny_core_read() { return reg8(0x2000); }
void tiny_core_write(uint8_t value) { reg8(0x2001) = value; }
int main() {
  setup();
  for (;;) loop();
}
"""


def make_tree(root: Path, core: str, board: str | None = BOARD, header: str = HEADER) -> None:
    core_dir = root / "firmware" / "tiny" / "core"
    core_dir.mkdir(parents=True)
    (core_dir / "tiny.h").write_text(header)
    (core_dir / "tiny.cpp").write_text(core)
    (root / "protocol" / "src").mkdir(parents=True)
    lib = root / "tools" / "embedded" / "stubs" / "tinycore"
    lib.mkdir(parents=True)
    (lib / "TinyCore.h").write_text(LIB_HEADER)
    (lib / "core.cpp").write_text(LIB_SOURCE)
    if board is not None:
        (root / "firmware" / "tiny" / "board").mkdir()
        (root / "firmware" / "tiny" / "board" / "main.cpp").write_text(board)


def tiny_target(cpu: str, flash_budget: int = 4096, ram_budget: int = 512):
    real = BY_NAME[cpu]
    if shutil.which(real.cxx) is None or shutil.which(real.linker or real.cxx) is None:
        pytest.skip(f"{real.cxx} is not installed")
    return dataclasses.replace(
        real,
        name="tiny",
        module="tiny",
        with_nanopb=False,
        libraries=("tinycore",),
        core_libraries=(),
        flash_budget=flash_budget,
        ram_budget=ram_budget,
        image_note="",
    )


def run(target, tmp_path: Path):
    work = tmp_path / "work"
    work.mkdir()
    return ec.check_target(target, work, root=tmp_path / "tree")


@pytest.mark.parametrize("cpu", ["gripper", "joint_module"])
def test_heap_symbol_caught_and_array_ram_counted(tmp_path, cpu):
    target = tiny_target(cpu)
    make_tree(tmp_path / "tree", CORE_WITH_HEAP)
    result = run(target, tmp_path)
    assert not result.ok
    assert any(
        p.startswith("references the heap or exceptions: ") and "malloc" in p for p in result.problems
    ), result.problems
    # The objects alone: the array and the pointer are .bss of the core.
    assert result.objects_ram >= 300
    if result.linked:  # newlib-nano links malloc; avr-libc's needs __heap_end from start files
        assert result.ram >= 300
        assert result.sections.get(".bss", 0) >= 300


@pytest.mark.parametrize("cpu", ["gripper", "joint_module", "master_wifi"])
def test_image_counts_the_array_in_static_ram(tmp_path, cpu):
    target = tiny_target(cpu)
    make_tree(tmp_path / "tree", CORE_CLEAN)
    result = run(target, tmp_path)
    assert result.ok, result.problems
    assert result.linked
    assert 300 <= result.ram < 512
    assert result.sections.get(".bss", 0) + result.sections.get(".sbss", 0) >= 300


def test_unused_code_dropped_and_ram_budget_enforced(tmp_path):
    # ARM: the gripper links with LTO, which merges the board layer into the core's units.
    target = tiny_target("joint_module", ram_budget=256)
    make_tree(tmp_path / "tree", CORE_CLEAN)
    result = run(target, tmp_path)
    assert result.linked
    assert result.objects_flash >= 2048  # the object sum counts the unused table
    assert result.flash < 2048  # the linked image does not
    assert result.board_flash > 0  # setup() and loop() are the board layer's
    assert result.lib_flash > 0  # main() and the tiny_core_* stand-ins are the library's
    assert result.stub_flash == result.board_flash + result.lib_flash
    assert result.core_flash == result.flash - result.board_flash - result.lib_flash
    assert result.ram >= 300
    assert result.problems == [f"image RAM {result.ram} B over budget 256 B"]
    assert not result.ok


def test_flash_budget_applies_to_the_core_share(tmp_path):
    target = tiny_target("gripper", flash_budget=16)
    make_tree(tmp_path / "tree", CORE_CLEAN)
    result = run(target, tmp_path)
    assert result.linked and not result.ok
    assert result.problems == [f"core flash in the image {result.core_flash} B over budget 16 B"]


def test_clean_core_passes(tmp_path):
    target = tiny_target("gripper")
    make_tree(tmp_path / "tree", CORE_CLEAN)
    result = run(target, tmp_path)
    assert result.ok, result.problems
    assert result.objects == 1
    assert result.board_objects == 1
    # LTO (the gripper, as PlatformIO builds it): the board is merged into the core's units,
    # the library stand-ins (compiled without LTO) stay apart.
    assert result.board_flash == 0
    assert result.lib_flash > 0


def test_conversion_warning_is_an_error(tmp_path):
    target = tiny_target("gripper")
    narrowing = CORE_CLEAN.replace(
        "g_buffer[value % sizeof g_buffer] = value;", "int wide = value * 3; g_buffer[0] = wide;"
    )
    make_tree(tmp_path / "tree", narrowing)
    result = run(target, tmp_path)
    assert not result.ok and not result.linked
    assert "firmware/tiny/core/tiny.cpp does not compile" in result.problems[0]
    assert "conversion" in result.problems[0]


def test_missing_board_and_unresolved_symbol_fail(tmp_path):
    target = tiny_target("gripper")
    make_tree(tmp_path / "tree", CORE_CLEAN, board=None)
    result = run(target, tmp_path)
    assert not result.ok
    assert result.problems == ["no board layer: firmware/tiny/board/*.cpp"]

    other = tmp_path / "other"
    other.mkdir()
    calls_missing = BOARD.replace("void setup() {", "void tiny_missing();\nvoid setup() {\n  tiny_missing();")
    make_tree(other / "tree", CORE_CLEAN, board=calls_missing)
    result = run(target, other)
    assert not result.ok and not result.linked
    assert result.problems[0].startswith("image does not link")
    assert "tiny_missing" in result.problems[0]


@pytest.mark.parametrize("cpu", ["gripper", "master_wifi"])
def test_board_calling_an_api_the_library_lacks_does_not_compile(tmp_path, cpu):
    # What the stand-ins are for: a board layer calling a function its library does not declare
    # (a wrong name or signature at the pinned version) fails here, not on a user's machine.
    target = tiny_target(cpu)
    wrong = BOARD.replace("tiny_core_begin();", "tiny_core_begin(115200);")
    make_tree(tmp_path / "tree", CORE_CLEAN, board=wrong)
    result = run(target, tmp_path)
    assert not result.ok and not result.linked
    assert result.problems[0].startswith("firmware/tiny/board/main.cpp does not compile")
    assert "tiny_core_begin" in result.problems[0]


def test_board_heap_use_is_caught(tmp_path):
    target = tiny_target("joint_module")
    heap = "#include <stdlib.h>\n" + BOARD.replace(
        "void setup() { tiny_core_begin(); }",
        "uint8_t* g_block = nullptr;\nvoid setup() {\n  tiny_core_begin();\n"
        "  g_block = static_cast<uint8_t*>(malloc(4));\n}",
    )
    make_tree(tmp_path / "tree", CORE_CLEAN, board=heap)
    result = run(target, tmp_path)
    assert not result.ok
    assert any(
        p.startswith("board layer references the heap or exceptions: ") and "malloc" in p
        for p in result.problems
    ), result.problems


def test_board_warning_is_an_error(tmp_path):
    target = tiny_target("joint_module")
    narrowing = BOARD.replace(
        "tiny_step(tiny_core_read());", "int wide = tiny_core_read() * 3;\n  tiny_step(wide);"
    )
    make_tree(tmp_path / "tree", CORE_CLEAN, board=narrowing)
    result = run(target, tmp_path)
    assert not result.ok and not result.linked
    assert "firmware/tiny/board/main.cpp does not compile" in result.problems[0]
    assert "conversion" in result.problems[0]


def test_every_stub_header_names_what_it_mirrors():
    # Each stand-in header says which upstream file and version its declarations follow.
    stubs = ROOT / "tools" / "embedded" / "stubs"
    used = {name for target in ec.TARGETS for name in target.libraries}
    assert used and all((stubs / name).is_dir() for name in used)
    for name in used:
        headers = sorted((stubs / name).rglob("*.h"))  # nanopb: Debian's own headers
        for header in headers:
            first = header.read_text().lstrip("/* ").splitlines()[0]
            assert first.startswith("Stub of "), f"{header.relative_to(ROOT)}: {first}"


def test_map_contributions_split_flash_and_ram():
    text = """\
Discarded input sections
 .text.gone     0x00000000       0x40 /x/000_core.o

Linker script and memory map

.text           0x00000000      0x120
 .text          0x00000000       0x20 /x/board_000_main.o
 .text._ZN4long4nameEv
                0x00000020       0x80 /x/000_core.o
 *fill*         0x000000a0        0x2
 .text          0x000000a2       0x10 /usr/lib/libgcc.a(_mulsi3.o)
 *fill*         0x000000b2        0x6
.rodata         0x00000100     0x2100
 .rodata        0x00000100        0x8 /x/lib_000_core.o
 *fill*         0x00000108     0x1ef8
 .rodata._ZL6kStore
                0x00002000      0x200 /x/board_001_flash.o
.data           0x00800000        0x4
 .data          0x00800000        0x4 /x/000_core.o
.bss            0x00800004       0x30
 .bss.g_buffer  0x00800004       0x30 /x/000_core.o
.comment        0x00000000       0x11
 .comment       0x00000000       0x11 /x/000_core.o
"""
    assert ec.map_contributions(text) == {
        "board_000_main.o": (0x20, 0),
        "000_core.o": (0x80 + 0x4, 0x4 + 0x30),
        # fill is charged to the section after it (whose alignment asked for it)...
        "libgcc.a(_mulsi3.o)": (0x2 + 0x10, 0),
        "lib_000_core.o": (0x8, 0),
        "board_001_flash.o": (0x1EF8 + 0x200, 0),
        # ...and the 6 bytes at the end of .text belong to nobody
    }
