# The space resections (core/include/mapfix/resection) against OpenCV's solvePnP (ITERATIVE, SQPNP)
# and solvePnPRefineLM on the same random problems in the same run; L2L and P2L timings.
if(NOT OpenCV_FOUND)
  message(STATUS "bench/resection: no OpenCV, skipped")
  return()
endif()
add_executable(mapfix-bench-resection main.cpp)
target_include_directories(mapfix-bench-resection SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mapfix-bench-resection PRIVATE mapfix::core ${OpenCV_LIBS} mapfix_bench_common mapfix_warnings)
