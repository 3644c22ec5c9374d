add_executable(mapfix-track main.cpp track_cli.cpp overlay.cpp alloc_count.cpp)
target_link_libraries(mapfix-track PRIVATE mapfix_io mapfix::core mapfix_warnings)
# mapfix-track-floor: the best pose a perturbed map allows at the truth (docs/TRACKER.md).
add_executable(mapfix-track-floor floor.cpp)
target_link_libraries(mapfix-track-floor PRIVATE mapfix_io mapfix::core mapfix_warnings)
