# The ViSP anchor: Debian's ViSP 3.5 vpMbGenericTracker (edge, edge+KLT) on the reference data sets,
# written in mapfix-track's CSV format so mapfix-eval scores both the same way. visp_run (the data
# sets and a frame-by-frame tracker) is a library so bench/pipeline interleaves ViSP with ours.
if(NOT VISP_FOUND)
  message(STATUS "bench/visp_baseline: no ViSP; skipped")
  return()
endif()
add_library(mapfix_bench_visp STATIC visp_run.cpp)
target_include_directories(mapfix_bench_visp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(mapfix_bench_visp SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(mapfix_bench_visp PUBLIC ${VISP_LIBRARIES} PRIVATE mapfix_warnings)
add_executable(mapfix-bench-visp main.cpp)
target_link_libraries(mapfix-bench-visp PRIVATE mapfix_bench_visp mapfix_bench_common mapfix_warnings)
