# The ViSP anchor: Debian's ViSP 3.5 vpMbGenericTracker (edge, edge+KLT) on the reference data sets,
# written in mapfix-track's CSV format so mapfix-eval scores both the same way.
find_package(VISP REQUIRED COMPONENTS visp_core visp_mbt visp_io visp_klt)
add_executable(mapfix-bench-visp main.cpp)
target_include_directories(mapfix-bench-visp SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
target_link_libraries(mapfix-bench-visp PRIVATE ${VISP_LIBRARIES} mapfix_warnings)
