# burrow --screenshot on the demo project, then on a truncated and a foreign file.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CLI} demo --out ${WORK}/demo --no-gui --quiet RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "burrow-cli demo failed: ${rc}")
endif()

execute_process(COMMAND ${XVFB} ${APP} --screenshot ${WORK}/window.png --size 1024x640
                        ${WORK}/demo/demo.burrow
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "burrow --screenshot failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${PYTHON} ${CHECKER} ${WORK}/window.png 1024 640 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the screenshot's 3D view is empty or the size is wrong")
endif()

file(WRITE ${WORK}/text.burrow "not a project\n")
foreach(bad text.burrow missing.burrow)
  execute_process(COMMAND ${XVFB} ${APP} --screenshot ${WORK}/bad.png ${WORK}/${bad}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 1 OR NOT err MATCHES "${bad}")
    message(FATAL_ERROR "burrow on ${bad}: exit ${rc}, stderr '${err}' (expected 1 and the name)")
  endif()
  if(EXISTS ${WORK}/bad.png)
    message(FATAL_ERROR "a screenshot was written for ${bad}")
  endif()
endforeach()
