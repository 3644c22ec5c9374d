# mapfix-selfcheck: the README's main job until the tracker exists: geometry self-checks on the
# embedded default, a table of worst errors, non-zero exit on any failure. Core only.
add_executable(mapfix-selfcheck main.cpp checks.cpp)
target_link_libraries(mapfix-selfcheck PRIVATE mapfix::core mapfix_warnings)
install(TARGETS mapfix-selfcheck RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
