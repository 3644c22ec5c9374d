# Absolute localization evaluation (docs/LOCALIZATION.md): Castle-simu with no prior pose, and the
# truth tables of seed 7.10/7.11 on generated rooms and an outdoor block.
# One source per line, so that branches adding a file do not conflict.
add_executable(mapfix-locate-eval
  main.cpp
  castle.cpp
  castle_funnel.cpp
  rooms.cpp
  rooms_funnel.cpp
  rooms_lost.cpp
  rooms_order.cpp
  similarity_causes.cpp
  block.cpp
  block_corners.cpp
  block_map_error.cpp
  block_truth.cpp
  truth.cpp
  trace.cpp
  line_misses.cpp
  matched_lines.cpp
  nees.cpp)
target_link_libraries(mapfix-locate-eval PRIVATE mapfix::core mapfix_io mapfix_warnings)
target_compile_definitions(mapfix-locate-eval PRIVATE MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}"
  MAPFIX_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
