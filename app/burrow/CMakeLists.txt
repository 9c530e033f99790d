add_executable(burrow main.cpp)
target_link_libraries(burrow PRIVATE burrow_ui burrow_warnings)
vtk_module_autoinit(TARGETS burrow MODULES ${VTK_LIBRARIES})
install(TARGETS burrow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
