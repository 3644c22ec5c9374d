include(CMakePackageConfigHelpers)
set(_targets mapfix_core)
foreach(_t mapfix_io mapfix_hal)
  if(TARGET ${_t})
    list(APPEND _targets ${_t})
  endif()
endforeach()
install(TARGETS ${_targets} EXPORT mapfixTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(_d apps/io hal)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_d}/include)
    install(DIRECTORY ${_d}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endforeach()
install(EXPORT mapfixTargets NAMESPACE mapfix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
configure_package_config_file(cmake/mapfixConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mapfixConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
