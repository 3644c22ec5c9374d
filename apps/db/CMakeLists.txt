add_executable(mapfix-db main.cpp)
target_link_libraries(mapfix-db PRIVATE mapfix_io mapfix::core mapfix_warnings)
