# The Debian package (issue #15): `tools/holdfast package` builds it with
# CPack from this build. One package, `holdfast`, for the vehicle and the
# topside computer; each enables its own target (deploy/README.md).
#
#   /usr/bin/holdfast                 the entry point (tools/holdfast; installed mode)
#   /usr/bin/holdfast-make-pki        deploy/security/make-pki
#   /usr/lib/holdfast/holdfast-*      the service binaries, holdfast-cli and holdfast-cli-dds,
#                                     holdfast-ceres-problem.so (solver "problem", loaded on demand)
#   /usr/share/holdfast/{config,dds,web,tools}
#                                     profiles, DDS XML, the console, the plot scripts
#   /etc/holdfast/{vehicle,topside}.env, config.pbtxt   conffiles
#   /lib/systemd/system/holdfast-*    units, from the templates in deploy/systemd
#
# Runtime dependencies: dpkg-shlibdeps (CPACK_DEBIAN_PACKAGE_SHLIBDEPS) for
# the shared libraries; what the scripts run is listed below.

set(HOLDFAST_LIBDIR /usr/lib/holdfast)
set(HOLDFAST_DATADIR /usr/share/holdfast)
set(HOLDFAST_DOCDIR /usr/share/doc/holdfast)
set(src ${PROJECT_SOURCE_DIR})
set(gen ${CMAKE_CURRENT_BINARY_DIR}/root)

