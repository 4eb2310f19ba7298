# `cmake --install build --prefix P`: the libraries, the public headers under include/telewalk/, the
# telewalk tool, the robot models and configs under share/telewalk/, and a package config so that
# another project does `find_package(telewalk 0.2 REQUIRED)` and links telewalk::solvers,
# telewalk::control, telewalk::runtime, ... Simbody is a private dependency of telewalk::sim: nothing
# public includes it (a static build still lists its libraries for the final link).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TELEWALK_LAYERS io model trajectory estimation control teleop sim runtime)
set(_targets telewalk_solvers)
foreach(layer ${TELEWALK_LAYERS})
  if(TARGET telewalk_${layer})
    list(APPEND _targets telewalk_${layer})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/telewalk/${layer}
            FILES_MATCHING PATTERN "*.hpp")
  endif()
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/solvers/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/telewalk/solvers
        FILES_MATCHING PATTERN "*.hpp")
install(TARGETS ${_targets} EXPORT telewalkTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS telewalk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Data: the robots and configs; the view's page and the plot script, which the tool finds under
# share/telewalk/ beside its bin/ (runtime/assets.hpp).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/config DESTINATION ${CMAKE_INSTALL_DATADIR}/telewalk)
install(FILES ${PROJECT_SOURCE_DIR}/src/apps/view/index.html ${PROJECT_SOURCE_DIR}/src/apps/view/view.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/telewalk/src/apps/view)
install(FILES ${PROJECT_SOURCE_DIR}/src/apps/plot/plot_log.py DESTINATION ${CMAKE_INSTALL_DATADIR}/telewalk/src/apps/plot)
install(FILES ${PROJECT_SOURCE_DIR}/docs/robot_protocol.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)

set(TELEWALK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/telewalk)
install(EXPORT telewalkTargets NAMESPACE telewalk:: DESTINATION ${TELEWALK_INSTALL_CMAKEDIR})
set(TELEWALK_SHARED ${BUILD_SHARED_LIBS})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/telewalkConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/telewalkConfig.cmake
                              INSTALL_DESTINATION ${TELEWALK_INSTALL_CMAKEDIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may break the API, so 0.2 accepts 0.2.* only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/telewalkConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/telewalkConfig.cmake ${PROJECT_BINARY_DIR}/telewalkConfigVersion.cmake
        DESTINATION ${TELEWALK_INSTALL_CMAKEDIR})
