# hal/: devices (camera, GPIO, UART, MAVLink, clock). Every backend that needs a system library is
# optional: when its package is missing the layer still builds, the backend's source compiles to
# nothing, and open() of that backend returns -ENOTSUP (docs/HAL.md).
mapfix_add_layer(hal)
target_link_libraries(mapfix_hal PUBLIC mapfix::core)
find_package(Threads REQUIRED)
target_link_libraries(mapfix_hal PUBLIC Threads::Threads)
# openpty() (tests and the pseudo-terminal path of the UART) lives in libutil on glibc < 2.34.
include(CheckLibraryExists)
check_library_exists(util openpty "" MAPFIX_HAVE_LIBUTIL)
if(MAPFIX_HAVE_LIBUTIL)
  target_link_libraries(mapfix_hal PUBLIC util)
endif()

# OFF leaves the libcamera backend out even when the package is there: under qemu-user every binary
# that links libcamera spins at start-up (docs/HAL.md), so the qemu test build turns it off to run
# the camera, UART and node tests; a board build keeps it.
option(MAPFIX_WITH_LIBCAMERA "Build the libcamera camera backend when libcamera is found" ON)
find_package(PkgConfig)
set(MAPFIX_HAVE_GPIOD 0)
set(MAPFIX_HAVE_LIBCAMERA 0)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(GPIOD IMPORTED_TARGET libgpiod>=1.6)
  if(MAPFIX_WITH_LIBCAMERA)
    pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)
  endif()
endif()
if(GPIOD_FOUND)
  if(GPIOD_VERSION VERSION_GREATER_EQUAL 2.0)
    message(STATUS "hal: libgpiod ${GPIOD_VERSION} has the 2.x API; the GPIO backend needs 1.6 and is disabled")
  else()
    set(MAPFIX_HAVE_GPIOD 1)
    target_link_libraries(mapfix_hal PRIVATE PkgConfig::GPIOD)
    message(STATUS "hal: GPIO backend with libgpiod ${GPIOD_VERSION}")
  endif()
else()
  message(STATUS "hal: libgpiod not found (Debian: libgpiod-dev); GPIO trigger/strobe disabled, null backend only")
endif()
if(LIBCAMERA_FOUND)
  set(MAPFIX_HAVE_LIBCAMERA 1)
  target_link_libraries(mapfix_hal PRIVATE PkgConfig::LIBCAMERA)
  message(STATUS "hal: libcamera ${LIBCAMERA_VERSION} camera backend")
elseif(NOT MAPFIX_WITH_LIBCAMERA)
  message(STATUS "hal: MAPFIX_WITH_LIBCAMERA=OFF; the libcamera camera backend is disabled")
else()
  message(STATUS "hal: libcamera not found (Debian: libcamera-dev); the libcamera camera backend is disabled")
endif()
target_compile_definitions(mapfix_hal PUBLIC
  MAPFIX_HAVE_GPIOD=${MAPFIX_HAVE_GPIOD} MAPFIX_HAVE_LIBCAMERA=${MAPFIX_HAVE_LIBCAMERA})
