# mapfix_bench_common: what every bench program shares (timing, statistics, the JSON report of
# docs/BENCHMARKS.md, machine description, peak RSS). Allocates freely: benches are not core.
add_library(mapfix_bench_common STATIC src/report.cpp src/stats.cpp src/machine.cpp)
target_include_directories(mapfix_bench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfix_bench_common PRIVATE mapfix_warnings)
target_compile_definitions(mapfix_bench_common PRIVATE MAPFIX_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
