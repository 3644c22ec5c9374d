# Extra hal tests beyond the per-area doctest executables.
# node-mavlink interop: a C++ peer program plus a node script (tests/hal/interop/); npm installs the
# pinned node-mavlink into the build tree on first run. The peer sits in interop/peer/ so the
# per-area glob (tests/hal/<area>/*.cpp) does not take it for a doctest area.
add_executable(mapfix_mavlink_interop interop/peer/mavlink_interop.cpp)
target_link_libraries(mapfix_mavlink_interop PRIVATE mapfix::hal mapfix_warnings)
add_test(NAME hal.mavlink_interop
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/run_interop.sh $<TARGET_FILE:mapfix_mavlink_interop>
          ${CMAKE_BINARY_DIR}/npm-cache/mavlink-interop)
# label native: it runs the peer directly and needs node/npm, so the cross run (aarch64-full) skips it.
set_tests_properties(hal.mavlink_interop PROPERTIES LABELS "hal;native" TIMEOUT 300)

# Hardware-in-the-loop: mapfix-node against an autopilot emulator on a pseudo-terminal. Label
# timing: it asserts real-time figures (1 Hz heartbeat, 30 fps pacing) that qemu cannot hold.
if(TARGET mapfix-node)
  add_executable(mapfix_node_hil hil/peer/node_hil.cpp)
  target_link_libraries(mapfix_node_hil PRIVATE mapfix::hal mapfix_warnings)
  target_compile_definitions(mapfix_node_hil PRIVATE MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}"
    MAPFIX_CASTLE_GT="${PROJECT_SOURCE_DIR}/tests/data/castle_simu/gt.csv")
  # The pose.init auto run builds its localizer database with mapfix-db next to mapfix-node.
  if(TARGET mapfix-db)
    add_dependencies(mapfix_node_hil mapfix-db)
  endif()
  add_test(NAME hal.node_hil COMMAND mapfix_node_hil $<TARGET_FILE:mapfix-node> 300)
  set_tests_properties(hal.node_hil PROPERTIES LABELS "hal;timing" TIMEOUT 180)
endif()

# mapfix-node's logic (config, pose output, ring, latency); in hil/unit/ so the area glob skips it.
if(TARGET mapfix_node_lib)
  file(GLOB _node_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hil/unit/test_*.cpp)
  add_executable(mapfix_test_hal_node ${_node_tests})
  target_link_libraries(mapfix_test_hal_node PRIVATE mapfix_test_support mapfix_node_lib mapfix_warnings)
  target_compile_definitions(mapfix_test_hal_node PRIVATE MAPFIX_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
    MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}" MAPFIX_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MAPFIX_CASTLE_GT="${PROJECT_SOURCE_DIR}/tests/data/castle_simu/gt.csv")
  add_test(NAME hal.node COMMAND mapfix_test_hal_node --no-version)
  # 12-24 s natively; the Debug ASan build runs the localizer restarts several times slower.
  set_tests_properties(hal.node PROPERTIES LABELS hal TIMEOUT 300)
endif()