# The version: upgrades order by the commit count.
execute_process(COMMAND git -C ${src} rev-list --count HEAD OUTPUT_VARIABLE HOLDFAST_GIT_COUNT
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git -C ${src} rev-parse --short=8 HEAD OUTPUT_VARIABLE HOLDFAST_GIT_HASH
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(HOLDFAST_GIT_COUNT AND HOLDFAST_GIT_HASH)
  # Upgrades order by the commit count: 0.1.0+412.g75906c5a < 0.1.0+413.g…
  set(HOLDFAST_DEB_VERSION "${PROJECT_VERSION}+${HOLDFAST_GIT_COUNT}.g${HOLDFAST_GIT_HASH}")
else()
  set(HOLDFAST_DEB_VERSION "${PROJECT_VERSION}")
endif()
# Binaries. RPATH: none (every library is Debian's, in the default path).
set(HOLDFAST_INSTALLED_BINARIES holdfast_cli holdfast_cli_dds holdfast_plant holdfast_disturbance holdfast_controller
    holdfast_allocator holdfast_logger holdfast_navigator holdfast_station holdfast_link)
install(TARGETS ${HOLDFAST_INSTALLED_BINARIES} RUNTIME DESTINATION lib/holdfast)
# The ceres::Problem back end, beside the binaries that load it
# (common/control/problem_backend.h); a shared object, so not executable.
install(TARGETS holdfast_ceres_problem LIBRARY DESTINATION lib/holdfast
        PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
# The compilers' .comment section, which dh_strip would remove (CPack's strip
# keeps it; lintian binary-has-unneeded-section).
foreach(t ${HOLDFAST_INSTALLED_BINARIES} holdfast_ceres_problem)
  install(CODE "execute_process(COMMAND ${CMAKE_OBJCOPY} --remove-section=.comment
                \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/holdfast/$<TARGET_FILE_NAME:${t}>\"
                COMMAND_ERROR_IS_FATAL ANY)")
endforeach()
install(PROGRAMS ${src}/tools/holdfast DESTINATION bin)
install(PROGRAMS ${src}/deploy/security/make-pki DESTINATION bin RENAME holdfast-make-pki)

# Data: what util::dataPath maps (common/util/install_layout.h).
install(DIRECTORY ${src}/deploy/config/ DESTINATION share/holdfast/config FILES_MATCHING PATTERN "*.pbtxt")
install(DIRECTORY ${src}/deploy/dds/ DESTINATION share/holdfast/dds FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY ${src}/services/station/web/ DESTINATION share/holdfast/web)
install(FILES ${src}/tools/plot_run.py ${src}/tools/plot_compare.py ${src}/tools/plot_replay.py
        DESTINATION share/holdfast/tools)

# Units and environment files: one template each (deploy/systemd/*.in).
set(HOLDFAST_UNITS holdfast-allocator.service holdfast-controller.service holdfast-disturbance.service
    holdfast-link.service holdfast-navigator.service holdfast-plant.service holdfast-station.service
    holdfast-vehicle-logger.service holdfast-topside.target holdfast-vehicle.target)
foreach(name ${HOLDFAST_UNITS})
  configure_file(${src}/deploy/systemd/${name}.in ${gen}/systemd/${name} @ONLY)
  install(FILES ${gen}/systemd/${name} DESTINATION /lib/systemd/system)
endforeach()
foreach(side vehicle topside)
  configure_file(${src}/deploy/systemd/${side}.env.in ${gen}/etc/${side}.env @ONLY)
  install(FILES ${gen}/etc/${side}.env DESTINATION /etc/holdfast)
endforeach()
install(FILES ${src}/deploy/config/vehicle.pbtxt DESTINATION /etc/holdfast RENAME config.pbtxt)

# Documentation: copyright, changelog, the man page, the READMEs.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/holdfast.1.in ${gen}/man/holdfast.1 @ONLY)
set(gz ${gen}/gz)
add_custom_command(OUTPUT ${gz}/holdfast.1.gz ${gz}/holdfast-make-pki.1.gz ${gz}/changelog.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gz}
  COMMAND gzip -9n -c ${gen}/man/holdfast.1 > ${gz}/holdfast.1.gz
  COMMAND gzip -9n -c ${CMAKE_CURRENT_SOURCE_DIR}/holdfast-make-pki.1 > ${gz}/holdfast-make-pki.1.gz
  COMMAND gzip -9n -c ${CMAKE_CURRENT_SOURCE_DIR}/changelog > ${gz}/changelog.gz
  DEPENDS ${gen}/man/holdfast.1 ${CMAKE_CURRENT_SOURCE_DIR}/holdfast-make-pki.1 ${CMAKE_CURRENT_SOURCE_DIR}/changelog
  VERBATIM)
add_custom_target(holdfast_package_docs ALL DEPENDS ${gz}/holdfast.1.gz ${gz}/holdfast-make-pki.1.gz ${gz}/changelog.gz)
install(FILES ${gz}/holdfast.1.gz ${gz}/holdfast-make-pki.1.gz DESTINATION share/man/man1)
install(FILES ${gz}/changelog.gz ${CMAKE_CURRENT_SOURCE_DIR}/copyright DESTINATION share/doc/holdfast)
install(FILES ${src}/README.md DESTINATION share/doc/holdfast)
install(FILES ${src}/deploy/README.md DESTINATION share/doc/holdfast RENAME deploy.md)

if(NOT HOLDFAST_DEB_ARCH)
  if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(HOLDFAST_DEB_ARCH arm64)
  else()
    execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE HOLDFAST_DEB_ARCH
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
endif()

foreach(script postinst prerm postrm)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/${script}.in ${gen}/control/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/conffiles ${gen}/control/conffiles COPYONLY)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME holdfast)
set(CPACK_PACKAGE_VERSION ${HOLDFAST_DEB_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)
set(CPACK_PACKAGE_CONTACT "Holdfast developers <holdfast@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "dynamic positioning for small underwater and surface vehicles")
# CPack writes the summary as the synopsis and indents each line of the body.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "Holdfast is the Lyapunov-based MPC of Ji et al. 2024 as a distributed
control service over Fast DDS: navigation filter, controller (Ceres, with a
PID fallback on a missed deadline), thrust allocator, logger, the operator
station (web console, Foxglove bridge) and the link bridge, with systemd
targets for the vehicle and the topside computer.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${HOLDFAST_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.org/holdfast")
# Shared libraries: dpkg-shlibdeps, unless tools/holdfast package computed
# them already (cross builds: HOLDFAST_DEB_SHLIBS_DEPENDS, from the arm64 root).
set(holdfast_script_depends "adduser, openssl, python3")
if(HOLDFAST_DEB_SHLIBS_DEPENDS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${HOLDFAST_DEB_SHLIBS_DEPENDS}, ${holdfast_script_depends}")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${holdfast_script_depends}")
endif()
# The plots (sim, sil, log plot) need matplotlib; without it they warn.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "chromium")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${gen}/control/postinst ${gen}/control/prerm ${gen}/control/postrm
    ${gen}/control/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
include(CPack)
