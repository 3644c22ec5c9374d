cmake_minimum_required(VERSION 3.20)
project(mapfix VERSION 0.1.0 DESCRIPTION "Map-based camera localization for UAVs" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every program, test and benchmark lands in <build>/bin, so scripts name one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Layers: core is always built (it is what the companion boards run); the rest is optional so a
# cross build of the core alone needs nothing but the cross compiler and Eigen's headers.
option(MAPFIX_BUILD_HAL "Build hal/ (devices: camera, GPIO, UART, MAVLink)" ON)
option(MAPFIX_BUILD_APPS "Build apps/ (command-line programs, file loaders)" ON)
option(MAPFIX_BUILD_TESTS "Build tests/ (doctest, run by ctest)" ON)
option(MAPFIX_BUILD_BENCH "Build bench/ (needs OpenCV and ViSP for the comparisons)" OFF)
option(MAPFIX_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(MAPFIX_WERROR "Treat warnings in project code as errors" ON)

include(cmake/MapfixWarnings.cmake)

# Debian's visp-images-data (scripts/deps.sh data): the reference data sets tests and benches use.
set(MAPFIX_VISP_DATA "/usr/share/visp-images-data/ViSP-images" CACHE PATH "ViSP data sets")
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(core)
if(MAPFIX_BUILD_HAL)
  add_subdirectory(hal)
endif()
if(MAPFIX_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(MAPFIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAPFIX_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(MAPFIX_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/MapfixInstall.cmake)
