include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS meshlod EXPORT meshlodTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/meshlod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(MESHLOD_BUILD_CLI)
  install(TARGETS meshlod_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

set(MESHLOD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/meshlod)
install(EXPORT meshlodTargets NAMESPACE meshlod:: DESTINATION ${MESHLOD_CMAKE_DIR})
configure_package_config_file(cmake/meshlodConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/meshlodConfig.cmake
                              INSTALL_DESTINATION ${MESHLOD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/meshlodConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/meshlodConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/meshlodConfigVersion.cmake
        DESTINATION ${MESHLOD_CMAKE_DIR})
