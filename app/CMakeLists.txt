add_subdirectory(cli)
if(BURROW_BUILD_UI)
  add_subdirectory(burrow)
endif()
