#!/bin/sh
# qemu-aarch64 with the dynamic loader that matches the C library the program will load.
# With Debian's arm64 multiarch packages installed (libc6:arm64, pulled in by `scripts/deps.sh
# multiarch`), the libraries resolve to /lib/aarch64-linux-gnu whatever the -L prefix, so the loader
# must come from there too: `-L /usr/aarch64-linux-gnu` paired the cross toolchain's ld.so
# (libc6-arm64-cross) with the multiarch libc.so.6 of another build, and every program that starts a
# thread then spun for ever in pthread_create (the two glibc builds disagree on the loader's data
# layout). Without the multiarch libc, the cross toolchain's tree is the only one and is used whole.
if [ -e /lib/ld-linux-aarch64.so.1 ] && [ -e /lib/aarch64-linux-gnu/libc.so.6 ]; then
  prefix=/
else
  prefix=/usr/aarch64-linux-gnu
fi
exec qemu-aarch64 -L "$prefix" "$@"
