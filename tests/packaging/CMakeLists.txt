add_test(NAME package_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_package.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(package_deb PROPERTIES LABELS packaging TIMEOUT 300 RUN_SERIAL TRUE)

add_test(NAME desktop_files_valid
  COMMAND bash -c "desktop-file-validate org.burrow.Burrow.desktop && appstreamcli validate --no-net --pedantic org.burrow.Burrow.metainfo.xml && xmllint --noout burrow-mime.xml"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/resources)
set_tests_properties(desktop_files_valid PROPERTIES LABELS packaging)
