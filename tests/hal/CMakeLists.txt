# Extra hal tests beyond the per-area doctest executables.
# node-mavlink interop: a C++ peer program plus a node script (tests/hal/interop/); npm installs the
# pinned node-mavlink into the build tree on first run. The peer sits in interop/peer/ so the
# per-area glob (tests/hal/<area>/*.cpp) does not take it for a doctest area.
add_executable(mapfix_mavlink_interop interop/peer/mavlink_interop.cpp)
target_link_libraries(mapfix_mavlink_interop PRIVATE mapfix::hal mapfix_warnings)
add_test(NAME hal.mavlink_interop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/run_interop.sh $<TARGET_FILE:mapfix_mavlink_interop>
          ${CMAKE_BINARY_DIR}/npm-cache/mavlink-interop)
set_tests_properties(hal.mavlink_interop PROPERTIES LABELS hal TIMEOUT 300)
