# SPDX-License-Identifier: MIT
# systemd units, sysusers and tmpfiles snippets, with the install paths filled in.
set(ATT_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR})
set(ATT_SYSCONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR})
set(ATT_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(attituded.service.in attituded.service @ONLY)
configure_file(attituded.socket.in attituded.socket @ONLY)

# Conventional places below the prefix: lib/systemd/system, lib/sysusers.d, lib/tmpfiles.d.
set(ATT_SYSTEMD_LIBDIR ${CMAKE_INSTALL_PREFIX}/lib CACHE PATH "Where systemd/system, sysusers.d and tmpfiles.d go")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/attituded.service ${CMAKE_CURRENT_BINARY_DIR}/attituded.socket
        DESTINATION ${ATT_SYSTEMD_LIBDIR}/systemd/system)
install(FILES attituded.sysusers DESTINATION ${ATT_SYSTEMD_LIBDIR}/sysusers.d RENAME attituded.conf)
install(FILES attituded.tmpfiles DESTINATION ${ATT_SYSTEMD_LIBDIR}/tmpfiles.d RENAME attituded.conf)
# The ROS 2 output's drop-in, for the administrator to copy (README "ROS 2").
install(FILES ros2.conf DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples RENAME attituded-ros2.conf)
