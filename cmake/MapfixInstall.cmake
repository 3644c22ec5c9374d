include(CMakePackageConfigHelpers)
# The core is the installable product (firmware projects link it). hal/ is exported once its
# device libraries can be found by consumers too; apps/io is internal to the programs.
set(_targets mapfix_core)
install(TARGETS ${_targets} EXPORT mapfixTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mapfixTargets NAMESPACE mapfix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
configure_package_config_file(cmake/mapfixConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mapfixConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mapfixConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mapfix)
