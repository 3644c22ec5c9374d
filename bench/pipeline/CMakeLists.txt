# mapfix-bench-pipeline: stage breakdown, end-to-end track() against ViSP's edge tracker in the same
# run, heap allocations per frame and peak RSS, the node's two threads against one. Builds without
# ViSP (cross builds: then it runs as a functional check without the anchor).
add_executable(mapfix-bench-pipeline main.cpp sequences.cpp stages.cpp ${PROJECT_SOURCE_DIR}/apps/track/alloc_count.cpp)
target_link_libraries(mapfix-bench-pipeline PRIVATE mapfix_io mapfix::core mapfix_bench_common mapfix_warnings)
target_compile_definitions(mapfix-bench-pipeline PRIVATE MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}"
  MAPFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(mapfix-bench-pipeline PRIVATE ${PROJECT_SOURCE_DIR}/apps/track)
if(VISP_FOUND)
  target_link_libraries(mapfix-bench-pipeline PRIVATE mapfix_bench_visp)
  target_compile_definitions(mapfix-bench-pipeline PRIVATE MAPFIX_BENCH_HAVE_VISP=1)
endif()
# (d) needs the node's library (apps/node, which needs hal/).
if(TARGET mapfix_node_lib)
  target_sources(mapfix-bench-pipeline PRIVATE node_runner.cpp)
  target_link_libraries(mapfix-bench-pipeline PRIVATE mapfix_node_lib)
  target_compile_definitions(mapfix-bench-pipeline PRIVATE MAPFIX_BENCH_HAVE_NODE=1)
endif()
