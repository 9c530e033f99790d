foreach(case_name version help demo_and_info info_truncated info_foreign params volume_tifffile synth_tiny
       segment_bad_input data_safety readme_pipeline crosscheck_skimage real_removals verify_and_bench)
  add_test(NAME cli_${case_name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_cases.sh $<TARGET_FILE:burrow-cli> ${case_name}
            ${CMAKE_CURRENT_BINARY_DIR}/work/${case_name})
  set_tests_properties(cli_${case_name} PROPERTIES LABELS cli TIMEOUT 120)
endforeach()
# Generating and segmenting the tiny experiment takes ~40 s in release and about 15 minutes
# under ASan.
set_tests_properties(cli_synth_tiny PROPERTIES TIMEOUT 1800)
# The README's hand-run pipeline on the tiny experiment, simulation included: ~2 min here.
set_tests_properties(cli_readme_pipeline PROPERTIES TIMEOUT 1800)
# scikit-image needs about 3.5 GB and 30 s for the tiny scan.
set_tests_properties(cli_crosscheck_skimage PROPERTIES TIMEOUT 900 RESOURCE_LOCK memory)
# The tiny demo runs the whole pipeline (~2 min in release) and renders every movie kind:
# only where the CLI can render (builds with the UI).
if(TARGET burrow_scene)
  add_test(NAME cli_demo_tiny_render
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_cases.sh $<TARGET_FILE:burrow-cli> demo_tiny_render
            ${CMAKE_CURRENT_BINARY_DIR}/work/demo_tiny_render)
  set_tests_properties(cli_demo_tiny_render PROPERTIES LABELS cli TIMEOUT 1800 ENVIRONMENT
                       "BASELINE=${CMAKE_SOURCE_DIR}/tests/data/baseline/orbit-tiny.png")
endif()
