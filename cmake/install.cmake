# Installation and the Debian package. Included from CMakeLists.txt.
#
#   cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr
#   cmake --install build/release              # onto this machine
#   tools/package build/release                # the .deb (cpack -G DEB), checked
#
# The unit says ExecStart=/usr/bin/ftimud and --config /etc/ftimu/ftimud.yaml, so
# the system install is the prefix /usr; GNUInstallDirs then puts the
# configuration in /etc (CMAKE_INSTALL_FULL_SYSCONFDIR, absolute) rather than
# /usr/etc. Another prefix installs a coherent tree (e.g. /usr/local/etc) but the
# unit would not find the daemon there, hence the warning.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  message(STATUS "ftimu: install prefix ${CMAKE_INSTALL_PREFIX}; systemd/ftimud.service "
                 "expects /usr/bin/ftimud and /etc/ftimu (configure with -DCMAKE_INSTALL_PREFIX=/usr)")
endif()

# The daemon's configuration. Its daemon.devices paths are examples
# (/dev/serial/by-id/usb-ftimu_imu1-if00): edit them for the boards at hand.
install(FILES ${CMAKE_SOURCE_DIR}/config/ftimud.yaml
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/ftimu)
# The filter-only configuration, as a reference for ftimu-replay users (the
# daemon reads its filter:, pairing: and fdir: sections from ftimud.yaml).
install(FILES ${CMAKE_SOURCE_DIR}/config/ftimu.yaml
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# <prefix>/lib/..., relative so that `cmake --install --prefix` moves them too:
# with the prefix /usr, systemd, udev and modules-load read /usr/lib/... on
# bookworm (merged /usr or not: they search both /lib and /usr/lib).
install(FILES ${CMAKE_SOURCE_DIR}/systemd/ftimud.service
        DESTINATION lib/systemd/system)
install(FILES ${CMAKE_SOURCE_DIR}/systemd/60-ftimu.rules
        DESTINATION lib/udev/rules.d)
install(FILES ${CMAKE_SOURCE_DIR}/systemd/ftimu-modules.conf
        DESTINATION lib/modules-load.d RENAME ftimu.conf)

# Documentation: share/doc/ftimu.
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
file(GLOB FTIMU_DOCS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
install(FILES ${FTIMU_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/img DESTINATION ${CMAKE_INSTALL_DOCDIR})

# --- the .deb -----------------------------------------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ftimu)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "ftimu <ftimu@localhost>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "ftimu <ftimu@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "fault-tolerant IMU attitude daemon for UAVs")
# The long description; CPack puts the summary above it and indents each line.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "ftimud reads two or three IMU boards over serial/USB, runs one unscented
Kalman filter per IMU, detects and isolates a faulty IMU and publishes the
voted attitude over UDP. It is installed as a hardened systemd service
(ftimud.service), with udev rules for the serial adapters. Also ships
ftimu-sub, ftimu-imu-emu, ftimu-replay, ftimu-sim, ftimu-eval, ftimu-tune and
ftimu-config.")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies from the binaries (dpkg-shlibdeps, package dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The unit and rules need systemd/udev to mean anything; the tools do not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, udev")
# ftimu_0.1.0_amd64.deb (Debian's name-version-arch scheme).
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Package paths are the install paths (the prefix /usr, see above).
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_STRIP_FILES ON)
# conffiles: dpkg keeps a locally edited /etc/ftimu/ftimud.yaml on upgrade and
# removes it only on purge. Scripts: enable/start, stop, daemon-reload, purge.
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_SOURCE_DIR}/packaging/deb/conffiles
    ${CMAKE_SOURCE_DIR}/packaging/deb/postinst
    ${CMAKE_SOURCE_DIR}/packaging/deb/prerm
    ${CMAKE_SOURCE_DIR}/packaging/deb/postrm)
# Maintainer scripts 0755 and conffiles 0644 whatever the checkout's modes.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
