#!/usr/bin/env bash
# ctest driver of the node-mavlink interop test: installs the pinned node-mavlink (package-lock.json)
# into a cache folder of the build tree when missing, then runs interop.js. No node, no npm, or no
# registry: the test FAILS with the reason (it never passes without having compared anything).
#   run_interop.sh PEER_PROGRAM CACHE_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
peer=$1
cache=$2
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "FAIL: '$tool' not found: the interop test needs node >= 18 and npm"; exit 1; }
done
if [[ ! -d $cache/node_modules/node-mavlink ]] || ! cmp -s "$here/package-lock.json" "$cache/package-lock.json"; then
  mkdir -p "$cache"
  cp "$here/package.json" "$here/package-lock.json" "$cache/"
  echo "installing node-mavlink into $cache (npm ci)"
  if ! (cd "$cache" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "FAIL: npm ci could not install node-mavlink (registry unreachable?)"
    exit 1
  fi
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
node "$here/interop.js" "$peer" "$cache" "$work"
