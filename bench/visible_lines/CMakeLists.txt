# Visible-line computation (core/include/mapfix/model/visible_lines.hpp): the Castle-simu model at
# its 40 ground-truth poses and a generated 100k-triangle city block, medians over repeated runs.
add_executable(mapfix-bench-visible-lines main.cpp)
target_link_libraries(mapfix-bench-visible-lines PRIVATE mapfix::core mapfix_io mapfix_bench_common mapfix_warnings)
target_compile_definitions(mapfix-bench-visible-lines PRIVATE
  MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}")
