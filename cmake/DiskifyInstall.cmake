# Installs the library, headers, tools and a CMake package so that
#   find_package(Diskify) + target_link_libraries(app diskify::diskify)
# works after `cmake --install`.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS diskify EXPORT DiskifyTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/diskify DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT DiskifyTargets NAMESPACE diskify:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Diskify)
configure_package_config_file(cmake/DiskifyConfig.cmake.in
  ${PROJECT_BINARY_DIR}/DiskifyConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Diskify)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/DiskifyConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/DiskifyConfig.cmake ${PROJECT_BINARY_DIR}/DiskifyConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Diskify)
