# Line-feature extraction against OpenCV (Canny alone, FastLineDetector, LSD) on the reference frames,
# single-threaded, medians over repeated runs in the same process; repeatability on the cube sequence;
# and the feature pictures of docs/IMAGE_PIPELINE.md (PNG through libpng).
find_package(OpenCV REQUIRED COMPONENTS core imgproc ximgproc imgcodecs)
find_package(PNG REQUIRED)
add_executable(mapfix-bench-line-features main.cpp)
target_include_directories(mapfix-bench-line-features SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mapfix-bench-line-features PRIVATE mapfix::core ${OpenCV_LIBS} PNG::PNG mapfix_warnings)
target_compile_definitions(mapfix-bench-line-features PRIVATE
  MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}")
