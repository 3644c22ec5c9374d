#!/usr/bin/env bash
# Install the Debian packages a task needs, only when missing: idempotent, and `apt-get update`
# runs only when something has to be installed. Usage: scripts/deps.sh GROUP [GROUP...]
set -euo pipefail

declare -A groups=(
  [build]="cmake make g++ pkg-config libeigen3-dev doctest-dev"
  [io]="libpng-dev"
  [data]="visp-images-data"
  [hal]="libgpiod-dev libcamera-dev"
  [cross]="g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user"
  [fuzz]="clang libclang-rt-14-dev"
  [bench]="libopencv-dev libopencv-contrib-dev libvisp-dev"
  [node]="nodejs npm"
)

wanted=()
for g in "$@"; do
  [[ -n "${groups[$g]+x}" ]] || { echo "deps.sh: unknown group '$g' (known: ${!groups[*]})" >&2; exit 2; }
  read -r -a pkgs <<<"${groups[$g]}"
  wanted+=("${pkgs[@]}")
done

missing=()
for p in "${wanted[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "deps.sh: installing ${missing[*]}"
sudo_cmd=()
[[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
