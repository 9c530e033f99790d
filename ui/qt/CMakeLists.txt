# burrow_ui: the desktop application's widgets (Qt 6 + the VTK scene).
set(CMAKE_AUTOMOC ON)
add_library(burrow_ui SHARED
  include/burrow/ui/vtk_view.h
  include/burrow/ui/job_runner.h
  include/burrow/ui/gui_mailbox.h
  include/burrow/ui/main_window.h
  include/burrow/ui/movie_export_dialog.h
  include/burrow/ui/explorer_controls.h
  include/burrow/ui/tunnel_panel.h
  include/burrow/ui/cross_section_view.h
  include/burrow/ui/slice_views.h
  include/burrow/ui/plots_panel.h
  include/burrow/ui/project_plots.h
  include/burrow/ui/parameters_dialog.h
  src/vtk_view.cpp
  src/job_runner.cpp
  src/gui_mailbox.cpp
  src/main_window.cpp
  src/movie_export_dialog.cpp
  src/explorer_controls.cpp
  src/tunnel_panel.cpp
  src/cross_section_view.cpp
  src/slice_views.cpp
  src/plots_panel.cpp
  src/project_plots.cpp
  src/parameters_dialog.cpp
)
set_target_properties(burrow_ui PROPERTIES OUTPUT_NAME burrow-ui VERSION ${PROJECT_VERSION}
                                           SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(burrow_ui PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# QT_NO_KEYWORDS: OpenVDB's headers use `foreach`, which Qt defines as a macro.
target_compile_definitions(burrow_ui PUBLIC QT_NO_KEYWORDS)
target_link_libraries(burrow_ui
  PUBLIC burrow_core burrow_scene Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Charts ${VTK_LIBRARIES}
  PRIVATE burrow_warnings)
vtk_module_autoinit(TARGETS burrow_ui MODULES ${VTK_LIBRARIES})
install(TARGETS burrow_ui
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/burrow COMPONENT runtime NAMELINK_SKIP)
