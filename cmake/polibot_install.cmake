# Install rules and the Debian package (`make install PREFIX=...`, `make package`).
#   PREFIX/bin/polibot-*            the processes and tools a user runs (benchmarks stay in build/)
#   PREFIX/etc/polibot/*.yaml       params (to /etc/polibot when PREFIX is /usr: conffiles)
#   PREFIX/share/polibot/           data, models, scenarios, CAN DBC, LCM types jar, demo scripts
#   PREFIX/lib/systemd/system/      one unit per process, polibot.target for the stack
polibot_install_configs()

polibot_install_programs(polibot-candecode polibot-canplay polibot-terrain
  polibot-demo-monitor)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/tools/lcm-spy DESTINATION ${CMAKE_INSTALL_BINDIR}
  RENAME polibot-lcm-spy COMPONENT runtime)
install(FILES ${POLIBOT_JAVA_DIR}/polibot_lcmtypes.jar ${POLIBOT_JAVA_DIR}/polibot_spycheck.jar
  DESTINATION ${POLIBOT_INSTALL_SHARE_DIR}/java COMPONENT runtime)
polibot_share(DEST can FILES firmware/can/polibot.dbc)
foreach(_script make_stack.sh run_demo.sh zstd_logger.sh)   # staged too: the build tree runs them from share/
  configure_file(${CMAKE_SOURCE_DIR}/tools/demo/${_script} ${POLIBOT_STAGE_SHARE_DIR}/demo/${_script}
    COPYONLY)
  install(PROGRAMS ${CMAKE_SOURCE_DIR}/tools/demo/${_script}
    DESTINATION ${POLIBOT_INSTALL_SHARE_DIR}/demo COMPONENT runtime)
endforeach()
file(GLOB _units CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/deploy/systemd/*)
install(FILES ${_units} DESTINATION lib/systemd/system COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/tools/deploy/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
  RENAME README.deploy.md COMPONENT runtime)

# ---- Debian package (CPack) -------------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME polibot)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Polibot onboard stack maintainers <polibot@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Onboard autonomy stack for the Polibot tracked rover (LCM, SocketCAN, HAPF planner)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)          # polibot_<version>_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)                         # configs go to the absolute /etc/polibot
set(CPACK_STRIP_FILES ON)
# Shared-library dependencies from dpkg-shlibdeps, plus what the programs run but do not link.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "liblcm-bin, liblcm-java, libjchart2d-java, default-jre-headless | java-runtime-headless, can-utils, iproute2, python3, python3-yaml, zstd")
# polibot-campaign: the report's PNG page and the Slurm backend.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-matplotlib, slurm-client")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The .deb is the rover runtime; the libraries and headers (component dev) come with make install.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime)
set(CPACK_COMPONENTS_GROUPING ALL_COMPONENTS_IN_ONE)
include(CPack)

# ---- the algorithm libraries, for `find_package(polibot)` (component dev; not in the .deb) ----
# Pure libraries only (no LCM, no CAN I/O): CAN codec, core (params, clocks, containers, world,
# resources), suspension geometry / model / sinkage, maps (DTM, MovingAI, Mars terrain), HAPF
# planner, proprioceptive features and classifier.
set(POLIBOT_EXPORTED_LIBS polibot_can_codec polibot_core polibot_geometry polibot_suspension_model
  polibot_sinkage polibot_msgs_view polibot_maps polibot_planner polibot_proprio polibot_opencv)
install(TARGETS ${POLIBOT_EXPORTED_LIBS} EXPORT polibotTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
foreach(_dir firmware/can onboard/core onboard/msgs onboard/maps onboard/suspension onboard/planner
    onboard/proprio)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${_dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    COMPONENT dev)
endforeach()
install(EXPORT polibotTargets NAMESPACE polibot:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polibot
  COMPONENT dev)
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/polibotConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/polibotConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polibot)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/polibotConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/polibotConfig.cmake
  ${CMAKE_BINARY_DIR}/cmake/polibotConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/polibot COMPONENT dev)
