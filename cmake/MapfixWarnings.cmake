# Warnings for project code only: third-party headers (Eigen, doctest) come in as SYSTEM
# includes through their imported targets, so -Werror never trips on them.
add_library(mapfix_warnings INTERFACE)
target_compile_options(mapfix_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat -Wformat-security -Wimplicit-fallthrough)
if(MAPFIX_WERROR)
  target_compile_options(mapfix_warnings INTERFACE -Werror)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  # GCC on 32-bit ARM notes every ABI change of passing structs with doubles; not actionable.
  target_compile_options(mapfix_warnings INTERFACE -Wno-psabi)
endif()

# mapfix_add_layer(NAME DIR): one library per layer, sources globbed per folder so that adding a
# file under src/ never needs an edit here.
function(mapfix_add_layer name)
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(mapfix_${name} ${_srcs})
  add_library(mapfix::${name} ALIAS mapfix_${name})
  set_target_properties(mapfix_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(mapfix_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(mapfix_${name} PRIVATE $<BUILD_INTERFACE:mapfix_warnings>)
endfunction()
