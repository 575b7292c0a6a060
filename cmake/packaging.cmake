# Install rules and CPack Debian packages for the onboard and ground processes.
#
# Components (one Debian package each, `cpack -G DEB` in the build tree):
#   uav_agent    -> firefleet-uav-agent    /usr/bin/uav_agent, the systemd template unit
#                                          firefleet-uav-agent@.service, /etc/firefleet/ (the
#                                          default Fast DDS profile and an example config)
#   fire_server  -> firefleet-fire-server  /usr/bin/fire_server
#   base_station -> firefleet-base-station /usr/bin/base_station
# The node libraries are static, so each package needs only the system's Fast DDS and Boost
# (found by dpkg-shlibdeps). Files under /etc are marked as Debian conffiles, so an operator's
# edits survive upgrades. Build packages with -DFIREFLEET_NATIVE=OFF so they run on other CPUs.

include(GNUInstallDirs)

# `cpack` and `make install` install what is built instead of building every target first
# (tests, benchmarks and tools are not packaged): build the node targets, then run cpack.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

# Configuration directory. Absolute on purpose (Debian puts configuration in /etc whatever the
# prefix); stage a plain `cmake --install` with DESTDIR to keep it out of the host's /etc.
set(FIREFLEET_ETC_DIR "/etc/firefleet" CACHE PATH "Where the installed configuration goes")
set(FIREFLEET_SYSTEMD_DIR "${CMAKE_INSTALL_LIBDIR}/systemd/system" CACHE PATH
    "Where systemd units go, relative to the prefix")
set(_firefleet_share "${CMAKE_INSTALL_DATADIR}/firefleet")

# ---- uav_agent: the onboard package ------------------------------------------------------------
install(TARGETS uav_agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT uav_agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/profiles/firefleet_local.xml
              ${PROJECT_SOURCE_DIR}/deploy/etc/uav_agent.env
        DESTINATION ${FIREFLEET_ETC_DIR} COMPONENT uav_agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/firefleet-uav-agent@.service
        DESTINATION ${FIREFLEET_SYSTEMD_DIR} COMPONENT uav_agent)
install(FILES ${PROJECT_SOURCE_DIR}/models/madqn_default.ffm
        DESTINATION ${_firefleet_share}/models COMPONENT uav_agent OPTIONAL)

# ---- fire_server and base_station: the ground packages -----------------------------------------
install(TARGETS fire_server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT fire_server)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/profiles/firefleet_local.xml
        DESTINATION ${_firefleet_share}/profiles COMPONENT fire_server)
install(TARGETS base_station RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT base_station)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/profiles/firefleet_local.xml
        DESTINATION ${_firefleet_share}/profiles COMPONENT base_station)

# ---- CPack ------------------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME "firefleet")
set(CPACK_PACKAGE_VENDOR "firefleet")
set(CPACK_PACKAGE_CONTACT "firefleet maintainers <firefleet@localhost>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Firefighting UAV team over DDS (Haksar & Schwager 2018)")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_COMPONENTS_ALL uav_agent fire_server base_station)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_UAV_AGENT_PACKAGE_NAME "firefleet-uav-agent")
set(CPACK_DEBIAN_FIRE_SERVER_PACKAGE_NAME "firefleet-fire-server")
set(CPACK_DEBIAN_BASE_STATION_PACKAGE_NAME "firefleet-base-station")
set(CPACK_COMPONENT_UAV_AGENT_DESCRIPTION
    "firefleet onboard UAV agent\nOne process per UAV; systemd unit firefleet-uav-agent@ID.")
set(CPACK_COMPONENT_FIRE_SERVER_DESCRIPTION "firefleet forest-fire world server")
set(CPACK_COMPONENT_BASE_STATION_DESCRIPTION "firefleet refill base station")
# Every file under /etc in the agent package is a conffile.
set(_firefleet_conffiles "${CMAKE_BINARY_DIR}/packaging/uav_agent/conffiles")
file(WRITE ${_firefleet_conffiles}
     "${FIREFLEET_ETC_DIR}/firefleet_local.xml\n${FIREFLEET_ETC_DIR}/uav_agent.env\n")
set(CPACK_DEBIAN_UAV_AGENT_PACKAGE_CONTROL_EXTRA ${_firefleet_conffiles})
include(CPack)
