# burrow_scene: VTK pipelines built from core data, off-screen rendering and movie writing;
# no Qt (DESIGN.md), so burrow-cli renders without a widget.
add_library(burrow_scene SHARED
  src/project_scene.cpp
  src/virtual_display.cpp
  src/offscreen_canvas.cpp
  src/movie_writer.cpp
  src/colour_map.cpp
  src/grain_meshes.cpp
  src/explorer_scene.cpp
  src/cross_section_panel.cpp
  src/slice_scene.cpp
  src/movie_helpers.cpp
  src/movies.cpp
  src/movie_orbit.cpp
  src/movie_timeline.cpp
  src/movie_flythrough.cpp
  src/movie_cross_sections.cpp
  src/movie_surface.cpp
  src/movie_repose.cpp
)
set_target_properties(burrow_scene PROPERTIES OUTPUT_NAME burrow-scene VERSION ${PROJECT_VERSION}
                                              SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(burrow_scene PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(burrow_scene PUBLIC burrow_core ${VTK_LIBRARIES} PRIVATE burrow_warnings
                                                                           X11::X11)
vtk_module_autoinit(TARGETS burrow_scene MODULES ${VTK_LIBRARIES})
install(TARGETS burrow_scene
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/burrow COMPONENT runtime NAMELINK_SKIP)
