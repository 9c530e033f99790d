add_executable(burrow-cli
  main.cpp
  terminal_progress.cpp
  command_basic.cpp
  command_demo.cpp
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
)
target_link_libraries(burrow-cli PRIVATE burrow_core burrow_warnings CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
install(TARGETS burrow-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
