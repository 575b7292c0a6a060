# Install rules and CPack Debian packages (`cpack -G DEB` in the build tree). Every installed
# file belongs to exactly one package (dpkg refuses to install two packages that ship the same
# path; tests/packaging checks it):
#   common       -> firefleet-common       (Architecture: all) /etc/firefleet/firefleet_local.xml
#                                          (the default Fast DDS profile, a conffile),
#                                          /usr/share/firefleet/{profiles,models,arenas}/ (the
#                                          shipped profile, the multi-host template, the MADQN
#                                          models, the Robotarium arena)
#   uav_agent    -> firefleet-uav-agent    /usr/bin/uav_agent, firefleet-uav-agent@.service,
#                                          /etc/firefleet/uav_agent.env
#   fire_server  -> firefleet-fire-server  /usr/bin/fire_server, firefleet-fire-server.service,
#                                          /etc/firefleet/fire_server.env
#   base_station -> firefleet-base-station /usr/bin/base_station, firefleet-base-station.service,
#                                          /etc/firefleet/base_station.env
#   tools        -> firefleet-tools        /usr/bin/firefleet, its bash completion, the scripts
#                                          it runs (/usr/share/firefleet/{security,faultlab}/)
# Each package also has its man pages (help2man, from the binary's --help and --version) and
# /usr/share/doc/<package>/copyright (deploy/debian/copyright, DEP-5). The node packages and the
# tools depend on firefleet-common of the same version. The node libraries are static, so the
# system libraries are what dpkg-shlibdeps finds. Files under /etc are Debian conffiles (an
# operator's edits survive upgrades). The installed binaries find these files relative to their
# own location (runtime/core/data_paths.h). Build packages with -DFIREFLEET_NATIVE=OFF so that
# they run on other CPUs; docs/deployment.md has the commands.

include(GNUInstallDirs)

# `cpack` and `make install` install what is built instead of building every target first
# (tests, benchmarks and the Python module are not packaged): build uav_agent, fire_server,
# base_station, firefleet and manpages (the default build does), then run cpack.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

# Configuration directory. Absolute on purpose (Debian puts configuration in /etc whatever the
# prefix); stage a plain `cmake --install` with DESTDIR to keep it out of the host's /etc.
set(FIREFLEET_ETC_DIR "/etc/firefleet" CACHE PATH "Where the installed configuration goes")
set(FIREFLEET_SYSTEMD_DIR "${CMAKE_INSTALL_LIBDIR}/systemd/system" CACHE PATH
    "Where systemd units go, relative to the prefix")
set(_ff_share "${CMAKE_INSTALL_DATADIR}/firefleet")
set(_ff_deploy "${PROJECT_SOURCE_DIR}/deploy")

# component -> Debian package name.
set(_ff_package_common firefleet-common)
set(_ff_package_uav_agent firefleet-uav-agent)
set(_ff_package_fire_server firefleet-fire-server)
set(_ff_package_base_station firefleet-base-station)
set(_ff_package_tools firefleet-tools)
set(_ff_components common uav_agent fire_server base_station tools)

# ---- man pages: help2man from each binary's --help and --version --------------------------------
# Part of the default build when help2man is installed (deploy/install-deps.sh installs it);
# without it the packages simply have no man pages, and tests/packaging says so.
find_program(HELP2MAN help2man)
set(_ff_man_dir "${CMAKE_BINARY_DIR}/man")
set(_ff_manpages)
# firefleet_manpage(TARGET COMPONENT "one-line description")
function(firefleet_manpage target component description)
  if(NOT HELP2MAN)
    return()
  endif()
  set(page "${_ff_man_dir}/${target}.1")
  add_custom_command(OUTPUT "${page}.gz"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_ff_man_dir}"
    COMMAND ${HELP2MAN} --no-info --section 1 --name "${description}" --output "${page}"
            $<TARGET_FILE:${target}>
    COMMAND gzip -9nf "${page}"
    DEPENDS ${target}
    COMMENT "help2man ${target}.1"
    VERBATIM)
  set(_ff_manpages ${_ff_manpages} "${page}.gz" PARENT_SCOPE)
  install(FILES "${page}.gz" DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT ${component})
endfunction()
if(NOT HELP2MAN)
  message(STATUS "help2man not found: no man pages (deploy/install-deps.sh installs it)")
endif()

# ---- firefleet-common: what every other package reads ------------------------------------------
install(FILES ${_ff_deploy}/profiles/firefleet_local.xml
        DESTINATION ${FIREFLEET_ETC_DIR} COMPONENT common)
install(FILES ${_ff_deploy}/profiles/firefleet_local.xml ${_ff_deploy}/profiles/firefleet_multihost.xml
        DESTINATION ${_ff_share}/profiles COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/models/madqn_default.ffm
              ${PROJECT_SOURCE_DIR}/models/madqn_robotarium.ffm
              ${PROJECT_SOURCE_DIR}/models/madqn_wind.ffm
        DESTINATION ${_ff_share}/models COMPONENT common)
install(FILES ${_ff_deploy}/arenas/robotarium.ini DESTINATION ${_ff_share}/arenas COMPONENT common)
# The example terrains of --terrain (written by deploy/terrains/make_terrains.py).
install(FILES ${_ff_deploy}/terrains/ridge.pgm ${_ff_deploy}/terrains/hill_valley.csv
        DESTINATION ${_ff_share}/terrains COMPONENT common)

