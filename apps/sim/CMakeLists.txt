# mapfix-sim: synthetic frames with ground truth from the built-in scenes (docs/SIMULATOR.md).
add_executable(mapfix-sim main.cpp sim_args.cpp sim_run.cpp sim_overlay.cpp)
target_link_libraries(mapfix-sim PRIVATE mapfix_io mapfix_warnings)
install(TARGETS mapfix-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
