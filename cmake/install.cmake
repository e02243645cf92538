include(CMakePackageConfigHelpers)
install(TARGETS lyapcert EXPORT lyapcertTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lyapcert DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/include/lyapcert/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lyapcert)
install(EXPORT lyapcertTargets NAMESPACE lyapcert:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lyapcert)
configure_package_config_file(cmake/lyapcertConfig.cmake.in
  ${CMAKE_BINARY_DIR}/lyapcertConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lyapcert)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/lyapcertConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/lyapcertConfig.cmake ${CMAKE_BINARY_DIR}/lyapcertConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lyapcert)
install(TARGETS lyapcert_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
