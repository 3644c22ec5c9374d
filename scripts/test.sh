#!/usr/bin/env bash
# The README's test command: native release tests, the asan build's tests, and the aarch64 cross
# build's core tests under qemu-aarch64 (through CMAKE_CROSSCOMPILING_EMULATOR, run by ctest);
# the armhf preset builds the core. Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}

scripts/deps.sh build io data hal cross fuzz

run_preset() {
  local preset=$1
  echo "=== [$preset] configure + build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  if [[ ${2:-test} == test ]]; then
    echo "=== [$preset] ctest"
    ctest --preset "$preset" -j "$jobs"
  fi
}

start=$SECONDS
run_preset release
run_preset asan
run_preset aarch64
run_preset armhf build-only
scripts/consumer.sh
if [[ -x scripts/fuzz.sh ]]; then
  scripts/fuzz.sh
fi
echo "=== all test builds passed in $((SECONDS - start)) s"
