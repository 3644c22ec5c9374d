#!/bin/bash
# scripts/sanitize_tile_loader.sh thread|address RELEASE_BUILD_DIR OUT_DIR
# The tile loader's threads under ThreadSanitizer (or ASan + UBSan) without a whole sanitizer build
# (the 2-core boards' builders take most of an hour for one): the code the loader thread and the
# frame thread share (io::TileLoader, io::AutoStart, io::TileReloader and its index reader,
# io::FrameLocator, node::TrackerPoseSource) and tests/hal/hil/unit/test_node_tile_loader.cpp are compiled with the
# sanitizer; core, hal and the other io / node files are linked from a release build (which needs
# the target mapfix_test_hal_node built). Races or errors inside those uninstrumented parts are not
# seen. Prints the test's result; exit status: the test's.
#   cmake --build build/rel --target mapfix_test_hal_node && scripts/sanitize_tile_loader.sh thread build/rel build/tsan-tiles
set -euo pipefail
[ $# -eq 3 ] && { [ "$1" = thread ] || [ "$1" = address ]; } || { sed -n 2p "$0"; exit 2; }
S=$(cd "$(dirname "$0")/.." && pwd)
B=$(cd "$2" && pwd)
mkdir -p "$3" && cd "$3"
SAN="-fsanitize=$1"
[ "$1" = address ] && SAN="-fsanitize=address,undefined -fno-sanitize-recover=all"
FLAGS="$SAN -O1 -g -fno-omit-frame-pointer -std=c++17 -DNDEBUG -I$S/tests/support -I$S/apps/node/src -I$S/hal/include
  -I$S/core/include -I$S/apps/io/include -isystem /usr/include/eigen3 -DMAPFIX_CASTLE_GT=\"$S/tests/data/castle_simu/gt.csv\"
  -DMAPFIX_DOCS_DIR=\"$S/docs\" -DMAPFIX_TEST_DATA=\"$S/tests/hal/data\"
  -DMAPFIX_VISP_DATA=\"/usr/share/visp-images-data/ViSP-images\""
for f in apps/io/src/tile_loader.cpp apps/io/src/auto_start.cpp apps/io/src/tile_reloader.cpp apps/io/src/locate_frames.cpp \
         apps/io/src/locate_tile_index.cpp \
         apps/node/src/tracker_source.cpp tests/hal/hil/unit/test_node_tile_loader.cpp tests/support/doctest_main.cpp \
         tests/support/alloc_counter.cpp; do
  c++ $FLAGS -c "$S/$f" -o "$(basename "$f" .cpp).o"
done
# The link line of mapfix_test_hal_node (tests/CMakeLists.txt: the allocation counter's --wrap).
c++ $SAN -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign ./*.o \
  -o test_tile_loader "$B/apps/node/libmapfix_node_lib.a" "$B/hal/libmapfix_hal.a" -lutil -lgpiod -lcamera \
  -lcamera-base "$B/apps/io/libmapfix_io.a" "$B/core/libmapfix_core.a" -lpng -lz -lpthread
./test_tile_loader --no-version 2>&1 | grep -v '^  \(loaded\|missing\) \|^mapfix-node: '
