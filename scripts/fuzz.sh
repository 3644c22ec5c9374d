#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz preset, clang) and run each for a bounded time on a copy of its
# seed corpus (tests/fuzz/corpus/<name>/), so the repository's corpus never grows by itself.
# MAPFIX_FUZZ_SECONDS sets the time per target (default 20).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${MAPFIX_FUZZ_SECONDS:-20}
shopt -s nullglob
sources=(tests/fuzz/fuzz_*.cpp)
if [[ ${#sources[@]} -eq 0 ]]; then
  echo "=== [fuzz] no fuzz targets yet"
  exit 0
fi
cmake --preset fuzz >/dev/null
targets=()
for src in "${sources[@]}"; do targets+=("$(basename "$src" .cpp)"); done
# Only the fuzzers (and the libraries they link): the programs need no clang build.
cmake --build --preset fuzz -j "${MAPFIX_JOBS:-$(nproc)}" --target "${targets[@]}"
for src in "${sources[@]}"; do
  name=$(basename "$src" .cpp)
  work=$(mktemp -d)
  [[ -d tests/fuzz/corpus/${name#fuzz_} ]] && cp -r "tests/fuzz/corpus/${name#fuzz_}/." "$work/"
  echo "=== [fuzz] $name for ${seconds}s"
  build/fuzz/bin/"$name" -max_total_time="$seconds" -print_final_stats=1 "$work" 2>&1 |
    grep -E 'stat::number_of_executed_units|Done|ERROR|SUMMARY' || true
  status=${PIPESTATUS[0]}
  rm -rf "$work"
  [[ $status -eq 0 ]] || { echo "=== [fuzz] $name FAILED (exit $status)"; exit 1; }
done
