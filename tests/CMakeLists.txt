# Tests: tests/<layer>/<area>/test_*.cpp becomes one doctest executable per area, named
# mapfix_test_<layer>_<area> and labelled <layer>, so `ctest -L core` runs what the cross builds
# run under qemu. Adding a test file never needs an edit here.
find_package(doctest REQUIRED)

# OBJECT, not STATIC: the allocation counter's __wrap_malloc must be in every test program whatever
# the test itself references, or a core archive that calls malloc (Eigen's unused aligned-malloc
# helpers in a Debug build) fails to link against the --wrap below.
add_library(mapfix_test_support OBJECT support/doctest_main.cpp support/alloc_counter.cpp)
target_include_directories(mapfix_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(mapfix_test_support PUBLIC doctest::doctest PRIVATE mapfix_warnings)
# Count every malloc family call made from statically linked code (core and the tests), on top of
# the replaced global operator new: see support/alloc_counter.cpp.
set(MAPFIX_ALLOC_WRAP "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign")
target_link_options(mapfix_test_support INTERFACE ${MAPFIX_ALLOC_WRAP})

# MAPFIX_VISP_DATA (top-level CMakeLists.txt): tests that need it skip with a message if absent.

function(mapfix_add_test_area layer area)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/${area}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  set(_name mapfix_test_${layer}_${area})
  add_executable(${_name} ${_srcs})
  target_link_libraries(${_name} PRIVATE mapfix_test_support mapfix::core mapfix_warnings)
  if(NOT layer STREQUAL "core")
    foreach(_lib mapfix_io mapfix_hal)
      if(TARGET ${_lib})
        target_link_libraries(${_name} PRIVATE ${_lib})
      endif()
    endforeach()
  endif()
  target_compile_definitions(${_name} PRIVATE
    MAPFIX_VISP_DATA="${MAPFIX_VISP_DATA}"
    MAPFIX_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_test(NAME ${layer}.${area} COMMAND ${_name} --no-version)
  set_tests_properties(${layer}.${area} PROPERTIES LABELS ${layer} TIMEOUT 600)
endfunction()

set(_layers core)
if(MAPFIX_BUILD_APPS)
  list(APPEND _layers io apps)
endif()
if(MAPFIX_BUILD_HAL)
  list(APPEND _layers hal)
endif()
foreach(_layer ${_layers})
  file(GLOB _areas LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${_layer} ${CMAKE_CURRENT_SOURCE_DIR}/${_layer}/*)
  foreach(_area ${_areas})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_layer}/${_area})
      mapfix_add_test_area(${_layer} ${_area})
    endif()
  endforeach()
endforeach()

# Test areas that run the command-line programs (found next to the test in <build>/bin) build them
# first, so `cmake --build --target <test>` alone gives a runnable test.
foreach(_pair "io_track:mapfix-track" "apps_locate:mapfix-db,mapfix-locate,mapfix-track"
              "apps_sim:mapfix-sim" "apps_eval:mapfix-eval" "apps_track:mapfix-track-floor,mapfix-track,mapfix-db")
  string(REPLACE ":" ";" _pair "${_pair}")
  list(GET _pair 0 _test)
  list(GET _pair 1 _programs)
  string(REPLACE "," ";" _programs "${_programs}")
  foreach(_program ${_programs})
    if(TARGET mapfix_test_${_test} AND TARGET ${_program})
      add_dependencies(mapfix_test_${_test} ${_program})
    endif()
  endforeach()
endforeach()

# Extra per-layer test wiring (fuzz corpora replay, pseudo-terminal tests, node interop) lives
# beside the tests it drives.
foreach(_layer ${_layers})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_layer}/CMakeLists.txt)
    add_subdirectory(${_layer})
  endif()
endforeach()
