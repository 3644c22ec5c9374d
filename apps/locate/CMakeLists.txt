add_executable(mapfix-locate main.cpp locate_overlay.cpp)
target_link_libraries(mapfix-locate PRIVATE mapfix_io mapfix::core mapfix_warnings)
