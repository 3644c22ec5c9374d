#!/usr/bin/env bash
# The README's main job on the embedded default (no hardware): builds the release preset and runs
# the main job. Installs missing Debian packages first.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${MAPFIX_JOBS:-$(nproc)}
scripts/deps.sh build io data hal
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
build/release/bin/mapfix-selfcheck "$@"
