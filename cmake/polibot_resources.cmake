# Resources a process reads at run time: staged into the build tree with the same layout as an
# install, so the same binary finds them from build/bin, PREFIX/bin and /usr/bin (see
# onboard/core/include/polibot/core/resources.hpp). Nothing of the source tree is compiled in.
#
#   build tree      build/etc/polibot/*.yaml       build/share/polibot/...
#   make install    PREFIX/etc/polibot/*.yaml      PREFIX/share/polibot/...
#   Debian package  /etc/polibot/*.yaml (conffiles) /usr/share/polibot/...
include(GNUInstallDirs)
set(POLIBOT_STAGE_CONFIG_DIR ${CMAKE_BINARY_DIR}/etc/polibot)
set(POLIBOT_STAGE_SHARE_DIR ${CMAKE_BINARY_DIR}/share/polibot)
set(POLIBOT_INSTALL_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/polibot)
set_property(GLOBAL PROPERTY POLIBOT_CONFIG_FILES "")

# polibot_config(file...): a params file -> build/etc/polibot and <confdir>/polibot (conffile).
function(polibot_config)
  foreach(f ${ARGN})
    get_filename_component(abs ${f} ABSOLUTE)
    get_filename_component(name ${f} NAME)
    configure_file(${abs} ${POLIBOT_STAGE_CONFIG_DIR}/${name} COPYONLY)
    set_property(GLOBAL APPEND PROPERTY POLIBOT_CONFIG_FILES ${abs})
  endforeach()
endfunction()

# polibot_share(DEST subdir FILES file...): read-only data -> build/share/polibot/subdir and
# PREFIX/share/polibot/subdir.
function(polibot_share)
  cmake_parse_arguments(S "" "DEST" "FILES" ${ARGN})
  foreach(f ${S_FILES})
    get_filename_component(abs ${f} ABSOLUTE)
    get_filename_component(name ${f} NAME)
    configure_file(${abs} ${POLIBOT_STAGE_SHARE_DIR}/${S_DEST}/${name} COPYONLY)
    install(FILES ${abs} DESTINATION ${POLIBOT_INSTALL_SHARE_DIR}/${S_DEST} COMPONENT runtime)
  endforeach()
endfunction()

# Installs every polibot_config() file once all modules have declared theirs. Config files go
# to /etc/polibot when the prefix is /usr (Debian policy, and what the package ships as
# conffiles), else to PREFIX/etc/polibot; decided at install time so `cmake --install --prefix`
# and CPack both get it right. DESTDIR is honoured by file(INSTALL).
function(polibot_install_configs)
  get_property(files GLOBAL PROPERTY POLIBOT_CONFIG_FILES)
  install(CODE "
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(_polibot_confdir /etc/polibot)
    else()
      set(_polibot_confdir \"\${CMAKE_INSTALL_PREFIX}/etc/polibot\")
    endif()
    file(INSTALL ${files} DESTINATION \"\${_polibot_confdir}\")
  " COMPONENT runtime)
  set(conffiles "")
  foreach(f ${files})
    get_filename_component(name ${f} NAME)
    string(APPEND conffiles "/etc/polibot/${name}\n")
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/debian/conffiles "${conffiles}")
endfunction()

# polibot_install_programs(target...): executables a user runs -> PREFIX/bin.
function(polibot_install_programs)
  install(TARGETS ${ARGN} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endfunction()
