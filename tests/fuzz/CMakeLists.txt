# libFuzzer harnesses of the readers that take a user's files (docs/testing.md "Fuzzing").
# In the fuzz preset (clang) each links libFuzzer's main and fuzzes; in every other build it
# links replay_main.cpp, and CTest replays the kept corpus through it.

set(burrow_fuzz_harnesses tiff_volume raw_volume hdf5_volume project_file project_values parameters
                           removal_csv)

add_library(burrow_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(burrow_fuzz_support PUBLIC burrow_core PRIVATE burrow_warnings)

foreach(harness ${burrow_fuzz_harnesses})
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE burrow_fuzz_support burrow_warnings HDF5::HDF5)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  if(BURROW_FUZZ)
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
    # -runs=0: run the corpus once, mutate nothing, write nothing.
    add_test(NAME fuzz_replay_${harness} COMMAND fuzz_${harness} -runs=0 ${corpus})
  else()
    target_sources(fuzz_${harness} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_replay_${harness} COMMAND fuzz_${harness} ${corpus})
  endif()
  set_tests_properties(fuzz_replay_${harness} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(BURROW_FUZZ OR BURROW_SANITIZE)
    # As tests/fuzz/run.sh fuzzes: HDF5's own failed mallocs and caches are not findings.
    set_tests_properties(fuzz_replay_${harness} PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=allocator_may_return_null=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endif()
endforeach()

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE burrow_fuzz_support burrow_warnings)
if(BURROW_FUZZ)
  # Instrumented for coverage like everything else; its main is its own.
  target_link_options(fuzz_make_seeds PRIVATE -fsanitize=fuzzer-no-link)
endif()
