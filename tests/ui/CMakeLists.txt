# Widget tests need a real X server with GLX (QOpenGLWidget does not work on Qt's
# offscreen platform): each runs under an Xvfb of its own (with_xvfb.sh) with the xcb
# platform and Mesa llvmpipe.
find_program(XVFB Xvfb REQUIRED)
set(CMAKE_AUTOMOC ON)

add_executable(burrow_ui_tests test_ui.cpp)
target_link_libraries(burrow_ui_tests PRIVATE burrow_ui burrow_warnings Qt6::Test)
vtk_module_autoinit(TARGETS burrow_ui_tests MODULES ${VTK_LIBRARIES})

set(BURROW_XVFB bash ${CMAKE_CURRENT_SOURCE_DIR}/with_xvfb.sh)
set(BURROW_GUI_ENV "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;XDG_CONFIG_HOME=${CMAKE_CURRENT_BINARY_DIR}/config")

add_test(NAME ui_widgets COMMAND ${BURROW_XVFB} $<TARGET_FILE:burrow_ui_tests>)
# Each has its own display; they still take turns, for the two cores llvmpipe shares.
set_tests_properties(ui_widgets PROPERTIES LABELS ui ENVIRONMENT "${BURROW_GUI_ENV}" TIMEOUT 300
                                           RESOURCE_LOCK xvfb)

# The app's views on the demo project; the project is made by burrow-cli demo.
add_executable(burrow_ui_view_tests test_views.cpp)
target_link_libraries(burrow_ui_view_tests PRIVATE burrow_ui burrow_warnings Qt6::Test)
target_compile_definitions(burrow_ui_view_tests PRIVATE BURROW_CLI="$<TARGET_FILE:burrow-cli>")
add_dependencies(burrow_ui_view_tests burrow-cli)
vtk_module_autoinit(TARGETS burrow_ui_view_tests MODULES ${VTK_LIBRARIES})
add_test(NAME ui_views COMMAND ${BURROW_XVFB} $<TARGET_FILE:burrow_ui_view_tests>)
set_tests_properties(ui_views PROPERTIES LABELS ui ENVIRONMENT "${BURROW_GUI_ENV}" TIMEOUT 600
                                         RESOURCE_LOCK xvfb)

# The app's --screenshot on the demo project: a PNG whose 3D view is not empty.
add_test(NAME app_screenshot
  COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:burrow-cli> -DAPP=$<TARGET_FILE:burrow>
          "-DXVFB=${BURROW_XVFB}" -DWORK=${CMAKE_CURRENT_BINARY_DIR}/screenshot
          -DPYTHON=/usr/bin/python3 -DCHECKER=${CMAKE_CURRENT_SOURCE_DIR}/check_screenshot.py
          -P ${CMAKE_CURRENT_SOURCE_DIR}/app_screenshot.cmake)
set_tests_properties(app_screenshot PROPERTIES LABELS ui ENVIRONMENT "${BURROW_GUI_ENV}" TIMEOUT 300
                                               RESOURCE_LOCK xvfb)

# ThreadSanitizer (the tsan preset): the app's work off the GUI thread — the job runner,
# the plots' worker and the live simulation snapshots (docs/development.md). A child
# process (QProcess) forks the multi-threaded app: die_after_fork=0 lets it run to exec.
if(BURROW_TSAN)
  add_test(NAME tsan_ui_threads
    COMMAND ${BURROW_XVFB} $<TARGET_FILE:burrow_ui_tests> jobs_run_off_the_gui_thread_and_cancel_cleanly)
  add_test(NAME tsan_ui_view_threads
    COMMAND ${BURROW_XVFB} $<TARGET_FILE:burrow_ui_view_tests>
            the_plots_are_computed_on_a_worker_and_the_latest_request_wins
            a_running_simulation_shows_live_snapshots_and_cancel_leaves_the_project)
  set_tests_properties(tsan_ui_threads tsan_ui_view_threads PROPERTIES LABELS threads TIMEOUT 3600
    RESOURCE_LOCK xvfb ENVIRONMENT
    "${BURROW_GUI_ENV};TSAN_OPTIONS=halt_on_error=1:history_size=7:die_after_fork=0:suppressions=${CMAKE_SOURCE_DIR}/tests/tsan.supp")
endif()
