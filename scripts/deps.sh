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
  # arm64 libraries for the aarch64-full cross build of hal/ and apps/ (Debian multiarch; with the
  # cross group's compiler). The arm64 architecture is added to dpkg first when it is missing.
  [multiarch]="libgpiod-dev:arm64 libcamera-dev:arm64 libpng-dev:arm64 zlib1g-dev:arm64"
)

wanted=()
for g in "$@"; do
  [[ -n "${groups[$g]+x}" ]] || { echo "deps.sh: unknown group '$g' (known: ${!groups[*]})" >&2; exit 2; }
  read -r -a pkgs <<<"${groups[$g]}"
  wanted+=("${pkgs[@]}")
done

missing=()
native=$(dpkg --print-architecture)
for p in "${wanted[@]}"; do
  # The architecture named (native, else "all"): once the multiarch group's arm64 copy of a library
  # is installed, a bare name matches both and prints two statuses.
  if [[ $p == *:* ]]; then
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  else
    status=$(dpkg-query -W -f='${Status}' "$p:$native" 2>/dev/null || dpkg-query -W -f='${Status}' "$p:all" 2>/dev/null || true)
  fi
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "deps.sh: installing ${missing[*]}"
sudo_cmd=()
[[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
for p in "${missing[@]}"; do
  arch=${p##*:}
  [[ "$p" == *:* ]] || continue
  if [[ "$arch" != "$(dpkg --print-architecture)" ]] && ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
    echo "deps.sh: dpkg --add-architecture $arch"
    "${sudo_cmd[@]}" dpkg --add-architecture "$arch"
  fi
done
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
