# The systemd units of longmapd and RouDi, configured with the install paths (configure with
# -DCMAKE_INSTALL_PREFIX=/usr for /usr/bin and /etc/longmap), plus a copy for the tests whose
# ExecStart points into the build tree (systemd-analyze verify needs the binaries).
include(GNUInstallDirs)
find_program(IOX_ROUDI_EXECUTABLE iox-roudi REQUIRED)

set(LONGMAPD_PATH ${CMAKE_INSTALL_FULL_BINDIR}/longmapd)
set(IOX_ROUDI_PATH ${IOX_ROUDI_EXECUTABLE})
set(LONGMAP_CONFIG_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/longmap)
set(LONGMAP_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(longmapd.service.in ${CMAKE_CURRENT_BINARY_DIR}/install/longmapd.service @ONLY)
configure_file(iceoryx-roudi.service.in ${CMAKE_CURRENT_BINARY_DIR}/install/iceoryx-roudi.service
               @ONLY)

set(LONGMAPD_PATH ${CMAKE_BINARY_DIR}/bin/longmapd)
set(LONGMAP_CONFIG_DIR ${PROJECT_SOURCE_DIR}/config)
set(LONGMAP_DOC_DIR ${PROJECT_SOURCE_DIR})
configure_file(longmapd.service.in ${CMAKE_CURRENT_BINARY_DIR}/test/longmapd.service @ONLY)
configure_file(iceoryx-roudi.service.in ${CMAKE_CURRENT_BINARY_DIR}/test/iceoryx-roudi.service
               @ONLY)

install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/longmapd.service
              ${CMAKE_CURRENT_BINARY_DIR}/install/iceoryx-roudi.service
        DESTINATION lib/systemd/system)
install(FILES longmap.sysusers.conf DESTINATION lib/sysusers.d RENAME longmap.conf)
install(FILES ${PROJECT_SOURCE_DIR}/config/daemon.yaml ${PROJECT_SOURCE_DIR}/config/roudi.toml
              ${PROJECT_SOURCE_DIR}/config/cyclonedds.xml
        DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/longmap)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/sensors DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/longmap)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
