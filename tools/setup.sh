#!/usr/bin/env bash
# One-time, idempotent set-up of a fresh machine for MILAbot: system packages (Debian, when run
# as root and something is missing), the Python venv with the host package, and the twin's npm
# packages. Called by `make setup` (and so by `make demo` and `make test`).
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  cmake ninja-build g++ make
  libgtest-dev libgmock-dev googletest
  nanopb libnanopb-dev protobuf-compiler python3-protobuf libmbedtls-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
  gcc-avr avr-libc binutils-avr
  gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf
  valgrind chromium libboost-dev nlohmann-json3-dev
)

missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "setup: installing Debian packages: ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: missing Debian packages (run as root or install them): ${missing[*]}" >&2
    exit 1
  fi
fi

# Python: one venv at .venv with the host package (editable) and its pinned dependencies.
PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$PYTHON" -m venv .venv
fi
stamp=.venv/.milabot-installed
if [ ! -f "$stamp" ] || [ host/pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing the host package and its pinned dependencies"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e "host[dev]"
  touch "$stamp"
fi
# Generate the Python schema classes now (they are also refreshed on import when stale).
.venv/bin/python -c "import milabot.proto"

# The digital twin's JavaScript packages (three.js, playwright-core), when the twin is present.
if [ -f host/twin/package.json ]; then
  if [ ! -d host/twin/node_modules ] || [ host/twin/package-lock.json -nt host/twin/node_modules ]; then
    echo "setup: installing the twin's npm packages"
    (cd host/twin && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
echo "setup: done"
