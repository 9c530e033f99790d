# Desktop integration: launcher, AppStream metadata, icon and the .burrow MIME type.
install(FILES org.burrow.Burrow.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications
        COMPONENT runtime)
install(FILES org.burrow.Burrow.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo
        COMPONENT runtime)
install(FILES icons/org.burrow.Burrow.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps COMPONENT runtime)
install(FILES burrow-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
        RENAME org.burrow.Burrow.xml COMPONENT runtime)
