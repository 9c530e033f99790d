# burrow_scene: VTK pipelines built from core data; no Qt.
add_library(burrow_scene SHARED
  src/project_scene.cpp
)
set_target_properties(burrow_scene PROPERTIES OUTPUT_NAME burrow-scene VERSION ${PROJECT_VERSION}
                                              SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(burrow_scene PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(burrow_scene PUBLIC burrow_core ${VTK_LIBRARIES} PRIVATE burrow_warnings)
vtk_module_autoinit(TARGETS burrow_scene MODULES ${VTK_LIBRARIES})
install(TARGETS burrow_scene
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/burrow COMPONENT runtime NAMELINK_SKIP)
