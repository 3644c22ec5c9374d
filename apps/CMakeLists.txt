# apps/: command-line programs. apps/io is the allocating loader library (mapfix::io: model files,
# image files, CSV) that programs and tests share; every other folder with a CMakeLists.txt is a
# program (apps/<name>/). Adding a program never needs an edit here.
add_subdirectory(io)
file(GLOB _apps LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_app ${_apps})
  if(NOT _app STREQUAL "io" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_app}/CMakeLists.txt)
    add_subdirectory(${_app})
  endif()
endforeach()
