add_executable(mapfix-locate main.cpp)
target_link_libraries(mapfix-locate PRIVATE mapfix_io mapfix::core mapfix_warnings)
