# bench/: every folder with a CMakeLists.txt is one benchmark program (bench/<name>/). They compare
# against OpenCV and ViSP in the same run, so those are required here and nowhere else.
file(GLOB _benches LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_b ${_benches})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_b}/CMakeLists.txt)
    add_subdirectory(${_b})
  endif()
endforeach()
