# The benchmark executable: speed and memory figures for docs/performance.md. Never run
# as a timed test; CTest only checks that it starts (benchmarks_smoke).
add_executable(burrow_benchmarks bench_project_file.cpp bench_starter.cpp bench_volume_io.cpp
                                 bench_avatars.cpp bench_tunnels.cpp bench_track.cpp
                                 bench_watershed.cpp)
target_compile_definitions(burrow_benchmarks
  PRIVATE BURROW_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
target_link_libraries(burrow_benchmarks PRIVATE burrow_core burrow_itk_reference burrow_warnings
                                                benchmark::benchmark benchmark::benchmark_main
                                                Eigen3::Eigen)
# The core's private watershed header and the ITK reference beside the core tests.
target_include_directories(burrow_benchmarks PRIVATE ${CMAKE_SOURCE_DIR}/core/src
                                                     ${CMAKE_SOURCE_DIR}/tests/core)
add_test(NAME benchmarks_smoke COMMAND burrow_benchmarks --benchmark_list_tests)
set_tests_properties(benchmarks_smoke PROPERTIES LABELS bench)

# A paper-scale project for the app's interaction measurements (docs/performance.md).
add_executable(burrow_tile_project tile_project.cpp)
target_link_libraries(burrow_tile_project PRIVATE burrow_core burrow_warnings)
