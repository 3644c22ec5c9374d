#!/usr/bin/env bash
# The README's test command: native release tests, the asan build's tests, and the aarch64 cross
# build (core, hal, apps) with its core and hal codec tests under qemu-aarch64;
# the armhf preset builds the core. Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}

scripts/deps.sh build io data hal cross multiarch fuzz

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
# aarch64: core, hal, apps and the pipeline bench cross-built against Debian's arm64 multiarch
# packages. Under qemu only what does not link libcamera runs: every binary that links it spins at
# start-up there (docs/HAL.md), so hal's camera/uart/node tests are left to a board.
run_preset aarch64-full build-only
echo "=== [aarch64-full] ctest under qemu-aarch64: core, hal.mavlink, hal.gpio"
ctest --test-dir build/aarch64-full -L core -j "$jobs"
ctest --test-dir build/aarch64-full -R '^hal\.(mavlink|gpio)$' -j "$jobs"
run_preset armhf build-only
scripts/consumer.sh
if [[ -x scripts/fuzz.sh ]]; then
  scripts/fuzz.sh
fi
echo "=== all test builds passed in $((SECONDS - start)) s"