# ---- the node packages: binary, systemd unit, settings ------------------------------------------
# firefleet_node(TARGET COMPONENT UNIT ENV_FILE "man description")
function(firefleet_node target component unit env description)
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${component})
  install(FILES ${_ff_deploy}/systemd/${unit} DESTINATION ${FIREFLEET_SYSTEMD_DIR}
          COMPONENT ${component})
  install(FILES ${_ff_deploy}/etc/${env} DESTINATION ${FIREFLEET_ETC_DIR} COMPONENT ${component})
  firefleet_manpage(${target} ${component} "${description}")
  set(_ff_manpages ${_ff_manpages} PARENT_SCOPE)
endfunction()
firefleet_node(uav_agent uav_agent firefleet-uav-agent@.service uav_agent.env
               "one firefighting UAV of a firefleet team, over DDS")
firefleet_node(fire_server fire_server firefleet-fire-server.service fire_server.env
               "the forest-fire world server of a firefleet team, over DDS")
firefleet_node(base_station base_station firefleet-base-station.service base_station.env
               "the refill base station of a firefleet team, over DDS")

# ---- firefleet-tools: the firefleet command ---------------------------------------------------
install(TARGETS firefleet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
install(FILES ${_ff_deploy}/completion/firefleet
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions COMPONENT tools)
install(PROGRAMS ${_ff_deploy}/security/make-security.sh
        DESTINATION ${_ff_share}/security COMPONENT tools)
install(PROGRAMS ${_ff_deploy}/faultlab/lab.sh DESTINATION ${_ff_share}/faultlab COMPONENT tools)
install(FILES ${_ff_deploy}/faultlab/firefleet_faults.xml
        DESTINATION ${_ff_share}/faultlab COMPONENT tools)
firefleet_manpage(firefleet tools "simulate, train, launch, record and inspect firefleet runs")

if(_ff_manpages)
  add_custom_target(manpages ALL DEPENDS ${_ff_manpages})
endif()

# ---- every package: its copyright file ----------------------------------------------------------
foreach(component ${_ff_components})
  install(FILES ${_ff_deploy}/debian/copyright
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${_ff_package_${component}} COMPONENT ${component})
endforeach()

# ---- CPack ------------------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME "firefleet")
set(CPACK_PACKAGE_VENDOR "firefleet")
set(CPACK_PACKAGE_CONTACT "firefleet maintainers <firefleet@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
set(CPACK_COMPONENTS_ALL ${_ff_components})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
set(_ff_common_dep "firefleet-common (= ${PROJECT_VERSION})")
foreach(component ${_ff_components})
  string(TOUPPER ${component} upper)
  set(CPACK_DEBIAN_${upper}_PACKAGE_NAME ${_ff_package_${component}})
  if(NOT component STREQUAL "common")
    # Merged with what dpkg-shlibdeps finds.
    set(CPACK_DEBIAN_${upper}_PACKAGE_DEPENDS "${_ff_common_dep}")
  endif()
endforeach()
set(CPACK_DEBIAN_TOOLS_PACKAGE_RECOMMENDS
    "firefleet-uav-agent (= ${PROJECT_VERSION}), firefleet-fire-server (= ${PROJECT_VERSION}), firefleet-base-station (= ${PROJECT_VERSION})")
# The first line is the package's synopsis (no CPACK_PACKAGE_DESCRIPTION_SUMMARY, which CPack
# would put in front of every package's), the rest its long description.
set(CPACK_COMPONENT_COMMON_DESCRIPTION "firefleet shared files: DDS profiles, MADQN models
Files every firefleet package reads: the default Fast DDS profile (/etc/firefleet, UDP on \
127.0.0.1 only), a multi-host profile template and the MADQN models of the firefighting UAV \
team of Haksar & Schwager (IROS 2018), under /usr/share/firefleet.")
set(CPACK_COMPONENT_UAV_AGENT_DESCRIPTION "firefleet onboard UAV agent
One process per UAV of a firefleet team, over Fast DDS; systemd unit firefleet-uav-agent@ID.")
set(CPACK_COMPONENT_FIRE_SERVER_DESCRIPTION "firefleet forest-fire world server
The world every firefleet UAV flies in, over Fast DDS; systemd unit firefleet-fire-server.")
set(CPACK_COMPONENT_BASE_STATION_DESCRIPTION "firefleet refill base station
Refills the firefleet UAVs' retardant, over Fast DDS; systemd unit firefleet-base-station.")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "firefleet command-line tool
The firefleet command: sim, eval, train, launch, record, topic, render and the other commands.")
# conffiles: every file a component installs under /etc.
set(_ff_conffiles_common "${FIREFLEET_ETC_DIR}/firefleet_local.xml")
set(_ff_conffiles_uav_agent "${FIREFLEET_ETC_DIR}/uav_agent.env")
set(_ff_conffiles_fire_server "${FIREFLEET_ETC_DIR}/fire_server.env")
set(_ff_conffiles_base_station "${FIREFLEET_ETC_DIR}/base_station.env")
foreach(component common uav_agent fire_server base_station)
  string(TOUPPER ${component} upper)
  set(file "${CMAKE_BINARY_DIR}/packaging/${component}/conffiles")
  file(WRITE ${file} "${_ff_conffiles_${component}}\n")
  set(CPACK_DEBIAN_${upper}_PACKAGE_CONTROL_EXTRA ${file})
endforeach()
include(CPack)
