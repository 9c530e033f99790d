# CPack: a Debian package of the apps, their libraries and the desktop integration.
set(CPACK_PACKAGE_NAME burrow)
set(CPACK_PACKAGE_VENDOR "Burrow developers")
set(CPACK_PACKAGE_CONTACT "Burrow developers <burrow@example.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${PROJECT_HOMEPAGE_URL}")
# Shared-library dependencies come from dpkg-shlibdeps; the project's own libraries live
# in a private directory that it must search too.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
    ${CMAKE_BINARY_DIR}/lib ${CMAKE_INSTALL_FULL_LIBDIR}/burrow)
# What no library links but the programs need at run time: a GL driver for the 3D view,
# ffmpeg for movies, Xvfb for rendering without a display, the Qt xcb platform plugin.
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libgl1-mesa-dri | libgl1-nvidia-glvnd-glx, ffmpeg, qt6-qpa-plugins")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "xvfb, xauth")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
