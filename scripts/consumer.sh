#!/usr/bin/env bash
# Install the release build into a temporary prefix and build a separate project against it with
# find_package(mapfix) (tests/consumer), then run it.
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
echo "=== [install] find_package(mapfix) from a separate project"
cmake --install build/release --prefix "$prefix/install" >/dev/null
cmake -S tests/consumer -B "$prefix/build" -DCMAKE_PREFIX_PATH="$prefix/install" >/dev/null
cmake --build "$prefix/build" >/dev/null
"$prefix/build/consumer"
