# burrow --screenshot on a demo project (the window, then each view), then on a text file
# and a missing file.
#
# A run whose exit code is neither 0 nor 1 is Xvfb or the GL driver failing to start, not
# Burrow's answer: it is retried once, and its output printed, so a flaky X server does not
# hide (or fake) a result.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
# A small demo through every stage (150 grains, about half a minute), so that every view
# has something to show: scans to slice, a tunnel to section, frames to plot.
execute_process(COMMAND ${CLI} demo --preset tiny --grains 150 --max-steps 300 --out ${WORK}/demo
                        --no-gui --no-movies --no-repose --quiet
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "burrow-cli demo failed: ${rc}")
endif()

function(run_app out_rc out_err)
  foreach(attempt 1 2)
    execute_process(COMMAND ${XVFB} ${APP} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                    ERROR_VARIABLE err)
    if(rc EQUAL 0 OR rc EQUAL 1)
      break()
    endif()
    message(WARNING "attempt ${attempt}: burrow ${ARGN} exited with ${rc}:\n${out}\n${err}")
  endforeach()
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_err} "${err}" PARENT_SCOPE)
endfunction()

run_app(rc err --screenshot ${WORK}/window.png --size 1280x800 ${WORK}/demo/demo.burrow)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "burrow --screenshot failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${PYTHON} ${CHECKER} ${WORK}/window.png 1280 800 RESULT_VARIABLE rc
                OUTPUT_VARIABLE checked)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the screenshot's 3D view is empty or the size is wrong: ${checked}")
endif()

# Each view on its own: the 3D view, the slices (their scan loads first), the cross
# section and the plots.
foreach(view 3d slices section plots)
  run_app(rc err --screenshot ${WORK}/view-${view}.png --size 1280x860 --view ${view}
          ${WORK}/demo/demo.burrow)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "burrow --screenshot --view ${view} failed (${rc}): ${err}")
  endif()
  execute_process(COMMAND ${PYTHON} ${CHECKER} ${WORK}/view-${view}.png view 0.05
                  RESULT_VARIABLE rc OUTPUT_VARIABLE checked)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the ${view} screenshot looks empty: ${checked}")
  endif()
endforeach()
run_app(rc err --screenshot ${WORK}/bad.png --view nowhere ${WORK}/demo/demo.burrow)
if(NOT rc EQUAL 1 OR NOT err MATCHES "--view 'nowhere'")
  message(FATAL_ERROR "burrow --view nowhere: exit ${rc}, stderr '${err}'")
endif()

file(WRITE ${WORK}/text.burrow "not a project\n")
foreach(bad text.burrow missing.burrow)
  run_app(rc err --screenshot ${WORK}/bad.png ${WORK}/${bad})
  if(NOT rc EQUAL 1 OR NOT err MATCHES "${bad}")
    message(FATAL_ERROR "burrow on ${bad}: exit ${rc}, stderr '${err}' (expected 1 and the name)")
  endif()
  if(EXISTS ${WORK}/bad.png)
    message(FATAL_ERROR "a screenshot was written for ${bad}")
  endif()
endforeach()
