#!/usr/bin/env bash
# The README's test command: native release tests, the tile loader under TSan, the asan build's tests, the aarch64 cross
# build (core, hal, apps) with its core and hal tests under qemu-aarch64, the aarch64 firmware
# build, and the armhf preset's core build. Installs missing Debian packages first.
#
# The build trees together take about MAPFIX_TREES_GB (below) of disk (session 14's fresh clone:
# release and its TSan tree 0.17 GB, asan 5.7, aarch64-full 0.06, aarch64-board 0.01, armhf 0.02,
# fuzz 0.9). MAPFIX_PRUNE_BUILDS=1 (CI sets it) deletes each tree once no later stage reads it, so
# the peak is the largest tree, not their sum;
# MAPFIX_MIN_FREE_GB (default: what the run needs, pruned or not) is checked before anything is built,
# so a full disk fails at once with its numbers rather than in a linker 30 minutes in.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}
prune=${MAPFIX_PRUNE_BUILDS:-0}

scripts/deps.sh build io data hal cross multiarch fuzz

free_gb() { df -Pk . | awk 'NR == 2 { printf "%.1f", $4 / 1048576 }'; }
trees_gb=${MAPFIX_TREES_GB:-8}
peak_gb=${MAPFIX_PEAK_GB:-7}
need_gb=${MAPFIX_MIN_FREE_GB:-$([[ $prune == 1 ]] && echo "$peak_gb" || echo "$trees_gb")}
if awk -v f="$(free_gb)" -v n="$need_gb" 'BEGIN { exit !(f < n) }'; then
  echo "scripts/test.sh: $(free_gb) GB free on $(df -P . | awk 'NR == 2 { print $6 }'), the build trees need" \
    "about $need_gb GB (all of them: $trees_gb GB; with MAPFIX_PRUNE_BUILDS=1 the largest: $peak_gb GB)." \
    "Free some space, or set MAPFIX_MIN_FREE_GB=0 to try anyway." >&2
  exit 1
fi

start=$SECONDS
# Each stage's header carries the seconds since the start and the disk left, so a slow or failed CI
# run shows which stage cost it.
stage() { echo "=== $* (at $((SECONDS - start)) s, $(free_gb) GB free)"; }
# MAPFIX_PRUNE_BUILDS=1: the named build trees are deleted, no later stage reading them.
done_with() {
  [[ $prune == 1 ]] || return 0
  echo "=== pruned $* ($(du -shc "$@" 2>/dev/null | tail -1 | cut -f1))"
  rm -rf "$@"
}

run_preset() {
  local preset=$1
  stage "[$preset] configure + build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  if [[ ${2:-test} == test ]]; then
    stage "[$preset] ctest"
    ctest --preset "$preset" -j "$jobs"
  fi
}

run_preset release
# The loader thread and the frame thread of mapfix-node's tile reloads under ThreadSanitizer: only
# the code they share is instrumented (scripts/sanitize_tile_loader.sh), in about two minutes.
stage "[release] tile loader threads under ThreadSanitizer"
scripts/sanitize_tile_loader.sh thread build/release build/tsan-tiles
stage "[install] consumer project"
scripts/consumer.sh
done_with build/release build/tsan-tiles
run_preset asan
done_with build/asan
# aarch64-full: core, hal, apps and tests cross-built against Debian's arm64 multiarch packages,
# without the libcamera backend, and run under qemu-aarch64 (scripts/qemu-aarch64.sh). aarch64-board builds the firmware
# (mapfix-node) with libcamera, V4L2 and libgpiod, as a board runs it.
run_preset aarch64-full build-only
stage "[aarch64-full] ctest under qemu-aarch64: core, hal.mavlink, hal.gpio"
ctest --test-dir build/aarch64-full -L core -j "$jobs"
ctest --test-dir build/aarch64-full -R '^hal\.(mavlink|gpio)$' -j "$jobs"
# Two test cases stay native-only: qemu-user answers VIDIOC_QUERYCAP on /dev/null with ENOSYS (a
# kernel says ENOTTY) and does not translate the termios speed bits (cfgetospeed reads 0). Every
# whole-node run (two threads) runs under qemu too, since scripts/qemu-aarch64.sh pairs the loader
# with the C library it loads (docs/HAL.md).
stage "[aarch64-full] hal camera, uart and node tests under qemu-aarch64"
qemu_run() { scripts/qemu-aarch64.sh "$@"; }
qemu_run build/aarch64-full/bin/mapfix_test_hal_node --no-version
qemu_run build/aarch64-full/bin/mapfix_test_hal_camera --no-version \
  --test-case-exclude='V4L2: missing device and non-video files are clear errors'
qemu_run build/aarch64-full/bin/mapfix_test_hal_uart --no-version \
  --test-case-exclude='the baud rate reaches the line settings'
# The pipeline benchmark cross-built and run under qemu as a functional check (Castle-simu tracked,
# zero allocations in track()); emulated times mean nothing, so none are compared.
stage "[aarch64-full] mapfix-bench-pipeline --check under qemu-aarch64"
cmake --preset aarch64-full -DMAPFIX_BUILD_BENCH=ON >/dev/null
cmake --build --preset aarch64-full --target mapfix-bench-pipeline -j "$jobs"
qemu_run build/aarch64-full/bin/mapfix-bench-pipeline --sequences castle --max-frames 5 --reps 1 --no-node --check
done_with build/aarch64-full
run_preset aarch64-board build-only
done_with build/aarch64-board
run_preset armhf build-only
done_with build/armhf
if [[ -x scripts/fuzz.sh ]]; then
  stage "[fuzz] build + run"
  scripts/fuzz.sh
  done_with build/fuzz
fi
echo "=== all test builds passed in $((SECONDS - start)) s"
