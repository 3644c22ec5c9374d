# bench/: every folder with a CMakeLists.txt is one benchmark program (bench/<name>/), plus
# bench/common (mapfix_bench_common: timing, statistics, the --json report). They compare against
# OpenCV and ViSP in the same run; a cross build usually has neither, so each is looked up once here,
# quietly, and a bench that needs one returns early without it (bench/pipeline then still builds and
# runs under qemu as a functional check).
find_package(OpenCV QUIET COMPONENTS core imgproc ximgproc imgcodecs calib3d)
find_package(VISP QUIET COMPONENTS visp_core visp_mbt visp_io visp_klt)
message(STATUS "bench: OpenCV ${OpenCV_FOUND}, ViSP ${VISP_FOUND} (benches needing a missing one are skipped)")

add_subdirectory(common)
file(GLOB _benches LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_b ${_benches})
  if(NOT _b STREQUAL "common" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_b}/CMakeLists.txt)
    add_subdirectory(${_b})
  endif()
endforeach()
