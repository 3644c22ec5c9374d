# mapfix-eval: accuracy and latency of a poses CSV against ground truth (docs/EVAL.md).
add_executable(mapfix-eval main.cpp)
target_link_libraries(mapfix-eval PRIVATE mapfix_io mapfix_warnings)
install(TARGETS mapfix-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
