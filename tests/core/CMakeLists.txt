# ITK's own distance map, h-maxima and watershed filters: the independent implementation
# the core's watershed is checked against (test_marker_watershed.cpp). A library of its own
# because ITK bundles an Eigen that must not meet the system's in one translation unit.
add_library(burrow_itk_reference STATIC itk_marker_watershed.cpp)
target_include_directories(burrow_itk_reference PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(burrow_itk_reference PRIVATE burrow_core burrow_warnings ${ITK_LIBRARIES})
if(BURROW_SANITIZE)
  # ITK 5.2's ScanlineFilterCommon (inside SignedMaurerDistanceMap) builds a neighbourhood
  # iterator on an empty image and offsets a null pointer: undefined behaviour in ITK's
  # headers, harmless in practice, and not ours to fix. Only that check, only this file.
  set_source_files_properties(itk_marker_watershed.cpp PROPERTIES
    COMPILE_OPTIONS -fno-sanitize=pointer-overflow)
endif()

add_executable(burrow_core_tests
  test_marker_watershed.cpp
  test_parameters.cpp
  test_progress.cpp
  test_project_file.cpp
  test_file_guard.cpp
  test_label_statistics.cpp
  test_starter_sample.cpp
  test_volume_io.cpp
  test_experiment.cpp
  test_evaluate.cpp
  test_avatar.cpp
  test_avatar_io.cpp
  test_tunnel_math.cpp
  test_tunnel_centrelines.cpp
  test_removal_import.cpp
  test_track.cpp
  test_dem.cpp
  test_dem_sleep.cpp
  test_dem_fire.cpp
  test_dem_level_set_normal.cpp
  test_views_geometry.cpp
  test_sand_scan.cpp
  test_label_repair.cpp
  test_denoise.cpp
)
target_link_libraries(burrow_core_tests PRIVATE burrow_core burrow_itk_reference burrow_warnings GTest::gtest_main
                                                HDF5::HDF5 Eigen3::Eigen TIFF::TIFF
                                                OpenVDB::openvdb TBB::tbb)
target_compile_definitions(burrow_core_tests PRIVATE BURROW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The core's private headers (segment/marker_watershed.h) for the white-box tests.
target_include_directories(burrow_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
gtest_discover_tests(burrow_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# DESIGN.md: core knows nothing of Qt or VTK. Prove it on the built shared object.
add_test(NAME core_links_no_qt_or_vtk
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:burrow_core>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_links.cmake)
set_tests_properties(core_links_no_qt_or_vtk PROPERTIES LABELS core)

# ThreadSanitizer (the tsan preset): the tests whose work runs on several threads — the
# engine's kernels and the stage around them, the watershed, the non-local means, the
# avatars, cancellation across threads (docs/development.md "ThreadSanitizer").
if(BURROW_TSAN)
  set(threaded_tests
    DemEngine.TrajectoriesAreBitIdenticalForAnyThreadCount
    DemFire.RunsAreBitIdenticalForAnyThreadCount
    DemSleep.SleepingRunsAreBitIdenticalForAnyThreadCount
    DemSimulateStage.LiveSnapshotsShowTheRunningStateAndChangeNothing
    DemSimulateStage.AnInterruptedRunResumesToTheSameFrames
    MarkerWatershed.TheLabelsDoNotDependOnTheThreads
    NonLocalMeans.TheSameForAnySlabSizeAndThreadCount
    Avatar.ResultDoesNotDependOnTheThreadCountOrOrder
    Progress.CancellationCrossesThreads)
  list(JOIN threaded_tests ":" filter)
  add_test(NAME tsan_core_threads COMMAND burrow_core_tests --gtest_filter=${filter})
  set_tests_properties(tsan_core_threads PROPERTIES LABELS threads TIMEOUT 3600 ENVIRONMENT
    "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:history_size=7:suppressions=${CMAKE_SOURCE_DIR}/tests/tsan.supp")
endif()
