#!/usr/bin/env bash
# libFuzzer run of the bus frame decoders and the slave engine (tests/test_bus/fuzz_bus.cpp) with
# AddressSanitizer and UBSan: builds it with clang++ and runs it for a bounded time.
#
#   tools/fuzz_bus.sh [SECONDS]        default 30 (or FUZZ_SECONDS); make fuzz does the same
#
# Environment: FUZZ_DIR (build and corpus folder, default build-fuzz), CXX (default clang++),
# FUZZ_JOBS (parallel fuzzing processes, default 1). The corpus is seeded with every frame of
# protocol/vectors/bus_vectors.json and kept in FUZZ_DIR/corpus_bus between runs. A crash leaves
# its reproducer in FUZZ_DIR/artifacts/ (crash-<sha1>) and the script exits non-zero; replay it
# with: FUZZ_DIR/fuzz_bus FUZZ_DIR/artifacts/crash-<sha1>
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-${FUZZ_SECONDS:-30}}"
out="${FUZZ_DIR:-$root/build-fuzz}"
cxx="${CXX:-clang++}"
jobs="${FUZZ_JOBS:-1}"

if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz_bus: the run time must be a whole number of seconds >= 1, got '$seconds'" >&2
  exit 2
fi
if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "fuzz_bus: $cxx not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi

mkdir -p "$out/corpus_bus" "$out/artifacts"
sources=("$root/tests/test_bus/fuzz_bus.cpp")
for f in "$root"/protocol/src/milabot/bus/*.cpp; do sources+=("$f"); done

echo "fuzz_bus: building $out/fuzz_bus with $cxx (libFuzzer + ASan + UBSan)"
"$cxx" -std=c++17 -O1 -g -Wall -Wextra -fno-omit-frame-pointer \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/protocol/src" "${sources[@]}" -o "$out/fuzz_bus"

# Seeds: every hex frame of the shared vectors (valid CRCs let the fuzzer reach the engine).
python3 - "$root/protocol/vectors/bus_vectors.json" "$out/corpus_bus" <<'EOF'
import hashlib, json, sys
from pathlib import Path

def frames(node):
    if isinstance(node, dict):
        for key, value in node.items():
            if key.endswith("hex") and isinstance(value, str):
                yield value
            else:
                yield from frames(value)
    elif isinstance(node, list):
        for item in node:
            yield from frames(item)

corpus = Path(sys.argv[2])
count = 0
for text in frames(json.loads(Path(sys.argv[1]).read_text())):
    try:
        data = bytes.fromhex(text)
    except ValueError:
        continue
    (corpus / ("seed-" + hashlib.sha1(data).hexdigest())).write_bytes(data)
    count += 1
print(f"fuzz_bus: {count} seed inputs from protocol/vectors/bus_vectors.json")
EOF

echo "fuzz_bus: running for ${seconds} s"
cd "$out"
parallel=()
if [ "$jobs" -gt 1 ]; then parallel=(-jobs="$jobs" -workers="$jobs"); fi  # logs in fuzz-N.log
status=0
./fuzz_bus -max_total_time="$seconds" -max_len=64 -print_final_stats=1 \
  -artifact_prefix="$out/artifacts/" "${parallel[@]}" corpus_bus || status=$?
if [ "$status" -ne 0 ]; then
  echo "fuzz_bus: FAILED (exit $status); reproducers:" >&2
  ls -1 "$out/artifacts/" >&2 || true
  exit 1
fi
echo "fuzz_bus: no crash, leak or undefined behaviour in ${seconds} s"
