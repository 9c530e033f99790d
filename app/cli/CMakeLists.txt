add_executable(burrow-cli
  main.cpp
  terminal_progress.cpp
  output_guard.cpp
  project_update.cpp
  command_basic.cpp
  command_demo.cpp
  demo_report.cpp
  size_option.cpp
  command_volume.cpp
  command_synth.cpp
  command_evaluate.cpp
  command_segment.cpp
  command_export.cpp
  command_track.cpp
  command_tunnels.cpp
  command_verify.cpp
  command_simulate.cpp
  command_bench.cpp
  command_forces.cpp
  command_repose.cpp
  command_arching.cpp
  command_silo.cpp
)
target_link_libraries(burrow-cli PRIVATE burrow_core burrow_warnings CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
# Rendering (movies, stills) comes with the VTK scene; a build without the UI has no render.
if(TARGET burrow_scene)
  target_sources(burrow-cli PRIVATE command_render.cpp)
  target_link_libraries(burrow-cli PRIVATE burrow_scene)
  target_compile_definitions(burrow-cli PRIVATE BURROW_HAS_SCENE)
  vtk_module_autoinit(TARGETS burrow-cli MODULES ${VTK_LIBRARIES})
endif()
install(TARGETS burrow-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
