# Line-feature extraction against OpenCV (Canny alone, FastLineDetector, LSD) on the reference frames,
# single-threaded, medians over repeated runs in the same process; repeatability on the cube sequence;
# and the feature pictures of docs/IMAGE_PIPELINE.md (PNG through libpng).
find_package(PNG QUIET)
if(NOT OpenCV_FOUND OR NOT PNG_FOUND)
  message(STATUS "bench/line_features: needs OpenCV (with ximgproc) and libpng; skipped")
  return()
endif()
add_executable(mapfix-bench-line-features main.cpp)
target_include_directories(mapfix-bench-line-features SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mapfix-bench-line-features PRIVATE mapfix::core mapfix_bench_common ${OpenCV_LIBS} PNG::PNG
  mapfix_warnings)
target_compile_definitions(mapfix-bench-line-features PRIVATE
  MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}")
