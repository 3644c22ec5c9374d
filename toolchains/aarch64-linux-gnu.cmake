# Cross build for aarch64-linux-gnu with Debian's g++-aarch64-linux-gnu and multiarch packages:
# `scripts/deps.sh cross multiarch` (dpkg --add-architecture arm64; libgpiod-dev:arm64,
# libcamera-dev:arm64, libpng-dev:arm64, zlib1g-dev:arm64). Preset `aarch64-full` builds hal/ and
# apps/ with it; `aarch64` builds core only.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Search the cross toolchain's own tree, then Debian's multiarch tree (/usr/lib/aarch64-linux-gnu,
# arch-independent headers such as Eigen's), never the host's libraries or CMake packages.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_IGNORE_PATH /usr/lib/x86_64-linux-gnu /lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu/cmake)
set(CMAKE_LIBRARY_PATH /usr/lib/aarch64-linux-gnu /lib/aarch64-linux-gnu)
# pkg-config (the host program) reads only the arm64 .pc files: LIBDIR replaces its default search
# path, and a PKG_CONFIG_PATH from the caller's environment must not add the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} /)

# ctest runs the cross-built tests through user-mode QEMU, with the loader that matches the C library
# the tests load (scripts/qemu-aarch64.sh says why that matters).
get_filename_component(MAPFIX_QEMU_AARCH64 "${CMAKE_CURRENT_LIST_DIR}/../scripts/qemu-aarch64.sh" ABSOLUTE)
set(CMAKE_CROSSCOMPILING_EMULATOR "${MAPFIX_QEMU_AARCH64}")
