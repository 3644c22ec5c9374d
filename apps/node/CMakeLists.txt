# mapfix-node: the companion-board program (docs/HAL.md). The node's logic is a small library so
# tests/hal can test it without running the program. It links mapfix_io for the simulator's scenes
# and the tracker's model files (allocating side, used at start-up only).
add_library(mapfix_node_lib STATIC src/json.cpp src/node_config.cpp src/pose_output.cpp src/link.cpp src/node.cpp
  src/sim_renderer.cpp src/tracker_source.cpp src/node_setup.cpp)
target_include_directories(mapfix_node_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mapfix_node_lib PUBLIC mapfix::hal mapfix::core mapfix_io PRIVATE mapfix_warnings)
add_executable(mapfix-node src/main.cpp)
target_link_libraries(mapfix-node PRIVATE mapfix_node_lib mapfix_warnings)
